## Benchmark: ms per frame to advance and pose N horses with the native runtime (KgtsHerd)
## beside a GDScript evaluation of the same library (clock, limb phases, gait curves +
## adjusters from their ASTs, slot angles -> joint offsets -> every bone's local rotation).
## Run by tools/bench/godot_runtime:
##   godot4 --headless --path godot_project -s res://bench/godot_runtime.gd -- \
##       [--library PATH] [--counts 1,100,1000] [--seconds 1.5] [--label TEXT]
## Prints a table (and, with --json PATH, writes the numbers).
extends SceneTree

const DT := 1.0 / 60.0
# stack-machine opcodes of the GDScript evaluator
const OP_NUM := 0
const OP_T := 1
const OP_FR := 2
const OP_NEG := 3
const OP_ADD := 4
const OP_SUB := 5
const OP_MUL := 6
const OP_DIV := 7
const OP_SIN := 8
const OP_COS := 9

# the library as the GDScript evaluator uses it
var S := 100.0
var gait_names: PackedStringArray
var gait_offsets := []  # per gait: PackedFloat64Array of 4 anchors (Table B.3, minus S when > 0)
var gait_duty := []  # per gait: [fore coefficient, fore exponent, hind c, hind e]
var programs := []  # per gait: 21 x [code, consts] for the gait curve, then 21 for the adjuster
# per gait: 21 x the gait curve's sum of sinusoids [offset, a1, k1, p1, a2, ...] (the
# library's `sinusoids`; empty: use the program), then 21 x the adjuster's (empty: a program,
# [0.0]: zero)
var terms := []
var bone_parent := PackedInt32Array()
var bone_rest := PackedFloat64Array()  # rest angle relative to the parent, radians
var bone_slot := PackedInt32Array()  # slot driving the bone's flex DOF, -1 if none
var bone_sign := PackedFloat64Array()
var _stack := PackedFloat64Array()


func _initialize() -> void:
	_stack.resize(256)
	_main.call_deferred()


func _main() -> void:
	var opts := _options(OS.get_cmdline_user_args())
	var lib = ClassDB.instantiate("KgtsLibrary")
	if lib == null:
		printerr("bench: class KgtsLibrary not registered (build the native library)")
		quit(2)
		return
	if not lib.load(opts.library):
		printerr("bench: %s" % lib.last_error())
		quit(2)
		return
	_prepare(MuybridgeRuntime.new().load_json(opts.library))
	var rows := []
	var agree := maxf(_agreement(lib, false), _agreement(lib, true))
	for n in opts.counts:
		rows.append(_measure(lib, n, opts.seconds))
	_print(rows, opts, agree)
	if opts.json != "":
		var f := FileAccess.open(opts.json, FileAccess.WRITE)
		f.store_string(JSON.stringify({"label": opts.label, "rows": rows,
			"max_rotation_difference": agree}, "  "))
		f.close()
	quit(0)


func _options(args: PackedStringArray) -> Dictionary:
	var o := {"library": ProjectSettings.globalize_path("res://data/horse.gaits.json"),
		"counts": [1, 100, 1000], "seconds": 1.5, "label": "", "json": ""}
	var i := 0
	while i < args.size():
		var v := args[i + 1] if i + 1 < args.size() else ""
		match args[i]:
			"--library":
				o.library = v
			"--counts":
				o.counts = Array(v.split(",")).map(func(x): return int(x))
			"--seconds":
				o.seconds = float(v)
			"--label":
				o.label = v
			"--json":
				o.json = v
		i += 2
	return o


# ------------------------------------------------------------------ the GDScript evaluator

func _compile(node: Dictionary, code: PackedInt32Array, consts: PackedFloat64Array) -> void:
	match node.type:
		"num":
			code.append(OP_NUM)
			code.append(consts.size())
			consts.append(float(node.value))
		"const":
			code.append(OP_NUM)
			code.append(consts.size())
			consts.append(PI)
		"var":
			code.append(OP_T if node.name == "t" else OP_FR)
		"neg":
			_compile(node.arg, code, consts)
			code.append(OP_NEG)
		"call":
			_compile(node.arg, code, consts)
			code.append(OP_SIN if node.fn == "sin" else OP_COS)
		"add", "mul":
			# strictly left to right, as the reference evaluates
			_compile(node.args[0], code, consts)
			for i in node.ops.size():
				_compile(node.args[i + 1], code, consts)
				var op: String = node.ops[i]
				code.append({"+": OP_ADD, "-": OP_SUB, "*": OP_MUL, "/": OP_DIV}[op])


