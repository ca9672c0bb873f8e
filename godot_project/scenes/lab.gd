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
extends Control

const LabService := preload("res://lab/lab_service.gd")
const LabClient := preload("res://lab/lab_client.gd")
const LabModel := preload("res://lab/lab_model.gd")
const LabProtocol := preload("res://lab/lab_protocol.gd")
const FrameHistory := preload("res://lab/frame_history.gd")
const LabScreen := preload("res://lab/lab_screen.gd")
const UI := preload("res://lab/panels/ui.gd")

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
var limb := "FL"  ## the selected limb (its DOF of a two-sided curve, the limb plots)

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


func _on_frame(msg: Dictionary) -> void:
	var which: String = msg.get("horse", "hand")
	if which != "hand":  # another horse: never mixed into the plots
		if which == "evolved":
			_ghost_frame = msg
			_ghost_new = true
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


func select_limb(limb_name: String) -> void:
	limb = limb_name
	UI.select_text(screen.limb_option, limb)
	for p in _plots:
		p.set("limb", limb)
	select_curve(curve)


func _on_edited(c: String, index: int, value: float, _final: bool) -> void:
	send(LabProtocol.set_point(c, index, value))


# ---- every frame -------------------------------------------------------------------------

func _process(_delta: float) -> void:
	if _ghost_new:
		_ghost_new = false
		ghost.apply(_ghost_frame)
		ghost.visible = true
	if not _frame_new:
		return
	_frame_new = false
	horse.apply(_frame)
	camera.target = horse.trunk_position()
	camera.heading = float(_frame.heading)
	if _first_frame:
		camera.snap()
		_first_frame = false
	stage.follow(camera.target)
	status.show_frame(_frame, state)
	for p in _plots:
		if p.is_visible_in_tree():
			p.queue_redraw()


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
			"save_panel", "evolve_panel", "status", "motion_plot", "edit_plot"]:
		set(part, screen.get(part))
	_plots.assign(screen.plots)
	for p in _plots:
		p.set("history", history)
	screen.request.connect(send)
	screen.curve_selected.connect(select_curve)
	screen.limb_selected.connect(select_limb)
	screen.retry.connect(start)
	edit_plot.edited.connect(_on_edited)
	select_limb(limb)
