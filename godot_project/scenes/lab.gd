## The Motion Lab (the MDDE of thesis §7.2, Murphy 2011): the MuJoCo physics horse of
## `muybridge lab serve`, streamed live, with the panels to edit its motion while it runs and
## see the effect at once (docs/lab-protocol.md). This scene only assembles and routes: the
## service (lab/lab_service.gd) finds or starts the Python server, the client
## (lab/lab_client.gd) talks to it, the views and panels under lab/ draw and edit.
##   tools/godot4 --path godot_project res://scenes/lab.tscn [-- SERVE ARGS]
## run as the main scene, arguments after `--` go to `muybridge lab serve` (paths relative to
## the repository), e.g. `-- --gait-file data/optimised/trot-fr075.gait --froude 0.75`.
## Keys 1-4: side, front, top and three-quarter views; drag in the 3D view to orbit, wheel to
## zoom. The Panels menu shows and hides every panel.
## The top bar's MDDE / CMA switch: CMA mode (thesis §7.1) shows one limb played kinematically
## with the trunk still (the server's `horse: "cma"` frames) in a side view, its piecewise bone
## curves to edit feature by feature, the hoof's trail and cycle boxes and the kinematic CMA
## score after every edit; the physics horse is hidden meanwhile (it keeps running).
extends Control

const LabService := preload("res://lab/lab_service.gd")
const LabClient := preload("res://lab/lab_client.gd")
const LabModel := preload("res://lab/lab_model.gd")
const LabProtocol := preload("res://lab/lab_protocol.gd")
const FrameHistory := preload("res://lab/frame_history.gd")
const LabScreen := preload("res://lab/lab_screen.gd")
const UI := preload("res://lab/panels/ui.gd")
const CmaTrack := preload("res://lab/cma_track.gd")
const Coords := preload("res://lab/lab_coords.gd")

## Set before the scene enters the tree (tests, screenshots); the defaults suit a person.
var reuse_running := true
var info_path := "user://lab/server.json"
var save_dir := ""
var startup_timeout_s := 20.0
var server_args := PackedStringArray()  ## for `muybridge lab serve` (see above)

var service: Node
var client: Node
var model: RefCounted = null  ## LabModel, from welcome
var state := {}  ## the server's last state
var history: RefCounted = FrameHistory.new()
var welcomed := false
var fatal := ""  ## why the Lab cannot run ("" while it can), shown over the view
var last_error := ""
var last_score := {}
var last_saved := {}
var sent_ids := {}  ## message type -> the id it was last sent with (tests match frame.applied)
var curve := "humerus"  ## the selected bone curve
var limb := "FL"  ## the selected limb (its DOF of a two-sided curve, the limb plots, the CMA's)
var cma_mode := false  ## the server is in CMA mode (state.cma is not null)
var cma_frame := {}  ## the latest `horse: "cma"` frame
var cma_track: RefCounted = CmaTrack.new()  ## the hoof trail and cycle boxes
var last_cma_result := {}
var last_cma_error := ""

## the screen's parts (lab/lab_screen.gd), named here for the routing below and for tests
var screen: Control
var horse: Node3D
var ghost: Node3D  ## the evolve-from-here horse (frames with "horse": "evolved")
var camera: Camera3D
var stage: Node3D
var panels := {}  ## title -> the panel (a PanelContainer)
var gait_panel: VBoxContainer
var kd_panel: VBoxContainer
var score_panel: VBoxContainer
var save_panel: VBoxContainer
var evolve_panel: VBoxContainer
var cma_panel: VBoxContainer
var cma_curves: Control
var cma_score: Control
var cma_path: Control
var cma_horse: Node3D
var cma_overlay: MeshInstance3D
var status: PanelContainer
var motion_plot: Control
var edit_plot: Control
var _plots: Array[Control] = []
var _frame := {}
var _frame_new := false
var _ghost_frame := {}
var _ghost_new := false
var _first_frame := true
var _pending := {}  ## message id -> type, to route error replies
var _cma_pending := {}  ## cma_set_curve id -> its curve (to put it back when refused)
var _cma_new := false
var _cma_aim := false  ## point the camera at the CMA limb with the next cma frame
var _tried_own := false


