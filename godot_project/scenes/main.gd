## The game: the KGTS horse (thesis ch. 10) on a track, driven by keyboard, gamepad or a MIDI
## controller, or headless by a plan or a recorded MIDI session with per-frame telemetry
## (game/options.gd lists the command line). The KGTS itself is the native KgtsRuntime
## (native/API.md); this scene builds the horse from its library, poses it every frame, moves
## it along the track (root x -> -Z), and shows the HUD.
extends Node3D

const Options := preload("res://game/options.gd")
const LibraryFile := preload("res://game/library_file.gd")
const Controls := preload("res://game/controls.gd")
const InputRouter := preload("res://game/input_router.gd")
const Devices := preload("res://game/devices.gd")
const MidiFile := preload("res://game/midi_file.gd")
const MidiMap := preload("res://game/midi_map.gd")
const Telemetry := preload("res://game/telemetry.gd")
const LIMBS := ["FL", "FR", "HL", "HR"]
const EXTENSION := "res://bin/muybridge.gdextension"
const NATIVE_HINT := "the native KGTS runtime is not loaded: build it with tools/build-native.sh (or make native)"

## Set before the scene enters the tree to skip the command line (tests).
var options: RefCounted = null
## why the game cannot run ("" while it can), as shown on screen
var error := ""
var library: Object = null  # KgtsLibrary
var runtime: Object = null  # KgtsRuntime
var terrain: Object = null  # KgtsTerrain (--terrain), or null: the flat track
var controls := Controls.new()
var frame := {}
var paused := false
var finished := false
var exit_code := -1  # set when a headless run ends

@onready var rig: Node3D = $Horse
@onready var world: Node3D = $World
@onready var camera: Camera3D = $Camera
@onready var hud: Control = $HUD/Root

var router: Node
var devices: Node
var _planted := {}  # runtime.get_planted() this frame (heading, curvature)
var telemetry: RefCounted = null
var _session: Array = []  # [{time, event}] still to inject
var _session_length := -1.0
var _first_frame := true
var _change_count := 0
var _contacts := [false, false, false, false]
var _slots: PackedStringArray = []
var _humerus := -1
var _stages_text := ""


func _ready() -> void:
	if options == null:
		options = Options.parse(OS.get_cmdline_user_args(), DisplayServer.get_name() == "headless")
	router = InputRouter.new()
	router.name = "Input"
	add_child(router)
	router.notice.connect(func(t): hud.notice(t))
	router.learn_changed.connect(_on_learn_changed)
	devices = Devices.new()
	devices.name = "Devices"
	devices.enabled = options.midi_devices and options.error == ""
	devices.midi_changed.connect(_on_devices_changed.bind("MIDI"))
	devices.joypads_changed.connect(_on_devices_changed.bind("Gamepad"))
	add_child(devices)
	camera.target = rig
	hud.controls = controls
	if options.error != "":
		_fail("command line: " + options.error)
		return
	_start()
	camera.snap()


