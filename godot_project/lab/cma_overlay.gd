## The CMA's hoof trail and cycle boxes (thesis Fig 7.4) in the 3D view, beside the selected
## limb: ribbons in the limb's side plane (x forward, z up, a little outside the limb towards
## the camera), the trail fading with age, the current cycle's box blue, the last one black.
## Rebuilt from a CmaTrack every frame (a few hundred triangles).
extends MeshInstance3D

const Coords := preload("res://lab/lab_coords.gd")
const TRAIL := Color(1.0, 0.45, 0.08)
const CURRENT := Color(0.1, 0.3, 1.0)
const LAST := Color(0.02, 0.02, 0.02)
const TRAIL_WIDTH := 0.018
const BOX_WIDTH := 0.012
const OUTSIDE := 0.16  ## m outside the limb's plane, towards the viewer

var _mesh := ImmediateMesh.new()
var _verts := PackedVector3Array()
var _colours := PackedColorArray()


func _ready() -> void:
	mesh = _mesh
	var m := StandardMaterial3D.new()
	m.shading_mode = BaseMaterial3D.SHADING_MODE_UNSHADED
	m.vertex_color_use_as_albedo = true
	m.transparency = BaseMaterial3D.TRANSPARENCY_ALPHA
	m.cull_mode = BaseMaterial3D.CULL_DISABLED
	m.no_depth_test = false
	material_override = m
	cast_shadow = GeometryInstance3D.SHADOW_CASTING_SETTING_OFF


## `side`: +1 for a left limb (the trail goes to its left, +y), -1 for a right one.
func update(track: RefCounted, side: float) -> void:
	_mesh.clear_surfaces()
	if track == null or track.trail.size() < 2:
		return
	var y := float(track.trail[-1][1].y) + side * OUTSIDE
	_verts.clear()
	_colours.clear()
	if track.has_last:
		_box(track.last, y, LAST)
	if track.has_current:
		_box(track.current, y, CURRENT)
	for i in range(1, track.trail.size()):
		var f: float = track.freshness(i)
		_segment(track.trail[i - 1][1], track.trail[i][1], y, TRAIL_WIDTH * (0.4 + 0.6 * f), Color(TRAIL, 0.05 + 0.95 * f))
	if _verts.is_empty():  # an empty surface is an error
		return
	_mesh.surface_begin(Mesh.PRIMITIVE_TRIANGLES)
	for i in _verts.size():
		_mesh.surface_set_color(_colours[i])
		_mesh.surface_add_vertex(_verts[i])
	_mesh.surface_end()


func _box(b: AABB, y: float, col: Color) -> void:
	var x0 := b.position.x
	var x1 := b.end.x
	var z0 := b.position.z
	var z1 := b.end.z
	var corners := [Vector3(x0, y, z0), Vector3(x1, y, z0), Vector3(x1, y, z1), Vector3(x0, y, z1)]
	for k in 4:
		_segment(corners[k], corners[(k + 1) % 4], y, BOX_WIDTH, col)


## A ribbon from a to b (model coordinates) in the plane y, `width` across in that plane.
func _segment(a: Vector3, b: Vector3, y: float, width: float, col: Color) -> void:
	var d := Vector2(b.x - a.x, b.z - a.z)
	if d.length() < 1e-6:
		return
	var n := Vector2(-d.y, d.x).normalized() * width * 0.5
	var ext := d.normalized() * width * 0.5  # overlap at the joints
	var pa := Vector2(a.x, a.z) - ext
	var pb := Vector2(b.x, b.z) + ext
	var q := [pa + n, pb + n, pb - n, pa - n]
	var v: Array[Vector3] = []
	for p in q:
		v.append(Coords.point([p.x, y, p.y]))
	for i in [0, 1, 2, 0, 2, 3]:
		_colours.append(col)
		_verts.append(v[i])
