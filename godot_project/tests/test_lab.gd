## The Motion Lab (scenes/lab.tscn, thesis §7.2): its protocol validator against the shared
## vectors, the B-spline and piecewise curves it draws, and the acceptance test of the issue
## against the real `muybridge lab serve` that the Lab starts itself, running the evolved Fr 0.75
## trot (data/optimised/trot-fr075.gait, which stays up; the seed trot falls): a humerus that
## follows a dragged data point, a softened shoulder spring that lags, a 30° left turn without
## a fall, a save that names the `muybridge simulate` command reproducing the score, the
## status line of a run that fell (the seed trot), the CMA mode (thesis §7.1: a hind feature
## edited, the kinematic score changing, an invalid curve refused) and a short evolve from here
## beside the hand-made horse. Frames come in real time, so these tests wait in real time; each starts its
## own server (TEST_TIMEOUT_MS per test, for a slow machine) and skips when the Python side is
## not set up (no .venv).
extends "res://tests/test_case.gd"

const LabProtocol := preload("res://lab/lab_protocol.gd")
const LabService := preload("res://lab/lab_service.gd")
const BSpline := preload("res://lab/bspline.gd")
const Piecewise := preload("res://lab/piecewise.gd")
const LAB := "res://scenes/lab.tscn"
const VECTORS := "tests/lab/lab-messages.json"  # in the repository, next to godot_project
const START_TIMEOUT_MS := 12000
const TEST_TIMEOUT_MS := 60000  ## the runner's limit per test here (tests/run.gd; default 20 s)
## the motion the tests run: the evolved Fr 0.75 trot, which stays up (the server's default,
## the seed trot, falls: the MDDE's job is to fix it)
const SERVE_ARGS: PackedStringArray = ["--gait-file", "data/optimised/trot-fr075.gait", "--froude", "0.75"]


# ---- no server needed ---------------------------------------------------------------------

func test_validator_agrees_with_the_shared_vectors() -> void:
	var path := LabService.repo_root().path_join(VECTORS)
	if not FileAccess.file_exists(path):
		skip("%s is not there yet" % VECTORS)
		return
	var doc: Dictionary = JSON.parse_string(FileAccess.get_file_as_string(path))
	check(doc.accept.size() > 0 and doc.reject.size() > 0, "vectors to check")
	var unknown := {}
	for entry in doc.accept:
		if entry is Dictionary and entry.get("type") is String and not LabProtocol.CLIENT.has(entry.type):
			unknown[entry.type] = true
	if not check(unknown.is_empty(), "the vectors use client messages lab/lab_protocol.gd does not know yet: %s (add them to CLIENT)" % ", ".join(unknown.keys())):
		return
	for entry in doc.accept:
		var msg: Variant = entry.message if entry is Dictionary and entry.has("message") and not entry.has("type") else entry
		check_eq(LabProtocol.check_client(msg), "", "accept %s" % JSON.stringify(msg))
	for entry in doc.reject:
		var msg: Variant = entry.message if entry is Dictionary and entry.has("message") else entry
		check(LabProtocol.check_client(msg) != "", "reject (%s) %s" % [entry.get("why", ""), JSON.stringify(msg)])


func test_builders_make_valid_messages_and_the_validator_says_why() -> void:
	var built := [LabProtocol.hello("abc"), LabProtocol.set_point("humerus", 3, 12.5),
		LabProtocol.set_curve("radius", range(20)), LabProtocol.set_kd("FL_elbow.flex", 210.0),
		LabProtocol.set_kd("FL_elbow.flex", -1.0, 15.0), LabProtocol.set_gait("gallop"),
		LabProtocol.set_offsets([0.0, 0.5, 0.5, 0.0]), LabProtocol.set_froude(2.0),
		LabProtocol.set_balance("off"), LabProtocol.set_balance("placement"), LabProtocol.set_physics(0.001), LabProtocol.set_physics(0.0, 0.8),
		LabProtocol.lock("FL", true), LabProtocol.turn(30.0), LabProtocol.message("reset"),
		LabProtocol.pause(true), LabProtocol.message("get_state"), LabProtocol.message("score"),
		LabProtocol.save("test-lab"), LabProtocol.load_motion("test-lab")]
	for msg in built:
		check_eq(LabProtocol.check_client(msg), "", JSON.stringify(msg))
	check_eq(LabProtocol.check_client(LabProtocol.set_kd("FL_elbow.flex")), "set_kd: needs k or b", "neither k nor b")
	check_eq(LabProtocol.check_client(LabProtocol.save("a\n")), "save.name: must be 1-64 characters of A-Z a-z 0-9 _ -", "a name with a newline")
	check(LabProtocol.check_client(LabProtocol.turn(181.0)).begins_with("turn.degrees: must lie in"), "turn range")
	# server messages: type and required fields
	check_eq(LabProtocol.check_server({"v": 1, "type": "ack", "id": 3, "of": "set_point"}), "", "ack")
	check(LabProtocol.check_server({"v": 1, "type": "ack", "of": "set_point"}) != "", "ack without id")
	check(LabProtocol.check_server({"v": 1, "type": "frame", "t": 0.0}) != "", "frame without fields")


