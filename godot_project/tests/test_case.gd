## Base of every Godot test script. A test script is `res://tests/test_*.gd`, starts with
## `extends "res://tests/test_case.gd"` and has methods named `test_*` (they may `await`).
## The runner (res://tests/run.gd) makes a fresh instance per test method, adds it to the scene
## tree, runs the method, and fails it on a failed check or on any engine or script error logged
## while it ran (unless the test allowed that error with `allow_error`).
extends Node

var _failures: PackedStringArray = []
var _allowed_errors: PackedStringArray = []
var _skipped := ""


## Records a failure unless `condition` holds; returns `condition` so a test can stop early.
func check(condition: bool, message: String) -> bool:
	if not condition:
		fail(message)
	return condition


## Equality with types respected: 1 and 1.0 are equal numbers, 1 and "1" are not equal.
func check_eq(actual: Variant, expected: Variant, what: String = "") -> bool:
	var numbers := [TYPE_INT, TYPE_FLOAT]
	var same: bool
	if typeof(actual) in numbers and typeof(expected) in numbers:
		same = float(actual) == float(expected)
	else:
		same = typeof(actual) == typeof(expected) and actual == expected
	return check(same, "%sexpected %s, got %s" % [_prefix(what), _show(expected), _show(actual)])


func check_near(actual: float, expected: float, tolerance: float, what: String = "") -> bool:
	return check(absf(actual - expected) <= tolerance,
		"%sexpected %s ± %s, got %s" % [_prefix(what), expected, tolerance, actual])


## Marks the test skipped (reported as such, never as passed) when something it needs is not
## there, e.g. the native runtime before it is built. Returns true so a test can `return`.
func skip(reason: String) -> bool:
	_skipped = reason
	return true


func fail(message: String) -> void:
	_failures.append("%s: %s" % [_caller(), message])


## An engine error whose text contains `substring` does not fail this test (for tests of
## error paths: the engine logs the error, the test checks how the code handled it).
func allow_error(substring: String) -> void:
	_allowed_errors.append(substring)


## Waits `n` process frames (injected input is delivered on the next frame).
func frames(n: int = 1) -> void:
	for i in n:
		await get_tree().process_frame


func _prefix(what: String) -> String:
	return what + ": " if what != "" else ""


func _show(value: Variant) -> String:
	return ("\"%s\"" % value) if value is String or value is StringName else var_to_str(value)


## `res://tests/test_x.gd:LINE` of the test line that called a check.
func _caller() -> String:
	var here: String = get_script().resource_path
	for frame in get_stack():
		if frame.source != "res://tests/test_case.gd":
			return "%s:%d" % [frame.source, frame.line]
	return here
