## The CMA's hoof motion visualisation (thesis §7.1.2, Fig 7.4) in a side view (up, metres,
## the trunk still), seen from the limb's own side as the 3D view is (a left limb: forward to
## the left; a right one: to the right): the selected limb as sticks in the colours of its
## curves, the hoof's fading trail over the last 1.5 cycles, the bounding box of the cycle
## under way (blue, expanding as the hoof moves) and of the last cycle (black, static), on the
## thesis's light ground so the black box reads; the ground line is the standing sole plane.
extends "res://lab/plot_canvas.gd"

const Curves := preload("res://lab/panels/cma_curves_plot.gd")
const PAPER := Color(0.9, 0.9, 0.87)
const INK := Color(0.12, 0.12, 0.14)
const CURRENT := Color(0.1, 0.3, 1.0)  ## the box of this cycle: blue
const LAST := Color(0, 0, 0)  ## the last cycle's: black
const TRAIL := Color(0.85, 0.35, 0.05)

var track: RefCounted = null  ## CmaTrack
var frame := {}  ## the latest cma frame
var _extent := AABB()
var _has_extent := false
var _extent_limb := -1


func _ready() -> void:
	custom_minimum_size = Vector2(240, 230)


func _draw() -> void:
	draw_rect(Rect2(Vector2.ZERO, size), PAPER)
	var l: int = model.LIMBS.find(limb) if model != null else -1
	if l < 0 or frame.is_empty() or track == null:
		draw_string(_font(), Vector2(8, 17), "Hoof path: waiting for CMA frames", HORIZONTAL_ALIGNMENT_LEFT, -1, TITLE_SIZE, INK)
		return
	var chain: PackedInt32Array = model.chains[l]
	var pts: Array[Vector3] = []
	for b in chain:
		pts.append(_p(frame.bones[b]))
	pts.append(_p(frame.hooves[l]))
	# the view only grows (a jittering scale would hide what an edit changed)
	if l != _extent_limb:
		_has_extent = false
		_extent_limb = l
	for p in pts + ([track.current.position, track.current.end] if track.has_current else []):
		_extent = _extent.expand(p) if _has_extent else AABB(p, Vector3.ZERO)
		_has_extent = true
	var lo := Vector2(_extent.position.x, minf(_extent.position.z, 0.0))
	var hi := Vector2(_extent.end.x, _extent.end.z)
	var area := Rect2(10, 30, size.x - 20, size.y - 58)
	var scale := minf(area.size.x / maxf(hi.x - lo.x, 0.3), area.size.y / maxf(hi.y - lo.y, 0.3)) * 0.92
	var centre := area.get_center()
	var mid := (lo + hi) * 0.5
	var ahead := -1.0 if limb.ends_with("L") else 1.0  # screen x of forward, as the 3D side view
	var px := func(p: Vector3) -> Vector2: return centre + Vector2(ahead * (p.x - mid.x), -(p.z - mid.y)) * scale
	# ground: the standing sole plane
	var gy: float = px.call(Vector3(0, 0, 0)).y
	draw_line(Vector2(4, gy), Vector2(size.x - 4, gy), Color(0.55, 0.42, 0.28), 2.0)
	# the boxes: last (black, static), current (blue, growing)
	var sizes := PackedStringArray()
	if track.has_last:
		_box(track.last, px, LAST)
		sizes.append("last cycle %.2f × %.2f m" % [track.last.size.x, track.last.size.z])
	if track.has_current:
		_box(track.current, px, CURRENT)
	# the fading trail
	for i in range(1, track.trail.size()):
		var a: Vector2 = px.call(track.trail[i - 1][1])
		var b: Vector2 = px.call(track.trail[i][1])
		draw_line(a, b, Color(TRAIL, 0.08 + 0.92 * track.freshness(i)), 1.0 + 2.5 * track.freshness(i), true)
	# the limb: one stick per bone in its curve's colour, the hoof dark (green on the ground)
	for k in pts.size() - 1:
		var col: Color = Curves.colour(k) if k < pts.size() - 2 else (Color(0.1, 0.6, 0.2) if frame.contact[l] else INK)
		draw_line(px.call(pts[k]), px.call(pts[k + 1]), Color(col.darkened(0.15), 1.0), 4.0, true)
	for p in pts:
		draw_circle(px.call(p), 3.0, INK)
	draw_string(_font(), Vector2(8, 17), "Hoof path, %s: trail and cycle boxes" % limb, HORIZONTAL_ALIGNMENT_LEFT, size.x - 16, TITLE_SIZE, INK)
	var legend := "blue: this cycle · black: last cycle · %s" % ("← forward" if ahead < 0.0 else "forward →")
	draw_string(_font(), Vector2(8, size.y - 20), legend, HORIZONTAL_ALIGNMENT_LEFT, size.x - 16, LABEL_SIZE - 1, Color(INK, 0.75))
	draw_string(_font(), Vector2(8, size.y - 6), " · ".join(sizes) if not sizes.is_empty() else "the first cycle is under way",
		HORIZONTAL_ALIGNMENT_LEFT, size.x - 16, LABEL_SIZE - 1, Color(INK, 0.75))


func _box(b: AABB, px: Callable, col: Color) -> void:
	var a: Vector2 = px.call(b.position)
	var c: Vector2 = px.call(b.end)
	draw_rect(Rect2(Vector2(minf(a.x, c.x), minf(a.y, c.y)), (c - a).abs()), col, false, 2.0)


static func _p(v: Array) -> Vector3:
	return Vector3(float(v[0]), float(v[1]), float(v[2]))
