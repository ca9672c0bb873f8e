## The native KGTS classes (godot_project/native/API.md) from GDScript: errors come back as text
## (never a crash, never an engine error), the skeleton and the poses are in Godot's frame and
## agree with the library's own rest positions, the herd poses like single runtimes, and the
## MultiMesh buffer has the layout Godot expects.
extends "res://tests/test_case.gd"

const LIBRARY := "res://data/horse.gaits.json"


func _lib_path() -> String:
	return ProjectSettings.globalize_path(LIBRARY)


func _new(cls: String) -> Object:
	if not check(ClassDB.class_exists(cls), "class %s not registered: tools/build-native.sh" % cls):
		return null
	return ClassDB.instantiate(cls)


func _write(name: String, text: String) -> String:
	var path := "user://%s" % name
	var f := FileAccess.open(path, FileAccess.WRITE)
	f.store_string(text)
	f.close()
	return path


func test_a_missing_or_corrupt_library_gives_an_error_not_a_crash() -> void:
	var rt = _new("KgtsRuntime")
	if rt == null:
		return
	check(not rt.load_library("user://no_such_library.json"), "a missing file loads")
	check(rt.last_error().contains("no_such_library.json: cannot read"), rt.last_error())
	var text := FileAccess.get_file_as_string(LIBRARY)
	# a newer format version: named by its JSON path
	var version := RegEx.create_from_string('"format_version":\\s*2')
	check(version.search(text) != null, "the library names its version")
	var wrong := _write("lib_v3.json", version.sub(text, '"format_version": 3'))
	check(not rt.load_library(wrong), "a version-3 library does not load")
	check(rt.last_error().contains("$.format_version: 3 is not 2"), rt.last_error())
	# a corrupted table entry deep inside
	var table := RegEx.create_from_string('"stride_length":\\s*\\[')
	check(table.search(text) != null, "the library has stride-length tables")
	var bad := _write("lib_bad.json", table.sub(text, '"stride_length": ["x", '))
	check(not rt.load_library(bad), "a corrupt library loads")
	check(rt.last_error().contains("$.gaits.walk.kinematics.stride_length[0]: invalid type: string"),
		rt.last_error())
	check(rt.last_error().contains("(hint: regenerate it with `muybridge export godot`)"),
		rt.last_error())
	# cut in the middle: a JSON syntax error with its line
	var cut := _write("lib_cut.json", text.substr(0, text.length() / 2))
	check(not rt.load_library(cut), "a truncated library loads")
	check(rt.last_error().contains(":1: invalid JSON"), rt.last_error())
	# nothing loaded: every call refuses politely
	check(not rt.start(1.0), "start without a library")
	check(rt.last_error().begins_with("no library loaded"), rt.last_error())
	check_eq(rt.get_gait(), "", "no gait before a library")
	check_eq(rt.get_bone_rotations().size(), 0, "no bones before a library")
	var lib = _new("KgtsLibrary")
	check(not lib.load(bad), "KgtsLibrary.load of a corrupt file")
	check(lib.last_error().contains("stride_length[0]"), lib.last_error())
	check(not lib.is_loaded(), "nothing loaded")
	check(not rt.set_library(lib), "set_library with an empty KgtsLibrary")


func test_inputs_before_start_and_bad_arguments_are_refused() -> void:
	var rt = _new("KgtsRuntime")
	if rt == null or not check(rt.load_library(LIBRARY), rt.last_error()):
		return
	check(not rt.set_froude(2.0), "input before start")
	check(rt.last_error().begins_with("not started"), rt.last_error())
	check(not rt.set_mode("sideways"), "unknown mode")
	check(rt.last_error().contains("unknown mode \"sideways\""), rt.last_error())
	check(rt.start(1.2), rt.last_error())
	check_eq(rt.get_gait(), "walk", "Fr 1.2 is a walk (Table 4.1)")
	check(not rt.select_gait("pace"), "unknown gait")
	check(rt.last_error().contains("unknown gait \"pace\""), rt.last_error())
	check(not rt.advance(-0.1), "negative dt")
	check(not rt.advance_to(-1.0), "time backwards")
	check(not rt.set_froude(NAN), "NaN Froude number")
	check(rt.advance(0.5), rt.last_error())
	check_eq(rt.last_error(), "", "a success clears the error")


