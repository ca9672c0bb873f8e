## The CMA's bone curves (thesis §7.1, Fig 7.1-7.3): the piecewise curves of the selected limb's
## bones, girdle to pastern, one strip each in the colour of its bone in the 3D view, the
## selected one taller, the features (knots) as dots and the moving cycle indicator at the
## limb's phase across all of them; the curve as it was when CMA mode started, faint, behind
## an edited one. Editing as in Fig 7.2: select a feature, change its value or its position.
##   mouse: press on a dot to select it, drag it (up/down: value, left/right: position);
##          press elsewhere in a strip to select that curve
##   keys:  Tab / Shift+Tab next / previous curve, Left / Right previous / next feature,
##          Up / Down value ±1° (Shift ±5°), Shift+Left / Shift+Right position ∓/± 0.01
## Every change goes out as the curve's new string (`edited`; throttled while dragging, once
## more on release); the MAX/MIN and position rules are kept here (lab/piecewise.gd), and a
## curve the server still refuses comes back with `revert`.
extends "res://lab/plot_canvas.gd"

const Piecewise := preload("res://lab/piecewise.gd")
const PICK_RADIUS := 12.0
const SEND_EVERY_MS := 120
const STALE_MS := 600  ## a state older than our last edit of a curve is not shown for this long
const COLOURS := [Color(1.0, 0.56, 0.22), Color(1.0, 0.86, 0.3), Color(0.4, 0.88, 0.45),
	Color(1.0, 0.45, 0.72), Color(0.72, 0.55, 1.0), Color(0.5, 0.9, 0.95)]
const KNOT := Color(0.95, 0.95, 0.92)
const SAMPLES := 120

## (curve, its piecewise string, final: a release or a key, not a drag under way)
signal edited(curve: String, text: String, final: bool)
signal selection_changed

var names: PackedStringArray = []  ## the limb's curves, girdle first
var curves := {}  ## name -> Piecewise (what is drawn and edited)
var selected_curve := ""
var selected_feature := 0
var phase := -1.0  ## the limb's phase now (the cycle indicator)
var dragging := false
var _original := {}  ## name -> samples of the curve when CMA mode started (faint line)
var _ranges := {}  ## name -> Vector2 (value axis of its strip)
var _sent_ms := {}  ## name -> when our last edit of it went out
var _last_sent_ms := 0
var _unsent := false
var _drag_from := Vector2.ZERO  ## where the mouse was pressed
var _drag_start := Vector2.ZERO  ## the feature's (phase, value) then


func _ready() -> void:
	custom_minimum_size = Vector2(300, 260)
	focus_mode = Control.FOCUS_ALL
	mouse_default_cursor_shape = Control.CURSOR_POINTING_HAND


static func colour(i: int) -> Color:
	return COLOURS[posmod(i, COLOURS.size())]


func colour_of(curve_name: String) -> Color:
	return colour(names.find(curve_name))


## The limb's curves from state.cma.curves ({name: piecewise string}); a new limb (or a new CMA
## session, `fresh`) takes the curves as the originals to compare edits against.
func set_curves(limb_names: PackedStringArray, texts: Dictionary, fresh: bool = false) -> void:
	var changed_limb := limb_names != names
	names = limb_names
	if fresh or changed_limb:
		_original.clear()
	var now := Time.get_ticks_msec()
	for n in names:
		if not texts.has(n):
			continue
		var c: Variant = Piecewise.parse(str(texts[n]))
		if not c is RefCounted:
			continue
		if not _original.has(n):
			_original[n] = c.sample(SAMPLES)
		if dragging and n == selected_curve:
			continue
		# a state sent before our latest edit of this curve reached the server: wait for the next
		if curves.has(n) and now - int(_sent_ms.get(n, -STALE_MS)) < STALE_MS and c.to_text() != curves[n].to_text():
			continue
		curves[n] = c
		_fit(n)
	for n in curves.keys():
		if not n in names:
			curves.erase(n)
	if not selected_curve in names:
		selected_curve = names[0] if not names.is_empty() else ""
		selected_feature = 0
	_clamp_feature()
	queue_redraw()


