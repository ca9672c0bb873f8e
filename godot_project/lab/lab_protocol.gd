## The Motion Lab protocol, version 1 (docs/lab-protocol.md), on the Godot side: builders for
## the messages a client sends, and a small hand-written validator of both directions. It
## mirrors optimizer/muybridge/lab/schema/lab-message.schema.json: client messages strictly
## (an unknown field is a mistake, as the server sees it), server messages by type and required
## fields only (a newer server may add fields). tests/lab/lab-messages.json is checked
## against it in tests/test_lab.gd.
## JSON numbers reach GDScript as floats: an "integer" is a float with no fraction.
extends RefCounted

const VERSION := 1
const GAITS: PackedStringArray = ["walk", "trot", "canter", "gallop"]
const LIMBS: PackedStringArray = ["FL", "FR", "HL", "HR"]
const BALANCE_MODES: PackedStringArray = ["torques", "placement", "off"]
const MAX_ID := 9007199254740991.0  # 2^53 - 1: the largest integer a JSON double holds exactly

## Client message type -> {field: [kind, required, ...limits]}. Kinds: "string" (max length),
## "int" (min, max), "number" (min, max, exclusive max?), "bool", "enum" (allowed values),
## "name" (save/load names), "numbers" (min items, max items, item min, item max, exclusive).
const CLIENT := {
	"hello": {"token": ["string", true, 256]},
	"set_point": {"curve": ["string", true, 64], "index": ["int", true, 0, 199],
		"value": ["number", true, -360.0, 360.0]},
	"set_curve": {"curve": ["string", true, 64], "values": ["numbers", true, 4, 200, -360.0, 360.0, false]},
	"set_kd": {"dof": ["string", true, 64], "k": ["number", false, 0.0, 1e7],
		"b": ["number", false, 0.0, 1e6]},
	"set_gait": {"gait": ["enum", true, GAITS]},
	"set_offsets": {"offsets": ["numbers", true, 4, 4, 0.0, 1.0, true]},
	"set_froude": {"froude": ["number", true, 0.05, 6.0]},
	"set_balance": {"mode": ["enum", true, BALANCE_MODES]},
	"set_physics": {"timestep": ["number", false, 0.0005, 0.005], "friction": ["number", false, 0.1, 3.0]},
	"lock": {"target": ["string", true, 64], "locked": ["bool", true]},
	"turn": {"degrees": ["number", true, -180.0, 180.0]},
	"reset": {},
	"pause": {"paused": ["bool", true]},
	"get_state": {},
	"score": {},
	"save": {"name": ["name", true]},
	"load": {"name": ["name", true]},
	# evolve from here (a GE run seeded with the motion on screen; a second horse shows its best)
	"evolve": {"population": ["int", false, 4, 50], "generations": ["int", false, 1, 30],
		"seed": ["int", false, 0, 4294967295]},
	"evolve_stop": {},
	"adopt": {},
	"discard": {},
	# the kinematic CMA (thesis §7.1) of one limb, in the piecewise representation
	"cma": {"enabled": ["bool", true], "limb": ["enum", false, LIMBS]},
	"cma_set_curve": {"curve": ["string", true, 64], "piecewise": ["string", true, 4000]},
	"cma_apply": {},
}
## Messages that need at least one of these (optional) fields.
const ONE_OF := {"set_kd": ["k", "b"], "set_physics": ["timestep", "friction"]}

## Server message type -> required fields and the kind each must be ("any": present).
const SERVER := {
	"welcome": {"version": "number", "model": "object", "state": "object"},
	"state": {"gait": "string", "froude": "number", "offsets": "array", "stride_frequency": "number",
		"velocity": "number", "curves": "object", "kd": "object", "balance": "string",
		"timestep": "number", "friction": "number", "locks": "array", "heading_target": "number",
		"paused": "bool", "points": "number"},
	"frame": {"t": "number", "phase": "array", "bones": "array", "q": "array", "q_target": "array",
		"hooves": "array", "contact": "array", "heading": "number", "speed": "number",
		"fallen": "bool", "applied": "array"},
	"ack": {"id": "number", "of": "string"},
	"error": {"message": "string"},
	"score_result": {"fitness": "any", "valid": "bool", "components": "object", "errors": "any",
		"measured": "any", "predicted": "any", "seconds": "any"},
	"saved": {"gait_file": "string", "kd_file": "string", "lab_file": "string", "command": "string"},
	"evolve_progress": {"generation": "number", "generations": "number", "best": "any", "average": "any"},
	"evolve_done": {"stopped": "bool", "run_dir": "string"},
	"cma_result": {"score": "any", "valid": "bool", "froude": "any", "per_froude": "any", "duty": "any",
		"extent": "any"},
}
## Which horse a frame shows: the hand-edited one, the best of an evolve-from-here run, or the
## kinematic CMA limb.
const HORSES: PackedStringArray = ["hand", "evolved", "cma"]
## The model's fields the Lab reads (welcome.model).
const MODEL := {"bones": "array", "dofs": "array", "curves": "object", "limbs": "array"}

