## Motion curve editing (thesis Fig 7.7/7.8): the N data points of the selected bone curve as
## red dots at phases i/N, the periodic cubic B-spline through them in grey, as the physics
## reads them. Press on a dot to select it (it turns green) and drag it up or down; the new
## value goes to the server throttled while dragging and once more on release (`edited`).
## Up/Down nudge the selected point by 1° (Shift: 5°), Left/Right select its neighbours.
## The buttons in the title row shift the whole curve down or up by 5° or 1° (`shifted`: one
## set_curve with every value moved), e.g. to lower a scapula curve that holds the limb too far
## forward.
extends "res://lab/plot_canvas.gd"

const BSpline := preload("res://lab/bspline.gd")
const PICK_RADIUS := 14.0  # px around a dot that select it
const SEND_EVERY_MS := 120  # while dragging: at most ~8 set_point a second
const HEADROOM := 12.0  # degrees of room above and below the points
const POINT := Color(0.92, 0.25, 0.22)  ## data points red (Fig 7.8)
const SELECTED := Color(0.25, 0.95, 0.35)  ## the selected one green

## (curve, index, value in degrees, final: the mouse was released)
signal edited(curve: String, index: int, value: float, final: bool)
## (curve, every data point moved by the same amount)
signal shifted(curve: String, values: Array)

const SHIFTS := [-5.0, -1.0, 1.0, 5.0]

var curve := ""
var selected := -1
var dragging := false
var _points := PackedFloat64Array()
var _range := Vector2(-10, 10)
var _last_sent_ms := 0
var _unsent := false


var shift_buttons: Array[Button] = []


func _ready() -> void:
	custom_minimum_size = Vector2(260, 180)
	focus_mode = Control.FOCUS_CLICK
	mouse_default_cursor_shape = Control.CURSOR_POINTING_HAND
	var row := HBoxContainer.new()
	row.add_theme_constant_override("separation", 2)
	for d in SHIFTS:
		var b := Button.new()
		b.text = ("%+.0f°" % d).replace("-", "−")
		b.tooltip_text = "shift the whole curve %s by %.0f°" % ["up" if d > 0 else "down", absf(d)]
		b.focus_mode = Control.FOCUS_NONE
		b.add_theme_font_size_override("font_size", 11)
		b.custom_minimum_size = Vector2(30, 20)
		b.pressed.connect(shift.bind(d))
		shift_buttons.append(b)
		row.add_child(b)
	add_child(row)
	var w := row.get_combined_minimum_size().x
	row.set_anchors_preset(Control.PRESET_TOP_RIGHT)
	row.offset_left = -w - 4.0
	row.offset_right = -4.0
	row.offset_top = 3.0
	row.offset_bottom = 24.0
	title_inset = w + 6.0


## Moves every data point of the curve by `degrees` (the title row's buttons).
func shift(degrees: float) -> void:
	if _points.is_empty() or curve == "":
		return
	var values := []
	for i in _points.size():
		_points[i] = clampf(_points[i] + degrees, -180.0, 180.0)
		values.append(snappedf(_points[i], 0.01))
	_fit_range()
	shifted.emit(curve, values)
	queue_redraw()


## The data points from a state message (not while a drag is under way).
func set_points(values: Array) -> void:
	if dragging:
		return
	_points = PackedFloat64Array(values)
	_fit_range()
	queue_redraw()


func select_curve(curve_name: String, values: Array) -> void:
	if curve_name != curve:
		selected = -1
		dragging = false
	curve = curve_name
	set_points(values)


func points() -> PackedFloat64Array:
	return _points


## Moves point `index` to `value` as a drag would (for scripted use: tests, screenshots).
func drag_point(index: int, value: float, final: bool = true) -> void:
	selected = index
	_points[index] = value
	edited.emit(curve, index, value, final)
	queue_redraw()