## The server refused an edit of `curve`: back to its last good string.
func revert(curve_name: String, text: String) -> void:
	var c: Variant = Piecewise.parse(text)
	if c is RefCounted:
		curves[curve_name] = c
		_sent_ms.erase(curve_name)
		dragging = false
		_fit(curve_name)
		_clamp_feature()
		selection_changed.emit()
		queue_redraw()


func curve() -> RefCounted:
	return curves.get(selected_curve)


func feature() -> Dictionary:
	var c := curve()
	if c == null:
		return {}
	var f: Array = c.features()
	return f[clampi(selected_feature, 0, f.size() - 1)]


func feature_count() -> int:
	var c := curve()
	return c.features().size() if c != null else 0


## What is selected, for the CMA panel: "tibia: MAX 48.01 at 0.77 (feature 8 of 17)".
func selection_text() -> String:
	var c := curve()
	if c == null:
		return "no curve"
	return "%s: %s (feature %d of %d)" % [selected_curve, c.feature_text(feature()),
		selected_feature + 1, feature_count()]


func select(curve_name: String, feature_index: int = -1) -> void:
	if not curve_name in names:
		return
	selected_curve = curve_name
	if feature_index >= 0:
		selected_feature = feature_index
	_clamp_feature()
	selection_changed.emit()
	queue_redraw()


func next_curve(step: int = 1) -> void:
	if names.is_empty():
		return
	var i := posmod(names.find(selected_curve) + step, names.size())
	var old_phase := feature_point().x
	select(names[i])
	# keep the selection near the same phase on the new curve
	var best := 0
	var features: Array = curve().features()
	for k in features.size():
		if absf(curve().feature_point(features[k]).x - old_phase) < absf(curve().feature_point(features[best]).x - old_phase):
			best = k
	select(names[i], best)


func next_feature(step: int = 1) -> void:
	var n := feature_count()
	if n > 0:
		select(selected_curve, posmod(selected_feature + step, n))


## The selected feature's (phase, value).
func feature_point() -> Vector2:
	var c := curve()
	return c.feature_point(feature()) if c != null else Vector2.ZERO


## Moves the selected feature's value by `delta` degrees and sends the curve.
func nudge_value(delta: float) -> void:
	var c := curve()
	if c == null:
		return
	c.set_value(feature(), feature_point().y + delta)
	_send(true)


## Moves the selected feature's position by `delta` (phase) and sends the curve.
func nudge_position(delta: float) -> void:
	var c := curve()
	if c == null:
		return
	c.set_position(feature(), feature_point().x + delta)
	_send(true)


func _send(final: bool) -> void:
	var c := curve()
	if c == null:
		return
	_sent_ms[selected_curve] = Time.get_ticks_msec()
	_last_sent_ms = Time.get_ticks_msec()
	_unsent = false
	if final:
		_fit(selected_curve)
	edited.emit(selected_curve, c.to_text(), final)
	selection_changed.emit()
	queue_redraw()


func _clamp_feature() -> void:
	selected_feature = clampi(selected_feature, 0, maxi(feature_count() - 1, 0))


## A strip's value axis: the curve (and its original) with some room above and below.
func _fit(n: String) -> void:
	var values: PackedFloat64Array = curves[n].sample(SAMPLES) if curves.has(n) else PackedFloat64Array()
	if _original.has(n):
		values.append_array(_original[n])
	var r := value_range(values, 10.0)
	var pad := maxf((r.y - r.x) * 0.08, 2.0)
	_ranges[n] = Vector2(r.x - pad, r.y + pad)


# ---- layout ----------------------------------------------------------------------------

func _area() -> Rect2:
	return Rect2(LEFT, 28.0, size.x - LEFT - 10.0, size.y - 28.0 - 20.0)


