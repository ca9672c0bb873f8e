## The control surface of thesis §10.3.2 (Fig. 10.4): an automatic-mode Froude slider, one
## slider per gait and a select toggle per gait for manual mode, a Transition button, and the
## mode. Every input device (keyboard, gamepad, MIDI, a replayed session) goes through here;
## this forwards to the native KgtsRuntime (set_froude, set_gait_slider, select_gait,
## press_transition, set_mode, set_auto_check) and keeps what the HUD shows. The KGTS rules
## (what a press or a slider does, and when) are the runtime's.
extends RefCounted

signal changed(what: String)

var runtime: Object = null  # KgtsRuntime, or null (no native runtime)
var gaits: PackedStringArray = []
var froude_range := PackedFloat64Array([0.1, 4.5])  # automatic slider: [lo, hi] (doubles: the
# MIDI rule must give the reference's Froude numbers to 1e-9, which Vector2's floats cannot)
var gait_ranges := {}  # gait -> PackedFloat64Array [lo, hi] (manual sliders)
var froude := 1.0  # automatic slider
var gait_sliders := {}
var selected := ""
var mode := "automatic"
var auto_check := "cycle_start"
var enabled := true  # false while a plan drives the horse (the runtime refuses input)
var last_press_ms := -100000
var last_source := ""  # "keyboard" | "gamepad" | "midi"
var steer := 0.0  # the heading control sent to the runtime: -1 full right .. 1 full left
var knob_steer := 0.0  # the MIDI steer knob's last value (holds while no key or stick steers)


## `library`: a KgtsLibrary (for the ranges); the runtime must be started.
func setup(rt: Object, library: Object) -> void:
	runtime = rt
	gaits = library.get_gait_names()
	var s: Dictionary = library.get_settings()
	froude_range = PackedFloat64Array([s.froude_min, s.froude_max])
	for g in gaits:
		var sl = library.get_gait_info(g).slider
		gait_ranges[g] = PackedFloat64Array([sl[0], sl[1]])
	mode = rt.get_mode()
	auto_check = rt.get_auto_check()
	sync_from_runtime()


## Reads the sliders and selection back from the runtime (after start() or a plan).
func sync_from_runtime() -> void:
	if runtime == null:
		return
	froude = runtime.get_slider()
	selected = runtime.get_selected_gait()
	for g in gaits:
		var r: PackedFloat64Array = gait_ranges[g]
		gait_sliders[g] = clampf(runtime.get_gait_slider(g), r[0], r[1])  # (0 while a plan runs)
	changed.emit("all")


func range_of(control: String) -> PackedFloat64Array:
	return froude_range if control == "froude" else gait_ranges.get(control.trim_prefix("slider_"), froude_range)


func slider_value(control: String) -> float:
	return froude if control == "froude" else float(gait_sliders.get(control.trim_prefix("slider_"), 0.0))


## The slider a relative input (keys, stick, triggers) moves: the automatic one, or in manual
## mode the selected gait's.
func active_slider() -> String:
	return "froude" if mode == "automatic" else "slider_" + selected


func set_slider(control: String, value: float) -> void:
	if not enabled:
		return
	var r := range_of(control)
	value = clampf(value, r[0], r[1])
	if control == "froude":
		if value == froude:
			return
		froude = value
		if runtime:
			runtime.set_froude(value)
	else:
		var g := control.trim_prefix("slider_")
		if not gait_ranges.has(g) or value == gait_sliders.get(g):
			return
		gait_sliders[g] = value
		if runtime:
			runtime.set_gait_slider(g, value)
	changed.emit(control)


## A 7-bit slider (MIDI): value 0-127 over the control's range, linear in sqrt(Fr) like the
## keys' steps (the map's rule, optimizer/muybridge/midi/mapfile.py says why).
func set_slider_7bit(control: String, value: int) -> void:
	var r := range_of(control)
	var s := sqrt(r[0]) + (sqrt(r[1]) - sqrt(r[0])) * clampi(value, 0, 127) / 127.0
	set_slider(control, s * s)


## Move the active slider by `delta` in sqrt(Fr) (input_router.gd says why).
func nudge(delta: float) -> void:
	var c := active_slider()
	set_slider(c, pow(maxf(sqrt(maxf(slider_value(c), 0.0)) + delta, 0.0), 2.0))


func select(gait: String) -> void:
	if not enabled or not gait_ranges.has(gait):
		return
	selected = gait
	if runtime:
		runtime.select_gait(gait)
	changed.emit("select")


func select_step(step: int) -> void:
	var i := gaits.find(selected)
	select(gaits[clampi(i + step, 0, gaits.size() - 1)])


func press() -> void:
	if not enabled:
		return
	last_press_ms = Time.get_ticks_msec()
	if runtime:
		runtime.press_transition()
	changed.emit("press")


## Switching keeps the horse as it is: manual selects the current gait with its slider at
## the current Froude number; automatic puts the automatic slider there.
func set_mode(new_mode: String) -> void:
	if not enabled or new_mode == mode or new_mode not in ["automatic", "manual"]:
		return
	mode = new_mode
	if runtime:
		runtime.set_mode(new_mode)
		var g: String = runtime.get_gait()
		var fr: float = runtime.get_froude()
		if new_mode == "manual":
			select(g)
			set_slider("slider_" + g, fr)
		else:
			set_slider("froude", fr)
	changed.emit("mode")


func toggle_mode() -> void:
	set_mode("manual" if mode == "automatic" else "automatic")


func toggle_auto_check() -> void:
	if not enabled:
		return
	auto_check = "button" if auto_check == "cycle_start" else "cycle_start"
	if runtime:
		runtime.set_auto_check(auto_check)
	changed.emit("auto_check")


## The heading control (-1 full right .. 1 full left); sent only when it changes. Steering
## works while a plan drives the horse too.
func set_steer(value: float) -> void:
	value = clampf(value, -1.0, 1.0)
	if value == steer:
		return
	steer = value
	if runtime != null:
		runtime.set_steer(value)