func test_set_froude_changes_gait_at_a_cycle_start() -> void:
	var rt = _new("KgtsRuntime")
	if rt == null or not check(rt.load_library(LIBRARY), rt.last_error()):
		return
	check(rt.start(1.0), rt.last_error())
	var lib: Object = rt.get_library()
	# one walk cycle at Fr 1.0 lasts 1 / f seconds
	var period: float = 1.0 / lib.stride_frequency("walk", 1.0)
	check_near(rt.get_stride_frequency(), 1.0 / period, 1e-12, "stride frequency")
	check_near(rt.get_velocity(), sqrt(1.0 * lib.get_gravity() * lib.get_hip_height()), 1e-12,
		"velocity (eq 4.2)")
	rt.advance(0.25 * period)
	check(rt.set_froude(2.0), rt.last_error())
	check_eq(rt.get_slider(), 2.0, "the slider moved at once")
	check_eq(rt.get_gait(), "walk", "the gait waits for the next cycle start")
	rt.advance(0.8 * period)
	check_eq(rt.get_gait(), "trot", "requested at the cycle start")
	check_eq(rt.get_transition(), PackedStringArray(["walk", "trot"]), "a transition runs")
	check_eq(rt.get_change_count(), 1, "one change")
	var c: Dictionary = rt.get_changes()[0]
	check_eq(c.kind, "transition", "change kind")
	check_eq(c.cycle, 1, "at cycle 1")
	# Table 10.3 walk -> trot stages: FL 100, FR 99, HL 80, HR 81
	check_eq(c.stages, {"FL": 100.0, "FR": 99.0, "HL": 80.0, "HR": 81.0}, "stages")
	check_eq(rt.get_changes_since(1).size(), 0, "nothing new since")
	for i in 100:
		rt.advance(0.05)
	check_eq(rt.get_transition().size(), 0, "the transition ended")
	check_eq(rt.get_limb_modes(), PackedStringArray(["gait", "gait", "gait", "gait"]), "modes")


## Bone transforms composed along the parents put every bone frame where the library says it
## stands at rest (computed by the Python model, mapped x forward -> -Z, y left -> -X, z up -> Y).
func test_rest_pose_composes_to_the_library_rest_positions() -> void:
	var lib = _new("KgtsLibrary")
	if lib == null or not check(lib.load(LIBRARY), lib.last_error()):
		return
	var bones: Array = lib.get_bones()
	check_eq(bones.size(), lib.get_bone_count(), "bone count")
	var world: Array[Transform3D] = []
	for b in bones:
		var local: Transform3D = b.rest_transform
		world.append(local if b.parent_index < 0 else world[b.parent_index] * local)
	for i in bones.size():
		var want: Vector3 = bones[i].rest_position
		if not check(world[i].origin.distance_to(want) < 1e-5,
				"%s at %s, library rest %s" % [bones[i].name, world[i].origin, want]):
			return
	# the head is in front of (-Z) and above the trunk; the left fore hoof is on -X, near Y = 0
	var by_name := {}
	for i in bones.size():
		by_name[bones[i].name] = world[i].origin
	check(by_name.neck_head.z < by_name.trunk_thoracic.z, "head forward (-Z)")
	check(by_name.neck_head.y > by_name.trunk_thoracic.y, "head up (+Y)")
	check(by_name.FL_hoof.x < 0.0 and by_name.FR_hoof.x > 0.0, "left is -X")
	check(absf(by_name.FL_hoof.y - 0.075) < 1e-5, "hoof frame 7.5 cm above the ground")


