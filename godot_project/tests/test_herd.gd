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
		# drawn with its skinned body (the committed herd has one per morphology)
		check(m["body"] != null, "%s has no skinned body" % m["name"])
		check_eq(m["meshes"].size(), 0, "%s capsule MultiMeshes beside the body" % m["name"])
	by_hip.sort_custom(func(a, b): return a[0] < b[0])
	for i in range(1, by_hip.size()):
		if by_hip[i][0] - by_hip[i - 1][0] > 0.02:
			check(by_hip[i][1] > by_hip[i - 1][1], "taller horse, higher trunk: %s" % [by_hip])


## The skinned bodies: each member's texture holds its horses' bone transforms as uploaded, and
## its body, skinned as the shader skins it, stands on its hooves: the lowest hoof vertex of
## every hoof in contact is on the ground, and the body is where the horse's bones are.
func test_the_skinned_bodies_stand_on_their_hooves() -> void:
	var scene := _herd()
	if scene == null:
		return
	for i in 40:
		scene.step(1.0 / 60.0)
	var worst := 0.0
	for m in scene.morphologies():
		var body = m["body"]
		if not check(body != null, "%s has no skinned body" % m["name"]):
			continue
		var world: PackedFloat32Array = m["herd"].get_world_buffer()
		var nb: int = m["library"].get_bone_count()
		check_eq(world.size(), int(m["count"]) * nb * 12, "%s world buffer" % m["name"])
		check(body._image.get_data() == world.to_byte_array(), "%s texture" % m["name"])
		check(m["herd"].get_world_bytes() == world.to_byte_array(), "%s world bytes" % m["name"])
		var bones: Array = m["library"].get_bones()
		var contacts: PackedByteArray = m["herd"].get_contacts()
		# each vertex's main bone
		var lowest := {}  # hoof bone -> lowest skinned y of horse 0
		var vertex_count: int = body.vertices.size()
		for v in range(0, vertex_count, 3):
			var main: int = body.vertex_bones[4 * v]
			if bones[main].get("role", "") != "hoof" or body.vertex_weights[4 * v] < 0.99:
				continue
			var y: float = body.skinned_vertex(world, 0, v).y
			lowest[main] = minf(lowest.get(main, INF), y)
		check_eq(lowest.size(), 4, "%s hooves found in the body" % m["name"])
		for b in lowest:
			var limb: int = ["FL", "FR", "HL", "HR"].find(bones[b]["limb"])
			if contacts[limb] == 1:
				worst = maxf(worst, absf(lowest[b]))
				check(absf(lowest[b]) < 0.015, "%s %s hoof in contact: lowest vertex %.3f m" % [m["name"], bones[b]["limb"], lowest[b]])
			else:
				check(lowest[b] > -0.015, "%s %s hoof in swing: lowest vertex %.3f m" % [m["name"], bones[b]["limb"], lowest[b]])
		# the body goes with the horse: its vertices near horse 0's trunk, not at the origin
		var trunk := Vector3(world[3], world[7], world[11])
		var centre := Vector3.ZERO
		for v in range(0, vertex_count, 50):
			centre += body.skinned_vertex(world, 0, v)
		centre /= float(len(range(0, vertex_count, 50)))
		check(centre.distance_to(trunk) < 1.0, "%s body centre %s, trunk %s" % [m["name"], centre, trunk])
	print("herd bodies: every hoof in contact has its lowest vertex within %.1f mm of the ground" % (worst * 1000.0))


## A body that does not fit the library (another morphology's, or no file) is refused with the
## reason, and the herd draws that member with capsules instead.
func test_a_body_that_does_not_fit_is_refused() -> void:
	var lib = ClassDB.instantiate("KgtsLibrary")
	if not check(lib.load(ProjectSettings.globalize_path("res://data/herd/colt_26w.gaits.json")), "library"):
		return
	var bones: Array = lib.get_bones()
	var body = load("res://scenes/herd_body.gd").new()
	var why: String = body.build("res://data/herd/colt_84w.glb", bones, 3)
	check(why.contains("is not where this skeleton has it"), "another morphology's body: %s" % why)
	why = body.build("res://data/herd/no_such_body.glb", bones, 3)
	check(why.contains("cannot read"), "a missing body: %s" % why)
	check_eq(body.build("res://data/herd/colt_26w.glb", bones, 3), "", "its own body")
	body.free()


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