func _run(code: PackedInt32Array, consts: PackedFloat64Array, t: float, fr: float) -> float:
	var sp := 0
	var pc := 0
	var n := code.size()
	while pc < n:
		var op := code[pc]
		pc += 1
		if op == OP_NUM:
			_stack[sp] = consts[code[pc]]
			pc += 1
			sp += 1
		elif op == OP_T:
			_stack[sp] = t
			sp += 1
		elif op == OP_FR:
			_stack[sp] = fr
			sp += 1
		elif op == OP_NEG:
			_stack[sp - 1] = -_stack[sp - 1]
		elif op == OP_SIN:
			_stack[sp - 1] = sin(_stack[sp - 1])
		elif op == OP_COS:
			_stack[sp - 1] = cos(_stack[sp - 1])
		else:
			sp -= 1
			var b := _stack[sp]
			if op == OP_ADD:
				_stack[sp - 1] += b
			elif op == OP_SUB:
				_stack[sp - 1] -= b
			elif op == OP_MUL:
				_stack[sp - 1] *= b
			else:
				_stack[sp - 1] /= b
	return _stack[0]


## A curve from its sum of sinusoids when the library has one, else from its program.
func _sum(t3: PackedFloat64Array, program: Array, t: float, fr: float) -> float:
	var n := t3.size()
	if n == 0:
		return _run(program[0], program[1], t, fr)
	var v := t3[0]
	var i := 1
	while i < n:
		v += t3[i] * sin(t3[i + 1] * TAU * t + t3[i + 2])
		i += 3
	return v


const SYM_OF_SLOT := [0, 1, 2, 3, 4, 0, 1, 2, 3, 4, 5, 6, 7, 8, 5, 6, 7, 8, 9, 10, 11]


func _block_terms(block: Dictionary) -> Array:
	var out := []
	for s in 21:
		var c: Dictionary = block.curves[SYM_OF_SLOT[s] if block.symmetry == "SYM" else s]
		var t := PackedFloat64Array()
		if c.get("sinusoids") != null:
			t.append(float(c.sinusoids.offset))
			for term in c.sinusoids.terms:
				t.append(float(term.amplitude))
				t.append(float(term.harmonic))
				t.append(float(term.phase))
		out.append(t)
	return out


func _block_programs(block: Dictionary) -> Array:
	var out := []
	for s in 21:
		var c: Dictionary = block.curves[SYM_OF_SLOT[s] if block.symmetry == "SYM" else s]
		var code := PackedInt32Array()
		var consts := PackedFloat64Array()
		_compile(c.ast, code, consts)
		out.append([code, consts])
	return out


func _prepare(doc: Dictionary) -> void:
	S = float(doc.kgts.stages_per_cycle)
	gait_names = PackedStringArray(doc.gait_order)
	for name in doc.gait_order:
		var g: Dictionary = doc.gaits[name]
		var anchors := PackedFloat64Array()
		for limb in ["FL", "FR", "HL", "HR"]:
			var p := float(g.phase_offsets_percent[limb])
			anchors.append(p - S if p > 0.0 else p)
		gait_offsets.append(anchors)
		var laws: Dictionary = g.power_laws
		gait_duty.append([laws.duty_factor_fore.coefficient, laws.duty_factor_fore.exponent,
			laws.duty_factor_hind.coefficient, laws.duty_factor_hind.exponent])
		programs.append(_block_programs(g.motion.block) + _block_programs(g.adjuster.block))
		terms.append(_block_terms(g.motion.block) + _block_terms(g.adjuster.block))
	var bones: Array = doc.skeleton.bones
	var index := {}
	for i in bones.size():
		index[bones[i].name] = i
	var slot_of_dof := {}
	for s in doc.skeleton.curve_slots.size():
		slot_of_dof[int(doc.skeleton.curve_slots[s].dof_index)] = s
	for i in bones.size():
		var b: Dictionary = bones[i]
		var parent: int = index[b.parent] if b.parent != null else -1
		bone_parent.append(parent)
		bone_rest.append(0.0 if parent < 0 else deg_to_rad(b.rest_angle_deg - bones[parent].rest_angle_deg))
		var slot := -1
		if b.joint != null:
			for d in b.joint.dofs:
				if d.kind == "flex" and slot_of_dof.has(int(d.index)):
					slot = slot_of_dof[int(d.index)]
		bone_slot.append(slot)
		bone_sign.append(0.0 if slot < 0 else float(doc.skeleton.curve_slots[slot].sign))


