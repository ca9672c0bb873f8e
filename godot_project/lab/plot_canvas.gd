## Base of the Lab's plots: the dark panel, a title, a value axis, and lines of a quantity
## against a limb's cycle phase drawn from the frame history (the MDDE's visualisations,
## thesis §7.2.3). Subclasses draw in `_draw` with these helpers.
extends Control

const LabModel := preload("res://lab/lab_model.gd")
const FrameHistory := preload("res://lab/frame_history.gd")

const BG := Color(0.07, 0.08, 0.1)
const GRID := Color(1, 1, 1, 0.1)
const TEXT := Color(0.88, 0.88, 0.86)
const DIM_TEXT := Color(0.62, 0.63, 0.65)
const TARGET := Color(1.0, 0.32, 0.28)  ## thesis Fig 7.10: target red
const ACTUAL := Color(1, 1, 1)  ## ... actual white
const DATA := Color(0.65, 0.65, 0.68)  ## the spline through the data points: grey (Fig 7.8)
const INDICATOR := Color(0.35, 0.65, 1.0)  ## the moving cycle indicator: blue (Fig 7.3)
const TITLE_SIZE := 13
const LABEL_SIZE := 12
const LEFT := 40.0  # room for the value axis labels
const PHASE_TICKS: PackedStringArray = ["0", "0.25", "0.5", "0.75", "1"]

var title := ""
var model: LabModel = null
var history: FrameHistory = null
var state: Dictionary = {}  ## the server's last state
var limb := "FL"  ## the selected limb
var neck_offset := 0.0  ## state.offsets[0]: see phase_of
var title_inset := 0.0  ## px at the right end of the title row kept free (buttons there)


func _font() -> Font:
	return get_theme_default_font()


## Background and title (clipped so that it never runs into `right_text`, drawn dimmer at the
## right end of the title row); returns the plot area under the title.
func draw_frame(text: String = title, right_text: String = "") -> Rect2:
	draw_rect(Rect2(Vector2.ZERO, size), BG)
	var right_w := 0.0
	if right_text != "":
		right_w = _font().get_string_size(right_text, HORIZONTAL_ALIGNMENT_LEFT, -1, LABEL_SIZE).x
		draw_string(_font(), Vector2(size.x - 8.0 - title_inset - right_w, 17), right_text, HORIZONTAL_ALIGNMENT_LEFT, -1, LABEL_SIZE, DIM_TEXT)
	draw_string(_font(), Vector2(8, 17), text, HORIZONTAL_ALIGNMENT_LEFT, maxf(size.x - 24.0 - title_inset - right_w, 10.0),
		TITLE_SIZE, TEXT, TextServer.JUSTIFICATION_NONE)
	return Rect2(LEFT, 28.0, size.x - LEFT - 10.0, size.y - 28.0 - 20.0)


## Value axis: lines and labels at round values between lo and hi; phase ticks below.
func draw_axes(rect: Rect2, lo: float, hi: float, unit: String = "°", phase_axis: bool = true) -> void:
	draw_rect(rect, GRID, false, 1.0)
	var step := nice_step((hi - lo) / 4.0)
	var v := ceilf(lo / step) * step
	while v <= hi + 1e-9:
		var y := to_y(rect, v, lo, hi)
		draw_line(Vector2(rect.position.x, y), Vector2(rect.end.x, y), GRID if absf(v) > 1e-9 else Color(1, 1, 1, 0.25))
		draw_string(_font(), Vector2(2, y + 4), _tick(v, step) + unit, HORIZONTAL_ALIGNMENT_RIGHT, LEFT - 5, LABEL_SIZE, DIM_TEXT)
		v += step
	if phase_axis:
		for k in 5:
			var x := rect.position.x + rect.size.x * k / 4.0
			draw_line(Vector2(x, rect.end.y), Vector2(x, rect.end.y + 3), DIM_TEXT)
			draw_string(_font(), Vector2(x - 20, rect.end.y + 15), PHASE_TICKS[k], HORIZONTAL_ALIGNMENT_CENTER, 40, LABEL_SIZE, DIM_TEXT)


func to_y(rect: Rect2, v: float, lo: float, hi: float) -> float:
	return rect.position.y + (hi - v) / maxf(hi - lo, 1e-9) * rect.size.y


