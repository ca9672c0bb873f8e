## The shared reject vectors (tests/vectors/library-reject.json): every malformed gait library
## there is refused by KgtsLibrary.load at the case's place and with its class of message, as
## the Python reader and the Rust core refuse it (Godot reads through the Rust core, so its
## phrases are the "rust" ones).
extends "res://tests/test_case.gd"


func _vectors_dir() -> String:
	return ProjectSettings.globalize_path("res://").path_join("../tests/vectors").simplify_path()


## JSON with integers kept (the native loader; Godot's JSON makes every number a float, and
## the library's counts and indices must stay integers).
func _load(path: String) -> Variant:
	return MuybridgeRuntime.new().load_json(path)


func _parts(pointer: String) -> PackedStringArray:
	var out := PackedStringArray()
	for p in pointer.split("/").slice(1):
		out.append(p.replace("~1", "/").replace("~0", "~"))
	return out


func _at(doc: Variant, parts: PackedStringArray) -> Variant:
	for p in parts:
		doc = doc[int(p)] if doc is Array else doc[p]
	return doc


## RFC 6902 add / remove / replace / copy (what the vectors use).
func _apply(doc: Variant, patch: Array) -> Variant:
	for op in patch:
		var parts := _parts(op.path)
		var value: Variant = op.get("value")
		if op.op == "copy":
			value = _at(doc, _parts(op.from))
		value = value.duplicate(true) if (value is Array or value is Dictionary) else value
		if parts.is_empty():
			doc = value
			continue
		var parent: Variant = _at(doc, parts.slice(0, parts.size() - 1))
		var key: String = parts[parts.size() - 1]
		if parent is Array:
			var k: int = parent.size() if key == "-" else int(key)
			match op.op:
				"remove": parent.remove_at(k)
				"replace": parent[k] = value
				_: parent.insert(k, value)
		elif op.op == "remove":
			parent.erase(key)
		else:
			parent[key] = value
	return doc


func _write(path: String, doc: Variant) -> void:
	var f := FileAccess.open(path, FileAccess.WRITE)
	# full precision and the document's own key order: only the patch may differ
	f.store_string(JSON.stringify(doc, "", false, true))
	f.close()


func test_every_reject_vector_is_refused_at_its_place() -> void:
	if not check(ClassDB.class_exists("KgtsLibrary"), "KgtsLibrary: tools/build-native.sh"):
		return
	var reject = _load(_vectors_dir().path_join("library-reject.json"))
	if not check(reject is Dictionary, "cannot read library-reject.json"):
		return
	var base_path: String = _vectors_dir().path_join(reject.input.library)
	var out := ProjectSettings.globalize_path("user://reject-library.json")
	var cases: Array = reject.cases
	check(cases.size() >= 20, "%d cases" % cases.size())
	# the unpatched library written back the same way loads: only a patch makes it fail
	_write(out, _load(base_path))
	var good = ClassDB.instantiate("KgtsLibrary")
	check(good.load(out), "the vectors library written back: %s" % good.last_error())
	for c in cases:
		_write(out, _apply(_load(base_path), c.patch))
		var lib = ClassDB.instantiate("KgtsLibrary")
		if not check(not lib.load(out), "%s: the library loaded" % c.name):
			continue
		var err: String = lib.last_error()
		var message := err.trim_prefix(out + ": ")
		var place := RegEx.create_from_string("^\\$[^: ]*").search(message)
		check(place != null and place.get_string() == c.where,
			"%s: %s (expected the place %s)" % [c.name, message, c.where])
		var found := false
		for phrase in reject.classes[c["class"]].rust:
			found = found or message.contains(phrase)
		check(found, "%s: %s has no %s phrase" % [c.name, message, c["class"]])
