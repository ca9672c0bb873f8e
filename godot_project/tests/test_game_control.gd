## Injected MIDI and joypad events, through the game's input path, change the Froude number
## and trigger transitions in the native KGTS (thesis §10.3.2: automatic and manual modes).
## The game runs at a fixed 1/60 s step per frame.
extends "res://tests/test_case.gd"

const H := preload("res://tests/support/game_helpers.gd")

var game: Node


func _start(fields: Dictionary = {}) -> bool:
	var missing := H.native_missing()
	if missing != "":
		return not skip(missing)
	game = H.start_game(self, fields)
	await frames(2)
	return check_eq(game.error, "", "game error")


## Frames until the runtime's change log has a change of `kind` (at most `limit` frames).
func _until_change(kind: String, limit: int = 600) -> Dictionary:
	for i in limit:
		for c in game.runtime.get_changes():
			if c.kind == kind:
				return c
		await frames(1)
	return {}


func _joy_axis(axis: JoyAxis, value: float) -> void:
	var ev := InputEventJoypadMotion.new()
	ev.device = 0
	ev.axis = axis
	ev.axis_value = value
	Input.parse_input_event(ev)


func _joy_button(button: JoyButton) -> void:
	for pressed in [true, false]:
		var ev := InputEventJoypadButton.new()
		ev.device = 0
		ev.button_index = button
		ev.pressed = pressed
		Input.parse_input_event(ev)
		await frames(1)


func test_midi_slider_moves_froude_and_the_horse_trots() -> void:
	if not await _start({"froude": 1.0}):
		return
	check_eq(game.runtime.get_gait(), "walk", "start")
	# nanoKONTROL slider 1 (CC 2) at 77, linear in sqrt(Fr) over 0.1-4.5:
	# (sqrt 0.1 + (sqrt 4.5 - sqrt 0.1) * 77/127)^2 = 1.990 (a trot, Table 4.1)
	Input.parse_input_event(H.cc(2, 77))
	await frames(2)
	var expected := pow(sqrt(0.1) + (sqrt(4.5) - sqrt(0.1)) * 77.0 / 127.0, 2.0)
	check_near(game.controls.froude, expected, 1e-9, "control surface")
	check_near(game.runtime.get_slider(), expected, 1e-9, "runtime slider")
	var c := await _until_change("transition")
	if not check(not c.is_empty(), "a transition within 10 s"):
		return
	check_eq([c.from.gait, c.to.gait], ["walk", "trot"], "transition")
	check_near(c.to.froude, expected, 1e-9, "target Froude number")
	check_eq(game.runtime.get_gait(), "trot", "gait after the flag")


func test_joypad_trigger_raises_froude_at_its_rate() -> void:
	if not await _start({"froude": 1.0}):
		return
	var before: float = game.controls.froude
	_joy_axis(JOY_AXIS_TRIGGER_RIGHT, 1.0)
	await frames(31)  # the event arrives on the next frame; then 30 frames of 1/60 s
	_joy_axis(JOY_AXIS_TRIGGER_RIGHT, 0.0)
	await frames(2)
	# RATE is in sqrt(Fr) per second (the same speed change in every gait): after n frames
	# Fr = (sqrt(before) + n RATE / 60)^2
	var got: float = sqrt(game.controls.froude) - sqrt(before)
	var per_frame: float = game.router.RATE / 60.0
	check(got >= 29 * per_frame - 1e-9 and got <= 32 * per_frame + 1e-9,
		"full trigger for ~30 frames at %.3f sqrt(Fr)/s gives ~%.3f, got %.4f" % [game.router.RATE, 30 * per_frame, got])
	var held: float = game.controls.froude
	await frames(10)
	check_eq(game.controls.froude, held, "released: no more change")
	check_near(game.runtime.get_slider(), held, 1e-9, "runtime slider follows")


func test_joypad_manual_mode_transition() -> void:
	if not await _start({"froude": 1.0}):
		return
	await _joy_button(JOY_BUTTON_Y)  # automatic -> manual
	check_eq(game.runtime.get_mode(), "manual", "mode")
	await _joy_button(JOY_BUTTON_RIGHT_SHOULDER)  # select the next gait: trot
	check_eq(game.runtime.get_selected_gait(), "trot", "selected")
	_joy_axis(JOY_AXIS_TRIGGER_RIGHT, 1.0)  # the trot slider up from its lower end
	await frames(20)
	_joy_axis(JOY_AXIS_TRIGGER_RIGHT, 0.0)
	await frames(2)
	var trot_fr: float = game.runtime.get_gait_slider("trot")
	check(trot_fr > 1.5, "trot slider raised: %s" % trot_fr)
	await frames(200)
	check_eq(game.runtime.get_gait(), "walk", "no transition before Transition is pressed")
	await _joy_button(JOY_BUTTON_A)
	var c := await _until_change("transition")
	if check(not c.is_empty(), "Transition (A) starts a transition"):
		check_eq([c.from.gait, c.to.gait], ["walk", "trot"], "transition")
		check_near(c.to.froude, trot_fr, 1e-9, "at the trot slider's Froude number")


func test_midi_manual_mode_and_a_non_adjacent_request() -> void:
	if not await _start({"froude": 1.0}):
		return
	for ev in [H.cc(23, 127), H.cc(23, 0), H.cc(26, 127), H.cc(26, 0), H.cc(45, 127), H.cc(45, 0)]:
		Input.parse_input_event(ev)  # mode, select canter, Transition
	await frames(2)
	check_eq(game.runtime.get_mode(), "manual", "mode button")
	check_eq(game.runtime.get_selected_gait(), "canter", "canter selected")
	var c := await _until_change("ignored")
	if check(not c.is_empty(), "walk to canter is asked for"):
		check_eq(c.to.gait, "canter", "ignored request")
	check_eq(game.runtime.get_gait(), "walk", "walk to canter is not adjacent: still walking")
	# select trot, set its slider (CC 4) to the top, press Transition
	for ev in [H.cc(25, 127), H.cc(25, 0), H.cc(4, 127), H.cc(45, 127), H.cc(45, 0)]:
		Input.parse_input_event(ev)
	c = await _until_change("transition")
	if check(not c.is_empty(), "walk to trot"):
		check_near(c.to.froude, 2.5, 1e-9, "trot slider at the top of its range (Table 4.1)")
