## The kinematic CMA score of the CMA curves (`cma_result`; thesis §7.1, §10.2.1, the
## `fitness.kinematic` score the GE uses): the total over the gait's Froude range (lower is
## better, 0 perfect), one bar per Froude number (full width: 400, all four components — fore
## and hind duty factor, fore and hind extent — at their worst, 100 each), the previous result
## as a tick on each bar so the effect of the last edit shows, and under each bar the measured
## duty factors and extents against their predictions. It is recomputed after every edit.
extends "res://lab/plot_canvas.gd"

const WORST := 400.0
const GOOD := Color(0.35, 0.85, 0.45)
const BAD := Color(1.0, 0.35, 0.28)

var result := {}
var previous := {}
var updates := 0  ## cma_result messages shown (tests)


func _ready() -> void:
	custom_minimum_size = Vector2(240, 220)


func show_result(msg: Dictionary) -> void:
	if not result.is_empty():
		previous = result
	result = msg
	updates += 1
	queue_redraw()


func clear() -> void:
	result = {}
	previous = {}
	queue_redraw()


func total() -> float:
	return float(result.score) if result.get("score") is float or result.get("score") is int else INF


func _draw() -> void:
	if result.is_empty():
		draw_frame("CMA score: waiting for cma_result")
		return
	var right := str(result.get("gait", ""))
	if previous.get("score") is float and result.get("score") is float:
		right = "last edit: %+.2f" % (float(result.score) - float(previous.score))
	var score_text := ("%.2f" % total()) if is_finite(total()) else "∞ (invalid)"
	var area := draw_frame("CMA score %s" % score_text, right)
	var fr: Array = result.get("froude", []) if result.get("froude") is Array else []
	var per: Array = result.get("per_froude", []) if result.get("per_froude") is Array else []
	var old: Array = previous.get("per_froude", []) if previous.get("per_froude") is Array else []
	var duty: Array = result.get("duty", []) if result.get("duty") is Array else []
	var extent: Array = result.get("extent", []) if result.get("extent") is Array else []
	if per.is_empty():
		draw_string(_font(), area.position + Vector2(0, 16), "no per-Froude scores (%s)" % ("valid" if result.get("valid") else "invalid"), HORIZONTAL_ALIGNMENT_LEFT, -1, LABEL_SIZE, DIM_TEXT)
		return
	var row_h := minf((area.size.y + 4.0) / per.size(), 54.0)
	var x0 := 54.0
	var x1 := size.x - 56.0
	var top := 26.0
	var worst := WORST
	for v in per:
		worst = maxf(worst, float(v))
	for k in per.size():
		var y := top + k * row_h
		var v := float(per[k])
		draw_string(_font(), Vector2(6, y + 14), "Fr %.2f" % float(fr[k]) if k < fr.size() else "", HORIZONTAL_ALIGNMENT_LEFT, -1, LABEL_SIZE, TEXT)
		var bar := Rect2(x0, y + 4, x1 - x0, 13)
		draw_rect(bar, Color(1, 1, 1, 0.06))
		var frac := clampf(v / worst, 0.0, 1.0)
		draw_rect(Rect2(bar.position, Vector2(bar.size.x * frac, bar.size.y)), GOOD.lerp(BAD, frac))
		if k < old.size():
			var ox := x0 + bar.size.x * clampf(float(old[k]) / worst, 0.0, 1.0)
			draw_line(Vector2(ox, y + 1), Vector2(ox, y + 20), Color(1, 1, 1, 0.9), 2.0)
		draw_string(_font(), Vector2(x1 + 4, y + 15), "%.1f" % v, HORIZONTAL_ALIGNMENT_LEFT, -1, LABEL_SIZE, TEXT)
		var lines := PackedStringArray()
		if k < duty.size() and duty[k] is Dictionary:
			var d: Dictionary = duty[k]
			lines.append("duty     fore %.2f / %.2f   hind %.2f / %.2f" % [float(d.get("fore", 0)),
				float(d.get("predicted_fore", 0)), float(d.get("hind", 0)), float(d.get("predicted_hind", 0))])
		if k < extent.size() and extent[k] is Dictionary:
			var e: Dictionary = extent[k]
			lines.append("extent  fore %.2f   hind %.2f / %.2f m" % [float(e.get("fore", 0)), float(e.get("hind", 0)),
				float(e.get("predicted", 0))])
		for j in lines.size():
			if row_h >= 30.0 + 11.0 * j:
				draw_string(_font(), Vector2(x0, y + 29 + 11 * j), lines[j], HORIZONTAL_ALIGNMENT_LEFT, size.x - x0 - 4, LABEL_SIZE - 2, DIM_TEXT)
	draw_string(_font(), Vector2(6, size.y - 5), "lower is better · measured / predicted · tick: before the edit",
		HORIZONTAL_ALIGNMENT_LEFT, size.x - 12, LABEL_SIZE - 3, DIM_TEXT)
