## Fixture for tools/godot-test.sh's self-check of the runner, NOT part of the suite: each test
## below must be reported as stated (1 passes, 5 fail; run with --timeout-ms 500), or the runner cannot be trusted.
extends "res://tests/test_case.gd"


func test_passes() -> void:
	check_eq(1 + 1, 2, "arithmetic")


func test_fails_a_check() -> void:
	check_eq(1, "1", "int against string")


func test_fails_on_script_error() -> void:
	var nothing: Variant = null
	nothing.missing_method()


func test_fails_on_script_error_after_await() -> void:
	await frames(1)
	var nothing: Variant = null
	print(nothing.missing_property)


func test_fails_on_pushed_error() -> void:
	push_error("selftest: an error the test did not allow")


func test_fails_when_it_never_finishes() -> void:
	await get_tree().create_timer(3600.0).timeout
