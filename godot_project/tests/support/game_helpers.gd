## Helpers for tests of the game scene: start it with chosen options (not the command line),
## build MIDI messages and Standard MIDI File bytes by hand.
extends RefCounted

const Options := preload("res://game/options.gd")
const MAIN := "res://scenes/main.tscn"


static func options(fields: Dictionary = {}) -> RefCounted:
	var o = Options.parse(PackedStringArray(), false)
	o.fixed_step = true  # 1/60 s per frame, whatever the machine's speed
	o.midi_devices = false
	o.midi_map = "res://config/midi_map.json"  # never a player's learned map
	for k in fields:
		o.set(k, fields[k])
	return o


## The main scene under `parent`, started with `fields` as options.
static func start_game(parent: Node, fields: Dictionary = {}) -> Node:
	var game = load(MAIN).instantiate()
	game.options = options(fields)
	parent.add_child(game)
	return game


static func native_missing() -> String:
	return "" if ClassDB.class_exists("KgtsRuntime") else "the native KgtsRuntime is not built (tools/build-native.sh) or not merged yet"


static func cc(controller: int, value: int, channel: int = 0) -> InputEventMIDI:
	var ev := InputEventMIDI.new()
	ev.message = MIDI_MESSAGE_CONTROL_CHANGE
	ev.channel = channel
	ev.controller_number = controller
	ev.controller_value = value
	return ev


static func varlen(n: int) -> PackedByteArray:
	var out := PackedByteArray([n & 0x7F])
	n >>= 7
	while n > 0:
		out.insert(0, (n & 0x7F) | 0x80)
		n >>= 7
	return out


## An SMF with one track: `events` = [[delta_ticks, PackedByteArray message], ...].
static func smf(events: Array, ticks_per_beat: int = 480, fmt: int = 0) -> PackedByteArray:
	var track := PackedByteArray()
	for e in events:
		track.append_array(varlen(e[0]))
		track.append_array(e[1])
	track.append_array(PackedByteArray([0, 0xFF, 0x2F, 0]))
	var out := "MThd".to_ascii_buffer()
	out.append_array(PackedByteArray([0, 0, 0, 6, 0, fmt, 0, 1, ticks_per_beat >> 8, ticks_per_beat & 0xFF]))
	out.append_array("MTrk".to_ascii_buffer())
	var n := track.size()
	out.append_array(PackedByteArray([(n >> 24) & 0xFF, (n >> 16) & 0xFF, (n >> 8) & 0xFF, n & 0xFF]))
	out.append_array(track)
	return out


static func write_bytes(path: String, data: PackedByteArray) -> void:
	var f := FileAccess.open(path, FileAccess.WRITE)
	f.store_buffer(data)
	f.close()


static func write_text(path: String, text: String) -> void:
	var f := FileAccess.open(path, FileAccess.WRITE)
	f.store_string(text)
	f.close()
