## The native KGTS runtime (KgtsRuntime, godot_project/native/API.md) replays the shared vectors
## of tests/vectors/ (written by the Python reference) from GDScript: every number within 1e-9,
## strings, booleans and counts exactly, the same keys and lengths.
extends "res://tests/test_case.gd"

const TOL := 1e-9


func _vectors_dir() -> String:
	return ProjectSettings.globalize_path("res://").path_join("../tests/vectors").simplify_path()


## The vector file as JSON with integers kept (the native loader; Godot's JSON makes every
## number a float, and counts must compare as counts).
func _load(name: String) -> Dictionary:
	var doc = MuybridgeRuntime.new().load_json(_vectors_dir().path_join(name))
	check(doc is Dictionary, "cannot read vector %s" % name)
	return doc if doc is Dictionary else {}


func _runtime(doc: Dictionary) -> Object:
	var rt = ClassDB.instantiate("KgtsRuntime")
	if not check(rt != null, "class KgtsRuntime not registered: build it with tools/build-native.sh"):
		return null
	var ok: bool = rt.load_library(_vectors_dir().path_join(doc.input.library))
	if not check(ok, "load_library: %s" % rt.last_error()):
		return null
	return rt


## Mismatches between `actual` and `expected` (paths), at most a few.
func _compare(actual: Variant, expected: Variant, path: String, out: PackedStringArray) -> void:
	if out.size() > 10:
		return
	var a: Variant = actual
	if typeof(a) in [TYPE_PACKED_FLOAT64_ARRAY, TYPE_PACKED_FLOAT32_ARRAY, TYPE_PACKED_STRING_ARRAY]:
		a = Array(a)
	match typeof(expected):
		TYPE_DICTIONARY:
			if typeof(a) != TYPE_DICTIONARY:
				out.append("%s: %s is not a Dictionary" % [path, a])
				return
			var ak: Array = a.keys()
			var ek: Array = expected.keys()
			ak.sort()
			ek.sort()
			if ak != ek:
				out.append("%s: keys %s, expected %s" % [path, ak, ek])
				return
			for k in ek:
				_compare(a[k], expected[k], "%s.%s" % [path, k], out)
		TYPE_ARRAY:
			if typeof(a) != TYPE_ARRAY or a.size() != expected.size():
				out.append("%s: %s, expected %d items" % [path, a, expected.size()])
				return
			for i in expected.size():
				_compare(a[i], expected[i], "%s[%d]" % [path, i], out)
		TYPE_INT:
			if typeof(a) != TYPE_INT or a != expected:
				out.append("%s: %s, expected the integer %d" % [path, a, expected])
		TYPE_FLOAT:
			if typeof(a) not in [TYPE_FLOAT, TYPE_INT] or not (absf(float(a) - expected) <= TOL):
				out.append("%s: %s, expected %s" % [path, a, expected])
		_:
			if typeof(a) != typeof(expected) or a != expected:
				out.append("%s: %s, expected %s" % [path, a, expected])


func _check_same(actual: Variant, expected: Variant, what: String) -> bool:
	var out := PackedStringArray()
	_compare(actual, expected, "$", out)
	return check(out.is_empty(), "%s:\n        %s" % [what, "\n        ".join(out)])


func _frames(rt: Object, times: Array) -> Array:
	var frames := []
	for t in times:
		if not check(rt.advance_to(t), "advance_to(%s): %s" % [t, rt.last_error()]):
			return frames
		frames.append(rt.get_frame())
	return frames


