## A recorded controller session (`--midi SESSION.mid`) replays through the live MIDI path and
## changes the gait; telemetry is written for it.
extends "res://tests/test_case.gd"

const H := preload("res://tests/support/game_helpers.gd")


func test_session_replay_changes_the_gait() -> void:
	var missing := H.native_missing()
	if missing != "":
		skip(missing)
		return
	# 480 ticks/beat at 120 bpm: 960 ticks per second. CC 2 (automatic slider) = 77 at 0.25 s
	# (Fr (sqrt 0.1 + (sqrt 4.5 - sqrt 0.1) * 77 / 127)^2 = 1.990: trot), then end of track at 6 s.
	var path := "user://t_session.mid"
	H.write_bytes(path, H.smf([[240, PackedByteArray([0xB0, 2, 77])],
		[5520, PackedByteArray([0xB0, 99, 0])]]))
	var out := "user://t_session.jsonl"
	var game := H.start_game(self, {"midi": ProjectSettings.globalize_path(path),
		"telemetry": ProjectSettings.globalize_path(out)})
	await frames(2)
	if not check_eq(game.error, "", "game error"):
		return
	for i in 420:  # 7 s of game time
		await frames(1)
	check_eq(game.controls.last_source, "midi", "the session arrived as MIDI input")
	check_eq(game.runtime.get_gait(), "trot", "gait after the session")
	var kinds := []
	for c in game.runtime.get_changes():
		kinds.append("%s:%s>%s" % [c.kind, c.from.gait, c.to.gait])
	check("transition:walk>trot" in kinds, "changes: %s" % [kinds])
	game._finish(0)
	var lines := FileAccess.get_file_as_string(out).strip_edges().split("\n")
	var header = JSON.parse_string(lines[0])
	check_eq(header.format, "muybridge-telemetry", "header")
	var last = JSON.parse_string(lines[-1])
	check_eq(last.gait, "trot", "last telemetry frame")
	check_eq(lines.size() - 1, last.frame + 1, "one line per frame")