func _ready() -> void:
	set_anchors_and_offsets_preset(Control.PRESET_FULL_RECT)
	_build()
	service = LabService.new()
	service.name = "Service"
	service.info_path = info_path
	service.save_dir = save_dir
	service.reuse_running = reuse_running
	service.startup_timeout_s = startup_timeout_s
	# the command line's user arguments are the server's only when the Lab is the program (a
	# test runner's or a screenshot script's are their own)
	var main_scene: bool = get_tree().current_scene == self
	service.server_args = OS.get_cmdline_user_args() if main_scene and server_args.is_empty() else server_args
	service.found.connect(_on_found)
	service.failed.connect(_on_failed)
	add_child(service)
	client = LabClient.new()
	client.name = "Client"
	client.welcome.connect(_on_welcome)
	client.state.connect(_apply_state)
	client.frame.connect(_on_frame)
	client.error.connect(_on_error)
	client.closed.connect(_on_closed)
	client.problem.connect(func(t: String) -> void: _note_error(t))
	client.score_result.connect(_on_score)
	client.saved.connect(_on_saved)
	client.evolve_progress.connect(func(m: Dictionary) -> void: evolve_panel.show_progress(m))
	client.evolve_done.connect(func(m: Dictionary) -> void: evolve_panel.show_done(m))
	client.cma_result.connect(_on_cma_result)
	add_child(client)
	start()


## Finds or starts the server and connects (again, after a failure).
func start() -> void:
	fatal = ""
	screen.show_message("")
	status.connection = "starting the lab server…"
	_tried_own = not reuse_running
	service.start()


## Sends a client message; returns its id (-1: not sent, the status line says why).
func send(msg: Dictionary) -> int:
	var id: int = client.send(msg)
	if id >= 0:
		_pending[id] = msg.type
		sent_ids[msg.type] = id
	return id


func is_ready() -> bool:
	return welcomed and client.is_open() and not history.is_empty()


# ---- service and connection ------------------------------------------------------------

func _on_found(url: String, token: String) -> void:
	status.connection = "connecting to %s…" % url
	client.connect_to(url, token)


func _on_failed(message: String) -> void:
	_show_fatal(message)


func _on_closed(reason: String) -> void:
	var was_welcomed := welcomed
	welcomed = false
	if not was_welcomed and not _tried_own:
		# the server in the info file would not have us (gone, or another token): start ours
		_tried_own = true
		status.connection = "starting the lab server…"
		service.start_own()
		return
	var tail: String = service.output().right(400)  # the server's last words, if it died
	_show_fatal("The lab server connection ended (%s).%s" % [reason, ("\n" + tail) if tail != "" else ""])


func _on_welcome(msg: Dictionary) -> void:
	welcomed = true
	model = LabModel.from(msg.model)
	horse.build(model)
	ghost.build(model)
	cma_horse.build(model)
	gait_panel.set_model(model)
	kd_panel.set_model(model)
	screen.curve_option.clear()
	var names: PackedStringArray = model.curve_names()
	for n in names:
		screen.curve_option.add_item(n)
	if not curve in names and not names.is_empty():
		curve = names[0]
	for p in _plots:
		p.set("model", model)
	status.connection = "connected (%s)" % client.url
	_first_frame = true
	_apply_state(msg.state)
	select_curve(curve)


func _apply_state(msg: Dictionary) -> void:
	state = msg
	gait_panel.apply_state(state)
	kd_panel.apply_state(state)
	evolve_panel.apply_state(state)
	if not state.get("evolved", false):
		ghost.visible = false
	for p in _plots:
		p.set("state", state)
		p.neck_offset = float(state.offsets[0]) if state.offsets.size() > 0 else 0.0
	if state.curves.has(curve):
		edit_plot.set_points(state.curves[curve])
	cma_panel.apply_state(state)
	var cma: Variant = state.get("cma")
	var entering: bool = cma is Dictionary and not cma_mode
	if cma is Dictionary and str(cma.get("limb", limb)) != limb:
		_set_limb(str(cma.limb))  # another client, or the server's choice
	if (cma is Dictionary) != cma_mode:
		_set_cma_mode(cma is Dictionary)
	if cma is Dictionary:
		_show_cma_curves(entering)


func _on_frame(msg: Dictionary) -> void:
	var which: String = msg.get("horse", "hand")
	if which != "hand":  # another horse: never mixed into the plots
		if which == "evolved":
			_ghost_frame = msg
			_ghost_new = true
		elif which == "cma" and cma_mode:
			cma_frame = msg
			_cma_new = true
			var l := LabProtocol.LIMBS.find(limb)
			cma_track.add(msg, l, 1.0 / maxf(float(state.get("stride_frequency", 1.0)), 0.05))
			cma_curves.phase = float(msg.phase[l])
		return
	history.add(msg)
	_frame = msg
	_frame_new = true


