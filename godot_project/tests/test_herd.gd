## The herd scene (scenes/herd.tscn, thesis §9.2.5): at least 20 horses of at least 3
## morphologies from the committed herd (data/herd/herd.json, `muybridge herd`), driven by the
## native KgtsHerd, trot forward together, and really differ in size.
extends "res://tests/test_case.gd"

const SCENE := "res://scenes/herd.tscn"
const MANIFEST := "res://data/herd/herd.json"


func _herd(terrain := "") -> Node:
	var packed := load(SCENE) as PackedScene
	if not check(packed != null, "cannot load %s" % SCENE):
		return null
	var scene := packed.instantiate()
	scene.follow_camera = false
	scene.terrain_path = terrain
	add_child(scene)
	if not check(scene.error == "", "herd failed to load: %s" % scene.error):
		return null
	scene.set_process(false)  # the test steps it
	return scene


func test_at_least_20_horses_of_at_least_3_morphologies() -> void:
	var scene := _herd()
	if scene == null:
		return
	check(scene.horse_count() >= 20, "%d horses" % scene.horse_count())
	var heights := {}
	for m in scene.morphologies():
		heights[snappedf(m["hip_height"], 0.01)] = true
	check(heights.size() >= 3, "distinct hip heights: %s" % [heights.keys()])
	# the manifest's members are all there, each with its own library
	var doc = JSON.parse_string(FileAccess.get_file_as_string(MANIFEST))
	check_eq(scene.morphologies().size(), doc["members"].size(), "members")
	for m in scene.morphologies():
		check_near(m["library"].get_hip_height(), m["hip_height"], 1e-9, "%s hip" % m["name"])
		check(m["froude"] > 1.5 and m["froude"] <= 2.5, "%s trots at Fr %f" % [m["name"], m["froude"]])


func test_the_herd_trots_forward_together() -> void:
	var scene := _herd()
	if scene == null:
		return
	var start := {}
	for m in scene.morphologies():
		start[m["name"]] = m["herd"].get_root_x()
	for i in 120:
		scene.step(1.0 / 60.0)
	var speed: float = scene.speed
	for m in scene.morphologies():
		var before: PackedFloat64Array = start[m["name"]]
		var after: PackedFloat64Array = m["herd"].get_root_x()
		for k in after.size():
			var v := (after[k] - before[k]) / 2.0
			# every horse at the herd's speed (its Froude number was chosen for it)
			check_near(v, speed, 0.08 * speed, "%s #%d speed" % [m["name"], k])
		var gaits: PackedStringArray = m["herd"].get_gaits()
		for g in gaits:
			check_eq(g, "trot", "%s gait" % m["name"])
	# hooves come and go: some contact pattern changes over the run
	var m0: Dictionary = scene.morphologies()[0]
	var c1: PackedByteArray = m0["herd"].get_contacts()
	scene.step(0.2)
	var c2: PackedByteArray = m0["herd"].get_contacts()
	check(c1 != c2, "contacts did not change in 0.2 s of trotting")


func test_morphologies_are_drawn_at_their_own_size() -> void:
	var scene := _herd()
	if scene == null:
		return
	# the thoracic box (bone 0) of each morphology's first horse: its height above the ground
	# is the model's trunk height, which grows with the hip height
	var by_hip := []
	for m in scene.morphologies():
		var buf: PackedFloat32Array = m["herd"].get_bone_world_buffer(0)
		check_eq(buf.size(), 12 * int(m["count"]), "%s buffer" % m["name"])
		by_hip.append([float(m["hip_height"]), buf[7]])  # origin y (row-major 3x4: index 7)
		var meshes: Array = m["meshes"]
		check_eq(meshes.size(), m["library"].get_bone_count(), "%s MultiMeshes" % m["name"])
	by_hip.sort_custom(func(a, b): return a[0] < b[0])
	for i in range(1, by_hip.size()):
		if by_hip[i][0] - by_hip[i - 1][0] > 0.02:
			check(by_hip[i][1] > by_hip[i - 1][1], "taller horse, higher trunk: %s" % [by_hip])


func test_a_bad_manifest_is_an_error_not_a_crash() -> void:
	var node = load("res://scenes/herd.gd").new()
	var path := "user://bad_herd.json"
	var f := FileAccess.open(path, FileAccess.WRITE)
	f.store_string('{"format": "muybridge-herd", "format_version": 2, "members": []}')
	f.close()
	check(not node.load_herd(path), "a version-2 manifest loads")
	check(node.error.contains("not a muybridge-herd format 1 manifest"), node.error)
	check(not node.load_herd("user://no_such_herd.json"), "a missing manifest loads")
	check(node.error.contains("cannot read"), node.error)
	node.free()


## Open ground: every horse of the herd plants on the hills (each through its own placement):
## the hoof joints of the hooves in contact sit the same small height above the terrain
## wherever the ground under them rises or falls.
func test_the_herd_plants_on_the_hills() -> void:
	var scene := _herd("res://data/hills.terrain.json")
	if scene == null:
		return
	check(not scene.get_node("Ground").visible, "the flat field gives way to the hills")
	check_eq(scene.get_node("Terrain").tiles().size(), 9, "terrain tiles")
	var above := []
	var ground := []
	for i in 150:
		scene.step(1.0 / 60.0)
		if i % 10 != 9:
			continue
		for m in scene.morphologies():
			var bones: Array = m["library"].get_bones()
			var contacts: PackedByteArray = m["herd"].get_contacts()
			for b in bones.size():
				if bones[b].get("role", "") != "hoof":
					continue
				var limb: int = ["FL", "FR", "HL", "HR"].find(bones[b]["limb"])
				var buf: PackedFloat32Array = m["herd"].get_bone_world_buffer(b)
				for k in m["count"]:
					if contacts[k * 4 + limb] == 0:
						continue
					var p := Vector3(buf[k * 12 + 3], buf[k * 12 + 7], buf[k * 12 + 11])
					var g: float = scene.terrain.height_at(p)
					above.append(p.y - g)
					ground.append(g)
	if not check(above.size() > 100, "%d hooves in contact seen" % above.size()):
		return
	check(ground.max() - ground.min() > 0.2, "the herd went over hills: ground %.2f .. %.2f m" % [ground.min(), ground.max()])
	check(above.min() > 0.0 and above.max() - above.min() < 0.05,
		"planted hoof joints %.3f .. %.3f m above the hills" % [above.min(), above.max()])
