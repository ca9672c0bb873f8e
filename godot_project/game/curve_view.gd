## Joint-curve mini-plot after thesis Fig. 10.6 (lower): one slot's curve value (degrees,
## published convention) against time over the last SECONDS, coloured by the gait it was in.
extends Control

const SECONDS := 6.0
const GAIT_COLOURS := preload("res://game/footfall_view.gd").GAIT_COLOURS

var title := "right humerus (°)"
var _points: Array = []  # [time, value, gait]


func clear() -> void:
	_points.clear()
	queue_redraw()


func add(time: float, value: float, gait: String) -> void:
	_points.append([time, value, gait])
	while _points.size() > 2 and _points[1][0] < time - SECONDS:
		_points.pop_front()
	queue_redraw()


func _draw() -> void:
	var font := get_theme_default_font()
	draw_rect(Rect2(Vector2.ZERO, size), Color(0.05, 0.06, 0.08, 0.78))
	draw_string(font, Vector2(8, 15), title, HORIZONTAL_ALIGNMENT_LEFT, -1, 12, Color(0.85, 0.85, 0.85))
	if _points.size() < 2:
		return
	var lo := INF
	var hi := -INF
	for p in _points:
		lo = minf(lo, p[1])
		hi = maxf(hi, p[1])
	var pad := maxf((hi - lo) * 0.1, 2.0)
	lo -= pad
	hi += pad
	var t1: float = _points[-1][0]
	var t0 := t1 - SECONDS
	var top := 20.0
	var left := 30.0
	var plot := Rect2(left, top, size.x - left - 6.0, size.y - top - 6.0)
	var to_px := func(t: float, v: float) -> Vector2:
		return Vector2(plot.position.x + (t - t0) / SECONDS * plot.size.x,
			plot.position.y + (hi - v) / (hi - lo) * plot.size.y)
	# zero line and scale
	if lo < 0.0 and hi > 0.0:
		var y0: float = to_px.call(t0, 0.0).y
		draw_line(Vector2(plot.position.x, y0), Vector2(plot.end.x, y0), Color(1, 1, 1, 0.15))
	draw_string(font, Vector2(2, plot.position.y + 10), "%+.0f" % hi, HORIZONTAL_ALIGNMENT_LEFT, -1, 10, Color(0.7, 0.7, 0.7))
	draw_string(font, Vector2(2, plot.end.y), "%+.0f" % lo, HORIZONTAL_ALIGNMENT_LEFT, -1, 10, Color(0.7, 0.7, 0.7))
	for i in range(1, _points.size()):
		var a: Array = _points[i - 1]
		var b: Array = _points[i]
		if b[0] < t0:
			continue
		draw_line(to_px.call(a[0], a[1]), to_px.call(b[0], b[1]), GAIT_COLOURS.get(b[2], Color.WHITE), 2.0, true)