## The posed transforms agree with the slot angles: a driven bone's local rotation is its rest
## rotation turned about +X by sign * radians(slot angle).
func test_pose_follows_the_slot_angles() -> void:
	var rt = _new("KgtsRuntime")
	if rt == null or not check(rt.load_library(LIBRARY), rt.last_error()):
		return
	rt.start(2.0)
	rt.advance(0.37)
	var lib: Object = rt.get_library()
	var bones: Array = lib.get_bones()
	var angles: PackedFloat64Array = rt.get_slot_angles()
	var rotations: Array = rt.get_bone_rotations()
	var transforms: Array = rt.get_bone_transforms()
	var offsets: PackedFloat64Array = rt.get_joint_offsets()
	var dofs: PackedStringArray = lib.get_dof_names()
	check_eq(angles.size(), 21, "21 slots")
	check_eq(rotations.size(), bones.size(), "a rotation per bone")
	var checked := 0
	for i in bones.size():
		var b: Dictionary = bones[i]
		if b.slot < 0:
			continue
		var q: float = offsets[dofs.find(b.dofs[0])]
		var want: Quaternion = b.rest_transform.basis.get_rotation_quaternion() \
			* Quaternion(Vector3.RIGHT, q)
		var got: Quaternion = rotations[i]
		check(got.is_equal_approx(want) or got.is_equal_approx(-want),
			"%s: %s, expected %s" % [b.name, got, want])
		check(transforms[i].origin.is_equal_approx(b.rest_transform.origin), "anchor of %s" % b.name)
		checked += 1
	check_eq(checked, 21, "every slot drives a bone")
	var root: Transform3D = rt.get_root_transform()
	check_near(root.origin.z, bones[0].rest_position.z - rt.get_root_x(), 1e-4,
		"the root moves forward along -Z")


func test_apply_to_skeleton_and_nodes() -> void:
	var rt = _new("KgtsRuntime")
	if rt == null or not check(rt.load_library(LIBRARY), rt.last_error()):
		return
	rt.start(3.0)
	rt.advance(1.3)
	var bones: Array = rt.get_library().get_bones()
	var sk := Skeleton3D.new()
	for b in bones:
		var i := sk.add_bone(b.name)
		if b.parent_index >= 0:
			sk.set_bone_parent(i, b.parent_index)
		sk.set_bone_rest(i, b.rest_transform)
	add_child(sk)
	# poses start at the rests (apply_to_skeleton sets rotations and the root's position only)
	sk.reset_bone_poses()
	check(rt.apply_to_skeleton(sk), rt.last_error())
	var nodes := []
	for b in bones:
		var n := Node3D.new()
		if b.parent_index >= 0:
			nodes[b.parent_index].add_child(n)
		else:
			add_child(n)
		nodes.append(n)
	check(rt.apply_to_nodes(nodes), rt.last_error())
	for i in bones.size():
		var a: Vector3 = sk.get_bone_global_pose(i).origin
		var b: Vector3 = nodes[i].global_position
		if not check(a.distance_to(b) < 1e-4, "%s: skeleton %s, nodes %s" % [bones[i].name, a, b]):
			break
	var empty := Skeleton3D.new()
	check(not rt.apply_to_skeleton(empty), "a skeleton without library bones")
	check(rt.last_error().contains("no Skeleton3D bone"), rt.last_error())
	var plain := Node.new()
	check(not rt.apply_to_nodes([plain]), "a Node that is not a Node3D")
	empty.free()
	plain.free()
	sk.queue_free()
	nodes[0].queue_free()


