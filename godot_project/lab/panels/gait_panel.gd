## Motion and simulation controls (thesis §7.2.1, Fig 7.6 C-E): gait, speed (Froude number),
## per-limb phase offsets (novel gait patterns), the balance torques, the physics time step and
## ground friction, locking limbs at stance (§7.2.4: tune one limb while the others hold),
## turning by an angle, reset and pause. Every change is a protocol message (`request`); the
## widgets show the server's `state`, so they never claim what the simulation is not doing.
extends VBoxContainer

const UI := preload("res://lab/panels/ui.gd")
const LabProtocol := preload("res://lab/lab_protocol.gd")
const LOCK_TARGETS: PackedStringArray = ["FL", "FR", "HL", "HR", "neck", "all"]

signal request(msg: Dictionary)

var gait: OptionButton
var froude: HSlider
var froude_label: Label
var offsets: Array[SpinBox] = []
var balance: OptionButton
var timestep: SpinBox
var friction: SpinBox
var locks := {}  ## target -> Button
var turn_by: SpinBox
## made at once, so the Lab can put them in the panel's title row (the Panel's own content
## has no room to spare in a 720 px window)
var reset := UI.button("Reset")
var pause := UI.button("Pause", true)
var _model: RefCounted = null
var _froude_timer: Timer


func _ready() -> void:
	add_theme_constant_override("separation", 3)
	gait = UI.option(LabProtocol.GAITS)
	gait.item_selected.connect(func(i: int) -> void: request.emit(LabProtocol.set_gait(gait.get_item_text(i))))
	balance = UI.option(LabProtocol.BALANCE_MODES)
	balance.tooltip_text = ("§7.2.2 balance: corrective trunk torques; placement (swinging limbs abduct to land under a\n"
		+ "tipping trunk, turns by abducting the stance limbs, pitch and roll torques kept); or none")
	balance.item_selected.connect(func(i: int) -> void: request.emit(LabProtocol.set_balance(balance.get_item_text(i))))
	UI.row(self, "Gait", [gait, UI.label("balance"), balance])
	froude = HSlider.new()
	froude.min_value = 0.05
	froude.max_value = 6.0
	froude.step = 0.05
	froude.size_flags_horizontal = Control.SIZE_EXPAND_FILL
	froude.size_flags_vertical = Control.SIZE_SHRINK_CENTER
	froude_label = UI.label("1.00")
	froude_label.custom_minimum_size.x = 36
	# a slider sends on every pixel: send once it rests for 150 ms
	_froude_timer = Timer.new()
	_froude_timer.one_shot = true
	_froude_timer.wait_time = 0.15
	_froude_timer.timeout.connect(func() -> void: request.emit(LabProtocol.set_froude(froude.value)))
	add_child(_froude_timer)
	froude.value_changed.connect(func(v: float) -> void:
		froude_label.text = "%.2f" % v
		_froude_timer.start())
	UI.row(self, "Froude", [froude, froude_label])
	var grid := GridContainer.new()
	grid.columns = 2
	for limb in LabProtocol.LIMBS:
		var s := UI.spin(0.0, 0.99, 0.01, "", 96)
		s.prefix = limb
		s.value_changed.connect(func(_v: float) -> void: _send_offsets())
		offsets.append(s)
		grid.add_child(s)
	UI.row(self, "Offsets", [grid])
	timestep = UI.spin(0.5, 5.0, 0.1, "ms", 84)
	timestep.value_changed.connect(func(v: float) -> void: request.emit(LabProtocol.set_physics(v / 1000.0)))
	friction = UI.spin(0.1, 3.0, 0.05, "", 70)
	friction.value_changed.connect(func(v: float) -> void: request.emit(LabProtocol.set_physics(0.0, v)))
	UI.row(self, "Time step", [timestep, UI.label("friction"), friction])
	var lock_row := HBoxContainer.new()
	for target in LOCK_TARGETS:
		var b := UI.button(target, true)
		b.tooltip_text = "hold %s at stance (equality locks)" % ("every joint" if target == "all" else target)
		b.toggled.connect(func(on: bool) -> void: request.emit(LabProtocol.lock(target, on)))
		locks[target] = b
		lock_row.add_child(b)
	UI.row(self, "Lock", [lock_row])
	turn_by = UI.spin(1.0, 180.0, 1.0, "°", 70)
	turn_by.value = 30.0
	var left := UI.button("◀ Left")
	left.pressed.connect(func() -> void: request.emit(LabProtocol.turn(turn_by.value)))
	var right := UI.button("Right ▶")
	right.pressed.connect(func() -> void: request.emit(LabProtocol.turn(-turn_by.value)))
	UI.row(self, "Turn", [turn_by, left, right])
	reset.tooltip_text = "stand the horse up again (locked 0.25 s, motion ramped in over a cycle)"
	reset.pressed.connect(func() -> void: request.emit(LabProtocol.message("reset")))
	pause.tooltip_text = "stop / resume the physics clock"
	pause.toggled.connect(func(on: bool) -> void: request.emit(LabProtocol.pause(on)))
	if reset.get_parent() == null:  # nobody took them for a title row
		UI.row(self, "", [reset, pause])


func set_model(model: RefCounted) -> void:
	_model = model


## Shows the server's state (no messages are sent from here).
func apply_state(s: Dictionary) -> void:
	UI.select_text(gait, str(s.gait))
	if not froude.has_focus() and _froude_timer.is_stopped():
		froude.set_value_no_signal(float(s.froude))
		froude_label.text = "%.2f" % float(s.froude)
	froude.tooltip_text = "stride %.2f Hz, predicted speed %.2f m/s (eq 4.2-4.4)" % [float(s.stride_frequency), float(s.velocity)]
	for i in mini(offsets.size(), s.offsets.size()):
		UI.set_spin(offsets[i], float(s.offsets[i]))
	UI.select_text(balance, str(s.balance))
	UI.set_spin(timestep, float(s.timestep) * 1000.0)
	UI.set_spin(friction, float(s.friction))
	var locked := PackedStringArray(s.locks)
	for target in locks:
		var dofs := _dofs_of(target)
		var on := not dofs.is_empty() and Array(dofs).all(func(d: String) -> bool: return d in locked)
		(locks[target] as Button).set_pressed_no_signal(on)
	pause.set_pressed_no_signal(bool(s.paused))
	pause.text = "Resume" if bool(s.paused) else "Pause"


func _send_offsets() -> void:
	var values := []
	for s in offsets:
		values.append(s.value)
	request.emit(LabProtocol.set_offsets(values))


## The free DOFs a lock target holds (as the server reads the target).
func _dofs_of(target: String) -> PackedStringArray:
	var out := PackedStringArray()
	if _model == null:
		return out
	for d in _model.dofs:
		if target == "all" or d.begins_with(target + "_") \
				or (target == "neck" and (d.begins_with("neck") or d.begins_with("head") or d.begins_with("poll"))):
			out.append(d)
	return out