## name -> Rect2 of its strip; the selected curve's strip twice as tall as the others.
func strips() -> Dictionary:
	var out := {}
	if names.is_empty():
		return out
	var area := _area()
	var gap := 5.0
	var units := float(names.size() + 1)
	var unit := (area.size.y - gap * (names.size() - 1)) / units
	var y := area.position.y
	for n in names:
		var h := unit * (2.0 if n == selected_curve else 1.0)
		out[n] = Rect2(area.position.x, y, area.size.x, h)
		y += h + gap
	return out


func knot_px(n: String, rect: Rect2, p: Vector2) -> Vector2:
	var r: Vector2 = _ranges.get(n, Vector2(-10, 10))
	return to_point(rect, p.x, clampf(p.y, r.x, r.y), r.x, r.y)


# ---- input ------------------------------------------------------------------------------

func _gui_input(event: InputEvent) -> void:
	if names.is_empty():
		return
	if event is InputEventMouseButton and (event as InputEventMouseButton).button_index == MOUSE_BUTTON_LEFT:
		var button := event as InputEventMouseButton
		if button.pressed:
			grab_focus()
			_press(button.position)
		elif dragging:
			dragging = false
			_send(true)
		accept_event()
	elif event is InputEventMouseMotion and dragging:
		_drag((event as InputEventMouseMotion).position)
		accept_event()
	elif event is InputEventKey and event.pressed:
		var key := event as InputEventKey
		var handled := true
		match key.keycode:
			KEY_TAB: next_curve(-1 if key.shift_pressed else 1)
			KEY_LEFT:
				if key.shift_pressed:
					nudge_position(-Piecewise.MIN_GAP)
				else:
					next_feature(-1)
			KEY_RIGHT:
				if key.shift_pressed:
					nudge_position(Piecewise.MIN_GAP)
				else:
					next_feature(1)
			KEY_UP: nudge_value(5.0 if key.shift_pressed else 1.0)
			KEY_DOWN: nudge_value(-5.0 if key.shift_pressed else -1.0)
			KEY_PAGEUP: nudge_value(5.0)
			KEY_PAGEDOWN: nudge_value(-5.0)
			_: handled = false
		if handled:
			accept_event()


func _press(at: Vector2) -> void:
	var rects := strips()
	var best := ["", -1]
	var best_d := PICK_RADIUS
	for n in names:
		if not curves.has(n):
			continue
		var features: Array = curves[n].features()
		for k in features.size():
			var d := knot_px(n, rects[n], curves[n].feature_point(features[k])).distance_to(at)
			if d < best_d:
				best = [n, k]
				best_d = d
	if best[1] >= 0:
		select(best[0], best[1])  # its strip grows: the drag goes by the mouse's movement
		dragging = true
		_drag_from = at
		_drag_start = feature_point()
		return
	for n in names:
		if (rects[n] as Rect2).grow(2.0).has_point(at):
			select(n)
			return


## The feature follows the mouse's movement since the press (the strip's scale, fixed while
## dragging): up/down its value, left/right its position.
func _drag(at: Vector2) -> void:
	var rect: Rect2 = strips()[selected_curve]
	var r: Vector2 = _ranges[selected_curve]
	var moved := at - _drag_from
	var value := _drag_start.y - moved.y / rect.size.y * (r.y - r.x)
	var phase_at := clampf(_drag_start.x + moved.x / rect.size.x, 0.0, 1.0)
	var c := curve()
	c.set_value(feature(), value)
	c.set_position(feature(), phase_at)
	_unsent = true
	_throttle()
	queue_redraw()


func _throttle() -> void:
	if _unsent and Time.get_ticks_msec() - _last_sent_ms >= SEND_EVERY_MS:
		_send(false)


func _process(_delta: float) -> void:
	if dragging:
		_throttle()


