## Loads a glTF file at run time (GLTFDocument, as a game would), plays one of its animations
## and checks it: a Skeleton3D, a skinned mesh, the animation; optionally saves a picture.
##   godot4 [--headless] --path godot_project -s res://tests/gltf_view.gd -- --file F.glb
##       [--animation plan] [--time 3.0] [--out FILE.png] [--expect FILE.json]
## --expect: {"time": t, "animation": name, "hooves": {bone name: [x, y, z] (Godot frame)}}:
## each bone's origin at that time must be within 1 mm. Exit 0 fine, 1 a check failed, 2 usage.
extends SceneTree


func _initialize() -> void:
	_run.call_deferred()


func _option(args: PackedStringArray, name: String, fallback: String) -> String:
	var i := args.find(name)
	return args[i + 1] if i >= 0 and i + 1 < args.size() else fallback


func _first(node: Node, cls: String) -> Node:
	var found := node.find_children("*", cls, true, false)
	return found[0] if found.size() > 0 else null


func _run() -> void:
	var args := OS.get_cmdline_user_args()
	var file := _option(args, "--file", "")
	var doc := GLTFDocument.new()
	var state := GLTFState.new()
	if file == "" or doc.append_from_file(file, state) != OK:
		printerr("gltf_view.gd: cannot read --file %s" % file)
		quit(2)
		return
	var scene := doc.generate_scene(state)
	root.add_child(scene)
	var skeleton := _first(scene, "Skeleton3D") as Skeleton3D
	var mesh := _first(scene, "MeshInstance3D") as MeshInstance3D
	var player := _first(scene, "AnimationPlayer") as AnimationPlayer
	var fail := []
	if skeleton == null or mesh == null or player == null:
		printerr("gltf_view.gd: missing skeleton %s, mesh %s or animations %s" % [skeleton, mesh, player])
		quit(1)
		return
	if mesh.skin == null:
		fail.append("the mesh has no skin")
	var anim := _option(args, "--animation", "plan")
	var t := float(_option(args, "--time", "0.0"))
	var expect_path := _option(args, "--expect", "")
	var expect := {}
	if expect_path != "":
		expect = JSON.parse_string(FileAccess.get_file_as_string(expect_path))
		anim = expect.animation
		t = float(expect.time)
	if not player.has_animation(anim):
		printerr("gltf_view.gd: no animation %s in %s" % [anim, player.get_animation_list()])
		quit(1)
		return
	player.play(anim)
	player.seek(t, true)
	player.pause()
	print("gltf_view: %d bones, %d surfaces, animations %s" % [skeleton.get_bone_count(),
		mesh.mesh.get_surface_count(), player.get_animation_list()])
	for bone in expect.get("hooves", {}):
		var i := skeleton.find_bone(bone)
		if i < 0:
			fail.append("no bone %s" % bone)
			continue
		var got := (skeleton.global_transform * skeleton.get_bone_global_pose(i)).origin
		var want_a: Array = expect.hooves[bone]
		var want := Vector3(want_a[0], want_a[1], want_a[2])
		var err := got.distance_to(want)
		print("gltf_view: %s at %s, reference %s: %.3f mm" % [bone, got, want, err * 1000.0])
		if err > 0.001:
			fail.append("%s %.3f mm from the reference" % [bone, err * 1000.0])
	var out := _option(args, "--out", "")
	if out != "":
		var cam := Camera3D.new()
		root.add_child(cam)
		var centre := (skeleton.global_transform * skeleton.get_bone_global_pose(0)).origin
		cam.look_at_from_position(centre + Vector3(-4.5, 0.2, 1.2), centre + Vector3(0, -0.3, 0))
		cam.current = true
		var sun := DirectionalLight3D.new()
		sun.rotation_degrees = Vector3(-50, -30, 0)
		sun.shadow_enabled = true
		root.add_child(sun)
		var env := WorldEnvironment.new()
		env.environment = Environment.new()
		env.environment.background_mode = Environment.BG_COLOR
		env.environment.background_color = Color(0.62, 0.72, 0.85)
		env.environment.ambient_light_source = Environment.AMBIENT_SOURCE_COLOR
		env.environment.ambient_light_color = Color(0.55, 0.55, 0.6)
		root.add_child(env)
		var ground := MeshInstance3D.new()
		var plane := PlaneMesh.new()
		plane.size = Vector2(40, 40)
		ground.mesh = plane
		ground.position = Vector3(centre.x, 0, centre.z)
		var gm := StandardMaterial3D.new()
		gm.albedo_color = Color(0.35, 0.5, 0.25)
		ground.material_override = gm
		root.add_child(ground)
		for i in 8:
			await process_frame
		var img := root.get_viewport().get_texture().get_image()
		img.save_png(out)
		print("gltf_view: saved %s" % out)
	for f in fail:
		printerr("gltf_view.gd: " + f)
	quit(1 if fail.size() > 0 else 0)