func _on_error(msg: Dictionary) -> void:
	var text := str(msg.message)
	_note_error(text)
	var of: String = _pending.get(int(msg.get("id", -1)), "")
	if of == "score":
		score_panel.failed(text)
	elif of in ["save", "load"]:
		save_panel.show_error(text)
	elif of in ["cma", "cma_set_curve", "cma_apply"]:
		last_cma_error = text
		cma_panel.show_error(text)
		var c: String = _cma_pending.get(int(msg.get("id", -1)), "")
		_cma_pending.erase(int(msg.get("id", -1)))
		if c != "" and state.get("cma") is Dictionary and state.cma.curves.has(c):
			cma_curves.revert(c, str(state.cma.curves[c]))  # keep the last good curve
			_show_cma_selection()


func _on_cma_result(msg: Dictionary) -> void:
	_cma_pending.erase(int(msg.get("id", -1)))
	last_cma_result = msg
	cma_score.show_result(msg)


func _on_score(msg: Dictionary) -> void:
	last_score = msg
	score_panel.show_result(msg)


func _on_saved(msg: Dictionary) -> void:
	last_saved = msg
	save_panel.show_saved(msg)


func _note_error(text: String) -> void:
	last_error = text
	status.last_error = text
	status.show_frame(_frame, state)


func _show_fatal(text: String) -> void:
	fatal = text
	status.connection = "not connected"
	screen.show_message(text)
	status.show_frame(_frame, state)


# ---- selection ---------------------------------------------------------------------------

func select_curve(curve_name: String) -> void:
	curve = curve_name
	UI.select_text(screen.curve_option, curve)
	for p in [motion_plot, edit_plot]:
		p.set("curve", curve)
	if state.has("curves") and state.curves.has(curve):
		edit_plot.select_curve(curve, state.curves[curve])
	if model != null:
		kd_panel.highlight(str(model.curve_dof(curve, limb).get("dof", "")))
	if cma_mode and curve_name in cma_curves.names:
		cma_curves.select(curve_name)


func select_limb(limb_name: String) -> void:
	_set_limb(limb_name)
	if cma_mode:
		send(LabProtocol.message("cma", {"enabled": true, "limb": limb}))


func _set_limb(limb_name: String) -> void:
	limb = limb_name
	UI.select_text(screen.limb_option, limb)
	for p in _plots:
		p.set("limb", limb)
	select_curve(curve)
	if cma_mode:
		_show_cma_curves(false)
		_cma_aim = true


# ---- CMA mode ------------------------------------------------------------------------------

## The top bar's switch: asks the server (the mode follows its state).
func select_mode(m: String) -> void:
	var on := m == "CMA"
	if on == cma_mode:
		screen.set_mode(m)
		return
	var id := send(LabProtocol.message("cma", {"enabled": on, "limb": limb}) if on
		else LabProtocol.message("cma", {"enabled": false}))
	if id < 0:  # not sent (the status line says why): the switch shows the mode we are in
		screen.set_mode("CMA" if cma_mode else "MDDE")


func _set_cma_mode(on: bool) -> void:
	cma_mode = on
	screen.set_mode("CMA" if on else "MDDE")
	horse.visible = not on
	if on:
		ghost.visible = false
	elif state.get("evolved", false) and not _ghost_frame.is_empty():
		ghost.visible = true
	cma_horse.visible = on
	cma_overlay.visible = on
	cma_track.clear()
	cma_frame = {}
	status.mode = ("CMA mode: %s, kinematic, trunk still" % limb) if on else ""
	if on:
		_cma_aim = true
		camera.set_view(0)
		cma_curves.grab_focus.call_deferred()
	else:
		camera.set_view(0)
		_first_frame = true  # back to the physics horse at once
		cma_score.clear()
		cma_panel.clear_error()


## The selected limb's curves from state.cma on the CMA curve plot, its bones in their colours.
func _show_cma_curves(fresh: bool) -> void:
	if model == null or not state.get("cma") is Dictionary:
		return
	var texts: Dictionary = state.cma.curves
	var names := PackedStringArray()
	for n in model.limb_curves(limb):
		if texts.has(n):
			names.append(n)
	cma_curves.set_curves(names, texts, fresh)
	var l := LabProtocol.LIMBS.find(limb)
	var colours := {}
	var chain: PackedInt32Array = model.chains[l]
	for k in mini(chain.size(), names.size()):
		colours[chain[k]] = cma_curves.colour(k)
	cma_horse.set_focus(l, colours)
	status.mode = "CMA mode: %s, kinematic, trunk still" % limb
	_show_cma_selection()


func _show_cma_selection() -> void:
	var c: RefCounted = cma_curves.curve()
	cma_panel.show_selection(cma_curves.selection_text(), cma_curves.selected_curve,
		c.to_text() if c != null else "", c.feature_span(cma_curves.feature()) if c != null else Vector2i.ZERO)