func test_bspline_passes_through_its_points_and_wraps() -> void:
	var y := [0.0, 10.0, -5.0, 3.0, 7.0, 1.0, -2.0, 4.0]
	var c := BSpline.coefficients(PackedFloat64Array(y))
	for i in y.size():
		check_near(BSpline.evaluate(c, float(i) / y.size()), y[i], 1e-9, "point %d" % i)
	check_near(BSpline.evaluate(c, 1.0 - 1e-9), y[0], 1e-6, "periodic")
	var s := BSpline.sample(y, 100)
	check_eq(s.size(), 100, "100 samples, as the thesis's curves")
	# a constant stays constant; one raised point lifts the curve most at that point
	var flat := BSpline.sample([2.0, 2.0, 2.0, 2.0, 2.0], 50)
	check(Array(flat).all(func(v: float) -> bool: return absf(v - 2.0) < 1e-9), "constant")


func test_piecewise_curves_evaluate_and_keep_their_rules() -> void:
	var text := "START 0 MAX 10 0.25 PLATEAU 4 0.5 0.6 MIN -10 0.8 WAVE 0 1 END"
	var c: Variant = Piecewise.parse(text)
	if not check(c is RefCounted, "parses: %s" % str(c)):
		return
	check_eq(c.to_text(), text, "the string comes back as it was")
	# eq 6.1: eased from knot to knot; a PLATEAU is a WAVE to its value, then flat
	for probe in [[0.0, 0.0], [0.125, 5.0], [0.25, 10.0], [0.375, 7.0], [0.5, 4.0], [0.55, 4.0],
			[0.6, 4.0], [0.7, -3.0], [0.8, -10.0], [0.9, -5.0], [1.0, 0.0]]:
		check_near(c.evaluate(probe[0]), probe[1], 1e-9, "at phase %.3f" % probe[0])
	check_near(c.evaluate(-0.5), 0.0, 1e-9, "before 0: the START value")
	var features: Array = c.features()
	check_eq(features.size(), 6, "START, MAX, PLATEAU start and end, MIN, WAVE")
	check_eq(c.feature_text(features[1]), "MAX 10 at 0.25", "feature 1")
	var span: Vector2i = c.feature_span(features[4])
	check_eq(text.substr(span.x, span.y - span.x), "MIN -10 0.8", "where feature 4 is in the string")
	check_near(c.set_value(features[0], 2.5), 2.5, 1e-9, "START")
	check(c.to_text().begins_with("START 2.5 ") and c.to_text().ends_with("WAVE 2.5 1 END"),
		"the closing WAVE follows START, the cycle still joins up: %s" % c.to_text())
	check_near(c.set_value(features[0], 30.0), 10.0, 1e-9, "START stops at the MAX after it")
	c.set_value(features[0], 2.5)
	# the rules: a MAX not below the value before it, a MIN not above it, positions in order
	check_near(c.set_value(features[1], -3.0), 2.5, 1e-9, "MAX 10 lowered to -3 stops at START's 2.5")
	check_near(c.set_value(features[4], 20.0), 4.0, 1e-9, "MIN -10 raised to 20 stops at the PLATEAU's 4 before it")
	check_near(c.set_position(features[1], 0.7), 0.49, 1e-9, "the MAX cannot pass the PLATEAU")
	check_near(c.set_position(features[3], 0.3), 0.51, 1e-9, "a PLATEAU's end stays after its start")
	check_near(c.set_position(features[5], 1.3), 1.0, 1e-9, "nothing beyond the end of the cycle")
	check_eq(c.to_text(), "START 2.5 MAX 2.5 0.49 PLATEAU 4 0.5 0.51 MIN 4 0.8 WAVE 2.5 1 END", "after the edits")
	check_eq(Piecewise.num(-0.001), "0", "never -0")
	check_eq(Piecewise.num(1.239), "1.24", "2 decimals")
	check(Piecewise.parse("START 0 MAX 10 END") is String, "a MAX without its position")
	check(Piecewise.parse("START 0 MAX 10 0.5") is String, "no END")


func test_missing_python_side_says_what_to_do() -> void:
	var old := OS.get_environment("MUYBRIDGE_LAB_CMD")
	OS.set_environment("MUYBRIDGE_LAB_CMD", "/nonexistent/muybridge")
	var lab := _new_lab()
	add_child(lab)
	await frames(3)
	_restore_env(old)
	check(lab.fatal.begins_with("Python side not found: run `make setup`"), "message: %s" % lab.fatal)
	check(lab.get_node("Service").pid < 0, "nothing started")


