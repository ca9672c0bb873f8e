## Controllers coming and going: no errors, no log spam, the HUD is told.
extends "res://tests/test_case.gd"

const Devices := preload("res://game/devices.gd")


func test_polling_without_sound_devices_never_opens_midi() -> void:
	if DirAccess.dir_exists_absolute("/dev/snd"):
		skip("this machine has /dev/snd: the no-device path cannot be checked here")
		return
	var d := Devices.new()
	var seen := []
	d.midi_changed.connect(func(names): seen.append(names))
	add_child(d)
	for i in 4:
		d._poll_midi()
	check(not d._opened, "MIDI inputs are not opened without /dev/snd (ALSA would complain)")
	check_eq(d.midi_names, PackedStringArray(), "no MIDI inputs")
	check(seen.is_empty(), "nothing changed, nothing reported")


func test_joypad_connection_signal_updates_quietly() -> void:
	var d := Devices.new()
	d.enabled = false
	var seen := []
	d.joypads_changed.connect(func(names): seen.append(names))
	add_child(d)
	# what Godot emits when a pad is plugged in and out; the list is read from Input again
	Input.joy_connection_changed.emit(3, true)
	Input.joy_connection_changed.emit(3, false)
	await frames(1)
	var names: PackedStringArray = []
	for id in Input.get_connected_joypads():
		names.append(Input.get_joy_name(id))
	check_eq(d.joypad_names, names, "the connected pads")
	check(seen.size() <= 2, "one report per change at most: %s" % [seen])
