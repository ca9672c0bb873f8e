## Scores the motion on the screen the way `muybridge simulate` does (the server runs it in the
## background from standing: 2 warm-up and 4 measured cycles) and shows the fitness and each
## of its components (eq 8.2-8.9) from `score_result`.
extends VBoxContainer

const UI := preload("res://lab/panels/ui.gd")
const LabProtocol := preload("res://lab/lab_protocol.gd")
const COMPONENTS: PackedStringArray = ["stride", "duty", "energy", "distance", "deviation"]

signal request(msg: Dictionary)

## made at once, so the Lab can put it in the panel's title row
var score := UI.button("Run score")
var result: Label
var running := false


func _ready() -> void:
	score.tooltip_text = "simulate it as `muybridge simulate` does (from standing, 2 + 4 cycles)"
	score.pressed.connect(_on_score)
	result = UI.label("not scored yet", true)
	result.autowrap_mode = TextServer.AUTOWRAP_WORD_SMART
	result.size_flags_horizontal = Control.SIZE_EXPAND_FILL
	result.add_theme_font_size_override("font_size", 12)
	add_child(result)
	if score.get_parent() == null:  # nobody took it for a title row
		add_child(score)


func _on_score() -> void:
	running = true
	score.disabled = true
	result.text = "running…"
	request.emit(LabProtocol.message("score"))


## The score request failed (an error reply): ready for another.
func failed(message: String) -> void:
	running = false
	score.disabled = false
	result.text = "score failed: " + message


func show_result(msg: Dictionary) -> void:
	running = false
	score.disabled = false
	var verdict := "valid" if msg.valid else "invalid: %s" % str(msg.get("invalid_reason", "?"))
	var parts := PackedStringArray(["fitness %s (%s)" % [_num(msg.fitness), verdict]])
	var components: Dictionary = msg.components if msg.components is Dictionary else {}
	for c in COMPONENTS:
		if components.has(c):
			parts.append("%s %s" % [c, _num(components[c])])
	if components.is_empty():
		parts.append("no components")
	# three to a line: the panel keeps to three lines in a 720 px window
	var lines := PackedStringArray()
	for i in range(0, parts.size(), 3):
		lines.append(" · ".join(parts.slice(i, i + 3)))
	if msg.get("measured") is Dictionary:
		var m: Dictionary = msg.measured
		var predicted: Dictionary = msg.predicted if msg.get("predicted") is Dictionary else {}
		lines.append("%s m/s (predicted %s), duty %s, stride %s m" % [_num(m.get("velocity")),
			_num(predicted.get("velocity")), _num(m.get("duty_factor")), _num(m.get("stride_length"))])
	result.text = "\n".join(lines)


## A number (2 decimals below 1000); a per-limb {FL: x, ...} as its mean over the limbs.
static func _num(v: Variant) -> String:
	if v is Dictionary and not v.is_empty():
		var total := 0.0
		for k in v:
			total += float(v[k]) if (v[k] is float or v[k] is int) else 0.0
		return _num(total / v.size())
	if v is float or v is int:
		return ("%.0f" % v) if absf(v) >= 1000.0 else ("%.2f" % v)
	return str(v)
