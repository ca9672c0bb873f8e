## Evolve from here (docs/lab-protocol.md `evolve`): a GE run seeded with the motion on the
## screen under the present settings; while it runs a second, translucent horse shows each
## generation's best, beside the hand-made one. The progress line gives the generation and the
## best and average GE scores; when the run ends the hand-made and the evolved motion are scored
## alike; Adopt makes the evolved one the Lab's motion, Discard drops it.
extends VBoxContainer

const UI := preload("res://lab/panels/ui.gd")
const LabProtocol := preload("res://lab/lab_protocol.gd")

signal request(msg: Dictionary)

var population: SpinBox
var generations: SpinBox
var start: Button
var stop: Button
var adopt: Button
var discard: Button
var progress: Label
var result: Label
var _was_evolving := false


func _ready() -> void:
	population = UI.spin(4, 50, 1, "", 64)
	population.value = 20
	population.tooltip_text = "population"
	generations = UI.spin(1, 30, 1, "", 64)
	generations.value = 10
	generations.tooltip_text = "generations"
	UI.row(self, "Population", [population, UI.label("generations"), generations])
	start = UI.button("Evolve")
	start.tooltip_text = "a GE run seeded with the motion on the screen"
	start.pressed.connect(func() -> void:
		request.emit(LabProtocol.evolve(int(population.value), int(generations.value))))
	stop = UI.button("Stop")
	stop.pressed.connect(func() -> void: request.emit(LabProtocol.message("evolve_stop")))
	adopt = UI.button("Adopt")
	adopt.tooltip_text = "the evolved best becomes the Lab's motion"
	adopt.pressed.connect(func() -> void:
		request.emit(LabProtocol.message("adopt"))
		result.text = "adopted: the evolved motion drives the horse")
	discard = UI.button("Discard")
	discard.tooltip_text = "drop the evolved horse (and stop its run)"
	discard.pressed.connect(func() -> void:
		request.emit(LabProtocol.message("discard"))
		result.text = "discarded")
	UI.row(self, "", [start, stop, adopt, discard])
	var hint := UI.label("the evolved horse: translucent blue, beside the hand-made one", true)
	hint.add_theme_font_size_override("font_size", 11)
	hint.autowrap_mode = TextServer.AUTOWRAP_WORD_SMART
	add_child(hint)
	progress = UI.label("", true)
	progress.add_theme_font_size_override("font_size", 12)
	add_child(progress)
	result = UI.label("", true)
	result.autowrap_mode = TextServer.AUTOWRAP_WORD_SMART
	result.add_theme_font_size_override("font_size", 12)
	add_child(result)
	apply_state({})


func apply_state(s: Dictionary) -> void:
	var evolving := bool(s.get("evolving", false))
	start.disabled = evolving
	stop.disabled = not evolving
	adopt.disabled = evolving or not bool(s.get("evolved", false))
	discard.disabled = not evolving and not bool(s.get("evolved", false))
	if evolving and not _was_evolving:
		progress.text = "evolving: generation 0…"
		result.text = ""
	_was_evolving = evolving


func show_progress(msg: Dictionary) -> void:
	progress.text = "generation %d of %d: best %s, average %s" % [int(msg.generation), int(msg.generations),
		_num(msg.best), _num(msg.average)]


func show_done(msg: Dictionary) -> void:
	var run := str(msg.run_dir)
	var where := run.get_base_dir().get_file() if run.get_file() == "run" else run.get_file()
	result.tooltip_text = "the GE run: %s" % run
	if msg.has("hand") and msg.has("evolved"):
		result.text = "%s: fitness %s by hand, %s evolved (simulate's score, lower is better; %s)" % [
			"stopped" if msg.stopped else "done", _num(msg.hand.get("fitness")),
			_num(msg.evolved.get("fitness")), where]
	else:
		result.text = "stopped (%s)" % where


static func _num(v: Variant) -> String:
	return ("%.3f" % v) if (v is float or v is int) else str(v)
