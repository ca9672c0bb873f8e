## The skinned body (data/horse_body.glb, `muybridge export gltf`) in the game's rig: read at run
## time in place of the capsules, a skinned mesh within the triangle budget, and its skeleton
## posed exactly as the rig's bone nodes (hence as the runtime's planted pose).
extends "res://tests/test_case.gd"

const LIBRARY := "res://data/horse.gaits.json"
const HorseRig := preload("res://addons/muybridge/horse_rig.gd")


func test_the_rig_shows_the_skinned_body_posed_like_its_bones() -> void:
	if not check(ClassDB.class_exists("KgtsRuntime"), "tools/build-native.sh"):
		return
	var rt = ClassDB.instantiate("KgtsRuntime")
	if not check(rt.load_library(LIBRARY), rt.last_error()):
		return
	var rig := HorseRig.new()
	add_child(rig)
	rig.build(rt.get_library().get_bones())
	if not check(rig.has_body(), "the rig shows the capsules: no usable %s" % HorseRig.BODY):
		return
	var mesh := rig.find_children("*", "MeshInstance3D", true, false).filter(
		func(m): return m.visible) as Array
	check_eq(mesh.size(), 1, "visible meshes (the body only)")
	var body: MeshInstance3D = mesh[0]
	check(body.skin != null, "the body is skinned")
	var tris: int = body.mesh.surface_get_arrays(0)[Mesh.ARRAY_INDEX].size() / 3
	check(tris > 5000 and tris <= 30000, "%d triangles" % tris)
	var sk := body.get_node(body.skeleton) as Skeleton3D
	rt.start(3.0)  # a canter: flexed limbs, tuck, heave
	for t in [0.4, 1.3, 2.2]:
		rt.advance(0.9)
		check(rt.apply_to_nodes(rig.nodes), rt.last_error())
		rig.sync_body()
		for i in rig.nodes.size():
			var name: String = rig.nodes[i].name
			var got: Vector3 = (sk.global_transform * sk.get_bone_global_pose(sk.find_bone(name))).origin
			var want: Vector3 = rig.nodes[i].global_position
			if not check(got.distance_to(want) < 1e-5, "%s at %.1f s: body %s, rig %s" % [name, t, got, want]):
				return


func test_a_body_made_for_another_morphology_is_not_used() -> void:
	if not check(ClassDB.class_exists("KgtsLibrary"), "tools/build-native.sh"):
		return
	var lib = ClassDB.instantiate("KgtsLibrary")
	if not check(lib.load(ProjectSettings.globalize_path(LIBRARY)), lib.last_error()):
		return
	# the same bones, the forearms 5 cm longer: the warmblood's body does not fit
	var bones: Array = lib.get_bones()
	for b in bones:
		if b.role == "metacarpus":
			b.rest_transform.origin.y -= 0.05
	allow_error("does not fit this skeleton")
	var rig := HorseRig.new()
	add_child(rig)
	rig.build(bones)
	check(not rig.has_body(), "the body was used on a skeleton it was not made for")
	var shown := rig.find_children("*", "MeshInstance3D", true, false).filter(func(m): return m.visible)
	check(shown.size() > 20, "the capsule horse is shown (%d meshes)" % shown.size())
