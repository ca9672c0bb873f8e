## Herd scene (thesis §9.2.5, Fig. 9.10): horses of different ages and sexes trotting together,
## each morphology with the motion and spring-dampers optimised for it (`muybridge herd`).
##
## Reads a herd manifest (format "muybridge-herd" 1, optimizer/muybridge/export/schema/
## herd.schema.json): one gait library per morphology. Every morphology is one native
## `KgtsHerd` (one library, N independent KGTS horses, godot_project/native/API.md) drawn with
## one MultiMesh per bone from `get_bone_world_buffer`. All horses move at one speed, so the
## herd keeps its formation: each morphology trots at the Froude number that speed means for its
## hip height (Fr = v^2 / (g h), eq 4.2), the smaller horses at a higher one.
##
## Routes: straight down the field, a seeded wander, or a Path3D followed by pure pursuit. Every
## horse gets the same heading control each frame, so each path is the others' moved and the
## formation keeps its shape (no two horses meet); the horses' time offsets are whole steering
## steps so that a command bends every path at the same instant (docs/kgts-runtime.md §10).
extends Node3D

@export_file("*.json") var manifest_path := "res://data/herd/herd.json"
## Froude number of the tallest morphology (0: the manifest's); the others follow the speed.
@export var lead_froude := 0.0
@export var lateral_spacing := 2.4
@export var rank_spacing := 3.6
@export var follow_camera := true
## open ground: a terrain file (`muybridge terrain`) every horse plants on; "" the flat field
@export_file("*.json") var terrain_path := ""
## how the herd moves: "straight", "wander" (a smooth heading drift from `wander_seed`) or
## "path" (follows the Path3D `route_path`)
@export_enum("straight", "wander", "path") var route := "straight"
@export var route_path: NodePath
@export var wander_seed := 1
## the wander's strongest heading control (1: full lock at the herd's speed)
@export_range(0.0, 1.0) var wander_strength := 0.6
## draw each morphology with its skinned body (the manifest's `body`; off: the capsule horses)
@export var use_bodies := true

const TerrainTiles := preload("res://game/terrain_tiles.gd")
const HerdBody := preload("res://scenes/herd_body.gd")
const TROT_FROUDE := Vector2(1.55, 2.45)  # inside Table 4.1's trot range (1.51, 2.5]
## metres ahead on the route path that the herd's centre aims at (pure pursuit)
const PATH_LOOKAHEAD := 10.0

var error := ""
var terrain: Object = null  # KgtsTerrain, when terrain_path is set
var _tiles: Node3D
var speed := 0.0
var _members: Array[Dictionary] = []
var _time := 0.0
var _wander := PackedFloat64Array()  # two sines' angular frequencies and phases

@onready var _camera: Camera3D = $Camera3D
@onready var _label: Label = $HUD/Status


func _ready() -> void:
	if not load_herd(manifest_path):
		_label.text = "Herd: %s" % error
		printerr("herd.gd: %s" % error)
		set_process(false)
		return
	var route_arg := _user_option("--route")
	if route_arg != "":
		route = route_arg
	error = route_error()
	if error != "":
		_label.text = "Herd: %s" % error
		printerr("herd.gd: %s" % error)
		set_process(false)
		return
	_label.text = summary()
	_place_camera()


static func _user_option(name: String) -> String:
	var args := OS.get_cmdline_user_args()
	var i := args.find(name)
	return args[i + 1] if i >= 0 and i + 1 < args.size() else ""


## Loads the manifest and spawns every morphology; false (and `error`) on failure.
func load_herd(path: String) -> bool:
	for cls in ["KgtsLibrary", "KgtsHerd"]:
		if not ClassDB.class_exists(cls):
			error = "native class %s not registered (build it: tools/build-native.sh)" % cls
			return false
	var text := FileAccess.get_file_as_string(path) if FileAccess.file_exists(path) else ""
	if text == "":
		error = "%s: cannot read the herd manifest" % path
		return false
	var doc = JSON.parse_string(text)
	if typeof(doc) != TYPE_DICTIONARY or doc.get("format", "") != "muybridge-herd" \
			or int(doc.get("format_version", 0)) != 1:
		error = "%s: not a muybridge-herd format 1 manifest" % path
		return false
	if terrain_path != "":
		terrain = ClassDB.instantiate("KgtsTerrain")
		if not terrain.load(ProjectSettings.globalize_path(terrain_path)):
			error = terrain.last_error()
			return false
		_tiles = TerrainTiles.new()
		_tiles.name = "Terrain"
		add_child(_tiles)
		_tiles.set_terrain(terrain)
		$Ground.visible = false
	var base_dir := path.get_base_dir()
	var froude := lead_froude if lead_froude > 0.0 else float(doc["froude"])
	var tallest := 0.0
	for m in doc["members"]:
		tallest = maxf(tallest, float(m["hip_height"]))
	var gravity := 9.81
	speed = sqrt(froude * gravity * tallest)
	var rng := RandomNumberGenerator.new()
	rng.seed = 9  # the formation is the same on every run
	var wander_rng := RandomNumberGenerator.new()
	wander_rng.seed = wander_seed
	_wander = PackedFloat64Array([wander_rng.randf_range(0.12, 0.25),
		wander_rng.randf_range(0.0, TAU), wander_rng.randf_range(0.3, 0.5),
		wander_rng.randf_range(0.0, TAU)])
	var slot := 0
	var total := 0
	for m in doc["members"]:
		total += int(m["count"])
	var columns := maxi(1, int(ceil(sqrt(float(total) * lateral_spacing / rank_spacing))))
	for m in doc["members"]:
		var member := _spawn_member(m, base_dir, gravity, rng, slot, columns, total)
		if member.is_empty():
			return false
		slot += int(m["count"])
		_members.append(member)
	return true