func test_views_orbit_and_panels_without_a_server() -> void:
	var old := OS.get_environment("MUYBRIDGE_LAB_CMD")
	OS.set_environment("MUYBRIDGE_LAB_CMD", "/nonexistent/muybridge")
	var lab := _new_lab()
	add_child(lab)
	_window_size(lab)
	await frames(3)
	_restore_env(old)
	var camera: Camera3D = lab.camera
	check_eq(camera.view_name(), "side", "starts in the side view")
	await _key(KEY_2)
	check_eq(camera.view_name(), "front", "key 2: front")
	await _key(KEY_4)
	check_eq(camera.view_name(), "three-quarter", "key 4: three-quarter")
	# drag in the 3D view (away from the centre, where the error box is) to orbit; wheel to zoom
	var view: Rect2 = (lab.camera.get_viewport().get_parent() as Control).get_global_rect()
	var at := view.position + Vector2(40, 40)
	var yaw: float = camera.yaw
	_mouse_button(at, true)
	await frames(1)
	_mouse_motion(at + Vector2(60, 0), Vector2(60, 0))
	await frames(1)
	_mouse_button(at + Vector2(60, 0), false)
	await frames(1)
	check(camera.yaw < yaw - 10.0, "dragging right orbits (yaw %.0f -> %.0f)" % [yaw, camera.yaw])
	var distance: float = camera.distance
	var wheel := InputEventMouseButton.new()
	wheel.button_index = MOUSE_BUTTON_WHEEL_UP
	wheel.pressed = true
	wheel.position = at
	wheel.global_position = at
	Input.parse_input_event(wheel)
	await frames(1)
	check(camera.distance < distance, "the wheel zooms in")
	# the Panels menu: a column with no panel left goes, and the 3D view takes its room
	var width := view.size.x
	for title in ["Limb reach", "Lateral motion", "Hoof lift", "Hoof timing"]:
		lab.set_panel_visible(title, false)
	await frames(2)
	check(not (lab.panels["Hoof timing"].get_parent() as Control).visible, "the right column is hidden")
	# the menu itself: its items are the panels, checked while shown
	var popup: PopupMenu = lab.screen._panel_menu.get_popup()
	var score_item := -1
	for i in popup.item_count:
		if popup.get_item_text(i) == "Score":
			score_item = i
	check(popup.is_item_checked(score_item), "Score listed and shown")
	popup.id_pressed.emit(popup.get_item_id(score_item))
	check(not lab.panels["Score"].visible and not popup.is_item_checked(score_item), "Score hidden from the menu")
	check(not lab.panels["Evolve"].visible, "Evolve starts hidden")
	var grown: float = (lab.camera.get_viewport().get_parent() as Control).size.x
	check(grown > width + 200, "the view grew (%.0f -> %.0f px)" % [width, grown])
	# the CMA switch with no server: nothing to switch, the MDDE stays and says why
	lab.screen.mode_buttons["CMA"].pressed.emit()
	await frames(1)
	check(lab.screen.mode == "MDDE" and lab.screen.mode_buttons["MDDE"].button_pressed and not lab.cma_mode,
		"still MDDE without a server")
	check(lab.last_error.contains("not connected"), "why: %s" % lab.last_error)
	check(not lab.panels["CMA curves"].visible, "no CMA panels")


# ---- the acceptance test, against the real server ------------------------------------

func test_a_dragged_humerus_point_moves_the_actual_humerus() -> void:
	var lab: Node = await _started_lab()
	if lab == null:
		return
	var dof: Dictionary = lab.model.curve_dof("humerus", "FL")
	check_eq(dof.dof, "FL_shoulder.flex", "the humerus curve drives the FL shoulder")
	# the hooves are coloured by contact
	var on_ground: Array = lab.history.frames.filter(func(f: Dictionary) -> bool: return f.contact[0])
	if check(not on_ground.is_empty(), "the FL hoof touched the ground in the first 2 s"):
		lab.horse.apply(on_ground[-1])
		var hoof: MeshInstance3D = lab.horse.frames[lab.model.hoof[0]].get_child(0)
		check_eq((hoof.material_override as StandardMaterial3D).albedo_color, lab.horse.HOOF_GROUND, "FL hoof green on the ground")
	var n: int = lab.state.points
	var index := 14  # in the swing (trot duty ~0.4): the joint is free to follow
	var period: float = 1.0 / float(lab.state.stride_frequency)
	var actual := func(f: Dictionary) -> float: return dof.sign * float(f.q[dof.index])
	var target := func(f: Dictionary) -> float: return dof.sign * float(f.q_target[dof.index])
	var t0: float = lab.history.now()
	await _until(lab, t0 + 2.0 * period)
	var before := _frames_between(lab, t0, t0 + 2.0 * period)
	# drag the point up by 10° with the mouse, on the Curve edit panel
	var old: float = lab.state.curves.humerus[index]
	await _drag_point(lab, index, old + 10.0)
	check_near(lab.edit_plot.points()[index], old + 10.0, 0.3, "the dot follows the mouse")
	check(lab.edit_plot.selected == index, "the dragged point is the selected (green) one")
	var id: int = lab.sent_ids.get("set_point", -1)
	check(id > 0, "set_point sent on release")
	var applied := await _applied_at(lab, id)
	check(applied > 0.0, "the frame computed with the edit lists its id")
	check_near(float(lab.state.curves.humerus[index]), old + 10.0, 0.3, "the server's state has the new point")
	# within two cycles: skip one, measure the next (two cycles, for enough samples)
	var t1 := applied + period
	await _until(lab, t1 + 2.0 * period)
	var after := _frames_between(lab, t1, t1 + 2.0 * period)
	var phase := float(index) / n
	var rise_actual := _mean_near(after, phase, actual) - _mean_near(before, phase, actual)
	var rise_target := _mean_near(after, phase, target) - _mean_near(before, phase, target)
	print("test_lab: humerus point %d +10°: near phase %.2f the target rose %.1f°, the actual humerus %.1f°" % [index, phase, rise_target, rise_actual])
	check(rise_target > 3.0, "the target near phase %.2f rose (%.1f°)" % [phase, rise_target])
	check(rise_actual > 3.0, "the actual humerus near phase %.2f followed (%.1f°, target %.1f°)" % [phase, rise_actual, rise_target])
	check(not _any_fallen(after), "still on its feet")