func to_point(rect: Rect2, phase: float, v: float, lo: float, hi: float) -> Vector2:
	return Vector2(rect.position.x + phase * rect.size.x, to_y(rect, v, lo, hi))


## A quantity against `limb`'s phase over `frames`, broken where the phase wraps (so the line
## of the present cycle ends at the indicator and the previous cycle's continues after it).
## `value` maps a frame to a number (NAN: no point). `limb` -1: the gait's own phase.
func draw_phase_line(rect: Rect2, frames: Array, limb: int, value: Callable, lo: float, hi: float,
		colour: Color, width: float = 2.0) -> void:
	var line := PackedVector2Array()
	var last_phase := -1.0
	for f in frames:
		var ph := phase_of(f, limb)
		var v: float = value.call(f)
		if ph < 0.0 or is_nan(v):
			continue
		if ph < last_phase:
			_flush(line, colour, width)
			line = PackedVector2Array()
		line.append(to_point(rect, ph, clampf(v, lo, hi), lo, hi))
		last_phase = ph
	_flush(line, colour, width)


## The cycle indicator at `phase` (thesis Fig 7.3's arrow): a line and a triangle on top.
func draw_indicator(rect: Rect2, phase: float) -> void:
	if phase < 0.0:
		return
	var x := rect.position.x + phase * rect.size.x
	draw_line(Vector2(x, rect.position.y), Vector2(x, rect.end.y), Color(INDICATOR, 0.8), 1.5)
	draw_colored_polygon(PackedVector2Array([Vector2(x - 5, rect.position.y - 6),
		Vector2(x + 5, rect.position.y - 6), Vector2(x, rect.position.y)]), INDICATOR)


## Names in their colours along the top inside edge of the plot: [[text, colour], ...].
func draw_legend(rect: Rect2, entries: Array) -> void:
	var x := rect.position.x + 6.0
	for e in entries:
		var w := _font().get_string_size(e[0], HORIZONTAL_ALIGNMENT_LEFT, -1, LABEL_SIZE).x
		draw_rect(Rect2(x - 3, rect.position.y + 2, w + 6, 15), Color(BG, 0.75))
		draw_string(_font(), Vector2(x, rect.position.y + 14), e[0], HORIZONTAL_ALIGNMENT_LEFT, -1, LABEL_SIZE, e[1])
		x += w + 12.0


## A limb's cycle phase in a frame ([0, 1), -1 while locked); limb -1: the neck's, which runs
## on the gait's own phase, the FL phase plus the FL offset (`neck_offset`).
func phase_of(frame: Dictionary, limb: int) -> float:
	if limb >= 0:
		return float(frame.phase[limb])
	var p := float(frame.phase[0])
	return fposmod(p + neck_offset, 1.0) if p >= 0.0 else -1.0


## lo, hi padded around `values` (at least `min_span` apart).
static func value_range(values: PackedFloat64Array, min_span: float = 4.0) -> Vector2:
	var lo := INF
	var hi := -INF
	for v in values:
		if not is_nan(v):
			lo = minf(lo, v)
			hi = maxf(hi, v)
	if lo > hi:
		return Vector2(-min_span * 0.5, min_span * 0.5)
	var mid := (lo + hi) * 0.5
	var half := maxf((hi - lo) * 0.5 * 1.12, min_span * 0.5)
	return Vector2(mid - half, mid + half)


## 1, 2 or 5 times a power of ten, near `raw`.
static func nice_step(raw: float) -> float:
	if raw <= 0.0 or not is_finite(raw):
		return 1.0
	var p := pow(10.0, floorf(log(raw) / log(10.0)))
	for m in [1.0, 2.0, 5.0, 10.0]:
		if raw <= m * p:
			return m * p
	return 10.0 * p


static func _tick(v: float, step: float) -> String:
	if absf(v) < step * 1e-6:
		return "0"  # not "-0"
	return ("%.0f" % v) if step >= 1.0 else ("%.2f" % v).rstrip("0").rstrip(".")


func _flush(line: PackedVector2Array, colour: Color, width: float) -> void:
	if line.size() >= 2:
		draw_polyline(line, colour, width, true)