## One frame of `n` GDScript horses: state[h] = [sigma, gait, froude, stride frequency];
## writes every bone's local rotation (x y z w, Godot frame) into `out`.
func _gd_frame(state: Array, out: PackedFloat32Array, angles: PackedFloat64Array,
		contacts: PackedByteArray, use_terms: bool) -> void:
	var nb := bone_parent.size()
	var limb_of_slot := [0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 0, 0, 0]
	var phase := PackedFloat64Array([0.0, 0.0, 0.0, 0.0])
	for h in state.size():
		var st: PackedFloat64Array = state[h]
		st[0] += S * (st[3] * DT)
		var g := int(st[1])
		var fr := st[2]
		var anchors: PackedFloat64Array = gait_offsets[g]
		var duty: Array = gait_duty[g]
		for limb in 4:
			var r := fmod(st[0] - anchors[limb], S)
			if r < 0.0:
				r += S
			phase[limb] = r / S
			var c: float = duty[0] if limb < 2 else duty[2]
			var e: float = duty[1] if limb < 2 else duty[3]
			contacts[h * 4 + limb] = 1 if phase[limb] < c * pow(fr, e) else 0
		var progs: Array = programs[g]
		var sums: Array = terms[g]
		for s in 21:
			var t := phase[limb_of_slot[s]]
			var gp: Array = progs[s]
			var ap: Array = progs[s + 21]
			if use_terms:
				angles[s] = _sum(sums[s], gp, t, fr) + _sum(sums[s + 21], ap, t, fr)
			else:
				angles[s] = _run(gp[0], gp[1], t, fr) + _run(ap[0], ap[1], t, fr)
		var base := h * nb * 4
		for b in nb:
			var o := base + b * 4
			if bone_parent[b] < 0:
				out[o] = 0.0
				out[o + 1] = 0.0
				out[o + 2] = 0.0
				out[o + 3] = 1.0
				continue
			var theta := bone_rest[b]
			var s := bone_slot[b]
			if s >= 0:
				theta += bone_sign[b] * deg_to_rad(angles[s])
			out[o] = sin(0.5 * theta)
			out[o + 1] = 0.0
			out[o + 2] = 0.0
			out[o + 3] = cos(0.5 * theta)
		state[h] = st


func _herd_input(n: int) -> Array:
	# Froude numbers spread over the four gaits, start times spread over a cycle
	var froudes := PackedFloat64Array()
	var offsets := PackedFloat64Array()
	for i in n:
		var g := i % 4
		froudes.append([0.6, 2.0, 3.0, 4.0][g] + 0.3 * fmod(i * 0.618034, 1.0) - 0.15)
		offsets.append(fmod(i * 0.381966, 1.0))
	return [froudes, offsets]


func _gd_state(lib: Object, froudes: PackedFloat64Array, offsets: PackedFloat64Array) -> Array:
	var state := []
	for i in froudes.size():
		var gait: String = lib.gait_for_froude(froudes[i])
		var f: float = lib.stride_frequency(gait, froudes[i])
		state.append(PackedFloat64Array([S * (f * offsets[i]), gait_names.find(gait), froudes[i], f]))
	return state


## Largest difference between the GDScript and the native rotations over a few frames.
func _agreement(lib: Object, use_terms: bool) -> float:
	var input := _herd_input(8)
	var herd = ClassDB.instantiate("KgtsHerd")
	herd.set_library(lib)
	herd.spawn(input[0], input[1])
	var state := _gd_state(lib, input[0], input[1])
	var nb := bone_parent.size()
	var out := PackedFloat32Array()
	out.resize(8 * nb * 4)
	var angles := PackedFloat64Array()
	angles.resize(21)
	var contacts := PackedByteArray()
	contacts.resize(8 * 4)
	var worst := 0.0
	for k in 30:
		herd.advance(DT)
		_gd_frame(state, out, angles, contacts, use_terms)
		var native: PackedFloat32Array = herd.get_bone_rotations()
		for i in out.size():
			worst = maxf(worst, absf(out[i] - native[i]))
	return worst