## The shoulder, not the elbow: on this trot the FL elbow's spring is soft already and the joint
## rides its limit, so a softer one changes little.
func test_a_softer_shoulder_spring_makes_the_humerus_lag() -> void:
	var lab: Node = await _started_lab()
	if lab == null:
		return
	var dof := "FL_shoulder.flex"
	var i: int = lab.model.dofs.find(dof)
	var period: float = 1.0 / float(lab.state.stride_frequency)
	var k: float = lab.state.kd[dof][0]
	var t0: float = lab.history.now()
	await _until(lab, t0 + period)
	var lag_before := _lag(_frames_between(lab, t0, t0 + period), i)
	# through the Spring-dampers panel: its k spin box for the shoulder
	var spin: SpinBox = lab.kd_panel.rows[dof].k
	spin.value = k / 10.0
	var id: int = lab.sent_ids.get("set_kd", -1)
	check(id > 0, "set_kd sent from the panel")
	var applied := await _applied_at(lab, id)
	await frames(2)
	check_near(float(lab.state.kd[dof][0]), k / 10.0, 1e-6, "the state has the new k")
	var t1 := applied + period
	await _until(lab, t1 + period)
	var lag_after := _lag(_frames_between(lab, t1, t1 + period), i)
	print("test_lab: FL shoulder k %.0f -> %.0f: mean |target - actual| %.1f° -> %.1f°" % [k, k / 10.0, lag_before, lag_after])
	check(lag_after > 2.0 * lag_before, "mean |target - actual| of the shoulder grew: %.1f° -> %.1f°" % [lag_before, lag_after])


func test_a_left_turn_of_30_degrees() -> void:
	var lab: Node = await _started_lab()
	if lab == null:
		return
	var h0 := float(lab.history.latest().heading)
	lab.gait_panel.turn_by.value = 30.0
	_press_button(lab.gait_panel, "◀ Left")
	var id: int = lab.sent_ids.get("turn", -1)
	check(id > 0, "turn sent from the Gait panel")
	var applied := await _applied_at(lab, id)
	await _until(lab, applied + 3.0)  # the set-point moves at 30°/s: 1 s, then the servo settles
	var turned := wrapf(float(lab.history.latest().heading) - h0, -180.0, 180.0)
	print("test_lab: turn left 30°: heading changed by %.1f° in 3 s" % turned)
	check_near(turned, 30.0, 10.0, "heading change (deg)")
	check(not _any_fallen(_frames_between(lab, applied, applied + 3.0)), "no fall while turning")
	check_near(float(lab.state.heading_target), h0 + 30.0, 10.0, "heading target")


func test_score_and_save_the_edited_motion() -> void:
	var lab: Node = await _started_lab()
	if lab == null:
		return
	# the Score panel: running… until score_result, then the fitness and its components
	lab.score_panel.score.pressed.emit()
	check_eq(lab.score_panel.result.text, "running…", "while the server scores")
	var t_score := Time.get_ticks_msec()
	while lab.last_score.is_empty() and Time.get_ticks_msec() - t_score < 8000:
		await frames(1)
	if check(not lab.last_score.is_empty(), "score_result (last error: %s)" % lab.last_error):
		check(lab.score_panel.result.text.begins_with("fitness "), "shown: %s" % lab.score_panel.result.text)
		check(not lab.score_panel.running and not lab.score_panel.score.disabled, "ready for another")
	var old: float = lab.state.curves.humerus[14]
	lab.edit_plot.drag_point(14, old + 10.0)
	await _applied_at(lab, lab.sent_ids.set_point)
	# the Curve edit panel's shift buttons: the whole curve down 5°, then up 1° (one set_curve each)
	await frames(2)
	var points: Array = lab.state.curves.humerus.duplicate()
	_press_button(lab.edit_plot, "−5°")
	_press_button(lab.edit_plot, "+1°")
	var shift_id: int = lab.sent_ids.get("set_curve", -1)
	check(shift_id > 0, "set_curve sent by the shift buttons")
	await _applied_at(lab, shift_id)
	await frames(2)
	var moved: Array = lab.state.curves.humerus
	var off := 0.0
	for i in points.size():
		off = maxf(off, absf(float(moved[i]) - (float(points[i]) - 4.0)))
	check(off < 0.02, "every humerus point 4° lower (largest miss %.3f°)" % off)
	lab.save_panel.name_field.text = "test-lab"
	_press_button(lab.save_panel, "Save")
	var t0 := Time.get_ticks_msec()
	while lab.last_saved.is_empty() and lab.last_error == "" and Time.get_ticks_msec() - t0 < 5000:
		await frames(1)
	var saved: Dictionary = lab.last_saved
	check(not saved.is_empty(), "saved reply (last error: %s)" % lab.last_error)
	if saved.is_empty():
		return
	for key in ["gait_file", "kd_file", "lab_file"]:
		check(FileAccess.file_exists(saved[key]), "%s written: %s" % [key, saved[key]])
	check(str(saved.gait_file).ends_with("test-lab.gait"), "gait file name")
	check(str(saved.command).begins_with("muybridge simulate ") and str(saved.command).contains(saved.gait_file)
		and str(saved.command).contains(saved.kd_file), "command: %s" % saved.command)
	check_eq(lab.save_panel.command, saved.command, "the panel has the command (Copy)")
	check(lab.save_panel.result.text.begins_with("muybridge simulate test-lab.gait --kd test-lab.kd"), "shown: %s" % lab.save_panel.result.text)
	print("test_lab: saved; reproduce with: %s" % saved.command)
	# the Lab's score of the saved (edited) motion, and `muybridge simulate` of the saved files:
	# the same within 1 % (the Lab scores with simulate's batch physics, so in fact equal)
	lab.last_score = {}
	lab.score_panel.score.pressed.emit()
	var t_rescore := Time.get_ticks_msec()
	while lab.last_score.is_empty() and Time.get_ticks_msec() - t_rescore < 15000:
		await frames(1)
	if not check(not lab.last_score.is_empty(), "score of the edited motion"):
		return
	var words: PackedStringArray = str(saved.command).split(" ", false)
	var args: PackedStringArray = words.slice(1)  # drop "muybridge": the executable is the Lab's
	args.append("--json")
	var out := []
	var code := OS.execute(LabService.executable(), args, out, true)
	if not check_eq(code, 0, "muybridge simulate ran (%s)" % "".join(out).right(300)):
		return
	var text := "".join(out)
	var simulated: Variant = JSON.parse_string(text.substr(text.find("{")))
	if not check(simulated is Dictionary, "simulate --json gave JSON"):
		return
	var lab_fitness := float(lab.last_score.fitness)
	var sim_fitness := float(simulated.fitness)
	print("test_lab: Lab score %.6f, muybridge simulate %.6f" % [lab_fitness, sim_fitness])
	check(absf(sim_fitness - lab_fitness) <= 0.01 * absf(lab_fitness),
		"simulate reproduces the Lab's score within 1 %% (%.6f vs %.6f)" % [sim_fitness, lab_fitness])


