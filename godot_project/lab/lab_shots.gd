## Pictures of the Motion Lab against the real server (which the Lab starts itself):
##   DIR/mdde.png        the whole Lab with every MDDE panel (three-quarter view), after a few
##                       seconds of the trot, the motion scored and saved
##   DIR/mdde-drag.png   side view, a humerus data point half-way through a mouse drag
##                       (selected, green) on the Curve edit panel
##   DIR/cma.png         CMA mode (thesis §7.1) on the HL limb: the limb bright in its curves'
##                       colours, the rest of the horse faint, the piecewise curves with a
##                       selected feature just raised, the hoof trail and the cycle boxes (3D
##                       and side view), the CMA score with the tick of the score before the edit
##   DIR/evolve.png      evolve from here: the evolved horse (translucent blue) beside the
##                       hand-made one, the Evolve panel with the progress and the result
##   DIR/turn.png        balance `placement` (§7.2.2), front view 2 s into a 30° left turn
##                       made by the hooves (3 s after a reset): the right fore and left hind
##                       abducted in stance
##   xvfb-run -a -s "-screen 0 1280x720x24" godot4 --rendering-driver opengl3 \
##       --resolution 1280x720 --path godot_project -s res://lab/lab_shots.gd -- --out DIR \
##       [--seconds 5] [--seed-trot] [--shots mdde,cma,evolve,turn]
## The motion is the evolved Fr 0.75 trot (data/optimised/trot-fr075.gait), which stays up;
## --seed-trot: the Lab's default, the seed trot, which falls.
## --shots: which of them (mdde covers mdde.png and mdde-drag.png; default all).
## Exit 0: all written and not blank; 1: blank or the Lab did not start; 2: usage.
extends SceneTree

const ImageStats := preload("res://tests/support/image_stats.gd")
const LabProtocol := preload("res://lab/lab_protocol.gd")
const LAB := "res://scenes/lab.tscn"
const DRAG_POINT := 14


func _initialize() -> void:
	_run.call_deferred()


func _run() -> void:
	var args := OS.get_cmdline_user_args()
	var out := _option(args, "--out", "")
	if out == "" or DisplayServer.get_name() == "headless":
		printerr("lab_shots.gd: --out DIR is required, and a display (Xvfb, not --headless)")
		quit(2)
		return
	# Godot runs in godot_project/ (--path): a relative DIR is the repository's, as the command
	# above is typed from the repository root
	if out.is_relative_path():
		out = preload("res://lab/lab_service.gd").repo_root().path_join(out)
	DirAccess.make_dir_recursive_absolute(out)
	var lab: Node = (load(LAB) as PackedScene).instantiate()
	lab.reuse_running = false
	lab.info_path = "user://lab/shots-server.json"
	lab.startup_timeout_s = 30.0
	# the evolved trot that stays up (docs/lab-protocol.md; the seed trot falls at Fr 1);
	# --seed-trot for the Lab's default motion
	if not args.has("--seed-trot"):
		lab.server_args = PackedStringArray(["--gait-file", "data/optimised/trot-fr075.gait", "--froude", "0.75"])
	root.add_child(lab)
	current_scene = lab
	# software rendering is slow: draw only the frames that are shot
	RenderingServer.render_loop_enabled = false
	var t0 := Time.get_ticks_msec()
	while not lab.is_ready() and lab.fatal == "" and Time.get_ticks_msec() - t0 < 35000:
		await process_frame
	if not lab.is_ready():
		printerr("lab_shots.gd: the Lab did not start: %s" % lab.fatal)
		await _shot(lab, out.path_join("mdde-error.png"))
		_finish(lab, 1)
		return
	var shots := _option(args, "--shots", "mdde,cma,evolve,turn").split(",")
	var ok := true
	if "mdde" in shots:
		ok = await _mdde(lab, out, float(_option(args, "--seconds", "5")), t0) and ok
	if "cma" in shots:
		ok = await _cma(lab, out) and ok
	if "evolve" in shots:
		ok = await _evolve(lab, out) and ok
	if "turn" in shots:
		ok = await _turn(lab, out) and ok
	_finish(lab, 0 if ok else 1)