## Every distance between two horses (ground points, metres), horse-major over the members.
func _distances(scene: Node) -> PackedFloat64Array:
	var points := PackedVector3Array()
	for m in scene.morphologies():
		points.append_array(m["herd"].get_ground_positions())
	var out := PackedFloat64Array()
	for i in points.size():
		for j in range(i + 1, points.size()):
			var d := points[i] - points[j]
			out.append(Vector2(d.x, d.z).length())
	return out


## Wandering: the herd turns this way and that (the same heading control for every horse), and
## no two horses come closer than they started: the formation moves as one body.
func test_the_herd_wanders_without_running_into_itself() -> void:
	var scene := _herd()
	if scene == null:
		return
	scene.route = "wander"
	var start := _distances(scene)
	var lo := INF
	var hi := -INF
	var worst := 0.0
	var closest := INF
	for i in 25 * 30:
		scene.step(1.0 / 30.0)
		var yaw: float = scene.herd_heading()
		lo = minf(lo, yaw)
		hi = maxf(hi, yaw)
		if i % 15 == 14:
			var now := _distances(scene)
			for k in now.size():
				worst = maxf(worst, absf(now[k] - start[k]))
				closest = minf(closest, now[k])
	check(hi - lo > deg_to_rad(60.0), "the wander turned only %.0f degrees" % rad_to_deg(hi - lo))
	check(lo < -deg_to_rad(10.0) or hi > deg_to_rad(10.0), "it never left the straight")
	var start_min := INF
	for d in start:
		start_min = minf(start_min, d)
	# the lean shifts each trunk sideways by its heave times the roll's sine: a few cm
	print("herd wander: turned over %.0f degrees in 25 s; distances changed by at most %.3f m, closest %.2f m (start %.2f)" % [
		rad_to_deg(hi - lo), worst, closest, start_min])
	check(worst < 0.1, "a distance between two horses changed by %.3f m" % worst)
	check(closest > start_min - 0.1, "two horses came within %.2f m" % closest)
	# and none overlap to begin with: each slot is where its horse is after its time offset
	check(start_min > 1.5, "two horses start %.2f m apart" % start_min)


## A route path: the herd's centre follows a closed Path3D (a 40 m circle) by pure pursuit.
func test_the_herd_follows_a_path() -> void:
	var packed := load(SCENE) as PackedScene
	var scene := packed.instantiate()
	scene.follow_camera = false
	var path := Path3D.new()
	path.name = "Route"
	var curve := Curve3D.new()
	var r := 40.0
	for k in 48:
		var a := TAU * k / 48.0
		# a circle through the start (0, 0, 0) heading -Z, centred at (-40, 0, 0)
		curve.add_point(Vector3(-r + r * cos(a), 0.0, -r * sin(a)))
	curve.closed = true
	path.curve = curve
	scene.add_child(path)
	scene.route = "path"
	scene.route_path = NodePath("Route")
	add_child(scene)
	if not check(scene.error == "", "herd failed to load: %s" % scene.error):
		return
	scene.set_process(false)
	var turned := 0.0
	var last: float = scene.herd_heading()
	var far := 0.0
	for i in 40 * 30:
		scene.step(1.0 / 30.0)
		var yaw: float = scene.herd_heading()
		turned += wrapf(yaw - last, -PI, PI)
		last = yaw
		if i > 10 * 30:  # once it has come onto the circle
			var c: Vector3 = scene.herd_centre()
			far = maxf(far, absf(Vector2(c.x + r, c.z).length() - r))
	# 40 s at ~4.9 m/s is ~196 m: more than three-quarters of the 251 m circle, turning left
	print("herd path: turned %.0f degrees in 40 s, centre within %.2f m of the 40 m circle" % [
		rad_to_deg(turned), far])
	check(turned > deg_to_rad(200.0), "turned %.0f degrees along the circle" % rad_to_deg(turned))
	check(far < 3.0, "the herd's centre strayed %.2f m from the path" % far)


func test_a_bad_route_is_a_clear_error() -> void:
	var packed := load(SCENE) as PackedScene
	var scene := packed.instantiate()
	scene.follow_camera = false
	scene.route = "circle"
	allow_error("route circle")
	add_child(scene)
	check_eq(scene.route_error(), "route circle: one of straight, wander, path", "unknown route")
	check(not scene.is_processing(), "a herd with a bad route runs on")
	scene.route = "path"
	scene.route_path = NodePath("NoSuchPath")
	check(scene.route_error().begins_with("route path: route_path NoSuchPath is no Path3D"),
		scene.route_error())