## The seed trot (the server's default) rises too high at 1.6 s and falls at 3.4 s: the status
## line says what the run scores as from the first limit crossed, FALLEN while it is down, and
## Reset clears both.
func test_status_line_shows_fallen_and_what_the_run_scores_as_until_reset() -> void:
	var lab: Node = await _started_lab(PackedStringArray())
	if lab == null:
		return
	var text := func() -> String: return lab.status._text.get_parsed_text()
	var t0 := Time.get_ticks_msec()
	while not lab.history.latest().fallen and Time.get_ticks_msec() - t0 < 8000:
		await frames(1)
	var f: Dictionary = lab.history.latest()
	if not check(f.fallen and f.invalid is String, "the seed trot fell (t %.1f s, invalid %s)" % [float(f.t), f.invalid]):
		return
	await frames(2)
	print("test_lab: seed trot at t %.1f s: %s" % [float(f.t), text.call()])
	check(text.call().contains("FALLEN: press Reset"), "fallen shown: %s" % text.call())
	check(text.call().contains("this run scores as: %s" % str(f.invalid).replace("_", " ")), "invalid shown: %s" % text.call())
	lab.gait_panel.reset.pressed.emit()
	var id: int = lab.sent_ids.get("reset", -1)
	var applied := await _applied_at(lab, id)
	check(applied >= 0.0, "the reset was applied")
	await frames(3)
	check(not lab.history.latest().fallen and lab.history.latest().invalid == null, "the server cleared both")
	check(not text.call().contains("FALLEN") and not text.call().contains("scores as"), "both gone: %s" % text.call())