func _mdde(lab: Node, out: String, seconds: float, t0: int) -> bool:
	# the Score and Save panels with something in them: score the motion meanwhile, then save
	lab.score_panel.score.pressed.emit()
	while (lab.history.now() < seconds or lab.score_panel.running) and Time.get_ticks_msec() - t0 < 60000:
		await process_frame
	lab.save_panel.name_field.text = "lab-shot"
	lab.save_panel._send("save")
	while lab.last_saved.is_empty() and Time.get_ticks_msec() - t0 < 65000:
		await process_frame
	lab.camera.set_view(3)
	lab.camera.snap()
	var ok := await _shot(lab, out.path_join("mdde.png"))
	# side view, a drag in progress: press on the dot, move it up 10°, shoot, then release
	lab.camera.set_view(0)
	lab.camera.snap()
	var plot: Control = lab.edit_plot
	var rect: Rect2 = plot._plot_rect()
	var at: Vector2 = plot._point_px(rect, DRAG_POINT)
	var r: Vector2 = plot._range
	var value: float = plot.points()[DRAG_POINT] + 10.0
	var to := Vector2(at.x, plot.to_y(rect, value, r.x, r.y))
	var origin := plot.get_global_rect().position
	_mouse(origin + at, true, true)
	await process_frame
	for k in range(1, 11):
		_mouse(origin + at.lerp(to, k / 10.0), false, true)
		await process_frame
	# a cycle of the edited motion, so the motion curve shows its effect
	var t1: float = lab.history.now()
	while lab.history.now() < t1 + 1.0 / float(lab.state.stride_frequency) and Time.get_ticks_msec() - t0 < 80000:
		await process_frame
	ok = await _shot(lab, out.path_join("mdde-drag.png")) and ok
	_mouse(origin + to, true, false)
	await process_frame
	return ok


## CMA mode on HL: a few cycles, then the tibia's MAX near phase 0.58 (late stance) lowered by
## 5° and moved on by 0.02 (the score moves: on this trot the fore hooves never reach the ground
## with the trunk still, the hind ones do), and a cycle more so that the blue box of the edited
## cycle grows beside the black one before it.
func _cma(lab: Node, out: String) -> bool:
	lab.select_limb("HL")
	lab.select_mode("CMA")
	var t0 := Time.get_ticks_msec()
	while (not lab.cma_mode or lab.last_cma_result.is_empty() or lab.cma_track.cycles < 2) \
			and Time.get_ticks_msec() - t0 < 20000:
		await process_frame
	if not lab.cma_mode:
		printerr("lab_shots.gd: CMA mode did not start (%s)" % lab.last_error)
		return false
	var plot: Control = lab.cma_curves
	var k := _feature_near(plot, "tibia", 0.58)
	var results: int = lab.cma_score.updates
	plot.select("tibia", k)
	for i in 5:
		plot.nudge_value(-1.0)
		await process_frame
	plot.nudge_position(0.02)
	while lab.cma_score.updates < results + 1 and Time.get_ticks_msec() - t0 < 30000:
		await process_frame
	var cycles: int = lab.cma_track.cycles
	while lab.cma_track.cycles < cycles + 1 and Time.get_ticks_msec() - t0 < 35000:
		await process_frame
	# the blue box part-way through its cycle
	var frames_until := Time.get_ticks_msec() + int(600.0 / float(lab.state.stride_frequency))
	while Time.get_ticks_msec() < frames_until:
		await process_frame
	return await _shot(lab, out.path_join("cma.png"))


## The feature of a curve nearest phase `at`.
func _feature_near(plot: Control, curve_name: String, at: float) -> int:
	plot.select(curve_name, 0)
	var c: RefCounted = plot.curve()
	var best := 0
	var features: Array = c.features()
	for k in features.size():
		if absf(c.feature_point(features[k]).x - at) < absf(c.feature_point(features[best]).x - at):
			best = k
	return best


