## The control surface (thesis Fig. 10.4, a nanoKONTROL's five sliders with their toggles and
## a Transition button) as the player's inputs have set it: the AUTO slider lit in automatic
## mode, the gait sliders and the selected gait's toggle lit in manual mode.
extends Control

const GAIT_COLOURS := preload("res://game/footfall_view.gd").GAIT_COLOURS

var controls: RefCounted  # controls.gd


func _process(_delta: float) -> void:
	queue_redraw()


func _draw() -> void:
	var font := get_theme_default_font()
	draw_rect(Rect2(Vector2.ZERO, size), Color(0.05, 0.06, 0.08, 0.78))
	if controls == null:
		return
	var names: Array = ["froude"] + Array(controls.gaits).map(func(g): return "slider_" + g)
	var n := names.size()
	var col_w := (size.x - 70.0) / n
	var top := 26.0
	var bottom := size.y - 30.0
	var auto: bool = controls.mode == "automatic"
	for i in n:
		var c: String = names[i]
		var gait := c.trim_prefix("slider_")
		var x := 10.0 + col_w * (i + 0.5)
		var active: bool = (c == "froude") == auto
		var colour: Color = Color(0.9, 0.9, 0.9) if c == "froude" else GAIT_COLOURS.get(gait, Color.WHITE)
		# inactive sliders dim their knob, but their labels stay readable on the dark panel
		var text_colour := colour if active else colour.lerp(Color(0.72, 0.74, 0.78), 0.6)
		if not active:
			colour = colour.darkened(0.55)
		# toggle LED: mode (AUTO) or gait selection
		var lit: bool = auto if c == "froude" else (not auto and controls.selected == gait)
		draw_circle(Vector2(x, 12), 5.0, colour if lit else Color(0.25, 0.25, 0.25))
		draw_line(Vector2(x, top), Vector2(x, bottom), Color(0.35, 0.35, 0.38), 4.0)
		var r: PackedFloat64Array = controls.range_of(c)
		var v: float = controls.slider_value(c)
		# the fader's travel is linear in sqrt(Fr), as a MIDI slider's value is (controls.gd)
		var u := (sqrt(maxf(v, 0.0)) - sqrt(r[0])) / maxf(sqrt(r[1]) - sqrt(r[0]), 1e-9)
		var y := bottom - u * (bottom - top)
		draw_rect(Rect2(x - 11, y - 5, 22, 10), colour)
		var label := "AUTO" if c == "froude" else gait.to_upper()
		draw_string(font, Vector2(x - col_w / 2, size.y - 16), label, HORIZONTAL_ALIGNMENT_CENTER, col_w, 11, text_colour)
		draw_string(font, Vector2(x - col_w / 2, size.y - 3), "%.2f" % v, HORIZONTAL_ALIGNMENT_CENTER, col_w, 11, text_colour)
	# Transition button: flashes when pressed
	var since: float = (Time.get_ticks_msec() - controls.last_press_ms) / 1000.0
	var glow := clampf(1.0 - since / 0.6, 0.0, 1.0)
	var bx := size.x - 56.0
	var rect := Rect2(bx, size.y * 0.5 - 16, 48, 32)
	draw_rect(rect, Color(0.2, 0.2, 0.22).lerp(Color(1.0, 0.85, 0.3), glow))
	draw_rect(rect, Color(0.6, 0.6, 0.6), false, 1.0)
	draw_string(font, Vector2(bx, size.y * 0.5 + 4), "TRANS", HORIZONTAL_ALIGNMENT_CENTER, 48, 11, Color(0.9, 0.9, 0.9) if glow < 0.5 else Color.BLACK)
	if not controls.enabled:
		draw_string(font, Vector2(0, size.y * 0.5), "plan running: controls locked", HORIZONTAL_ALIGNMENT_CENTER, size.x - 60, 13, Color(1, 0.85, 0.4))