## CMA mode (thesis §7.1) on a hind limb: on trot-fr075 the fore hooves never reach the ground
## with the trunk held still, so the fore components of the score are at their cap and only a
## hind edit moves it.
func test_cma_mode_edits_a_hind_feature_and_rescores() -> void:
	var lab: Node = await _started_lab()
	if lab == null:
		return
	lab.select_limb("HL")
	lab.screen.mode_buttons["CMA"].pressed.emit()
	var id: int = lab.sent_ids.get("cma", -1)
	check(id > 0, "cma sent from the top bar's switch")
	var t0 := Time.get_ticks_msec()
	while (not lab.cma_mode or lab.last_cma_result.is_empty() or lab.cma_track.trail.size() < 30) \
			and Time.get_ticks_msec() - t0 < 6000:
		await frames(1)
	if not check(lab.cma_mode and lab.state.cma is Dictionary, "CMA mode on (last error: %s)" % lab.last_error):
		return
	check_eq(str(lab.state.cma.limb), "HL", "the server's CMA limb")
	check(not lab.last_cma_result.is_empty(), "a cma_result came")
	check(lab.cma_track.trail.size() >= 30, "cma frames came (%d)" % lab.cma_track.trail.size())
	check(not lab.horse.visible and lab.cma_horse.visible, "the physics horse hidden, the CMA horse shown")
	check(lab.panels["CMA curves"].visible and lab.panels["CMA score"].visible and lab.panels["Hoof path"].visible,
		"the CMA panels shown")
	check(not lab.panels["Motion curve"].visible and not lab.panels["Spring-dampers"].visible, "the MDDE's hidden")
	check_eq(Array(lab.cma_curves.names), ["femur", "tibia", "metatarsus", "hind_pastern"], "the HL bone curves, hip down")
	# the kinematic horse: the trunk stays put, the indicator runs at the limb's phase
	var root: int = lab.model.root
	var a: Array = lab.cma_frame.bones[root]
	await frames(10)
	var b: Array = lab.cma_frame.bones[root]
	check(lab.cma_frame.t > 0.0 and absf(float(a[0]) - float(b[0])) < 1e-6 and absf(float(a[2]) - float(b[2])) < 1e-6,
		"the trunk is still")
	check_near(lab.cma_curves.phase, float(lab.cma_frame.phase[2]), 1e-9, "the cycle indicator at the HL phase")
	# the curve drawn is the server's string, evaluated here
	var tibia_text: String = lab.state.cma.curves.tibia
	check_eq(lab.cma_curves.curves.tibia.to_text(), tibia_text, "the tibia as the server has it")
	# a hind feature: the tibia's MAX in late stance, lowered 5° with the keys
	var score0 := float(lab.last_cma_result.score)
	var plot: Control = lab.cma_curves
	plot.select("tibia", _feature_near(plot.curves.tibia, 0.58))
	var before: Vector2 = plot.feature_point()
	check(plot.curve().feature_text(plot.feature()).begins_with("MAX"), "a MAX: %s" % plot.selection_text())
	plot.grab_focus()
	await _key(KEY_DOWN, true)
	var edit_id: int = lab.sent_ids.get("cma_set_curve", -1)
	check(edit_id > 0, "Shift+Down sent cma_set_curve")
	t0 = Time.get_ticks_msec()
	while int(lab.last_cma_result.get("id", -1)) != edit_id and Time.get_ticks_msec() - t0 < 5000:
		await frames(1)
	check_eq(int(lab.last_cma_result.get("id", -1)), edit_id, "the cma_result of the edit")
	var score1 := float(lab.last_cma_result.score)
	print("test_lab: CMA HL, tibia %s lowered 5°: score %.2f -> %.2f" % [_text(before), score0, score1])
	check(absf(score1 - score0) > 1.0, "the CMA score moved: %.2f -> %.2f" % [score0, score1])
	check(str(lab.state.cma.curves.tibia).contains("MAX %s %s" % [Piecewise.num(before.y - 5.0), Piecewise.num(before.x)]),
		"the server has the lowered MAX: %s" % lab.state.cma.curves.tibia)
	check(lab.cma_score.updates >= 2, "the score panel shows each result")
	# Shift+Right moves the feature on by 0.01
	await _key(KEY_RIGHT, true)
	check_near(plot.feature_point().x, before.x + 0.01, 1e-5, "Shift+Right: position")
	edit_id = lab.sent_ids.get("cma_set_curve", -1)
	t0 = Time.get_ticks_msec()
	while int(lab.last_cma_result.get("id", -1)) != edit_id and Time.get_ticks_msec() - t0 < 5000:
		await frames(1)
	await frames(2)
	# the mouse: press on a femur dot and drag it down and to the right (value and position)
	var femur_k := _feature_near(plot.curves.femur, 0.3)
	var femur_at: Vector2 = plot.curves.femur.feature_point(plot.curves.femur.features()[femur_k])
	var rect: Rect2 = plot.strips().femur
	var dot: Vector2 = plot.knot_px("femur", rect, femur_at)
	var origin: Vector2 = plot.get_global_rect().position
	var ids_before: int = lab.sent_ids.get("cma_set_curve", -1)
	_mouse_button(origin + dot, true)
	await frames(1)
	for k in range(1, 6):
		_mouse_motion(origin + dot + Vector2(2.0 * k, 2.0 * k))
		await frames(1)
	_mouse_button(origin + dot + Vector2(10, 10), false)
	await frames(1)
	var femur_now: Vector2 = plot.curves.femur.feature_point(plot.curves.femur.features()[femur_k])
	print("test_lab: CMA femur feature dragged with the mouse: %s -> %s" % [_text(femur_at), _text(femur_now)])
	check_eq(plot.selected_curve, "femur", "the pressed dot's curve is selected")
	check(femur_now.y < femur_at.y and femur_now.x > femur_at.x,
		"dragged down and on: %s -> %s" % [_text(femur_at), _text(femur_now)])
	check(int(lab.sent_ids.get("cma_set_curve", -1)) > ids_before, "the drag sent the curve")
	edit_id = lab.sent_ids.get("cma_set_curve", -1)
	t0 = Time.get_ticks_msec()
	while int(lab.last_cma_result.get("id", -1)) != edit_id and Time.get_ticks_msec() - t0 < 5000:
		await frames(1)
	await frames(2)
	check(str(lab.state.cma.curves.femur).contains("%s %s" % [Piecewise.num(femur_now.y), Piecewise.num(femur_now.x)]),
		"the server has the dragged femur feature: %s" % lab.state.cma.curves.femur)
	plot.select("tibia")
	await frames(1)
	# an invalid curve typed in: the server's error names the column, the last good curve stays
	var good: String = lab.state.cma.curves.tibia
	check(good.contains("MAX %s %s" % [Piecewise.num(before.y - 5.0), Piecewise.num(before.x + 0.01)]), "moved on: %s" % good)
	lab.cma_panel.text.text = "START 0 MIN 10 0.5 END"
	_press_button(lab.cma_panel, "Send")
	t0 = Time.get_ticks_msec()
	while lab.last_cma_error == "" and Time.get_ticks_msec() - t0 < 3000:
		await frames(1)
	print("test_lab: CMA refused: %s" % lab.last_cma_error)
	check(lab.last_cma_error.contains("column"), "the server's error names the column: %s" % lab.last_cma_error)
	check(lab.cma_panel.error.text.contains(lab.last_cma_error), "shown: %s" % lab.cma_panel.error.text)
	check_eq(str(lab.state.cma.curves.tibia), good, "the server kept the last good curve")
	check_eq(plot.curves.tibia.to_text(), good, "so does the plot")
	# Apply to physics: the piecewise curves drive the physics horse
	_press_button(lab.cma_panel, "Apply to physics")
	t0 = Time.get_ticks_msec()
	while not lab.state.get("exact", false) and Time.get_ticks_msec() - t0 < 3000:
		await frames(1)
	check(lab.state.get("exact", false), "state.exact after cma_apply")
	# back to the MDDE
	lab.screen.mode_buttons["MDDE"].pressed.emit()
	t0 = Time.get_ticks_msec()
	while lab.cma_mode and Time.get_ticks_msec() - t0 < 3000:
		await frames(1)
	check(not lab.cma_mode and lab.state.cma == null, "CMA mode off")
	check(lab.horse.visible and not lab.cma_horse.visible, "the physics horse back")
	check(lab.panels["Motion curve"].visible and not lab.panels["CMA curves"].visible, "the MDDE panels back")