func _spawn_member(m: Dictionary, base_dir: String, gravity: float,
		rng: RandomNumberGenerator, first_slot: int, columns: int, total: int) -> Dictionary:
	var lib = ClassDB.instantiate("KgtsLibrary")
	var lib_path := ProjectSettings.globalize_path(base_dir.path_join(str(m["library"])))
	if not lib.load(lib_path):
		error = "member %s: %s" % [m["name"], lib.last_error()]
		return {}
	var herd = ClassDB.instantiate("KgtsHerd")
	if not herd.set_library(lib):
		error = "member %s: %s" % [m["name"], herd.last_error()]
		return {}
	var count := int(m["count"])
	# heading breakpoints fall on each clock's multiples of the library's steering step: time
	# offsets that are whole steps let one command bend every horse's path at the same instant
	var steer_step: float = lib.get_settings()["steering"]["step"]
	var h: float = lib.get_hip_height()
	var fr := clampf(speed * speed / (gravity * h), TROT_FROUDE.x, TROT_FROUDE.y)
	var froudes := PackedFloat64Array()
	var offsets := PackedFloat64Array()
	var origins := PackedVector3Array()
	var yaws := PackedFloat64Array()
	for k in count:
		froudes.append(fr)
		offsets.append(snappedf(rng.randf_range(0.0, 1.5), steer_step))
		# interleave the morphologies through the formation: slot s of the whole herd
		var s := _interleaved_slot(first_slot + k, total)
		var col := s % columns
		var rank := s / columns
		origins.append(Vector3((col - (columns - 1) * 0.5) * lateral_spacing
				+ rng.randf_range(-0.3, 0.3), 0.0, rank * rank_spacing + rng.randf_range(-0.6, 0.6)))
		yaws.append(0.0)
	if not herd.spawn(froudes, offsets):
		error = "member %s: %s" % [m["name"], herd.last_error()]
		return {}
	# each horse's time offset has carried it forward along its track: its slot is where it
	# is now, not where its track starts (else horses of one rank overlap, 12 cm apart)
	var travelled: PackedFloat64Array = herd.get_root_x()
	for k in count:
		origins[k].z += travelled[k]
	if not herd.set_placements(origins, yaws) \
			or (terrain != null and not herd.set_terrain(terrain)):
		error = "member %s: %s" % [m["name"], herd.last_error()]
		return {}
	var colour := Color(float(m["colour"][0]), float(m["colour"][1]), float(m["colour"][2]))
	var meshes: Array[MultiMeshInstance3D] = []
	var bones: Array = lib.get_bones()
	# the member's skinned body when the manifest has one that fits, else the capsule horse
	var body: MultiMeshInstance3D = null
	if m.get("body") != null and use_bodies:
		body = HerdBody.new()
		body.name = "%s_body" % m["name"]
		var why: String = body.build(base_dir.path_join(str(m["body"])), bones, count)
		if why == "":
			add_child(body)
		else:
			push_warning("herd.gd: member %s: %s; drawing capsules" % [m["name"], why])
			body.free()
			body = null
	for i in (bones.size() if body == null else 0):
		var node := MultiMeshInstance3D.new()
		node.name = "%s_%s" % [m["name"], bones[i]["name"]]
		var mm := MultiMesh.new()
		mm.transform_format = MultiMesh.TRANSFORM_3D
		mm.mesh = bone_mesh(bones[i]["geometry"], _bone_colour(colour, bones[i]))
		mm.instance_count = count
		node.multimesh = mm
		add_child(node)
		meshes.append(node)
	var member := {"name": m["name"], "label": m["label"], "library": lib, "herd": herd,
		"count": count, "froude": fr, "hip_height": h, "mass": float(m["mass"]),
		"meshes": meshes, "body": body}
	_update_member(member)
	return member


## Horse k of n at a formation slot that spreads each morphology over the whole formation.
static func _interleaved_slot(k: int, n: int) -> int:
	# a fixed permutation of 0..n-1: multiply by a number coprime to n
	var step := 7
	while _gcd(step, n) != 1:
		step += 1
	return (k * step) % n


static func _gcd(a: int, b: int) -> int:
	while b != 0:
		var t := b
		b = a % b
		a = t
	return a


static func _bone_colour(base: Color, bone: Dictionary) -> Color:
	if bone["role"] == "hoof":
		return base.darkened(0.6)
	if bone["part"] == "neck":
		return base.darkened(0.1)
	return base