static var _name_re: RegEx = null


# ---- builders: each returns a complete client message (the client adds the id) ----------

static func message(type: String, fields: Dictionary = {}) -> Dictionary:
	var out := {"v": VERSION, "type": type}
	out.merge(fields)
	return out


static func hello(token: String) -> Dictionary:
	return message("hello", {"token": token})


static func set_point(curve: String, index: int, value: float) -> Dictionary:
	return message("set_point", {"curve": curve, "index": index, "value": value})


static func set_curve(curve: String, values: Array) -> Dictionary:
	return message("set_curve", {"curve": curve, "values": values})


## `k` or `b` < 0 leaves that coefficient as it is.
static func set_kd(dof: String, k: float = -1.0, b: float = -1.0) -> Dictionary:
	var fields := {"dof": dof}
	if k >= 0.0:
		fields.k = k
	if b >= 0.0:
		fields.b = b
	return message("set_kd", fields)


static func set_gait(gait: String) -> Dictionary:
	return message("set_gait", {"gait": gait})


static func set_offsets(offsets: Array) -> Dictionary:
	return message("set_offsets", {"offsets": offsets})


static func set_froude(froude: float) -> Dictionary:
	return message("set_froude", {"froude": froude})


static func set_balance(mode: String) -> Dictionary:
	return message("set_balance", {"mode": mode})


## A value <= 0 leaves that setting as it is.
static func set_physics(timestep: float = 0.0, friction: float = 0.0) -> Dictionary:
	var fields := {}
	if timestep > 0.0:
		fields.timestep = timestep
	if friction > 0.0:
		fields.friction = friction
	return message("set_physics", fields)


static func lock(target: String, locked: bool) -> Dictionary:
	return message("lock", {"target": target, "locked": locked})


static func turn(degrees: float) -> Dictionary:
	return message("turn", {"degrees": degrees})


static func pause(paused: bool) -> Dictionary:
	return message("pause", {"paused": paused})


static func save(name: String) -> Dictionary:
	return message("save", {"name": name})


static func load_motion(name: String) -> Dictionary:
	return message("load", {"name": name})


static func evolve(population: int, generations: int, seed: int = 1) -> Dictionary:
	return message("evolve", {"population": population, "generations": generations, "seed": seed})


# ---- validation: "" when valid, else one line saying what is wrong ----------------------

static func check_client(msg: Variant) -> String:
	var problem := _check_envelope(msg)
	if problem != "":
		return problem
	var type: String = msg.type
	if not CLIENT.has(type):
		return "unknown message type \"%s\"" % type
	var spec: Dictionary = CLIENT[type]
	for key in msg:
		if not key in ["v", "type", "id"] and not spec.has(key):
			return "%s: unknown field \"%s\"" % [type, key]
	for key in spec:
		var rule: Array = spec[key]
		if not msg.has(key):
			if rule[1]:
				return "%s: missing \"%s\"" % [type, key]
			continue
		problem = _check_field(msg[key], rule)
		if problem != "":
			return "%s.%s: %s" % [type, key, problem]
	if ONE_OF.has(type) and ONE_OF[type].all(func(k: String) -> bool: return not msg.has(k)):
		return "%s: needs %s" % [type, " or ".join(ONE_OF[type])]
	return ""