## ms per frame of the native herd: advance + "rotations" (get_bone_rotations), + "world"
## (and every bone's get_bone_world_buffer: capsule MultiMeshes), or "skin" (advance +
## get_world_bytes into the skinning texture, as scenes/herd_body.gd draws a skinned herd).
func _time_native(herd: Object, seconds: float, mode: String) -> Array:
	var nb := bone_parent.size()
	var n: int = herd.get_count()
	var image := Image.create_empty(nb * 3, n, false, Image.FORMAT_RGBAF)
	var texture := ImageTexture.create_from_image(image)
	var times := []
	var t_end := Time.get_ticks_usec() + int(seconds * 1e6)
	while Time.get_ticks_usec() < t_end or times.size() < 5:
		var t0 := Time.get_ticks_usec()
		if not herd.advance(DT):
			break
		if mode == "skin":
			image.set_data(nb * 3, n, false, Image.FORMAT_RGBAF, herd.get_world_bytes())
			texture.update(image)
		else:
			var rot: PackedFloat32Array = herd.get_bone_rotations()
			if mode == "world":
				for b in nb:
					var buf: PackedFloat32Array = herd.get_bone_world_buffer(b)
		times.append((Time.get_ticks_usec() - t0) / 1000.0)
	return times


func _median(v: Array) -> float:
	var s := v.duplicate()
	s.sort()
	return s[s.size() / 2]


func _measure(lib: Object, n: int, seconds: float) -> Dictionary:
	var input := _herd_input(n)
	var herd = ClassDB.instantiate("KgtsHerd")
	herd.set_library(lib)
	herd.spawn(input[0], input[1])
	_time_native(herd, 0.2, "world")  # warm up
	var native := _time_native(herd, seconds, "rotations")
	var world := _time_native(herd, seconds, "world")
	var skin := _time_native(herd, seconds, "skin")
	var state := _gd_state(lib, input[0], input[1])
	var out := PackedFloat32Array()
	out.resize(n * bone_parent.size() * 4)
	var angles := PackedFloat64Array()
	angles.resize(21)
	var contacts := PackedByteArray()
	contacts.resize(n * 4)
	var gd := [[], []]
	for use_terms in [false, true]:
		var t_end := Time.get_ticks_usec() + int(seconds * 1e6)
		var times: Array = gd[1 if use_terms else 0]
		while Time.get_ticks_usec() < t_end or times.size() < 3:
			var t0 := Time.get_ticks_usec()
			_gd_frame(state, out, angles, contacts, use_terms)
			times.append((Time.get_ticks_usec() - t0) / 1000.0)
	return {"horses": n, "native_ms": _median(native), "native_world_ms": _median(world),
		"native_skin_ms": _median(skin),
		"gdscript_ast_ms": _median(gd[0]), "gdscript_terms_ms": _median(gd[1]),
		"native_frames": native.size(), "gdscript_frames": gd[0].size() + gd[1].size()}


func _print(rows: Array, opts: Dictionary, agree: float) -> void:
	print("")
	print("KGTS runtime benchmark: advance one frame (1/60 s) and pose every bone of N horses")
	if opts.label != "":
		print(opts.label)
	print("library: %s" % opts.library)
	print("GDScript and native rotations agree within %s over 30 frames of 8 horses"
		% String.num_scientific(agree))
	print("")
	print("| horses | native | native + world buffers | native + skinning texture | GDScript (ASTs) | GDScript (sinusoid terms) | speed-up vs the faster GDScript |")
	print("|-------:|-------:|-----------------------:|--------------------------:|----------------:|--------------------------:|--------------------------------:|")
	for r in rows:
		var best := minf(r.gdscript_ast_ms, r.gdscript_terms_ms)
		print("| %6d | %6.3f | %22.3f | %25.3f | %15.3f | %25.3f | %30.0fx |" % [r.horses,
			r.native_ms, r.native_world_ms, r.native_skin_ms, r.gdscript_ast_ms,
			r.gdscript_terms_ms, best / maxf(r.native_ms, 1e-6)])
	print("")
	print("ms per frame (medians). native: KgtsHerd.advance(dt) + get_bone_rotations() (+ "
		+ ("get_bone_world_buffer() for each of the %d bones, MultiMesh-ready). " % bone_parent.size())
		+ "Skinning texture: advance + get_world_bytes() uploaded as the skinned herd's bone "
		+ "texture (scenes/herd_body.gd; the vertex shader skins). "
		+ "GDScript, same work: clock, limb phases and contacts, the 21 curves + adjusters, joint "
		+ "offsets, bone quaternions; curves from the ASTs on a stack machine, or from the "
		+ "library's sums of sinusoids where it has them (adjusters from their ASTs).")
