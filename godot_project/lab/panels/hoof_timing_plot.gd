## Hoof timing and contact (thesis §7.2.3, Fig 7.9): above, the footfall diagram of the last two
## cycles (one row per hoof, a bar while it is on the ground, grey lines where the selected
## limb's cycles start); below, the stick diagram of the selected limb's last completed cycle:
## its bones as lines at STICKS instants, side view relative to the top of the limb (forward to
## the right), green while the hoof is on the ground, so the persistence of contact reads.
extends "res://lab/plot_canvas.gd"

const Coords := preload("res://lab/lab_coords.gd")
const ROWS := ["FL", "HL", "HR", "FR"]  # the thesis's footfall order
const STICKS := 10
const CONTACT := Color(0.3, 0.9, 0.4)
const SWING := Color(0.92, 0.92, 0.9)



func _ready() -> void:
	custom_minimum_size = Vector2(240, 250)


func _draw() -> void:
	var l: int = model.LIMBS.find(limb) if model != null else -1
	if l < 0 or history == null or history.is_empty():
		draw_frame("Hoof timing")
		return
	var period := 1.0 / maxf(float(state.get("stride_frequency", 1.0)), 0.05)
	var duty := _duty(l)
	var full := draw_frame("Hoof timing, %s stick diagram" % limb,
		"duty %.0f%%" % (duty * 100.0) if duty >= 0.0 else "")
	var top := Rect2(full.position, Vector2(full.size.x, full.size.y * 0.36))
	var bottom := Rect2(Vector2(full.position.x, top.end.y + 10.0), Vector2(full.size.x, full.end.y + 14.0 - top.end.y - 10.0))
	_draw_footfalls(top, period, l)
	_draw_sticks(bottom, l)


func _draw_footfalls(rect: Rect2, period: float, l: int) -> void:
	var frames: Array = history.window(2.0 * period)
	var t1 := history.now()
	var t0 := t1 - 2.0 * period
	var row_h := rect.size.y / ROWS.size()
	var x_of := func(t: float) -> float: return rect.position.x + (t - t0) / (t1 - t0) * rect.size.x
	for r in ROWS.size():
		var y := rect.position.y + r * row_h
		draw_string(_font(), Vector2(8, y + row_h * 0.75), ROWS[r], HORIZONTAL_ALIGNMENT_LEFT, -1, LABEL_SIZE, TEXT if ROWS[r] == limb else DIM_TEXT)
		draw_line(Vector2(rect.position.x, y + row_h * 0.5), Vector2(rect.end.x, y + row_h * 0.5), GRID)
		var col: int = model.LIMBS.find(ROWS[r])
		var start := -1.0
		for i in frames.size():
			var f: Dictionary = frames[i]
			var on: bool = f.contact[col]
			if on and start < 0.0:
				start = float(f.t)
			if (not on or i == frames.size() - 1) and start >= 0.0:
				var xa: float = x_of.call(start)
				draw_rect(Rect2(xa, y + row_h * 0.15, maxf(x_of.call(float(f.t)) - xa, 1.0), row_h * 0.7), Color(0.93, 0.91, 0.86))
				start = -1.0
	for i in range(1, frames.size()):
		var a := float(frames[i - 1].phase[l])
		var b := float(frames[i].phase[l])
		if a >= 0.0 and b >= 0.0 and b < a - 0.5:
			var x: float = x_of.call(float(frames[i].t))
			draw_line(Vector2(x, rect.position.y), Vector2(x, rect.end.y), Color(INDICATOR, 0.7), 1.0)


func _draw_sticks(rect: Rect2, l: int) -> void:
	draw_rect(rect, GRID, false, 1.0)
	var cycle: Array = history.last_cycle(l)
	var chain: PackedInt32Array = model.chains[l]
	if cycle.size() < STICKS or chain.is_empty():
		draw_string(_font(), rect.position + Vector2(8, 18), "stick diagram after one full cycle", HORIZONTAL_ALIGNMENT_LEFT, -1, LABEL_SIZE, DIM_TEXT)
		return
	# every stick relative to the top of the limb, in the heading frame: x forward, z up
	var sticks: Array = []
	var ground := 0.0
	var lo := Vector2(INF, INF)
	var hi := Vector2(-INF, -INF)
	for k in STICKS:
		var f: Dictionary = cycle[k * cycle.size() / STICKS]
		var origin: Array = f.bones[chain[0]]
		var pts := PackedVector2Array()
		for b in chain:
			pts.append(_side(f.bones[b], origin, float(f.heading)))
		pts.append(_side(f.hooves[l], origin, float(f.heading)))
		for p in pts:
			lo = Vector2(minf(lo.x, p.x), minf(lo.y, p.y))
			hi = Vector2(maxf(hi.x, p.x), maxf(hi.y, p.y))
		ground += -float(origin[2]) / STICKS
		sticks.append([pts, bool(f.contact[l]), k])
	lo.y = minf(lo.y, ground)
	var span := hi - lo
	var scale := minf((rect.size.x - 16.0) / maxf(span.x, 1e-3), (rect.size.y - 26.0) / maxf(span.y, 1e-3))
	var centre := rect.get_center() + Vector2(0, 7)  # below the label
	var mid := (lo + hi) * 0.5
	var px := func(p: Vector2) -> Vector2: return centre + Vector2(p.x - mid.x, -(p.y - mid.y)) * scale
	var gy: float = px.call(Vector2(0, ground)).y
	draw_line(Vector2(rect.position.x + 4, gy), Vector2(rect.end.x - 4, gy), Color(0.7, 0.6, 0.45), 2.0)
	for s in sticks:
		var line := PackedVector2Array()
		for p in s[0]:
			line.append(px.call(p))
		var alpha := 0.35 + 0.65 * float(s[2]) / (STICKS - 1)
		draw_polyline(line, Color(CONTACT if s[1] else SWING, alpha), 2.0, true)
	draw_string(_font(), Vector2(rect.position.x + 6, rect.position.y + 14), "last cycle, forward →", HORIZONTAL_ALIGNMENT_LEFT, -1, LABEL_SIZE, DIM_TEXT)


## A world point [x, y, z] relative to `origin`, seen from the side: (forward, up).
static func _side(p: Array, origin: Array, heading: float) -> Vector2:
	var rel: Vector3 = Coords.in_heading_frame(p, origin, heading)
	return Vector2(rel.x, rel.z)


## The fraction of the last completed cycle the limb's hoof was on the ground (-1: no cycle yet).
func _duty(l: int) -> float:
	var cycle: Array = history.last_cycle(l)
	if cycle.is_empty():
		return -1.0
	var on := 0
	for f in cycle:
		on += 1 if f.contact[l] else 0
	return float(on) / cycle.size()
