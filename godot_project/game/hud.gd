## The HUD: gait, Froude number, speed, stride frequency, mode and transition (top left),
## devices (top right), the control surface, the live footfall diagram (Fig. 10.5) and the
## humerus curve (Fig. 10.6) along the bottom; a help overlay (H), the MIDI-learn prompt, short
## notices, and a centred error panel when the game cannot run (e.g. a corrupt gait library).
extends Control

const FootfallView := preload("res://game/footfall_view.gd")
const CurveView := preload("res://game/curve_view.gd")
const SurfaceView := preload("res://game/surface_view.gd")
const GAIT_COLOURS := FootfallView.GAIT_COLOURS

const HELP := """[b]Controls[/b]
[b]Keyboard[/b]  Up/Down (W/S): Froude number of the active slider (hold to slide)
  Space/Enter: Transition · M: automatic/manual · C: automatic checks at cycle starts/on Transition
  1-4 or Q/E: select walk/trot/canter/gallop (manual mode)
  V: camera view · right mouse drag: orbit · wheel: zoom · P: pause · R: restart · L: MIDI-learn · H: this help
[b]Gamepad[/b]  right/left trigger or left stick: faster/slower · A: Transition · LB/RB: select gait
  Y: automatic/manual · X: check mode · Start: help · Back: pause · right stick click: camera
[b]MIDI (Korg nanoKONTROL, scene 1)[/b]  slider 1: Froude (automatic) · sliders 2-5: walk/trot/canter/gallop (manual)
  buttons above sliders 2-5: select that gait · button above slider 1: automatic/manual · PLAY: Transition
[b]Manual mode[/b] (thesis §10.3.2): select a gait next to the current one, set its slider, press Transition."""

var controls: RefCounted:
	set(value):
		controls = value
		if surface:
			surface.controls = value

var footfalls: Control
var curve: Control
var surface: Control
var _gait: Label
var _numbers: Label
var _mode: Label
var _transition: Label
var _devices: Label
var _notice: Label
var _help: RichTextLabel
var _learn: Label
var _error: PanelContainer
var _error_text: Label
var _notice_until := 0


func _ready() -> void:
	set_anchors_preset(Control.PRESET_FULL_RECT)
	mouse_filter = Control.MOUSE_FILTER_IGNORE
	var info := _panel(Vector2(16, 12), Vector2(470, 132))
	_gait = _label(info, Vector2(14, 4), 40)
	_numbers = _label(info, Vector2(14, 56), 17)
	_mode = _label(info, Vector2(14, 80), 15)
	_transition = _label(info, Vector2(14, 102), 15)
	_transition.add_theme_color_override("font_color", Color(1.0, 0.6, 0.5))
	_devices = _label(self, Vector2(0, 14), 14)
	_devices.set_anchors_preset(Control.PRESET_TOP_RIGHT)
	_devices.horizontal_alignment = HORIZONTAL_ALIGNMENT_RIGHT
	_devices.position = Vector2(-520, 14)
	_devices.size = Vector2(504, 60)
	_notice = _label(self, Vector2(0, 0), 18)
	_notice.set_anchors_preset(Control.PRESET_CENTER_TOP)
	_notice.position = Vector2(-400, 150)
	_notice.size = Vector2(800, 30)
	_notice.horizontal_alignment = HORIZONTAL_ALIGNMENT_CENTER
	surface = SurfaceView.new()
	footfalls = FootfallView.new()
	curve = CurveView.new()
	for view in [surface, footfalls, curve]:
		view.set_anchors_preset(Control.PRESET_BOTTOM_LEFT)
		view.mouse_filter = Control.MOUSE_FILTER_IGNORE
		add_child(view)
	_layout_bottom()
	resized.connect(_layout_bottom)
	_help = RichTextLabel.new()
	_help.bbcode_enabled = true
	_help.text = HELP
	_help.fit_content = true
	_help.set_anchors_preset(Control.PRESET_CENTER)
	_help.position = Vector2(-470, -170)
	_help.size = Vector2(940, 300)
	_help.add_theme_font_size_override("normal_font_size", 15)
	_help.add_theme_font_size_override("bold_font_size", 15)
	var bg := StyleBoxFlat.new()
	bg.bg_color = Color(0.04, 0.05, 0.07, 0.9)
	bg.set_content_margin_all(14)
	bg.set_corner_radius_all(6)
	_help.add_theme_stylebox_override("normal", bg)
	_help.visible = false
	add_child(_help)
	_learn = _label(self, Vector2(0, 0), 20)
	_learn.set_anchors_preset(Control.PRESET_CENTER)
	_learn.position = Vector2(-420, -60)
	_learn.size = Vector2(840, 120)
	_learn.horizontal_alignment = HORIZONTAL_ALIGNMENT_CENTER
	_learn.add_theme_stylebox_override("normal", bg)
	_learn.visible = false
	_error = PanelContainer.new()
	var ebg := StyleBoxFlat.new()
	ebg.bg_color = Color(0.35, 0.05, 0.05, 0.93)
	ebg.set_content_margin_all(22)
	ebg.set_corner_radius_all(8)
	_error.add_theme_stylebox_override("panel", ebg)
	_error.set_anchors_preset(Control.PRESET_CENTER)
	_error.position = Vector2(-460, -90)
	_error.size = Vector2(920, 180)
	_error_text = Label.new()
	_error_text.autowrap_mode = TextServer.AUTOWRAP_WORD_SMART
	_error_text.custom_minimum_size = Vector2(876, 0)
	_error_text.add_theme_font_size_override("font_size", 17)
	_error.add_child(_error_text)
	_error.visible = false
	add_child(_error)