func test_table_10_2_plan() -> void:
	var doc := _load("kgts-plan-table-10-2.json")
	var rt = _runtime(doc)
	if rt == null:
		return
	# the vectors file itself is a plan source (its input.plan)
	if not check(rt.load_plan(_vectors_dir().path_join("kgts-plan-table-10-2.json")), rt.last_error()):
		return
	check_eq(rt.get_plan().size(), 7, "Table 10.2 has 7 steps")
	check(rt.start_plan(), rt.last_error())
	var frames := _frames(rt, doc.input.sample_times)
	check(not rt.set_froude(2.0), "inputs are refused during a plan")
	_check_same(frames, doc.expected.frames, "plan frames")
	var t: float = rt.get_time()
	while not rt.is_plan_finished() and t < 100.0:
		t += 0.05
		rt.advance_to(t)
	check(rt.is_plan_finished(), "the plan finishes")
	check_near(rt.get_plan_end_time(), doc.expected.end_time, TOL, "plan end time")
	_check_same(rt.get_changes(), doc.expected.changes, "plan changes")
	# Table 10.3 through the change log
	var transitions := []
	for c in rt.get_changes():
		if c.kind == "transition":
			transitions.append({"from": c.from.gait, "to": c.to.gait, "cycle": c.cycle,
				"stages": c.stages})
	_check_same(transitions, doc.expected.transitions, "plan transitions")


func _replay_events(name: String, exact: bool) -> void:
	var doc := _load(name)
	var rt = _runtime(doc)
	if rt == null:
		return
	var s: Dictionary = doc.input.settings
	check(rt.set_mode(s.mode) and rt.set_auto_check(s.auto_check)
		and rt.set_stride_frequency_rule(s.stride_frequency), rt.last_error())
	rt.set_exact_curves(exact)
	if doc.input.has("terrain"):
		var terrain = ClassDB.instantiate("KgtsTerrain")
		check(terrain.load(_vectors_dir().path_join(doc.input.terrain)), terrain.last_error())
		check(rt.set_terrain(terrain), rt.last_error())
	check(rt.start(doc.input.froude), rt.last_error())
	for e in doc.input.events:
		# a steer event's command travels in the value argument
		var value: float = e.get("froude", e.get("steer", 0.0))
		var ok: bool = rt.push_event(e.time, e.type, value, e.get("gait", ""))
		check(ok, "push_event %s: %s" % [e, rt.last_error()])
	var frames := _frames(rt, doc.input.sample_times)
	_check_same(frames, doc.expected.frames, "%s frames (exact %s)" % [name, exact])
	_check_same(rt.get_changes(), doc.expected.changes, "%s changes" % name)


func test_manual_mode_events() -> void:
	_replay_events("kgts-manual.json", false)


func test_automatic_button_events_with_reference_curves() -> void:
	_replay_events("kgts-automatic-button.json", true)


func test_automatic_cycle_start_events() -> void:
	_replay_events("kgts-automatic-cycle-start.json", false)


func test_steering_events() -> void:
	_replay_events("kgts-steering.json", false)


## Open ground: the planted poses on the vectors' hills (KgtsTerrain + set_terrain).
func test_terrain_events() -> void:
	_replay_events("kgts-terrain.json", false)


## The comparison itself can fail: a nudge of 2e-9, a missing key, a wrong string, or a count
## given as a float each give a mismatch.
func test_the_comparison_catches_differences() -> void:
	var doc := _load("kgts-manual.json")
	var frame: Dictionary = doc.expected.frames[3]
	var out := PackedStringArray()
	_compare(frame.duplicate(true), frame, "$", out)
	check_eq(out.size(), 0, "identical frames")
	for change in ["nudge", "drop", "string"]:
		var f: Dictionary = frame.duplicate(true)
		match change:
			"nudge":
				f.angles[4] += 2e-9
			"drop":
				f.erase("root_x")
			"string":
				f.limbs.FL[1] = "gallop"
		out = PackedStringArray()
		_compare(f, frame, "$", out)
		check(out.size() > 0, "%s: not caught" % change)
	var c: Dictionary = doc.expected.changes[0]
	check_eq(typeof(c.cycle), TYPE_INT, "cycle is a count")
	var d: Dictionary = c.duplicate(true)
	d.cycle = float(c.cycle)
	out = PackedStringArray()
	_compare(d, c, "$", out)
	check(out.size() > 0, "a count given as a float: not caught")
