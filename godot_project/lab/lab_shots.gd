## Pictures of the Motion Lab with every panel open, after a few seconds of the default trot
## against the real server (which the Lab starts itself):
##   DIR/mdde.png        the whole Lab (three-quarter view), the motion scored and saved
##   DIR/mdde-drag.png   side view, a humerus data point half-way through a mouse drag
##                       (selected, green) on the Curve edit panel
##   xvfb-run -a -s "-screen 0 1280x720x24" godot4 --rendering-driver opengl3 \
##       --resolution 1280x720 --path godot_project -s res://lab/lab_shots.gd -- --out DIR \
##       [--seconds 5] [--seed-trot]
## The motion is the evolved Fr 0.75 trot (data/optimised/trot-fr075.gait), which stays up;
## --seed-trot: the Lab's default, the seed trot, which falls.
## Exit 0: both written and not blank; 1: blank or the Lab did not start; 2: usage.
extends SceneTree

const ImageStats := preload("res://tests/support/image_stats.gd")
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
	var seconds := float(_option(args, "--seconds", "5"))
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
	_finish(lab, 0 if ok else 1)


func _finish(lab: Node, code: int) -> void:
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