static func check_server(msg: Variant) -> String:
	var problem := _check_envelope(msg)
	if problem != "":
		return problem
	var type: String = msg.type
	if not SERVER.has(type):
		return "unknown server message type \"%s\"" % type
	problem = _check_required(msg, SERVER[type], type)
	if problem != "":
		return problem
	match type:
		"welcome":
			problem = _check_required(msg.model, MODEL, "welcome.model")
			if problem == "":
				problem = _check_required(msg.state, SERVER.state, "welcome.state")
		"frame":
			problem = _check_frame(msg)
	return problem


static func _check_envelope(msg: Variant) -> String:
	if not msg is Dictionary:
		return "a message is a JSON object"
	if not msg.has("v") or not _is_integer(msg.v) or int(msg.v) != VERSION:
		return "\"v\" must be %d" % VERSION
	if not msg.get("type") is String or msg.type.length() > 32:
		return "\"type\" must be a string (at most 32 characters)"
	if msg.has("id") and not (_is_integer(msg.id) and msg.id >= 0.0 and msg.id <= MAX_ID):
		return "\"id\" must be a non-negative integer"
	return ""


static func _check_field(value: Variant, rule: Array) -> String:
	match rule[0]:
		"string":
			if not value is String:
				return "must be a string"
			if value.length() > rule[2]:
				return "at most %d characters" % rule[2]
		"int":
			if not _is_integer(value):
				return "must be an integer"
			if value < rule[2] or value > rule[3]:
				return "must lie in %s..%s" % [rule[2], rule[3]]
		"number":
			return _check_number(value, rule[2], rule[3], false)
		"bool":
			if not value is bool:
				return "must be true or false"
		"enum":
			if not value is String or not value in rule[2]:
				return "must be one of %s" % ", ".join(rule[2])
		"name":
			if not value is String or _name_pattern().search(value) == null:
				return "must be 1-64 characters of A-Z a-z 0-9 _ -"
		"numbers":
			if not value is Array:
				return "must be an array of numbers"
			if value.size() < rule[2] or value.size() > rule[3]:
				return "needs %s numbers" % (str(rule[2]) if rule[2] == rule[3] else "%d..%d" % [rule[2], rule[3]])
			for i in value.size():
				var problem := _check_number(value[i], rule[4], rule[5], rule[6])
				if problem != "":
					return "[%d] %s" % [i, problem]
	return ""


static func _check_number(value: Variant, lo: float, hi: float, exclusive_hi: bool) -> String:
	if not (value is float or value is int) or not is_finite(float(value)):
		return "must be a number"
	var x := float(value)
	if x < lo or x > hi or (exclusive_hi and x >= hi):
		return "must lie in %s..%s%s" % [lo, hi, " (exclusive)" if exclusive_hi else ""]
	return ""


static func _check_required(msg: Variant, fields: Dictionary, what: String) -> String:
	if not msg is Dictionary:
		return "%s must be an object" % what
	for key in fields:
		if not msg.has(key):
			return "%s: missing \"%s\"" % [what, key]
		if not _is_kind(msg[key], fields[key]):
			return "%s.%s: must be %s" % [what, key, fields[key]]
	return ""


static func _check_frame(msg: Dictionary) -> String:
	for key in ["phase", "hooves", "contact"]:
		if msg[key].size() != 4:
			return "frame.%s: needs 4 entries (FL FR HL HR)" % key
	for b in msg.bones:
		if not b is Array or b.size() != 7:
			return "frame.bones: each bone is [x, y, z, qw, qx, qy, qz]"
	if msg.q.size() != msg.q_target.size():
		return "frame.q and q_target differ in length"
	if msg.has("horse") and not msg.horse in HORSES:
		return "frame.horse: one of %s" % ", ".join(HORSES)
	return ""


static func _is_kind(value: Variant, kind: String) -> bool:
	match kind:
		"number": return (value is float or value is int) and not value is bool
		"string": return value is String
		"bool": return value is bool
		"array": return value is Array
		"object": return value is Dictionary
	return true


static func _is_integer(value: Variant) -> bool:
	return (value is int) or (value is float and is_finite(value) and value == floorf(value))


## \z, not $: "$" also matches before a trailing newline, and a name becomes a file name.
static func _name_pattern() -> RegEx:
	if _name_re == null:
		_name_re = RegEx.create_from_string("^[A-Za-z0-9_-]{1,64}\\z")
	return _name_re
