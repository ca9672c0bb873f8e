## The Standard MIDI File reader behind `--midi SESSION.mid`, on files built byte by byte here
## (times worked out by hand from ticks, tempo and division).
extends "res://tests/test_case.gd"

const H := preload("res://tests/support/game_helpers.gd")
const MidiFile := preload("res://game/midi_file.gd")


func test_times_follow_division_and_tempo_map() -> void:
	# 480 ticks per beat. Default tempo 500000 us/beat: 480 ticks = 0.5 s. At tick 480 the tempo
	# becomes 1000000 us/beat, so the next 240 ticks take 0.5 s, not 0.25 s.
	var path := "user://t_tempo.mid"
	H.write_bytes(path, H.smf([
		[480, PackedByteArray([0xB0, 2, 100])],  # CC 2 = 100 at 0.5 s
		[0, PackedByteArray([0xFF, 0x51, 3, 0x0F, 0x42, 0x40])],  # tempo 1 000 000
		[240, PackedByteArray([3, 7])],  # running status: CC 3 = 7 at 1.0 s
		[240, PackedByteArray([0x91, 60, 0])],  # note on vel 0 on channel 2 = note off, 1.5 s
	]))
	var r := MidiFile.read(path)
	if not check_eq(r.error, "", "error"):
		return
	check_eq(r.events.size(), 3, "channel messages")
	check_near(r.events[0].time, 0.5, 1e-9, "first CC time")
	check_eq(r.events[0].event.controller_number, 2, "first controller")
	check_eq(r.events[0].event.controller_value, 100, "first value")
	check_near(r.events[1].time, 1.0, 1e-9, "after the tempo change")
	check_eq(r.events[1].event.controller_number, 3, "running status keeps CC")
	check_eq(r.events[1].event.controller_value, 7, "running status value")
	check_eq(r.events[2].event.message, MIDI_MESSAGE_NOTE_OFF, "note on with velocity 0")
	check_eq(r.events[2].event.channel, 1, "channel 2 is index 1")
	check_near(r.length, 1.5, 1e-9, "length = end of track")


func test_corrupt_and_missing_files_are_errors() -> void:
	var path := "user://t_bad.mid"
	H.write_text(path, "this is not MIDI")
	var r := MidiFile.read(path)
	check(r.error.contains("t_bad.mid") and r.error.contains("no MThd header"), r.error)
	var good := H.smf([[10, PackedByteArray([0xB0, 2, 1])]])
	H.write_bytes(path, good.slice(0, good.size() - 6))  # cut inside the track
	r = MidiFile.read(path)
	check(r.error.contains("truncated"), r.error)
	r = MidiFile.read("user://no_such_session.mid")
	check(r.error.contains("not found"), r.error)