## Evolve from here, small (population 6, 2 generations), shot once it is done: the evolved
## horse beside the hand-made one, both trotting.
func _evolve(lab: Node, out: String) -> bool:
	if lab.cma_mode:
		lab.select_mode("MDDE")
	var t0 := Time.get_ticks_msec()
	while lab.cma_mode and Time.get_ticks_msec() - t0 < 5000:
		await process_frame
	lab.select_limb("FL")
	for title in ["Spring-dampers", "Save / Load"]:
		lab.set_panel_visible(title, false)
	lab.set_panel_visible("Evolve", true)
	lab.evolve_panel.population.value = 6
	lab.evolve_panel.generations.value = 2
	lab.evolve_panel.start.pressed.emit()
	var done := [false]
	lab.client.evolve_done.connect(func(_m: Dictionary) -> void: done[0] = true)
	while not done[0] and Time.get_ticks_msec() - t0 < 90000:
		await process_frame
	if not done[0]:
		printerr("lab_shots.gd: the evolution did not end (%s)" % lab.last_error)
		return false
	var t1: float = lab.history.now()
	while lab.history.now() < t1 + 1.5 and Time.get_ticks_msec() - t0 < 100000:
		await process_frame
	lab.camera.set_view(3)
	lab.camera.yaw = -22.0  # more from the front than the three-quarter view: both horses apart
	lab.camera.distance = 5.6
	lab.camera.snap()
	return await _shot(lab, out.path_join("evolve.png"))


## Balance `placement` through the Gait panel's switch, Reset, 3 s of trot, then Turn left
## (30°), shot from the front 2 s later.
func _turn(lab: Node, out: String) -> bool:
	if lab.cma_mode:
		lab.select_mode("MDDE")
	var panel: Control = lab.gait_panel
	var i := Array(LabProtocol.BALANCE_MODES).find("placement")
	panel.balance.select(i)
	panel.balance.item_selected.emit(i)
	# from standing: three seconds of trot (the pytest turns after three cycles), then the turn
	panel.reset.pressed.emit()
	var t0 := Time.get_ticks_msec()
	while lab.history.now() > 1.0 and Time.get_ticks_msec() - t0 < 10000:  # the reset arrives
		await process_frame
	while lab.history.now() < 3.0 and Time.get_ticks_msec() - t0 < 20000:
		await process_frame
	panel.turn_by.value = 30.0
	panel.request.emit(LabProtocol.turn(panel.turn_by.value))
	var t1: float = lab.history.now()
	while lab.history.now() < t1 + 2.0 and Time.get_ticks_msec() - t0 < 30000:
		await process_frame
	if str(lab.state.get("balance", "")) != "placement":
		printerr("lab_shots.gd: balance is %s, not placement" % lab.state.get("balance"))
		return false
	lab.camera.set_view(1)
	lab.camera.snap()
	return await _shot(lab, out.path_join("turn.png"))


func _finish(lab: Node, code: int) -> void:
	lab.client.close()  # first: the server then stops at once (no close handshake to wait for)
	lab.get_node("Service").stop()
	quit(code)


func _shot(lab: Node, path: String) -> bool:
	for p in lab._plots:
		p.queue_redraw()
	RenderingServer.render_loop_enabled = true
	await RenderingServer.frame_post_draw
	await RenderingServer.frame_post_draw  # the 3D view's SubViewport draws a frame behind
	RenderingServer.render_loop_enabled = false
	var image := root.get_viewport().get_texture().get_image()
	var stats: Dictionary = ImageStats.measure(image)
	if image.save_png(path) != OK:
		printerr("lab_shots.gd: cannot write %s" % path)
		return false
	print("lab_shots: %s %dx%d, %d colours, sim t %.1f s" % [path, image.get_width(), image.get_height(),
		stats.distinct_colours, lab.history.now()])
	return not ImageStats.is_blank(stats)


func _mouse(at: Vector2, button: bool, pressed: bool) -> void:
	var ev: InputEventMouse
	if button:
		var b := InputEventMouseButton.new()
		b.button_index = MOUSE_BUTTON_LEFT
		b.pressed = pressed
		ev = b
	else:
		ev = InputEventMouseMotion.new()
	ev.button_mask = MOUSE_BUTTON_MASK_LEFT if pressed else 0
	ev.position = at
	ev.global_position = at
	Input.parse_input_event(ev)


func _option(args: PackedStringArray, name: String, fallback: String) -> String:
	var i := args.find(name)
	return args[i + 1] if i >= 0 and i + 1 < args.size() else fallback
