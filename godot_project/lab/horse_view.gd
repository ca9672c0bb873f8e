## The physics horse as the stream shows it: one Node3D per bone (the MJCF body frame) holding
## a capsule or box mesh placed in that frame from `welcome.model.bones[].geom`; every frame
## sets each bone frame's world transform from frame.bones. The stylised look of the MDDE
## (thesis §7.2.3: "clearly shows individual bone movement"): left limbs lighter than right,
## hooves green while on the ground (frame.contact), dark while in the air.
## Two other looks: `ghost` (the evolve-from-here horse: one translucent blue), and `focus`
## (the CMA mode's kinematic horse, thesis §7.1: the selected limb's bones opaque, each in the
## colour of its curve in the CMA curve plot, the rest of the horse faint and translucent).
extends Node3D

const Coords := preload("res://lab/lab_coords.gd")
const TRUNK_COLOUR := Color(0.62, 0.45, 0.3)
const LEFT_COLOUR := Color(0.86, 0.74, 0.58)
const RIGHT_COLOUR := Color(0.55, 0.4, 0.28)
const HOOF_AIR := Color(0.16, 0.17, 0.2)
const HOOF_GROUND := Color(0.2, 0.85, 0.3)

const DIM := Color(0.55, 0.57, 0.62, 0.22)  ## focus look: the bones not in focus

## the evolve-from-here horse: one translucent colour, beside the hand-made one
var ghost := false
## the CMA look: per-bone materials, one limb in focus (set_focus)
var focus := false
var frames: Array[Node3D] = []  ## per bone
var _hoof_materials: Array[StandardMaterial3D] = []  ## per limb
var _bone_materials: Array[StandardMaterial3D] = []  ## per bone (focus look)
var _focus_limb := -1
var _model: RefCounted = null


## Builds the bones of `model` (a LabModel), replacing any built before.
func build(model: RefCounted) -> void:
	for child in get_children():
		child.queue_free()
	frames.clear()
	_hoof_materials.clear()
	_bone_materials.clear()
	_model = model
	var trunk := _material(TRUNK_COLOUR)
	var left := _material(LEFT_COLOUR)
	var right := _material(RIGHT_COLOUR)
	for l in model.LIMBS.size():
		_hoof_materials.append(_material(HOOF_AIR))
	for i in model.bones.size():
		var bone: Dictionary = model.bones[i]
		var frame := Node3D.new()
		frame.name = str(bone.name)
		add_child(frame)
		frames.append(frame)
		var limb: int = model.limb_of_bone(i)
		var mat := trunk
		if limb >= 0:
			mat = left if model.LIMBS[limb].ends_with("L") else right
			if i == model.hoof[limb]:
				mat = _hoof_materials[limb]
		if focus:
			mat = _material(DIM)
			mat.transparency = BaseMaterial3D.TRANSPARENCY_ALPHA
			_bone_materials.append(mat)
		var mesh := _geometry(bone.get("geom", {}))
		if mesh != null:
			mesh.material_override = mat
			frame.add_child(mesh)


## Focus look: limb `l` (0..3) opaque, bone i in colours[i] (a bone without one: light grey),
## every other bone faint.
func set_focus(l: int, colours: Dictionary) -> void:
	_focus_limb = l
	for i in _bone_materials.size():
		var m := _bone_materials[i]
		var on: bool = _model != null and _model.limb_of_bone(i) == l
		var c: Color = colours.get(i, Color(0.85, 0.85, 0.82)) if on else DIM
		m.albedo_color = c
		m.transparency = BaseMaterial3D.TRANSPARENCY_DISABLED if on else BaseMaterial3D.TRANSPARENCY_ALPHA
		m.emission_enabled = on
		m.emission = c * 0.35


## Poses the bones from one frame message.
func apply(frame: Dictionary) -> void:
	var bones: Array = frame.bones
	for i in mini(bones.size(), frames.size()):
		frames[i].transform = Coords.bone(bones[i])
	var contact: Array = frame.contact
	for l in mini(contact.size(), _hoof_materials.size()):
		if focus:
			if l == _focus_limb and _model != null:  # the focus limb's hoof shows its contact
				_bone_materials[_model.hoof[l]].albedo_color = HOOF_GROUND if contact[l] else HOOF_AIR
			continue
		_hoof_materials[l].albedo_color = Color(HOOF_GROUND if contact[l] else HOOF_AIR, 0.6 if ghost else 1.0)


## The trunk's position (Godot frame), for the cameras.
func trunk_position() -> Vector3:
	if frames.is_empty() or _model == null:
		return Vector3.ZERO
	return frames[_model.root].global_position


func _geometry(g: Dictionary) -> MeshInstance3D:
	var mi := MeshInstance3D.new()
	match str(g.get("type", "")):
		"capsule":
			var a := Coords.point(g.start)
			var b := Coords.point(g.end)
			var r := float(g.radius)
			var axis := b - a
			var capsule := CapsuleMesh.new()
			capsule.radius = r
			capsule.height = axis.length() + 2.0 * r  # Godot's height includes both caps
			capsule.radial_segments = 12
			capsule.rings = 4
			mi.mesh = capsule
			var basis := Basis.IDENTITY
			if axis.length() > 1e-6:
				# a capsule is symmetric: turn +Y onto whichever of ±axis is nearer, so that
				# the shortest arc is never the undefined half turn (vertical limb bones)
				var dir := axis.normalized() * (1.0 if axis.y >= 0.0 else -1.0)
				basis = Basis(Quaternion(Vector3.UP, dir))
			mi.transform = Transform3D(basis, (a + b) * 0.5)
		"box":
			var box := BoxMesh.new()
			box.size = Coords.size(g.size)
			mi.mesh = box
			mi.position = Coords.point(g.center)
		_:
			return null
	return mi


func _material(colour: Color) -> StandardMaterial3D:
	var m := StandardMaterial3D.new()
	m.albedo_color = colour
	m.roughness = 0.8
	if ghost:
		m.albedo_color = Color(0.45, 0.7, 1.0, 0.45)
		m.transparency = BaseMaterial3D.TRANSPARENCY_ALPHA
	return m