func _on_cma_edited(c: String, piecewise: String, _final: bool) -> void:
	cma_panel.clear_error()
	var id := send(LabProtocol.message("cma_set_curve", {"curve": c, "piecewise": piecewise}))
	if id >= 0:
		_cma_pending[id] = c


## The side view of the CMA limb: from its own side, at the height of its middle.
func _aim_at_cma_limb() -> void:
	var l := LabProtocol.LIMBS.find(limb)
	var chain: PackedInt32Array = model.chains[l]
	if chain.is_empty() or cma_frame.is_empty():
		return
	var top: Array = cma_frame.bones[chain[0]]
	var x := 0.0
	for b in chain:
		x += float(cma_frame.bones[b][0]) / chain.size()
	camera.target = Coords.point([x, float(top[1]), float(top[2]) * 0.5])
	camera.heading = 0.0
	camera.yaw = -90.0 if limb.ends_with("L") else 90.0
	camera.pitch = 4.0
	camera.distance = clampf(float(top[2]) * 1.2 + 0.5, 1.6, 3.0)  # the limb fills the view
	camera.snap()
	stage.follow(camera.target)


func _on_edited(c: String, index: int, value: float, _final: bool) -> void:
	send(LabProtocol.set_point(c, index, value))


# ---- every frame -------------------------------------------------------------------------

func _process(_delta: float) -> void:
	if _ghost_new:
		_ghost_new = false
		ghost.apply(_ghost_frame)
		ghost.visible = not cma_mode and state.get("evolved", false)
	if ghost.visible and not horse.frames.is_empty():
		_place_ghost()
	if _cma_new and cma_mode:
		_cma_new = false
		cma_horse.apply(cma_frame)
		if _cma_aim:
			_cma_aim = false
			_aim_at_cma_limb()
		cma_overlay.update(cma_track, 1.0 if limb.ends_with("L") else -1.0)
		cma_path.set("frame", cma_frame)
		for p in [cma_curves, cma_path]:
			if p.is_visible_in_tree():
				p.queue_redraw()
	if not _frame_new:
		return
	_frame_new = false
	horse.apply(_frame)
	if not cma_mode:
		# with the evolved horse beside it, the camera looks between the two
		camera.target = horse.trunk_position() if not ghost.visible \
			else (horse.trunk_position() + ghost.trunk_position()) * 0.5
		camera.heading = float(_frame.heading)
		if _first_frame:
			camera.snap()
			_first_frame = false
		stage.follow(camera.target)
	status.show_frame(_frame, state)
	for p in _plots:
		if p.is_visible_in_tree() and not p in [cma_curves, cma_path, cma_score]:
			p.queue_redraw()


## The evolved horse beside the hand-made one: its physics runs in a world of its own (from
## standing where the evolution started), so it is drawn with its trunk level with the
## hand-made trunk, EVOLVED_OFFSET to that horse's right; each moves as its own physics does.
func _place_ghost() -> void:
	var own: Vector3 = ghost.trunk_position() - ghost.position  # where its physics has it
	var hand: Vector3 = horse.trunk_position()
	var side: Vector3 = Coords.heading_basis(float(_frame.get("heading", 0.0))) * screen.EVOLVED_OFFSET
	ghost.position = Vector3(hand.x - own.x, 0.0, hand.z - own.z) + side


func _unhandled_key_input(event: InputEvent) -> void:
	var key := event as InputEventKey
	if key != null and key.pressed and not key.echo and key.keycode >= KEY_1 and key.keycode <= KEY_4:
		camera.set_view(key.keycode - KEY_1)
		accept_event()


func set_panel_visible(title: String, on: bool) -> void:
	screen.set_panel_visible(title, on)


func _build() -> void:
	screen = LabScreen.new()
	add_child(screen)
	for part in ["horse", "ghost", "camera", "stage", "panels", "gait_panel", "kd_panel", "score_panel",
			"save_panel", "evolve_panel", "status", "motion_plot", "edit_plot", "cma_panel", "cma_curves",
			"cma_score", "cma_path", "cma_horse", "cma_overlay"]:
		set(part, screen.get(part))
	_plots.assign(screen.plots)
	for p in _plots:
		p.set("history", history)
	screen.request.connect(send)
	screen.curve_selected.connect(select_curve)
	screen.limb_selected.connect(select_limb)
	screen.retry.connect(start)
	screen.mode_selected.connect(select_mode)
	cma_path.set("track", cma_track)
	cma_curves.edited.connect(_on_cma_edited)
	cma_curves.selection_changed.connect(_show_cma_selection)
	edit_plot.edited.connect(_on_edited)
	edit_plot.shifted.connect(func(c: String, values: Array) -> void: send(LabProtocol.set_curve(c, values)))
	select_limb(limb)