func _layout_bottom() -> void:
	var h := 150.0
	var y := size.y - h - 14.0
	surface.position = Vector2(16, y)
	surface.size = Vector2(300, h)
	curve.size = Vector2(330, h)
	curve.position = Vector2(size.x - 16 - curve.size.x, y)
	footfalls.position = Vector2(surface.position.x + surface.size.x + 12, y)
	footfalls.size = Vector2(maxf(curve.position.x - 12 - footfalls.position.x, 200.0), h)


func _panel(pos: Vector2, panel_size: Vector2) -> Panel:
	var p := Panel.new()
	var bg := StyleBoxFlat.new()
	bg.bg_color = Color(0.05, 0.06, 0.08, 0.72)
	bg.set_corner_radius_all(6)
	p.add_theme_stylebox_override("panel", bg)
	p.position = pos
	p.size = panel_size
	p.mouse_filter = Control.MOUSE_FILTER_IGNORE
	add_child(p)
	return p


func _label(parent: Control, pos: Vector2, font_size: int) -> Label:
	var l := Label.new()
	l.position = pos
	l.add_theme_font_size_override("font_size", font_size)
	l.add_theme_color_override("font_outline_color", Color(0, 0, 0, 0.8))
	l.add_theme_constant_override("outline_size", 4)
	l.mouse_filter = Control.MOUSE_FILTER_IGNORE
	parent.add_child(l)
	return l


## One frame of the KGTS: `f` is KgtsRuntime.get_frame(); `extra`: mode, auto_check,
## plan (text), distance.
func show_frame(f: Dictionary, extra: Dictionary) -> void:
	var gait: String = f.gait
	_gait.text = gait.to_upper()
	_gait.add_theme_color_override("font_color", GAIT_COLOURS.get(gait, Color.WHITE))
	var v: float = f.velocity
	_numbers.text = "Fr %.2f   ·   %.2f m/s (%.1f km/h)   ·   %.2f strides/s" % [f.froude, v, v * 3.6, f.stride_frequency]
	var m := "Automatic · Froude checked %s" % ("at every cycle start" if extra.auto_check == "cycle_start" else "on Transition")
	if extra.mode == "manual":
		m = "Manual · selected %s · set its slider, press Transition" % extra.selected
	if extra.get("plan", "") != "":
		m = extra.plan
	_mode.text = m
	var tr = f.transition
	if tr is Dictionary:
		_transition.text = "transition %s → %s   %s" % [tr.from, tr.to, extra.get("stages", "")]
		_transition.add_theme_color_override("font_color", Color(1.0, 0.6, 0.5))
	else:
		_transition.text = "cycle %.1f   ·   %.0f m travelled" % [f.sigma / 100.0, f.root_x]
		_transition.add_theme_color_override("font_color", Color(0.75, 0.78, 0.82))


func set_devices(midi: PackedStringArray, pads: PackedStringArray, map_text: String) -> void:
	var lines := []
	lines.append("MIDI: " + (", ".join(midi) if not midi.is_empty() else "no controller") + "  (" + map_text + ")")
	lines.append("Gamepad: " + (", ".join(pads) if not pads.is_empty() else "none"))
	lines.append("H: controls")
	_devices.text = "\n".join(lines)


func notice(text: String, seconds: float = 3.0) -> void:
	_notice.text = text
	_notice.visible = true
	_notice_until = Time.get_ticks_msec() + int(seconds * 1000)


func toggle_help() -> void:
	_help.visible = not _help.visible


func show_learn(text: String) -> void:
	_learn.text = text
	_learn.visible = text != ""


func show_error(text: String) -> void:
	_error_text.text = text
	_error.visible = true


func error_text() -> String:
	return _error_text.text if _error.visible else ""


func _process(_delta: float) -> void:
	if _notice.visible and Time.get_ticks_msec() > _notice_until:
		_notice.visible = false
