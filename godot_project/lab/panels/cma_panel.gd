## CMA mode's controls (thesis §7.1.1): what is selected on the CMA curve plot and how to edit
## it, the selected curve's piecewise string (it may be typed in too: Send, or Ctrl+Enter), the
## server's word on a curve it refused (the column it names; the last good curve stays), and
## "Apply to physics": the piecewise curves then drive the physics horse (`cma_apply`; the
## state's `exact` turns true), so back in MDDE mode the physics shows what the CMA made.
extends VBoxContainer

const UI := preload("res://lab/panels/ui.gd")
const LabProtocol := preload("res://lab/lab_protocol.gd")
const ERROR := Color(1.0, 0.62, 0.35)
const HELP := "Click a dot on a curve, drag it (↕ value, ↔ position), or: Tab next curve, ←/→ feature, ↑/↓ value ±1° (Shift ±5°), Shift+←/→ position ±0.01"

signal request(msg: Dictionary)

var selection: Label
var text: TextEdit
var send_text: Button
var error: Label
var apply: Button
var applied: Label
var curve := ""  ## the curve whose string the text box shows


func _ready() -> void:
	add_theme_constant_override("separation", 4)
	var help := UI.label(HELP, true)
	help.autowrap_mode = TextServer.AUTOWRAP_WORD_SMART
	help.add_theme_font_size_override("font_size", 11)
	add_child(help)
	selection = UI.label("no curve selected")
	selection.autowrap_mode = TextServer.AUTOWRAP_WORD_SMART
	selection.add_theme_color_override("font_color", Color(1.0, 0.92, 0.7))
	add_child(selection)
	text = TextEdit.new()
	text.wrap_mode = TextEdit.LINE_WRAPPING_BOUNDARY
	text.custom_minimum_size = Vector2(0, 60)
	text.scroll_fit_content_height = true  # the whole string, a few wrapped lines
	text.add_theme_font_size_override("font_size", 11)
	text.tooltip_text = "the selected curve in the piecewise form (§6.2.2); edit and Send (Ctrl+Enter)"
	text.gui_input.connect(_on_text_input)
	add_child(text)
	send_text = UI.button("Send")
	send_text.tooltip_text = "send the text as the curve (cma_set_curve)"
	send_text.pressed.connect(submit)
	apply = UI.button("Apply to physics")
	apply.tooltip_text = "the piecewise curves drive the physics horse (cma_apply)"
	apply.pressed.connect(func() -> void: request.emit(LabProtocol.message("cma_apply")))
	UI.row(self, "", [send_text, apply])
	error = UI.label("")
	error.autowrap_mode = TextServer.AUTOWRAP_WORD_SMART
	error.add_theme_color_override("font_color", ERROR)
	error.add_theme_font_size_override("font_size", 12)
	add_child(error)
	applied = UI.label("", true)
	applied.autowrap_mode = TextServer.AUTOWRAP_WORD_SMART
	applied.add_theme_font_size_override("font_size", 12)
	add_child(applied)


## The selection on the plot: its description and the curve's string (unless being typed in),
## the selected feature's words in it highlighted (`span`: first and past-the-last character).
func show_selection(description: String, curve_name: String, piecewise: String, span: Vector2i = Vector2i.ZERO) -> void:
	selection.text = description
	if curve_name != curve or not text.has_focus():
		curve = curve_name
		text.text = piecewise
		if span.y > span.x:
			text.select(0, span.x, 0, span.y)
		text.scroll_vertical = 0


func submit() -> void:
	if curve == "":
		return
	var piecewise := preload("res://lab/piecewise.gd").normalised(text.text)
	error.text = ""
	request.emit(LabProtocol.message("cma_set_curve", {"curve": curve, "piecewise": piecewise}))


func show_error(message: String) -> void:
	error.text = "refused: %s — the last good curve stays" % message


func clear_error() -> void:
	error.text = ""


func apply_state(s: Dictionary) -> void:
	applied.text = "the physics horse runs these piecewise curves (exact)" if s.get("exact", false) else ""


func _on_text_input(event: InputEvent) -> void:
	var key := event as InputEventKey
	if key != null and key.pressed and key.keycode in [KEY_ENTER, KEY_KP_ENTER] and key.ctrl_pressed:
		submit()
		text.accept_event()
