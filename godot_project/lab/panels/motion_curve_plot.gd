## The motion curve of one joint (thesis Fig 7.10): over the last cycle of its limb, the target
## the spring-damper pulls towards (red, sign × frame.q_target) and the angle the joint
## actually has (white, sign × frame.q), against the limb's phase, with the spline through the
## curve's data points (grey) and the moving cycle indicator. A spring that is too weak shows
## as the white curve lagging the red one; the title gives the mean gap over the cycle.
extends "res://lab/plot_canvas.gd"

var curve := ""


func _ready() -> void:
	custom_minimum_size = Vector2(260, 180)


func _draw() -> void:
	var dof: Dictionary = model.curve_dof(curve, limb) if model != null and curve != "" else {}
	if dof.is_empty() and model != null and curve != "":
		draw_frame("Motion curve: %s drives no %s joint" % [curve, limb])
		return
	if dof.is_empty() or history == null or history.is_empty():
		draw_frame("Motion curve: waiting for frames")
		return
	var index: int = dof.index
	var sign: float = dof.sign
	var l: int = dof.limb
	neck_offset = float(state.offsets[0]) if state.has("offsets") else 0.0
	var period := 1.0 / maxf(float(state.get("stride_frequency", 1.0)), 0.05)
	var frames: Array = history.window(period)
	var target := func(f: Dictionary) -> float: return sign * float(f.q_target[index])
	var actual := func(f: Dictionary) -> float: return sign * float(f.q[index])
	var data := PackedFloat64Array()
	if state.has("curves") and state.curves.has(curve):
		data = preload("res://lab/bspline.gd").sample(state.curves[curve], 100)
	var values := data.duplicate()
	var gap := 0.0
	for f in frames:
		values.append(target.call(f))
		values.append(actual.call(f))
		gap += absf(target.call(f) - actual.call(f))
	gap /= maxf(frames.size(), 1)
	var r := value_range(values, 6.0)
	var rect := draw_frame("Motion curve: %s, %s" % [curve, dof.dof.trim_suffix(".flex")], "lag %.1f°" % gap)
	draw_axes(rect, r.x, r.y)
	if data.size() > 1:
		var line := PackedVector2Array()
		for k in data.size() + 1:
			line.append(to_point(rect, float(k) / data.size(), data[k % data.size()], r.x, r.y))
		draw_polyline(line, Color(DATA, 0.55), 1.5, true)
	draw_phase_line(rect, frames, l, target, r.x, r.y, TARGET, 2.0)
	draw_phase_line(rect, frames, l, actual, r.x, r.y, ACTUAL, 2.0)
	draw_indicator(rect, phase_of(history.latest(), l))
	draw_legend(rect, [["target", TARGET], ["actual", ACTUAL], ["data spline", DATA]])
