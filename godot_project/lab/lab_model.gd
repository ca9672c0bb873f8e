## What `welcome.model` (docs/lab-protocol.md) means for the Lab's views: bone indices by name,
## the bones of each limb (top to hoof), the girdle joint the limb plots measure from, and
## which DOF (index into frame.q) and sign each bone curve drives.
## Each bone of welcome.model names its `limb` (FL, FR, HL, HR, or null for the trunk and neck)
## and its `role` (scapula, humerus, ..., hoof); the limb chains are read from those, in the
## model's order (a parent before its children: the girdle first, the hoof last).
extends RefCounted

const LIMBS: PackedStringArray = ["FL", "FR", "HL", "HR"]

var raw: Dictionary = {}
var bones: Array = []
var names: PackedStringArray = []
var dofs: PackedStringArray = []
var curves: Dictionary = {}  ## name -> [{dof, index, limb, sign}]
var points := 20
var root := 0  ## the trunk (the bone without a parent)
var chains: Array = []  ## per limb: bone indices from the girdle to the hoof
var girdle: PackedInt32Array = []  ## per limb: the shoulder (humerus) / hip (femur) bone
var hoof: PackedInt32Array = []  ## per limb: the last bone of its chain
var _index := {}


static func from(model: Dictionary) -> RefCounted:
	var m = load("res://lab/lab_model.gd").new()
	m._read(model)
	return m


func _read(model: Dictionary) -> void:
	raw = model
	bones = model.bones
	dofs = PackedStringArray(model.dofs)
	curves = model.curves
	points = int(model.get("points", 20))
	root = -1
	for i in bones.size():
		names.append(str(bones[i].name))
		_index[names[i]] = i
		if root < 0 and (bones[i].get("parent") == null or str(bones[i].parent) == ""):
			root = i
	root = maxi(root, 0)
	for limb in LIMBS:
		var chain := PackedInt32Array()
		for i in bones.size():
			if str(bones[i].get("limb")) == limb:  # null (trunk, neck) reads "<null>"
				chain.append(i)
		chains.append(chain)
		var g := chain[0] if not chain.is_empty() else root
		var h := chain[-1] if not chain.is_empty() else root
		for i in chain:
			if role(i) in ["humerus", "femur"]:
				g = i
			elif role(i) == "hoof":
				h = i
		girdle.append(g)
		hoof.append(h)


## A bone's role in its limb or the trunk (scapula, humerus, ..., hoof; thoracic ...).
func role(i: int) -> String:
	return str(bones[i].get("role", ""))


## The bone curves that drive `limb`'s joints, from the girdle down (the order of their DOFs
## in frame.q): scapula, humerus, radius, metacarpus, fore_pastern for a fore limb.
func limb_curves(limb: String) -> PackedStringArray:
	var by_dof := {}
	for c in curves:
		for e in curves[c]:
			if str(e.get("limb", "")) == limb:
				by_dof[dofs.find(str(e.dof))] = c
	var keys := by_dof.keys()
	keys.sort()
	var out := PackedStringArray()
	for k in keys:
		out.append(by_dof[k])
	return out


func bone_index(name: String) -> int:
	return _index.get(name, -1)


## The limb (0..3) a bone belongs to, -1 for the trunk and neck.
func limb_of_bone(i: int) -> int:
	return LIMBS.find(str(bones[i].get("limb")))


func curve_names() -> PackedStringArray:
	return PackedStringArray(curves.keys())


## The DOF a curve drives for one limb (the first one listed when `limb` is ""):
## {dof (name), index (into q), limb (index 0..3, or -1 for the neck), sign}; {} if unknown.
func curve_dof(curve: String, limb: String = "") -> Dictionary:
	var entries: Array = curves.get(curve, [])
	for e in entries:
		if limb == "" or str(e.get("limb", "")) == limb:
			var index := int(e.index) if e.has("index") else dofs.find(str(e.dof))
			return {"dof": str(e.dof), "index": index, "limb": LIMBS.find(str(e.get("limb", ""))),
				"sign": float(e.get("sign", 1.0))}
	return {}


## The curve that drives `dof` ("" if none).
func curve_of_dof(dof: String) -> String:
	for c in curves:
		for e in curves[c]:
			if str(e.dof) == dof:
				return c
	return ""
