## The Rust GDExtension (godot_project/native/) loads and answers.
extends "res://tests/test_case.gd"

const CLASS := "MuybridgeRuntime"


func _runtime() -> Object:
	if not check(ClassDB.class_exists(CLASS),
			"class %s not registered: build it with tools/build-native.sh" % CLASS):
		return null
	return ClassDB.instantiate(CLASS)


## The version the crate was built from, read from the workspace manifest (not from the library).
func _manifest_version() -> String:
	var text := FileAccess.get_file_as_string("res://native/Cargo.toml")
	var re := RegEx.create_from_string("(?m)^\\[workspace\\.package\\][^\\[]*?^version\\s*=\\s*\"([^\"]+)\"")
	var m := re.search(text)
	return m.get_string(1) if m else "<no version in native/Cargo.toml>"


func test_extension_is_listed_and_loaded() -> void:
	check("res://bin/muybridge.gdextension" in GDExtensionManager.get_loaded_extensions(),
		"loaded extensions: %s" % [GDExtensionManager.get_loaded_extensions()])


func test_version_matches_the_crate() -> void:
	var rt := _runtime()
	if rt == null:
		return
	var expected := _manifest_version()
	check_eq(ClassDB.class_call_static(CLASS, "version"), expected, "static version()")
	check_eq(rt.version(), expected, "version() on an instance")


func test_load_json_converts_types() -> void:
	var rt := _runtime()
	if rt == null:
		return
	var path := "user://native_ok.json"
	var f := FileAccess.open(path, FileAccess.WRITE)
	f.store_string('{"name": "walk", "froude": [0.1, 0.35], "cycles": 3, "flags": {"loop": true}, "none": null}')
	f.close()
	var doc = rt.load_json(path)
	check_eq(rt.last_error(), "", "last_error after success")
	if not check(doc is Dictionary, "document is a Dictionary, got %s" % [doc]):
		return
	check_eq(doc["name"], "walk", "string field")
	check_eq(typeof(doc["cycles"]), TYPE_INT, "whole numbers stay int")
	check_eq(doc["cycles"], 3, "int field")
	check_eq(typeof(doc["froude"][1]), TYPE_FLOAT, "fractions are float")
	check_near(doc["froude"][1], 0.35, 0.0, "float field")
	check_eq(doc["flags"]["loop"], true, "nested bool")
	check(doc.has("none") and doc["none"] == null, "null field kept as null")


func test_load_json_reports_file_and_line() -> void:
	var rt := _runtime()
	if rt == null:
		return
	var path := "user://native_bad.json"
	var f := FileAccess.open(path, FileAccess.WRITE)
	# the comma after line 2's value is missing; the parser stops at line 3's key
	f.store_string('{\n  "a": 1\n  "b": 2\n}\n')
	f.close()
	var doc = rt.load_json(path)
	check_eq(doc, null, "result of a bad file")
	var expected_start := "%s:3: invalid JSON" % ProjectSettings.globalize_path(path)
	check(rt.last_error().begins_with(expected_start),
		"error %s should begin with %s" % [rt.last_error(), expected_start])
	doc = rt.load_json("user://does_not_exist.json")
	check_eq(doc, null, "result of a missing file")
	check(rt.last_error().contains("does_not_exist.json: cannot read"), rt.last_error())
