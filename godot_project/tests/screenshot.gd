## Screenshot smoke test: renders the main scene in a real window and fails on a blank frame.
##   xvfb-run godot4 --rendering-driver opengl3 --path godot_project -s res://tests/screenshot.gd \
##       -- --out FILE.png [--scene res://scenes/main.tscn] [--frames 10]
## (Not under --headless: that renders nothing.) Exit 0: saved and not blank; 1: blank; 2: usage
## or load failure.
extends SceneTree

const ImageStats := preload("res://tests/support/image_stats.gd")


func _initialize() -> void:
	_run.call_deferred()


func _run() -> void:
	var args := OS.get_cmdline_user_args()
	var out := _option(args, "--out", "")
	var scene_path := _option(args, "--scene", "res://scenes/main.tscn")
	var warmup := int(_option(args, "--frames", "10"))
	if out == "":
		printerr("screenshot.gd: --out FILE.png is required")
		quit(2)
		return
	if DisplayServer.get_name() == "headless":
		printerr("screenshot.gd: the headless display renders nothing; run under Xvfb without --headless")
		quit(2)
		return
	var packed := load(scene_path) as PackedScene
	if packed == null:
		printerr("screenshot.gd: cannot load %s" % scene_path)
		quit(2)
		return
	change_scene_to_packed(packed)
	# a few frames for the scene to enter the tree, shaders to compile and shadows to settle
	for i in warmup:
		await process_frame
	await RenderingServer.frame_post_draw
	var image := root.get_viewport().get_texture().get_image()
	var err := image.save_png(out)
	if err != OK:
		printerr("screenshot.gd: cannot write %s: %s" % [out, error_string(err)])
		quit(2)
		return
	var stats := ImageStats.measure(image)
	var verdict := "BLANK" if ImageStats.is_blank(stats) else "ok"
	print("screenshot: %s %dx%d, %d distinct colours, luma stddev %.3f, renderer %s on %s -> %s" % [
		verdict, image.get_width(), image.get_height(), stats.distinct_colours, stats.luma_stddev,
		RenderingServer.get_current_rendering_method(), RenderingServer.get_video_adapter_name(), out])
	quit(1 if ImageStats.is_blank(stats) else 0)


func _option(args: PackedStringArray, key: String, default: String) -> String:
	var i := args.find(key)
	return args[i + 1] if i >= 0 and i + 1 < args.size() else default
