## Injected MIDI and joypad events travel the same path as a device's (thesis §10.4 drives the
## KGTS with a Korg nanoKONTROL; the game also takes a gamepad).
extends "res://tests/test_case.gd"

const InputProbe := preload("res://tests/support/input_probe.gd")

var probe: Node


func _ready() -> void:
	probe = InputProbe.new()
	add_child(probe)


func _midi_cc(channel: int, controller: int, value: int) -> InputEventMIDI:
	var ev := InputEventMIDI.new()
	ev.message = MIDI_MESSAGE_CONTROL_CHANGE
	ev.channel = channel
	ev.controller_number = controller
	ev.controller_value = value
	return ev


func test_midi_control_change_reaches_input() -> void:
	await frames(1)
	check_eq(probe.midi.size(), 0, "MIDI events before any was sent")
	# nanoKONTROL scene 1: slider 1 is CC 2, its button CC 23 (127 = pressed)
	Input.parse_input_event(_midi_cc(0, 2, 100))
	Input.parse_input_event(_midi_cc(0, 23, 127))
	await frames(2)
	if not check_eq(probe.midi.size(), 2, "MIDI events received"):
		return
	check_eq(probe.midi[0].message, MIDI_MESSAGE_CONTROL_CHANGE, "message")
	check_eq(probe.midi[0].controller_number, 2, "first controller")
	check_eq(probe.midi[0].controller_value, 100, "first value")
	check_eq(probe.midi[1].controller_number, 23, "second controller")
	check_eq(probe.midi[1].controller_value, 127, "second value")


func test_joypad_axis_reaches_input_and_input_state() -> void:
	var ev := InputEventJoypadMotion.new()
	ev.device = 0
	ev.axis = JOY_AXIS_TRIGGER_RIGHT
	ev.axis_value = 0.75
	Input.parse_input_event(ev)
	await frames(2)
	if check_eq(probe.joy_motion.size(), 1, "joypad motion events received"):
		check_eq(probe.joy_motion[0].axis, JOY_AXIS_TRIGGER_RIGHT, "axis")
	check_near(Input.get_joy_axis(0, JOY_AXIS_TRIGGER_RIGHT), 0.75, 1e-6, "trigger state")
	check_near(Input.get_joy_axis(0, JOY_AXIS_LEFT_X), 0.0, 1e-6, "an axis not moved")
	ev = ev.duplicate()
	ev.axis_value = 0.0
	Input.parse_input_event(ev)
	await frames(1)
	check_near(Input.get_joy_axis(0, JOY_AXIS_TRIGGER_RIGHT), 0.0, 1e-6, "trigger released")


func test_joypad_button_drives_an_action() -> void:
	var action := &"test_transition"
	InputMap.add_action(action)
	var bound := InputEventJoypadButton.new()
	bound.device = -1
	bound.button_index = JOY_BUTTON_A
	InputMap.action_add_event(action, bound)
	var press := InputEventJoypadButton.new()
	press.device = 0
	press.button_index = JOY_BUTTON_A
	press.pressed = true
	var other := press.duplicate()
	other.button_index = JOY_BUTTON_B
	Input.parse_input_event(other)
	await frames(2)
	check(not Input.is_action_pressed(action), "button B must not press an action bound to A")
	Input.parse_input_event(press)
	await frames(2)
	check(Input.is_action_pressed(action), "button A presses the action")
	check_eq(probe.joy_buttons.size(), 2, "joypad button events received")
	var release := press.duplicate()
	release.pressed = false
	Input.parse_input_event(release)
	await frames(2)
	check(not Input.is_action_pressed(action), "releasing A releases the action")
	InputMap.erase_action(action)