## Selects feature `k` of `curve_name` and drags it to (phase, value) with the mouse, as a
## person would (for scripted use: tests, screenshots); `release` ends the drag.
func drag_feature(curve_name: String, k: int, to_phase: float, to_value: float, release: bool = true) -> void:
	select(curve_name, k)
	var rect: Rect2 = strips()[selected_curve]
	var r: Vector2 = _ranges[selected_curve]
	dragging = true
	_drag_start = feature_point()
	_drag_from = to_point(rect, _drag_start.x, _drag_start.y, r.x, r.y)
	_drag(to_point(rect, to_phase, to_value, r.x, r.y))
	if release:
		dragging = false
		_send(true)


# ---- drawing ----------------------------------------------------------------------------

func _draw() -> void:
	if names.is_empty() or curves.is_empty():
		draw_frame("CMA curves: waiting for CMA mode")
		return
	var right := "%s  %s" % [selected_curve, curve().feature_text(feature())] if curve() != null else ""
	draw_frame("CMA curves, %s (piecewise)" % limb, right)
	var rects := strips()
	var area := _area()
	for n in names:
		if not curves.has(n):
			continue
		var rect: Rect2 = rects[n]
		var r: Vector2 = _ranges.get(n, Vector2(-10, 10))
		var col := colour_of(n)
		var is_sel := n == selected_curve
		draw_rect(rect, Color(1, 1, 1, 0.035 if not is_sel else 0.07))
		draw_rect(rect, Color(col, 0.5) if is_sel else GRID, false, 1.0)
		if r.x < 0.0 and r.y > 0.0:
			var y0 := to_y(rect, 0.0, r.x, r.y)
			draw_line(Vector2(rect.position.x, y0), Vector2(rect.end.x, y0), Color(1, 1, 1, 0.12))
		draw_string(_font(), Vector2(2, rect.position.y + 11), "%.0f°" % r.y, HORIZONTAL_ALIGNMENT_RIGHT, LEFT - 5, LABEL_SIZE - 1, DIM_TEXT)
		draw_string(_font(), Vector2(2, rect.end.y - 1), "%.0f°" % r.x, HORIZONTAL_ALIGNMENT_RIGHT, LEFT - 5, LABEL_SIZE - 1, DIM_TEXT)
		if _original.has(n):
			_draw_samples(rect, _original[n], r, Color(col, 0.3), 1.5)
		_draw_samples(rect, curves[n].sample(SAMPLES), r, col, 2.5 if is_sel else 1.8)
		var features: Array = curves[n].features()
		for k in features.size():
			var p := knot_px(n, rect, curves[n].feature_point(features[k]))
			if is_sel and k == selected_feature:
				continue
			draw_circle(p, 3.8 if is_sel else 2.6, KNOT if is_sel else Color(KNOT, 0.6))
		draw_string(_font(), rect.position + Vector2(6, 13), n, HORIZONTAL_ALIGNMENT_LEFT, -1, LABEL_SIZE, col)
	# the selected feature last, over everything: a ring in the curve's colour
	if curve() != null and rects.has(selected_curve):
		var p := knot_px(selected_curve, rects[selected_curve], feature_point())
		draw_circle(p, 7.5, Color(0, 0, 0, 0.85))
		draw_circle(p, 6.0, Color(1, 1, 1))
		draw_circle(p, 3.0, colour_of(selected_curve))
	draw_indicator(area, phase)
	for k in 5:
		var x := area.position.x + area.size.x * k / 4.0
		draw_string(_font(), Vector2(x - 20, area.end.y + 15), PHASE_TICKS[k], HORIZONTAL_ALIGNMENT_CENTER, 40, LABEL_SIZE, DIM_TEXT)
	if has_focus():
		draw_rect(Rect2(Vector2(1, 1), size - Vector2(2, 2)), Color(INDICATOR, 0.5), false, 1.0)


func _draw_samples(rect: Rect2, values: PackedFloat64Array, r: Vector2, col: Color, width: float) -> void:
	var line := PackedVector2Array()
	var n := values.size() - 1
	for j in values.size():
		line.append(to_point(rect, float(j) / n, clampf(values[j], r.x, r.y), r.x, r.y))
	draw_polyline(line, col, width, true)
