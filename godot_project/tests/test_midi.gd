## MIDI input must be safe to open on a machine without MIDI devices (CI, most laptops).
extends "res://tests/test_case.gd"


func test_open_midi_inputs_without_device_raises_nothing() -> void:
	# Opening twice (a player re-plugging a controller) must be as harmless as opening once.
	# Any engine error logged here fails the test (the runner watches the log).
	for attempt in 2:
		OS.open_midi_inputs()
		var inputs := OS.get_connected_midi_inputs()
		for name in inputs:
			check(name is String and name != "", "device names are non-empty strings: %s" % [inputs])
		OS.close_midi_inputs()
	await frames(1)
