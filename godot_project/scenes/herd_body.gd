## A herd member's horses drawn with its skinned body (the .glb `muybridge herd` writes for the
## morphology): one MultiMesh instance per horse, its vertices skinned on the GPU
## (herd_body.gdshader) from a texture of every horse's bone transforms, a row per horse
## (KgtsHerd.get_world_buffer), so that a member is one draw call and one texture upload a
## frame however many horses it has. The body must fit the library's skeleton
## (`HorseRig.open_body`, as the game horse's), else `build` says why and the herd keeps the
## capsules.
extends MultiMeshInstance3D

const SHADER := preload("res://scenes/herd_body.gdshader")
const HorseRig := preload("res://addons/muybridge/horse_rig.gd")
## bind_pose[] slots of the shader
const MAX_BONES := 32
## half the culling box's side (m)
const FIELD := 5000.0

## each vertex: its position (skeleton space), bone indices (library order) and weights, for
## the CPU skinning of `skinned_vertex` (tests); set by `build`
var vertices := PackedVector3Array()
var vertex_bones := PackedInt32Array()
var vertex_weights := PackedFloat32Array()
## bind pose per library bone
var binds: Array[Transform3D] = []
var _mesh: ArrayMesh
var _image: Image
var _texture: ImageTexture
var _bones := 0
var _count := 0


## Builds the MultiMesh of `count` horses from the body at `path` for a library whose bones
## are `lib_bones` (KgtsLibrary.get_bones()); "" when it fits, else why not.
func build(path: String, lib_bones: Array, count: int) -> String:
	if lib_bones.size() > MAX_BONES:
		return "%d bones, the shader takes %d" % [lib_bones.size(), MAX_BONES]
	var body := HorseRig.open_body(path, lib_bones)
	if body.error != "":
		return body.error
	var why := _take(body.scene, body.skeleton, lib_bones)
	body.scene.free()
	if why != "":
		return "%s: %s" % [path, why]
	_bones = lib_bones.size()
	_count = count
	var mm := MultiMesh.new()
	mm.transform_format = MultiMesh.TRANSFORM_3D
	mm.mesh = _mesh
	mm.instance_count = count
	# every instance's own transform is identity: the bones carry each horse into place
	for i in count:
		mm.set_instance_transform(i, Transform3D.IDENTITY)
	# the mesh's own box sits at the origin while the bones carry the horses anywhere: one
	# box over the whole field (a member is one draw call; culling it would save nothing)
	mm.custom_aabb = AABB(Vector3(-FIELD, -FIELD, -FIELD), Vector3.ONE * 2.0 * FIELD)
	multimesh = mm
	var material := ShaderMaterial.new()
	material.shader = SHADER
	var poses: Array[Projection] = []
	for b in MAX_BONES:
		poses.append(Projection(binds[b] if b < binds.size() else Transform3D.IDENTITY))
	material.set_shader_parameter("bind_pose", poses)
	material_override = material
	_image = Image.create_empty(_bones * 3, maxi(count, 1), false, Image.FORMAT_RGBAF)
	_texture = ImageTexture.create_from_image(_image)
	material.set_shader_parameter("bones", _texture)
	return ""



## The body's mesh with each vertex's bones renumbered to the library's order (CUSTOM0) and
## their weights (CUSTOM1), and the bind pose of every library bone.
func _take(scene: Node, skel: Skeleton3D, lib_bones: Array) -> String:
	var mis := scene.find_children("*", "MeshInstance3D", true, false)
	if mis.is_empty():
		return "no skinned mesh"
	var mi: MeshInstance3D = mis[0]
	if mi.skin == null or mi.mesh == null:
		return "no skin"
	var index := {}
	for i in lib_bones.size():
		index[lib_bones[i].name] = i
	# skin bind k -> library bone
	var skin: Skin = mi.skin
	var bind_bone := PackedInt32Array()
	binds.clear()
	binds.resize(lib_bones.size())
	for i in binds.size():
		binds[i] = Transform3D.IDENTITY
	for k in skin.get_bind_count():
		var name := String(skin.get_bind_name(k))
		if name == "":
			name = skel.get_bone_name(skin.get_bind_bone(k))
		if not index.has(name):
			return "bind %d (%s) is no bone of the library" % [k, name]
		bind_bone.append(index[name])
		binds[index[name]] = skin.get_bind_pose(k)
	var arrays: Array = mi.mesh.surface_get_arrays(0)
	var bones_in: PackedInt32Array = arrays[Mesh.ARRAY_BONES]
	var weights_in: PackedFloat32Array = arrays[Mesh.ARRAY_WEIGHTS]
	vertices = arrays[Mesh.ARRAY_VERTEX]
	var n := vertices.size()
	if bones_in.size() != 4 * n or weights_in.size() != 4 * n:
		return "not four influences a vertex"
	var custom0 := PackedFloat32Array()
	custom0.resize(4 * n)
	vertex_bones.resize(4 * n)
	for j in 4 * n:
		var b := bind_bone[bones_in[j]]
		vertex_bones[j] = b
		custom0[j] = float(b)
	vertex_weights = weights_in
	var out := []
	out.resize(Mesh.ARRAY_MAX)
	out[Mesh.ARRAY_VERTEX] = vertices
	out[Mesh.ARRAY_NORMAL] = arrays[Mesh.ARRAY_NORMAL]
	out[Mesh.ARRAY_COLOR] = arrays[Mesh.ARRAY_COLOR]
	out[Mesh.ARRAY_TEX_UV] = arrays[Mesh.ARRAY_TEX_UV]
	out[Mesh.ARRAY_CUSTOM0] = custom0
	out[Mesh.ARRAY_CUSTOM1] = weights_in
	out[Mesh.ARRAY_INDEX] = arrays[Mesh.ARRAY_INDEX]
	var format := (Mesh.ARRAY_CUSTOM_RGBA_FLOAT << Mesh.ARRAY_FORMAT_CUSTOM0_SHIFT) \
		| (Mesh.ARRAY_CUSTOM_RGBA_FLOAT << Mesh.ARRAY_FORMAT_CUSTOM1_SHIFT)
	_mesh = ArrayMesh.new()
	_mesh.add_surface_from_arrays(Mesh.PRIMITIVE_TRIANGLES, out, [], {}, format)
	return ""


## Uploads every horse's bone transforms: `herd.get_world_bytes()`, the bytes of N x bones x
## 12 floats (the bytes themselves: no per-frame copy of the whole buffer).
func update(world_bytes: PackedByteArray) -> void:
	if _image == null or world_bytes.size() != _count * _bones * 12 * 4:
		return
	_image.set_data(_bones * 3, _count, false, Image.FORMAT_RGBAF, world_bytes)
	_texture.update(_image)


## Vertex v of horse h skinned on the CPU as the shader does it (tests): the world buffer's
## bone transforms times the bind poses, weighted.
func skinned_vertex(world: PackedFloat32Array, h: int, v: int) -> Vector3:
	var p := Vector3.ZERO
	for j in 4:
		var w := vertex_weights[4 * v + j]
		if w <= 0.0:
			continue
		var b := vertex_bones[4 * v + j]
		var o := (h * _bones + b) * 12
		var t := Transform3D(
			Basis(Vector3(world[o], world[o + 4], world[o + 8]),
				Vector3(world[o + 1], world[o + 5], world[o + 9]),
				Vector3(world[o + 2], world[o + 6], world[o + 10])),
			Vector3(world[o + 3], world[o + 7], world[o + 11]))
		p += w * (t * (binds[b] * vertices[v]))
	return p