## A mesh in the bone's own frame (Godot axes) for a library geometry (box or capsule).
static func bone_mesh(geometry: Dictionary, colour: Color) -> Mesh:
	var src: PrimitiveMesh
	var xf := Transform3D.IDENTITY
	if geometry["type"] == "box":
		var box := BoxMesh.new()
		box.size = geometry["size"].abs()
		src = box
		xf.origin = geometry["center"]
	else:
		var start: Vector3 = geometry["start"]
		var end: Vector3 = geometry["end"]
		var r: float = geometry["radius"]
		var axis := end - start
		var cap := CapsuleMesh.new()
		cap.radius = r
		cap.height = axis.length() + 2.0 * r
		cap.radial_segments = 12
		cap.rings = 4
		src = cap
		var y := axis.normalized() if axis.length() > 1e-9 else Vector3.UP
		var x := y.cross(Vector3.FORWARD)
		if x.length() < 1e-6:
			x = y.cross(Vector3.RIGHT)
		x = x.normalized()
		xf.basis = Basis(x, y, x.cross(y).normalized())  # columns; x cross y = z: proper
		xf.origin = (start + end) * 0.5
	var material := StandardMaterial3D.new()
	material.albedo_color = colour
	material.roughness = 0.8
	var st := SurfaceTool.new()
	st.append_from(src, 0, xf)
	var mesh := st.commit()
	mesh.surface_set_material(0, material)
	return mesh


func _process(delta: float) -> void:
	step(delta)


## Advances every horse by dt seconds (all given the route's heading control) and redraws them.
func step(dt: float) -> void:
	var command := route_steer()
	_time += dt
	for m in _members:
		m["herd"].set_steer_all(command)
		m["herd"].advance(dt)
		_update_member(m)
	if _tiles != null:
		_tiles.follow(herd_centre())
	if follow_camera:
		_place_camera()


## Why the route cannot be followed ("" when it can).
func route_error() -> String:
	if route not in ["straight", "wander", "path"]:
		return "route %s: one of straight, wander, path" % route
	if route == "path":
		var path := get_node_or_null(route_path) as Path3D
		if path == null or path.curve == null or path.curve.get_baked_length() <= 0.0:
			return "route path: route_path %s is no Path3D with a curve" % route_path
	return ""


## The heading control (-1 full right .. 1 full left) the route asks of every horse now.
func route_steer() -> float:
	if route == "wander":
		return wander_strength * (0.65 * sin(_wander[0] * _time + _wander[1])
			+ 0.35 * sin(_wander[2] * _time + _wander[3]))
	if route == "path":
		var path := get_node_or_null(route_path) as Path3D
		if path == null or path.curve == null or path.curve.get_baked_length() <= 0.0:
			return 0.0  # route_error says why
		var centre := herd_centre()
		var curve := path.curve
		var along := curve.get_closest_offset(path.to_local(centre)) + PATH_LOOKAHEAD
		if path.curve.closed:
			along = fmod(along, curve.get_baked_length())
		var target := path.to_global(curve.sample_baked(along))
		var want := atan2(-(target.x - centre.x), -(target.z - centre.z))
		return clampf(2.0 * wrapf(want - herd_heading(), -PI, PI), -1.0, 1.0)
	return 0.0


## The mean of every horse's ground point (world).
func herd_centre() -> Vector3:
	var sum := Vector3.ZERO
	var n := 0
	for m in _members:
		for p in m["herd"].get_ground_positions():
			sum += p
			n += 1
	return sum / maxf(1.0, float(n))


## The herd's mean heading (radians about +Y, 0 facing -Z).
func herd_heading() -> float:
	var s := 0.0
	var c := 0.0
	for m in _members:
		for yaw in m["herd"].get_headings():
			s += sin(yaw)
			c += cos(yaw)
	return atan2(s, c)


func _update_member(m: Dictionary) -> void:
	if m["body"] != null:
		m["body"].update(m["herd"].get_world_bytes())
		return
	var meshes: Array = m["meshes"]
	for i in meshes.size():
		meshes[i].multimesh.buffer = m["herd"].get_bone_world_buffer(i)


## The camera beside and ahead of the herd's centre, turning with its heading.
func _place_camera() -> void:
	var centre := herd_centre() + Vector3(0.0, 0.9, 0.0)
	if terrain != null:
		centre.y = terrain.height_at(centre) + 0.9
	var offset := Vector3(16.0, 6.5, -6.0).rotated(Vector3.UP, herd_heading())
	_camera.look_at_from_position(centre + offset, centre)


func horse_count() -> int:
	var n := 0
	for m in _members:
		n += int(m["herd"].get_count())
	return n


func morphologies() -> Array[Dictionary]:
	return _members


func summary() -> String:
	var parts := PackedStringArray()
	for m in _members:
		parts.append("%s x%d (hip %.2f m, %.0f kg, Fr %.2f)" % [m["label"], m["count"],
			m["hip_height"], m["mass"], m["froude"]])
	return "Herd: %d horses, %d morphologies, trotting at %.2f m/s (route: %s)\n%s" % [
		horse_count(), _members.size(), speed, route, "\n".join(parts)]
