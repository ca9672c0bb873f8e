## Records the MIDI and joypad events that reach `_input`, for tests of the input path
## (the game's input layer will read the same events).
extends Node

var midi: Array[InputEventMIDI] = []
var joy_motion: Array[InputEventJoypadMotion] = []
var joy_buttons: Array[InputEventJoypadButton] = []


func _input(event: InputEvent) -> void:
	if event is InputEventMIDI:
		midi.append(event)
	elif event is InputEventJoypadMotion:
		joy_motion.append(event)
	elif event is InputEventJoypadButton:
		joy_buttons.append(event)
