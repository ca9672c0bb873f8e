## The Lab's status line: connection, simulation time, speed, heading (and the heading the yaw
## servo is turning to), a warning while the horse has fallen, what the run scores as once it
## has crossed one of `simulate`'s validity limits (frame.invalid: the first since the last
## reset, so it stays after the horse is up again), and the last error message. Both warnings
## clear on Reset (the server's frames carry them).
extends PanelContainer

const FALLEN := Color(1.0, 0.4, 0.3)
const INVALID := Color(1.0, 0.62, 0.3)

var connection := "starting the lab server…"
var last_error := ""
var mode := ""  ## "CMA: ..." while the Lab is in CMA mode
var _text: RichTextLabel


func _ready() -> void:
	_text = RichTextLabel.new()
	_text.bbcode_enabled = true
	_text.fit_content = true
	_text.scroll_active = false
	_text.autowrap_mode = TextServer.AUTOWRAP_OFF
	_text.custom_minimum_size.y = 22
	add_child(_text)
	show_frame({}, {})


func show_frame(frame: Dictionary, state: Dictionary) -> void:
	var parts := PackedStringArray([connection])
	if mode != "":
		parts.append("[b]%s[/b]" % mode)
	if not frame.is_empty():
		parts.append("t %.1f s" % float(frame.t))
		var speed := "speed %.2f m/s" % float(frame.speed)
		if state.has("velocity"):
			speed += " (predicted %.2f at %.2f Hz)" % [float(state.velocity), float(state.stride_frequency)]
		parts.append(speed)
		var heading := "heading %+.1f°" % float(frame.heading)
		if state.has("heading_target") and absf(float(state.heading_target) - float(frame.heading)) > 0.5:
			heading += " → %+.0f°" % float(state.heading_target)
		parts.append(heading)
		if state.get("paused", false):
			parts.append("[b]paused[/b]")
		if frame.fallen:
			parts.append("[color=#%s][b]FALLEN: press Reset[/b][/color]" % FALLEN.to_html(false))
		if frame.get("invalid") is String:
			parts.append("[color=#%s]this run scores as: %s[/color]" % [INVALID.to_html(false),
				str(frame.invalid).replace("_", " ")])
	if last_error != "":
		parts.append("[color=#ffb060]last error: %s[/color]" % last_error.replace("[", "[lb]"))
	_text.text = "   ·   ".join(parts)
