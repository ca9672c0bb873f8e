## Saves the edited motion (NAME.gait, NAME.kd, NAME.lab.toml in the server's save directory)
## and loads it back; shows the `muybridge simulate` command that reproduces its score (Copy
## puts it on the clipboard).
extends VBoxContainer

const UI := preload("res://lab/panels/ui.gd")
const LabProtocol := preload("res://lab/lab_protocol.gd")

signal request(msg: Dictionary)

var name_field: LineEdit
var result: Label
var copy: Button
var command := ""  ## the last save's `muybridge simulate` command


func _ready() -> void:
	name_field = LineEdit.new()
	name_field.text = "my-trot"
	name_field.placeholder_text = "name (A-Z a-z 0-9 _ -)"
	name_field.size_flags_horizontal = Control.SIZE_EXPAND_FILL
	name_field.max_length = 64
	var save := UI.button("Save")
	save.pressed.connect(func() -> void: _send("save"))
	var load_button := UI.button("Load")
	load_button.pressed.connect(func() -> void: _send("load"))
	copy = UI.button("Copy")
	copy.tooltip_text = "copy the muybridge simulate command to the clipboard"
	copy.disabled = true
	copy.pressed.connect(func() -> void: DisplayServer.clipboard_set(command))
	UI.row(self, "", [name_field, save, load_button, copy])
	result = UI.label("", true)
	result.autowrap_mode = TextServer.AUTOWRAP_ARBITRARY
	result.add_theme_font_size_override("font_size", 12)
	add_child(result)


func _send(kind: String) -> void:
	var n := name_field.text.strip_edges()
	var msg := LabProtocol.save(n) if kind == "save" else LabProtocol.load_motion(n)
	var why := LabProtocol.check_client(msg)
	if why != "":
		result.text = "name: letters, digits, _ and - only (1-64)"
		return
	result.text = "saving…" if kind == "save" else "loading…"
	request.emit(msg)


func show_saved(msg: Dictionary) -> void:
	command = str(msg.command)
	copy.disabled = false
	# the save directory's path once in the tooltip, not twice in the text (Copy gives it all)
	var dir := str(msg.gait_file).get_base_dir()
	result.text = command.replace(dir + "/", "")
	result.tooltip_text = "saved in %s:\n%s\n%s\n%s\n%s reproduces the score" % [dir,
		str(msg.gait_file).get_file(), str(msg.kd_file).get_file(), str(msg.lab_file).get_file(), command]


func show_loaded(what: String) -> void:
	result.text = "loaded %s" % what


func show_error(message: String) -> void:
	result.text = message