func _start() -> void:
	var lib_path: String = Options.resolve_path(options.library)
	var read := LibraryFile.read(lib_path)
	if read.error != "":
		_fail(read.error)
		return
	var map_err: String = router.load_map(Options.resolve_path(options.midi_map) if options.midi_map != "" else Options.DEFAULT_MIDI_MAP,
		options.midi_map != "")
	if map_err != "":
		_fail(map_err)
		return
	if not ClassDB.class_exists("KgtsRuntime") and FileAccess.file_exists(EXTENSION):
		# a project never imported (fresh clone, no .godot/extension_list.cfg) has not loaded
		# the extension at start-up; loading it now registers the classes all the same
		GDExtensionManager.load_extension(EXTENSION)
	if not ClassDB.class_exists("KgtsRuntime"):
		rig.build(LibraryFile.bones_from_doc(read.doc))  # the horse at rest behind the message
		camera.target = rig.nodes[0]
		_fail(NATIVE_HINT)
		return
	library = ClassDB.instantiate("KgtsLibrary")
	if not library.load(lib_path):
		rig.build(LibraryFile.bones_from_doc(read.doc))
		_fail(library.last_error())
		return
	rig.build(library.get_bones())
	camera.target = rig.nodes[0]
	_slots = library.get_slot_names()
	_humerus = _slots.find("humerus_right")
	if options.terrain != "":
		terrain = ClassDB.instantiate("KgtsTerrain")
		if not terrain.load(Options.resolve_path(options.terrain)):
			_fail(terrain.last_error())
			return
		world.set_terrain(terrain)
	runtime = ClassDB.instantiate("KgtsRuntime")
	var ok: bool = runtime.set_library(library)
	if ok and terrain != null:
		ok = runtime.set_terrain(terrain)
	if ok and options.mode != "":
		ok = runtime.set_mode(options.mode)
	if ok and options.auto_check != "":
		ok = runtime.set_auto_check(options.auto_check)
	if ok and options.plan != "":
		ok = runtime.load_plan(Options.resolve_path(options.plan)) and runtime.start_plan()
	elif ok:
		ok = runtime.start(options.froude)
	if not ok:
		_fail(runtime.last_error())
		return
	controls.setup(runtime, library)
	controls.enabled = options.plan == ""
	router.controls = controls
	if options.fixed_step:
		router.fixed_dt = 1.0 / options.fps
	if options.midi != "":
		var session := MidiFile.read(Options.resolve_path(options.midi))
		if session.error != "":
			_fail(session.error)
			return
		_session = session.events
		_session_length = session.length
	if options.telemetry != "":
		telemetry = Telemetry.new()
		telemetry.stages_per_cycle = library.get_settings().stages_per_cycle
		var err: String = telemetry.open(Options.resolve_path(options.telemetry), {
			"library": lib_path, "plan": options.plan, "midi": options.midi, "fps": options.fps,
			"fixed_step": options.fixed_step, "mode": runtime.get_mode(), "terrain": options.terrain,
			"auto_check": runtime.get_auto_check(), "godot": Engine.get_version_info().string,
			"native": ClassDB.class_call_static("MuybridgeRuntime", "version") if ClassDB.class_exists("MuybridgeRuntime") else ""}, _slots)
		if err != "":
			_fail(err)
			return
	_on_devices_changed(PackedStringArray(), "")
	print("muybridge: %s, %s" % [lib_path, "plan " + options.plan if options.plan != "" else
		("session " + options.midi if options.midi != "" else "live control")])


## Shows why the game cannot run, logs one line, and (headless) quits with exit code 2.
func _fail(message: String) -> void:
	error = message
	hud.show_error("The horse cannot run.\n\n" + message)
	printerr("muybridge: ERROR: " + message)
	if options != null and options.quit_when_done:
		_finish(2)


func _finish(code: int) -> void:
	if finished:
		return
	finished = true
	exit_code = code
	if telemetry != null:
		var err: String = telemetry.close()
		if err != "":
			printerr("muybridge: ERROR: " + err)
			exit_code = 2
		else:
			print("muybridge: telemetry %s (%d frames)" % [telemetry.path, telemetry.frames])
	if options.quit_when_done and is_inside_tree():
		get_tree().quit(exit_code)


func _unhandled_input(event: InputEvent) -> void:
	if event.is_action_pressed("game_help"):
		hud.toggle_help()
	elif event.is_action_pressed("game_camera"):
		hud.notice("camera: " + camera.next_view(), 1.5)
	elif event.is_action_pressed("game_pause"):
		paused = not paused
		hud.notice("paused" if paused else "running", 1.0)
	elif event.is_action_pressed("game_reset") and runtime != null and options.plan == "":
		runtime.start(controls.froude)
		controls.sync_from_runtime()
		controls.steer = 0.0  # a new run goes straight on until steered
		hud.footfalls.clear()
		hud.curve.clear()
		_change_count = 0
	elif event is InputEventKey and event.pressed and event.physical_keycode == KEY_ESCAPE and not router.learning:
		if not options.quit_when_done:
			get_tree().quit(0)