func test_herd_poses_like_single_runtimes_and_fills_multimesh_buffers() -> void:
	var lib = _new("KgtsLibrary")
	if lib == null or not check(lib.load(LIBRARY), lib.last_error()):
		return
	var herd = _new("KgtsHerd")
	check(herd.set_library(lib), herd.last_error())
	var froudes := PackedFloat64Array([0.8, 2.2, 3.9])
	var offsets := PackedFloat64Array([0.0, 0.4, 1.1])
	check(herd.spawn(froudes, offsets), herd.last_error())
	check_eq(herd.get_count(), 3, "three horses")
	for i in 10:
		herd.advance(0.1)
	var nb: int = lib.get_bone_count()
	var rotations: PackedFloat32Array = herd.get_bone_rotations()
	check_eq(rotations.size(), 3 * nb * 4, "N x bones x 4")
	var origins := PackedVector3Array([Vector3(0, 0, 0), Vector3(3, 0, -2), Vector3(-4, 0, 5)])
	var yaws := PackedFloat64Array([0.0, 0.5, -2.0])
	check(herd.set_placements(origins, yaws), herd.last_error())
	var head: int = -1
	for i in nb:
		if lib.get_bones()[i].name == "neck_head":
			head = i
	var buffer: PackedFloat32Array = herd.get_bone_world_buffer(head)
	check_eq(buffer.size(), 3 * 12, "N x 12")
	for h in 3:
		var rt = _new("KgtsRuntime")
		rt.set_library(lib)
		rt.start(froudes[h])
		rt.advance(offsets[h])
		for i in 10:
			rt.advance(0.1)
		var mine: Array = rt.get_bone_rotations()
		for b in nb:
			var q := Quaternion(rotations[(h * nb + b) * 4], rotations[(h * nb + b) * 4 + 1],
				rotations[(h * nb + b) * 4 + 2], rotations[(h * nb + b) * 4 + 3])
			if not check(q.is_equal_approx(mine[b]), "horse %d bone %d: %s vs %s" % [h, b, q, mine[b]]):
				return
		# the head's world transform: placement * root * the chain of local transforms
		var t: Transform3D = Transform3D(Basis(Vector3.UP, yaws[h]), origins[h]) * rt.get_root_transform()
		var chain := []
		var i := head
		var transforms: Array = rt.get_bone_transforms()
		while lib.get_bones()[i].parent_index >= 0:
			chain.push_front(i)
			i = lib.get_bones()[i].parent_index
		for j in chain:
			t = t * transforms[j]
		# MultiMesh.buffer's TRANSFORM_3D layout (Godot docs): basis.x.x, basis.y.x, basis.z.x,
		# origin.x, basis.x.y, basis.y.y, basis.z.y, origin.y, basis.x.z, basis.y.z, basis.z.z,
		# origin.z (the headless renderer keeps no MultiMesh data to read back)
		var m := buffer.slice(h * 12, h * 12 + 12)
		var got := Transform3D(Vector3(m[0], m[4], m[8]), Vector3(m[1], m[5], m[9]),
			Vector3(m[2], m[6], m[10]), Vector3(m[3], m[7], m[11]))
		check(got.origin.distance_to(t.origin) < 1e-4, "horse %d head at %s, expected %s" % [h, got.origin, t.origin])
		check(got.basis.x.distance_to(t.basis.x) < 1e-5 and got.basis.z.distance_to(t.basis.z) < 1e-5,
			"horse %d head basis %s, expected %s" % [h, got.basis, t.basis])
	check(not herd.spawn(PackedFloat64Array([1.0]), PackedFloat64Array([0.0, 1.0])), "length mismatch")
	check(herd.get_bone_world_buffer(999).is_empty(), "a bad bone index")
	check(herd.last_error().contains("no bone 999"), herd.last_error())


func test_library_tables() -> void:
	var lib = _new("KgtsLibrary")
	if lib == null or not check(lib.load(LIBRARY), lib.last_error()):
		return
	check_eq(lib.get_gait_names(), PackedStringArray(["walk", "trot", "canter", "gallop"]), "gaits")
	check_eq(lib.gait_for_froude(1.505), "trot", "1.505 is a trot (lower < Fr <= upper)")
	check_eq(lib.gait_for_froude(1.5), "walk", "1.5 is a walk")
	check_eq(lib.transition_stages("trot", "canter"), PackedFloat64Array([100.0, 131.0, 125.0, 144.0]),
		"Table 10.3 trot -> canter (FL FR HL HR)")
	var info: Dictionary = lib.get_gait_info("canter")
	check_eq(info.phase_offsets_percent, {"FL": 0.0, "FR": 80.0, "HL": 80.0, "HR": 50.0}, "Table B.3")
	check_near(lib.duty_factor("trot", "HL", 2.0), 0.51 * pow(2.0, -0.18), 1e-12, "Table 4.2 law")
	check_eq(lib.get_gait_info("pace"), {}, "unknown gait")
	check(lib.last_error().contains("unknown gait"), lib.last_error())
	check_eq(lib.evaluate_slots("trot", 0.3, 2.0).size(), 21, "21 slot values")
