## A corrupt or missing gait library: the game shows a clear error on screen, logs one line,
## and keeps running (no crash, no script error).
extends "res://tests/test_case.gd"

const H := preload("res://tests/support/game_helpers.gd")


func _game_with_library(path: String) -> Node:
	var game := H.start_game(self, {"library": path})
	await frames(3)
	return game


func test_corrupt_library_shows_file_and_line() -> void:
	var path := "user://t_corrupt.gaits.json"
	# the library, one key per line, with the comma that ends line k (the first from 40 on)
	# dropped
	var doc = JSON.parse_string(FileAccess.get_file_as_string("res://data/horse.gaits.json"))
	var lines := JSON.stringify(doc, "  ").split("\n")
	var k := 40
	while not lines[k - 1].ends_with(","):
		k += 1
	lines[k - 1] = lines[k - 1].trim_suffix(",")
	H.write_text(path, "\n".join(lines))
	var game = await _game_with_library(path)
	var shown: String = game.hud.error_text()
	# the line where the parser meets the next key (as Python's json says)
	var expected := "%s:%d: invalid JSON" % [ProjectSettings.globalize_path(path), k + 1]
	check(shown.contains(expected), "on screen: %s (expected %s)" % [shown, expected])
	check_eq(game.error, shown.trim_prefix("The horse cannot run.\n\n"), "the scene's error")
	check(game.is_inside_tree() and game.runtime == null, "the game runs on, without a KGTS")
	await frames(5)  # and keeps processing frames quietly


func test_missing_library_says_not_found() -> void:
	var game = await _game_with_library("user://no_such_library.json")
	check(game.error.contains("no_such_library.json: gait library not found"), game.error)
	check(game.hud.error_text() != "", "an error is on screen")


func test_library_without_a_skeleton_names_the_path() -> void:
	var path := "user://t_noskeleton.gaits.json"
	var doc = JSON.parse_string(FileAccess.get_file_as_string("res://data/horse.gaits.json"))
	doc.skeleton.bones[3].erase("geometry")
	H.write_text(path, JSON.stringify(doc))
	var game = await _game_with_library(path)
	check(game.error.contains("$.skeleton.bones[3].geometry"), game.error)