## The value axis: the points with room above and below (HEADROOM), so that a point can be
## dragged well past the others; it stays put during a drag (the scale must not move under
## the mouse) and is refitted after.
func _fit_range() -> void:
	var r := value_range(_points, 10.0)
	var pad := maxf((r.y - r.x) * 0.25, HEADROOM)
	_range = Vector2(r.x - pad, r.y + pad)


func _plot_rect() -> Rect2:
	return Rect2(LEFT, 28.0, size.x - LEFT - 10.0, size.y - 28.0 - 20.0)  # as draw_frame's


func _point_px(rect: Rect2, i: int) -> Vector2:
	return to_point(rect, float(i) / _points.size(), _points[i], _range.x, _range.y)


func _gui_input(event: InputEvent) -> void:
	if _points.is_empty():
		return
	var rect := _plot_rect()
	if event is InputEventMouseButton and (event as InputEventMouseButton).button_index == MOUSE_BUTTON_LEFT:
		var button := event as InputEventMouseButton
		if button.pressed:
			var best := -1
			var best_d := PICK_RADIUS
			for i in _points.size():
				var d := _point_px(rect, i).distance_to(button.position)
				if d < best_d:
					best = i
					best_d = d
			selected = best
			dragging = best >= 0
		elif dragging:
			dragging = false
			edited.emit(curve, selected, _points[selected], true)
			_unsent = false
			_fit_range()
		accept_event()
		queue_redraw()
	elif event is InputEventMouseMotion and dragging:
		var y := clampf((event as InputEventMouseMotion).position.y, rect.position.y, rect.end.y)
		var v := _range.y - (y - rect.position.y) / rect.size.y * (_range.y - _range.x)
		_points[selected] = clampf(snappedf(v, 0.1), -180.0, 180.0)
		_unsent = true
		_send_throttled()
		accept_event()
		queue_redraw()
	elif event is InputEventKey and event.pressed and selected >= 0:
		var key := (event as InputEventKey).keycode
		var step := 5.0 if event.shift_pressed else 1.0
		if key == KEY_UP or key == KEY_DOWN:
			drag_point(selected, _points[selected] + (step if key == KEY_UP else -step))
			_fit_range()
			accept_event()
		elif key == KEY_LEFT or key == KEY_RIGHT:
			selected = posmod(selected + (1 if key == KEY_RIGHT else -1), _points.size())
			accept_event()
			queue_redraw()


func _send_throttled() -> void:
	var now := Time.get_ticks_msec()
	if _unsent and now - _last_sent_ms >= SEND_EVERY_MS:
		_last_sent_ms = now
		_unsent = false
		edited.emit(curve, selected, _points[selected], false)


func _process(_delta: float) -> void:
	if dragging:
		_send_throttled()  # the last position of a drag that paused


func _draw() -> void:
	if _points.is_empty():
		draw_frame("Curve edit: waiting for the motion")
		return
	var rect := draw_frame("Curve edit: %s" % curve)
	draw_axes(rect, _range.x, _range.y)
	for i in _points.size():
		var x := rect.position.x + rect.size.x * i / _points.size()
		draw_line(Vector2(x, rect.position.y), Vector2(x, rect.end.y), Color(1, 1, 1, 0.04))
	var c := BSpline.coefficients(_points)
	var line := PackedVector2Array()
	for k in 101:
		var ph := k / 100.0
		line.append(to_point(rect, ph, clampf(BSpline.evaluate(c, ph), _range.x, _range.y), _range.x, _range.y))
	draw_polyline(line, DATA, 2.0, true)
	if history != null and not history.is_empty() and model != null:
		var dof: Dictionary = model.curve_dof(curve, limb)
		if not dof.is_empty():
			draw_indicator(rect, phase_of(history.latest(), dof.limb))
	for i in _points.size():
		var p := _point_px(rect, i)
		if i == selected:
			draw_circle(p, 7.0, SELECTED)
		else:
			draw_circle(p, 4.5, POINT)
	if selected >= 0:  # inside the plot: the title row has the shift buttons
		draw_legend(rect, [["point %d: %+.1f°" % [selected, _points[selected]], SELECTED]])