func _process(delta: float) -> void:
	if runtime == null or finished:
		return
	if not _first_frame:
		var dt: float = 1.0 / options.fps if options.fixed_step else (0.0 if paused else minf(delta, 0.1))
		runtime.advance(dt)
	_first_frame = false
	var t: float = runtime.get_time()
	_inject_session(t)
	if runtime.is_plan_running() and runtime.is_plan_finished() and options.quit_when_done:
		_finish(0)
		return
	if options.duration >= 0.0 and t > options.duration + 1e-9 and options.quit_when_done:
		_finish(0)
		return
	if _session_length >= 0.0 and _session.is_empty() and t > _session_length + options.tail and options.quit_when_done:
		_finish(0)
		return
	runtime.apply_to_nodes(rig.nodes)
	rig.sync_body()
	frame = runtime.get_frame()
	_planted = runtime.get_planted()
	camera.heading = deg_to_rad(_planted.get("heading", 0.0))
	_follow_changes()
	_show(t)
	if telemetry != null:
		var root: Vector3 = rig.nodes[0].global_position
		var hooves := {}
		var hp: Array = rig.hoof_positions()
		var hh: Array = rig.hoof_heights(terrain)
		var heights := {}
		for k in LIMBS.size():
			hooves[LIMBS[k]] = [hp[k].x, hp[k].y, hp[k].z]
			heights[LIMBS[k]] = hh[k]
		var planted: Dictionary = frame.get("planted", {})
		var steering: PackedFloat64Array = runtime.get_steering()
		telemetry.write(frame, {"mode": runtime.get_mode(), "auto_check": runtime.get_auto_check(),
			"plan_step": runtime.get_plan_step() if runtime.is_plan_running() else -1,
			"root": [root.x, root.y, root.z], "hooves": hooves, "hoof_heights": heights,
			"pitch": planted.get("pitch", 0.0), "roll": planted.get("roll", 0.0),
			"lumbosacral": planted.get("tuck", 0.0), "heave": planted.get("heave", 0.0),
			"heading": _planted.get("heading", 0.0), "curvature": _planted.get("curvature", 0.0),
			"steer": steering[0], "curvature_command": steering[2]})


## Session messages due by time t go through Input.parse_input_event, like a device's: they
## reach _input (the router) on the next frame, exactly as live MIDI does.
func _inject_session(t: float) -> void:
	while not _session.is_empty() and _session[0].time <= t + 1e-9:
		Input.parse_input_event(_session.pop_front().event)


func _follow_changes() -> void:
	var n: int = runtime.get_change_count()
	if n == _change_count:
		return
	for c in runtime.get_changes_since(_change_count):
		if c.kind == "transition":
			hud.footfalls.flag(c.sigma)
			var s: Dictionary = c.stages
			_stages_text = "stages FL %d  HL %d  HR %d  FR %d" % [roundi(s.FL), roundi(s.HL), roundi(s.HR), roundi(s.FR)]
		elif c.kind == "ignored":
			hud.notice("%s to %s is not between adjacent gaits: ignored (§10.3.2)" % [c.from.gait, c.to.gait])
	_change_count = n


func _show(t: float) -> void:
	var contacts: Array = []
	for k in LIMBS.size():
		var on: bool = frame.limbs[LIMBS[k]][6]
		contacts.append(on)
		if on and not _contacts[k]:
			world.print_hoof(rig.hoof_positions()[k])
	_contacts = contacts
	world.follow(rig.nodes[0].global_position)
	camera.ground_height = world.ground_height(rig.nodes[0].global_position)
	rig.animate_tail(frame.velocity, t)
	if DisplayServer.get_name() == "headless":
		return
	var plan_text := ""
	if runtime.is_plan_running():
		controls.froude = frame.froude  # display only: the plan makes the requests
		var steps: Array = runtime.get_plan()
		plan_text = "Plan %s · step %d of %d%s" % [options.plan.get_file(), runtime.get_plan_step() + 1, steps.size(),
			" · finished" if runtime.is_plan_finished() else ""]
	hud.show_frame(frame, {"mode": controls.mode, "auto_check": controls.auto_check,
		"selected": controls.selected, "plan": plan_text, "stages": _stages_text})
	hud.footfalls.add(frame.sigma, contacts, frame.gait, frame.transition)
	if _humerus >= 0:
		hud.curve.add(t, frame.angles[_humerus], frame.gait)


func _on_devices_changed(_names: PackedStringArray, what: String) -> void:
	var src: String = router.midi_map.source
	var map_text: String = "map: learned" if src == MidiMap.USER_MAP else "map: " + src.get_file()
	hud.set_devices(devices.midi_names, devices.joypad_names, map_text)
	if what != "":
		var names: PackedStringArray = devices.midi_names if what == "MIDI" else devices.joypad_names
		hud.notice("%s: %s" % [what, ", ".join(names) if not names.is_empty() else "disconnected"], 2.5)


func _on_learn_changed() -> void:
	if router.learning:
		var c: String = router.learn_control()
		hud.show_learn("MIDI-learn %d/%d: move or press the control for\n%s  (now %s)\nSpace: keep · Backspace: unbind · Esc: cancel" % [
			router.learn_index + 1, MidiMap.LEARN_ORDER.size(), MidiMap.LABELS[c], router.midi_map.describe(c)])
	else:
		hud.show_learn("")
		_on_devices_changed(PackedStringArray(), "")
