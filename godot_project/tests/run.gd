## Headless test runner for the Godot project.
##   godot4 --headless --path godot_project -s res://tests/run.gd [-- --dir DIR] [--filter TEXT]
##       [--timeout-ms MS]
## Runs every `test_*` method of every `DIR/test_*.gd` (DIR defaults to res://tests), one fresh
## instance per method, prints one line per test and a closing `godot: N passed, N failed`, and
## exits 0 when all passed, 1 when any failed, 2 when nothing ran. A test that calls
## skip(reason) (something it needs is missing) is reported as `skip` and counted apart, never
## as passed (the summary adds `, N skipped`). A test fails on a failed check, on any engine or script error logged while it runs, or when it does not finish within
## --timeout-ms (default: the test script's own `const TEST_TIMEOUT_MS` if it has one, else
## this runner's TEST_TIMEOUT_MS; a script error inside a coroutine can leave a test waiting
## forever).
## tools/godot-test.sh wraps this in `timeout` and also fails on SCRIPT ERROR lines.
extends SceneTree

const TEST_TIMEOUT_MS := 20000


## Collects what the engine logs as errors (script errors included), from any thread.
class ErrorLog extends Logger:
	var _mutex := Mutex.new()
	var _entries: PackedStringArray = []

	func _log_error(function: String, file: String, line: int, code: String, rationale: String,
			_editor_notify: bool, error_type: int, _script_backtraces: Array[ScriptBacktrace]) -> void:
		if error_type == ERROR_TYPE_WARNING:
			return
		var text := "%s%s (%s:%d in %s)" % [code, (": " + rationale) if rationale != "" else "",
			file, line, function]
		_mutex.lock()
		_entries.append(text)
		_mutex.unlock()

	func take() -> PackedStringArray:
		_mutex.lock()
		var out := _entries.duplicate()
		_entries.clear()
		_mutex.unlock()
		return out


var _errors := ErrorLog.new()


func _initialize() -> void:
	OS.add_logger(_errors)
	_run.call_deferred()


func _run() -> void:
	var options := _parse_options(OS.get_cmdline_user_args())
	if options.has("error"):
		printerr("run.gd: %s" % options.error)
		quit(2)
		return
	var files := _discover(options.dir)
	var passed := 0
	var skipped := 0
	var failed: PackedStringArray = []
	var t_start := Time.get_ticks_msec()
	for path in files:
		var short := path.get_file()
		var script := load(path) as GDScript
		var load_errors := _errors.take()
		if script == null or not script.can_instantiate():
			failed.append("%s: cannot load the script %s" % [short, "; ".join(load_errors)])
			print("FAIL  %s (does not load)" % short)
			continue
		var timeout_ms := int(options.timeout_ms) if options.timeout_ms != "" \
			else int(script.get_script_constant_map().get("TEST_TIMEOUT_MS", TEST_TIMEOUT_MS))
		for method in _test_methods(script):
			var name := "%s::%s" % [short, method]
			if options.filter != "" and not name.contains(options.filter):
				continue
			var problems := await _run_one(script, method, timeout_ms)
			if problems.size() == 1 and problems[0].begins_with("SKIP "):
				skipped += 1
			elif problems.is_empty():
				passed += 1
			else:
				failed.append("%s\n        %s" % [name, "\n        ".join(problems)])
	if passed + failed.size() == 0:
		printerr("run.gd: no tests ran (dir %s, filter '%s')" % [options.dir, options.filter])
		quit(2)
		return
	if not failed.is_empty():
		print("\nFailures:")
		for f in failed:
			print("  " + f)
	print("\ngodot: %d passed, %d failed%s (%.1f s)" % [passed, failed.size(),
		(", %d skipped" % skipped) if skipped > 0 else "", (Time.get_ticks_msec() - t_start) / 1000.0])
	quit(1 if failed.size() > 0 else 0)


## Runs one test method on a fresh instance; returns its problems (empty: it passed).
func _run_one(script: GDScript, method: String, timeout_ms: int) -> PackedStringArray:
	var case = script.new()
	case.name = method
	root.add_child(case)
	_errors.take()
	var done := [false]
	var runner := func() -> void:
		await case.call(method)
		done[0] = true
	var t0 := Time.get_ticks_usec()
	runner.call()
	while not done[0] and (Time.get_ticks_usec() - t0) / 1000 < timeout_ms:
		await process_frame
	var ms := (Time.get_ticks_usec() - t0) / 1000.0
	var problems: PackedStringArray = case._failures.duplicate()
	if not done[0]:
		problems.append("did not finish within %d ms (a script error in a coroutine, or a hang)" % timeout_ms)
	for err in _errors.take():
		var allowed := false
		for pattern in case._allowed_errors:
			allowed = allowed or err.contains(pattern)
		if not allowed:
			problems.append("engine error: " + err)
	root.remove_child(case)
	case.queue_free()
	var label := "%s::%s" % [script.resource_path.get_file(), method]
	if case._skipped != "" and problems.is_empty():
		print("skip  %s: %s" % [label, case._skipped])
		return PackedStringArray(["SKIP " + case._skipped])
	if problems.is_empty():
		print("ok    %s (%.1f ms)" % [label, ms])
	else:
		print("FAIL  %s (%.1f ms)" % [label, ms])
	return problems


func _test_methods(script: GDScript) -> PackedStringArray:
	var names: PackedStringArray = []
	for m in script.get_script_method_list():
		if m.name.begins_with("test_") and not m.name in names:
			names.append(m.name)
	return names


func _discover(dir: String) -> PackedStringArray:
	var files: PackedStringArray = []
	for f in DirAccess.get_files_at(dir):
		if f.begins_with("test_") and f.ends_with(".gd"):
			files.append(dir.path_join(f))
	files.sort()
	return files


func _parse_options(args: PackedStringArray) -> Dictionary:
	var options := {"dir": "res://tests", "filter": "", "timeout_ms": ""}
	var i := 0
	while i < args.size():
		var key := args[i].trim_prefix("--").replace("-", "_")
		if key in ["dir", "filter", "timeout_ms"] and i + 1 < args.size():
			options[key] = args[i + 1]
			i += 2
		else:
			options.error = "unknown option '%s' (use --dir DIR, --filter TEXT, --timeout-ms MS)" % args[i]
			return options
	return options