## Evolve from here, small (population 4, 1 generation: ~10 s): reachable from the Panels menu,
## the evolved horse beside the hand-made one, progress shown, Adopt and Discard.
func test_evolve_from_here_beside_the_hand_made_horse() -> void:
	var lab: Node = await _started_lab()
	if lab == null:
		return
	var popup: PopupMenu = lab.screen._panel_menu.get_popup()
	for i in popup.item_count:
		if popup.get_item_text(i) == "Evolve":
			popup.id_pressed.emit(popup.get_item_id(i))
	check(lab.panels["Evolve"].visible, "Evolve shown from the Panels menu")
	var panel: VBoxContainer = lab.evolve_panel
	panel.population.value = 4
	panel.generations.value = 1
	_press_button(panel, "Evolve")
	var t0 := Time.get_ticks_msec()
	while not panel.progress.text.begins_with("generation") and Time.get_ticks_msec() - t0 < 15000:
		await frames(1)
	check(panel.progress.text.begins_with("generation"), "progress shown: %s (%s)" % [panel.progress.text, lab.last_error])
	await frames(3)
	if check(lab.ghost.visible, "the evolved horse is shown"):
		var gap: Vector3 = lab.ghost.trunk_position() - lab.horse.trunk_position()
		print("test_lab: evolved horse %.2f m beside the hand-made one" % Vector2(gap.x, gap.z).length())
		check_near(Vector2(gap.x, gap.z).length(), 1.4, 0.05, "beside it (m)")
	var done := [{}]
	lab.client.evolve_done.connect(func(m: Dictionary) -> void: done[0] = m)
	while done[0].is_empty() and Time.get_ticks_msec() - t0 < 40000:
		await frames(1)
	if not check(not done[0].is_empty(), "evolve_done (%s)" % lab.last_error):
		return
	await frames(3)
	print("test_lab: evolve 4 x 1: %s" % panel.result.text)
	check(panel.result.text.begins_with("done: fitness "), "result: %s" % panel.result.text)
	check(not panel.adopt.disabled, "Adopt enabled once done")
	_press_button(panel, "Adopt")
	t0 = Time.get_ticks_msec()
	while (lab.state.get("evolved", true) or not lab.state.get("exact", false)) and Time.get_ticks_msec() - t0 < 3000:
		await frames(1)
	check(lab.state.exact and not lab.state.evolved, "adopted: exact, no evolved horse")
	await frames(2)
	check(not lab.ghost.visible, "the evolved horse gone")
	# a second run, discarded while it runs
	_press_button(panel, "Evolve")
	t0 = Time.get_ticks_msec()
	while not lab.state.get("evolved", false) and Time.get_ticks_msec() - t0 < 3000:
		await frames(1)
	check(lab.state.evolved and lab.state.evolving, "a second run")
	_press_button(panel, "Discard")
	t0 = Time.get_ticks_msec()
	while lab.state.get("evolved", true) and Time.get_ticks_msec() - t0 < 3000:
		await frames(1)
	check(not lab.state.evolved, "discarded")
	await frames(2)
	check(not lab.ghost.visible, "the evolved horse gone again")


# ---- helpers -------------------------------------------------------------------------------

## The headless window is 64 × 64 px: give the Lab the project's 1280 × 720 to lay out in.
func _window_size(lab: Control) -> void:
	lab.set_anchors_preset(Control.PRESET_TOP_LEFT)
	lab.size = Vector2(1280, 720)


func _restore_env(old: String) -> void:
	if old == "":
		OS.unset_environment("MUYBRIDGE_LAB_CMD")
	else:
		OS.set_environment("MUYBRIDGE_LAB_CMD", old)


func _key(code: Key, shift: bool = false) -> void:
	for pressed in [true, false]:
		var ev := InputEventKey.new()
		ev.keycode = code
		ev.physical_keycode = code
		ev.shift_pressed = shift
		ev.pressed = pressed
		Input.parse_input_event(ev)
		await frames(1)


