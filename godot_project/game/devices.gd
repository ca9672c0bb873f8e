## Watches MIDI inputs and gamepads coming and going, quietly. Godot opens MIDI inputs once
## (OS.open_midi_inputs) and does not notice a controller plugged in later, so on Linux this
## re-opens them when the /dev/snd listing changes (checked every POLL_S); with no /dev/snd at
## all it never opens them, so machines without sound hardware get no ALSA complaints. Other
## platforms: opened at start, and again every POLL_S while none is connected.
extends Node

signal midi_changed(names: PackedStringArray)
signal joypads_changed(names: PackedStringArray)

const POLL_S := 1.5

var enabled := true
var midi_names: PackedStringArray = []
var joypad_names: PackedStringArray = []
var _snd_listing := "<never>"
var _opened := false
var _timer := 0.0


func _ready() -> void:
	Input.joy_connection_changed.connect(_on_joy_changed)
	_update_joypads()
	if enabled:
		_poll_midi()


func _exit_tree() -> void:
	if _opened:
		OS.close_midi_inputs()
		_opened = false


func _process(delta: float) -> void:
	if not enabled:
		return
	_timer += delta
	if _timer >= POLL_S:
		_timer = 0.0
		_poll_midi()


func _poll_midi() -> void:
	if OS.get_name() == "Linux":
		var listing := _snd()
		if listing == _snd_listing:
			return
		_snd_listing = listing
		if _opened:
			OS.close_midi_inputs()
			_opened = false
		if listing != "":
			OS.open_midi_inputs()
			_opened = true
	elif midi_names.is_empty():
		if _opened:
			OS.close_midi_inputs()
		OS.open_midi_inputs()
		_opened = true
	var names := OS.get_connected_midi_inputs() if _opened else PackedStringArray()
	if names != midi_names:
		midi_names = names
		midi_changed.emit(names)


static func _snd() -> String:
	if not DirAccess.dir_exists_absolute("/dev/snd"):
		return ""
	var files := DirAccess.get_files_at("/dev/snd")
	var entries: PackedStringArray = []
	for f in files:
		if f.begins_with("midi") or f == "seq":
			entries.append(f)
	entries.sort()
	return ",".join(entries)


func _on_joy_changed(_device: int, _connected: bool) -> void:
	_update_joypads()


func _update_joypads() -> void:
	var names: PackedStringArray = []
	for id in Input.get_connected_joypads():
		names.append(Input.get_joy_name(id))
	if names != joypad_names:
		joypad_names = names
		joypads_changed.emit(names)