func _new_lab(serve_args: PackedStringArray = SERVE_ARGS) -> Node:
	var lab: Node = load(LAB).instantiate()
	lab.reuse_running = false
	lab.info_path = "user://lab/test-server.json"
	lab.save_dir = ProjectSettings.globalize_path("user://lab/test-saves")
	lab.startup_timeout_s = START_TIMEOUT_MS / 1000.0
	lab.server_args = serve_args
	return lab


## The Lab with its own server (running SERVE_ARGS, or `serve_args`), connected, trotting for
## 2 s of simulation; null (skipped or failed) when that cannot be had.
func _started_lab(serve_args: PackedStringArray = SERVE_ARGS) -> Node:
	if not FileAccess.file_exists(LabService.executable()):
		skip("the Python side is not set up (%s missing: make setup)" % LabService.executable())
		return null
	var lab := _new_lab(serve_args)
	add_child(lab)
	_window_size(lab)
	var t0 := Time.get_ticks_msec()
	while not lab.is_ready() and lab.fatal == "" and Time.get_ticks_msec() - t0 < START_TIMEOUT_MS + 2000:
		await frames(1)
	if not check(lab.is_ready(), "the Lab started its server and connected (%s)" % lab.fatal):
		return null
	check_eq(lab.state.gait, "trot", "the default motion is a trot")
	check(lab.get_node("Service").pid > 0, "the Lab started the server itself")
	await _until(lab, 2.0)
	check(not lab.history.latest().fallen, "standing after 2 s")
	return lab


## Waits until the simulation time reaches `t` (at most 8 s of wall time).
func _until(lab: Node, t: float) -> void:
	var t0 := Time.get_ticks_msec()
	while lab.history.now() < t and Time.get_ticks_msec() - t0 < 8000:
		await frames(1)


## The simulation time of the frame that lists `id` as applied (-1 if none within 3 s).
func _applied_at(lab: Node, id: int) -> float:
	var t0 := Time.get_ticks_msec()
	while Time.get_ticks_msec() - t0 < 3000:
		for f in lab.history.frames:
			if (f.applied as Array).has(float(id)) or (f.applied as Array).has(id):
				return float(f.t)
		await frames(1)
	return -1.0


func _frames_between(lab: Node, t0: float, t1: float) -> Array:
	return lab.history.frames.filter(func(f: Dictionary) -> bool: return float(f.t) >= t0 and float(f.t) <= t1)


## Mean of `value` over the frames whose FL phase lies within ±0.05 of `phase`.
func _mean_near(frames_list: Array, phase: float, value: Callable) -> float:
	var total := 0.0
	var n := 0
	for f in frames_list:
		var p := float(f.phase[0])
		if p >= 0.0 and absf(wrapf(p - phase, -0.5, 0.5)) <= 0.05:
			total += value.call(f)
			n += 1
	check(n >= 4, "enough frames near phase %.2f (%d)" % [phase, n])
	return total / maxi(n, 1)


func _lag(frames_list: Array, i: int) -> float:
	var total := 0.0
	for f in frames_list:
		total += absf(float(f.q_target[i]) - float(f.q[i]))
	return total / maxi(frames_list.size(), 1)


func _any_fallen(frames_list: Array) -> bool:
	return frames_list.any(func(f: Dictionary) -> bool: return f.fallen)


## Drags data point `index` of the Curve edit panel to `value` with the mouse: press on the
## dot, move in steps, release.
func _drag_point(lab: Node, index: int, value: float) -> void:
	var plot: Control = lab.edit_plot
	var rect: Rect2 = plot._plot_rect()
	var r: Vector2 = plot._range
	var at: Vector2 = plot._point_px(rect, index)
	var to := Vector2(at.x, plot.to_y(rect, value, r.x, r.y))
	var origin := plot.get_global_rect().position
	_mouse_button(origin + at, true)
	await frames(1)
	for k in range(1, 6):
		_mouse_motion(origin + at.lerp(to, k / 5.0))
		await frames(1)
	_mouse_button(origin + to, false)
	await frames(1)


func _mouse_button(at: Vector2, pressed: bool) -> void:
	var ev := InputEventMouseButton.new()
	ev.button_index = MOUSE_BUTTON_LEFT
	ev.pressed = pressed
	ev.button_mask = MOUSE_BUTTON_MASK_LEFT if pressed else 0
	ev.position = at
	ev.global_position = at
	Input.parse_input_event(ev)


func _mouse_motion(at: Vector2, relative: Vector2 = Vector2.ZERO) -> void:
	var ev := InputEventMouseMotion.new()
	ev.relative = relative
	ev.button_mask = MOUSE_BUTTON_MASK_LEFT
	ev.position = at
	ev.global_position = at
	Input.parse_input_event(ev)


## The feature of a piecewise curve nearest phase `at`.
func _feature_near(c: RefCounted, at: float) -> int:
	var features: Array = c.features()
	var best := 0
	for k in features.size():
		if absf(c.feature_point(features[k]).x - at) < absf(c.feature_point(features[best]).x - at):
			best = k
	return best


func _text(p: Vector2) -> String:
	return "%s at %s" % [Piecewise.num(p.y), Piecewise.num(p.x)]


func _press_button(panel: Node, text: String) -> void:
	for b in panel.find_children("*", "Button", true, false):
		if (b as Button).text == text:
			(b as Button).pressed.emit()
			return
	fail("no button '%s'" % text)
