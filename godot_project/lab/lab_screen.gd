## The Lab's screen (thesis Fig 7.5/7.6: the animation, the visualisations, the interface): a
## top bar (Panels menu, viewpoints, curve and limb selection), the control panels on the left,
## the 3D view in the middle above the motion curve plots, the limb and hoof plots on the right,
## the status line below, and a message box for a Lab that cannot run. It only builds and
## lays out; scenes/lab.gd connects it to the server. A panel hidden from the Panels menu
## takes its column with it when the column is left empty, so the 3D view gets the room.
## Two modes (the top bar's MDDE / CMA switch): the MDDE's panels, or the CMA's (thesis §7.1:
## the CMA controls, its bone curves under the 3D view, the hoof path and the CMA score on the
## right); the Gait panel belongs to both. The Panels menu lists every panel; those of the
## other mode are greyed out there.
extends Control

const HorseView := preload("res://lab/horse_view.gd")
const LabStage := preload("res://lab/lab_stage.gd")
const LabCamera := preload("res://lab/lab_camera.gd")
const GaitPanel := preload("res://lab/panels/gait_panel.gd")
const KdPanel := preload("res://lab/panels/kd_panel.gd")
const ScorePanel := preload("res://lab/panels/score_panel.gd")
const SavePanel := preload("res://lab/panels/save_panel.gd")
const EvolvePanel := preload("res://lab/panels/evolve_panel.gd")
const StatusLine := preload("res://lab/panels/status_line.gd")
const MotionCurvePlot := preload("res://lab/panels/motion_curve_plot.gd")
const CurveEditPlot := preload("res://lab/panels/curve_edit_plot.gd")
const LimbPlot := preload("res://lab/panels/limb_plot.gd")
const HoofTimingPlot := preload("res://lab/panels/hoof_timing_plot.gd")
const CmaPanel := preload("res://lab/panels/cma_panel.gd")
const CmaCurvesPlot := preload("res://lab/panels/cma_curves_plot.gd")
const CmaScorePlot := preload("res://lab/panels/cma_score_plot.gd")
const CmaPathPlot := preload("res://lab/panels/cma_path_plot.gd")
const CmaOverlay := preload("res://lab/cma_overlay.gd")
const MODES: PackedStringArray = ["MDDE", "CMA"]
## the panels of CMA mode, and those of both modes; every other one is the MDDE's
const CMA_PANELS: PackedStringArray = ["CMA", "CMA curves", "Hoof path", "CMA score"]
const BOTH_MODES: PackedStringArray = ["Gait"]
## the evolved horse is drawn this far to the right of the hand-made one (Godot frame: +X is the
## right of a horse at heading 0; turned with the heading), so that both are seen
const EVOLVED_OFFSET := Vector3(1.4, 0.0, 0.0)
const LIMBS: PackedStringArray = ["FL", "FR", "HL", "HR"]
const FONT_SIZE := 14
## off until asked for from the Panels menu: not one of the MDDE's, and no room in 720 px
const HIDDEN_AT_START: PackedStringArray = ["Evolve"]

signal request(msg: Dictionary)  ## a control panel wants this message sent
signal curve_selected(curve: String)
signal limb_selected(limb: String)
signal retry  ## the message box's "Try again"
signal mode_selected(mode: String)  ## the MDDE / CMA switch was pressed

var horse: Node3D
var ghost: Node3D  ## the evolve-from-here horse
var cma_horse: Node3D  ## CMA mode's kinematic horse (frames with "horse": "cma")
var cma_overlay: MeshInstance3D  ## its hoof trail and cycle boxes
var camera: Camera3D
var stage: Node3D
var panels := {}  ## title -> the panel (a PanelContainer)
var gait_panel: VBoxContainer
var kd_panel: VBoxContainer
var score_panel: VBoxContainer
var save_panel: VBoxContainer
var evolve_panel: VBoxContainer
var status: PanelContainer
var motion_plot: Control
var edit_plot: Control
var limb_plots: Array[Control] = []
var timing_plot: Control
var cma_panel: VBoxContainer
var cma_curves: Control
var cma_score: Control
var cma_path: Control
var plots: Array[Control] = []
var mode := "MDDE"
var mode_buttons := {}  ## mode -> Button
var curve_option: OptionButton
var limb_option: OptionButton
var message: PanelContainer
var message_label: Label
var _columns: Array[Control] = []
var _panel_menu: MenuButton
var _wanted := {}  ## title -> shown when its mode is on (the Panels menu's check)
var _bottom: HBoxContainer


func _init() -> void:
	set_anchors_and_offsets_preset(Control.PRESET_FULL_RECT)
	theme = _theme(FONT_SIZE)
	_build()


func show_message(text: String) -> void:
	message_label.text = text
	message.visible = text != ""


func set_panel_visible(title: String, on: bool) -> void:
	_wanted[title] = on
	_refresh_panels()


## MDDE or CMA: which panels are shown (the 3D view's horses are scenes/lab.gd's).
func set_mode(m: String) -> void:
	mode = m
	for k in mode_buttons:
		(mode_buttons[k] as Button).set_pressed_no_signal(k == m)
	_bottom.custom_minimum_size.y = 330 if m == "CMA" else 214
	_refresh_panels()


func panel_mode(title: String) -> String:
	if title in BOTH_MODES:
		return "both"
	return "CMA" if title in CMA_PANELS else "MDDE"


func _refresh_panels() -> void:
	var popup := _panel_menu.get_popup()
	for title in panels:
		var in_mode := panel_mode(title) in ["both", mode]
		(panels[title] as Control).visible = _wanted.get(title, true) and in_mode
		for i in popup.item_count:
			if popup.get_item_text(i) == title:
				popup.set_item_checked(i, _wanted.get(title, true))
				popup.set_item_disabled(i, not in_mode)
	for column in _columns:
		var inner: Node = column.get_child(0) if column is ScrollContainer else column
		column.visible = inner.get_children().any(func(c: Node) -> bool: return c is Control and c.visible)


func _build() -> void:
	var layout := VBoxContainer.new()
	layout.set_anchors_and_offsets_preset(Control.PRESET_FULL_RECT)
	layout.add_theme_constant_override("separation", 0)
	add_child(layout)
	layout.add_child(_top_bar())
	var middle := HBoxContainer.new()
	middle.size_flags_vertical = Control.SIZE_EXPAND_FILL
	middle.add_theme_constant_override("separation", 2)
	layout.add_child(middle)
	# left: the controls, scrolling when the window is short
	var left_scroll := ScrollContainer.new()
	left_scroll.custom_minimum_size.x = 330
	left_scroll.horizontal_scroll_mode = ScrollContainer.SCROLL_MODE_DISABLED
	left_scroll.theme = _theme(FONT_SIZE - 1)  # the controls a notch smaller: all four panels fit 720 px
	var left := VBoxContainer.new()
	left.size_flags_horizontal = Control.SIZE_EXPAND_FILL
	left_scroll.add_child(left)
	middle.add_child(left_scroll)
	gait_panel = GaitPanel.new()
	kd_panel = KdPanel.new()
	score_panel = ScorePanel.new()
	save_panel = SavePanel.new()
	evolve_panel = EvolvePanel.new()
	cma_panel = CmaPanel.new()
	for p in [gait_panel, kd_panel, score_panel, save_panel, evolve_panel, cma_panel]:
		p.request.connect(request.emit)
	left.add_child(_panel("CMA", cma_panel))
	left.add_child(_panel("Gait", gait_panel, true, [gait_panel.reset, gait_panel.pause]))
	left.add_child(_panel("Spring-dampers", kd_panel))
	left.add_child(_panel("Score", score_panel, true, [score_panel.score]))
	left.add_child(_panel("Save / Load", save_panel))
	left.add_child(_panel("Evolve", evolve_panel))
	# centre: the 3D view above the motion curve plots
	var centre := VBoxContainer.new()
	centre.size_flags_horizontal = Control.SIZE_EXPAND_FILL
	centre.add_theme_constant_override("separation", 2)
	middle.add_child(centre)
	centre.add_child(_view())
	var bottom := HBoxContainer.new()
	bottom.custom_minimum_size.y = 214
	bottom.add_theme_constant_override("separation", 2)
	centre.add_child(bottom)
	_bottom = bottom
	motion_plot = MotionCurvePlot.new()
	edit_plot = CurveEditPlot.new()
	cma_curves = CmaCurvesPlot.new()
	bottom.add_child(_panel("Motion curve", motion_plot, false))
	bottom.add_child(_panel("Curve edit", edit_plot, false))
	bottom.add_child(_panel("CMA curves", cma_curves, false))
	# right: the limb and hoof visualisations
	var right := VBoxContainer.new()
	right.custom_minimum_size.x = 320
	right.add_theme_constant_override("separation", 2)
	middle.add_child(right)
	for mode in ["reach", "lateral", "lift"]:
		var plot := LimbPlot.new()
		plot.mode = mode
		limb_plots.append(plot)
		var titles := {"reach": "Limb reach", "lateral": "Lateral motion", "lift": "Hoof lift"}
		right.add_child(_panel(titles[mode], plot, false))
	timing_plot = HoofTimingPlot.new()
	right.add_child(_panel("Hoof timing", timing_plot, false))
	cma_path = CmaPathPlot.new()
	right.add_child(_panel("Hoof path", cma_path, false))
	cma_score = CmaScorePlot.new()
	right.add_child(_panel("CMA score", cma_score, false))
	plots.assign([motion_plot, edit_plot] + limb_plots + [timing_plot, cma_curves, cma_path, cma_score])
	for p in plots:
		p.size_flags_horizontal = Control.SIZE_EXPAND_FILL
		p.size_flags_vertical = Control.SIZE_EXPAND_FILL
	_columns.assign([left_scroll, bottom, right])
	status = StatusLine.new()
	layout.add_child(status)
	message = _message_box()
	add_child(message)
	for title in panels:
		_panel_menu.get_popup().add_check_item(title)
	for title in panels:
		_wanted[title] = not title in HIDDEN_AT_START
	set_mode("MDDE")


func _top_bar() -> Control:
	var bar := PanelContainer.new()
	var row := HBoxContainer.new()
	row.add_theme_constant_override("separation", 6)
	bar.add_child(row)
	var title := Label.new()
	title.text = "Motion Lab"
	title.add_theme_font_size_override("font_size", 16)
	row.add_child(title)
	var group := ButtonGroup.new()
	for m in MODES:
		var b := Button.new()
		b.text = m
		b.toggle_mode = true
		b.button_group = group
		b.focus_mode = Control.FOCUS_NONE
		b.tooltip_text = "the physics horse and its panels (thesis §7.2)" if m == "MDDE" \
			else "one limb, kinematic, its piecewise curves edited live (thesis §7.1)"
		b.pressed.connect(func() -> void: mode_selected.emit(m))
		mode_buttons[m] = b
		row.add_child(b)
	_panel_menu = MenuButton.new()
	_panel_menu.text = "Panels ▾"
	_panel_menu.flat = false
	_panel_menu.get_popup().hide_on_checkable_item_selection = false
	_panel_menu.get_popup().id_pressed.connect(_on_panel_toggled)
	row.add_child(_panel_menu)
	row.add_child(VSeparator.new())
	row.add_child(_bar_label("View"))
	for i in LabCamera.VIEWS.size():
		var b := Button.new()
		b.text = "%d %s" % [i + 1, LabCamera.VIEWS[i].name]
		b.tooltip_text = "key %d; drag in the view to orbit, wheel to zoom" % (i + 1)
		b.focus_mode = Control.FOCUS_NONE
		b.pressed.connect(func() -> void: camera.set_view(i))
		row.add_child(b)
	row.add_child(VSeparator.new())
	row.add_child(_bar_label("Curve"))
	curve_option = OptionButton.new()
	curve_option.custom_minimum_size.x = 130
	curve_option.item_selected.connect(func(i: int) -> void: curve_selected.emit(curve_option.get_item_text(i)))
	row.add_child(curve_option)
	row.add_child(_bar_label("Limb"))
	limb_option = OptionButton.new()
	for l in LIMBS:
		limb_option.add_item(l)
	limb_option.item_selected.connect(func(i: int) -> void: limb_selected.emit(LIMBS[i]))
	row.add_child(limb_option)
	return bar


func _bar_label(text: String) -> Label:
	var l := Label.new()
	l.text = text
	l.add_theme_color_override("font_color", Color(0.7, 0.72, 0.75))
	return l


func _view() -> Control:
	var container := SubViewportContainer.new()
	container.stretch = true
	container.size_flags_vertical = Control.SIZE_EXPAND_FILL
	container.size_flags_horizontal = Control.SIZE_EXPAND_FILL
	var viewport := SubViewport.new()
	viewport.name = "View"
	viewport.msaa_3d = Viewport.MSAA_2X
	viewport.handle_input_locally = true
	container.add_child(viewport)
	stage = LabStage.new()
	stage.name = "Stage"
	viewport.add_child(stage)
	horse = HorseView.new()
	horse.name = "Horse"
	viewport.add_child(horse)
	ghost = HorseView.new()
	ghost.name = "Evolved"
	ghost.ghost = true
	ghost.visible = false
	viewport.add_child(ghost)
	cma_horse = HorseView.new()
	cma_horse.name = "CmaHorse"
	cma_horse.focus = true
	cma_horse.visible = false
	viewport.add_child(cma_horse)
	cma_overlay = CmaOverlay.new()
	cma_overlay.name = "CmaTrail"
	cma_overlay.visible = false
	viewport.add_child(cma_overlay)
	camera = LabCamera.new()
	camera.name = "Camera"
	camera.current = true
	camera.fov = 50.0
	viewport.add_child(camera)
	return container


## A panel: a titled box (controls; `extras` go at the right of the title) or a plain one
## (plots draw their own title).
func _panel(title: String, content: Control, titled: bool = true, extras: Array = []) -> PanelContainer:
	var box := PanelContainer.new()
	box.name = title.replace(" ", "").replace("/", "")
	box.size_flags_horizontal = Control.SIZE_EXPAND_FILL
	if titled:
		var v := VBoxContainer.new()
		var head := Label.new()
		head.text = title
		head.add_theme_font_size_override("font_size", 15)
		head.add_theme_color_override("font_color", Color(1.0, 0.85, 0.55))
		head.size_flags_horizontal = Control.SIZE_EXPAND_FILL
		var head_row := HBoxContainer.new()
		head_row.add_child(head)
		for e in extras:
			head_row.add_child(e)
		v.add_child(head_row)
		v.add_child(content)
		box.add_child(v)
	else:
		box.size_flags_vertical = Control.SIZE_EXPAND_FILL
		box.add_child(content)
	panels[title] = box
	return box


func _message_box() -> PanelContainer:
	var box := PanelContainer.new()
	box.set_anchors_and_offsets_preset(Control.PRESET_CENTER)
	box.grow_horizontal = Control.GROW_DIRECTION_BOTH
	box.grow_vertical = Control.GROW_DIRECTION_BOTH
	box.custom_minimum_size = Vector2(560, 0)
	var v := VBoxContainer.new()
	box.add_child(v)
	message_label = Label.new()
	message_label.autowrap_mode = TextServer.AUTOWRAP_WORD_SMART
	message_label.add_theme_font_size_override("font_size", 17)
	message_label.add_theme_color_override("font_color", Color(1.0, 0.75, 0.5))
	v.add_child(message_label)
	var again := Button.new()
	again.text = "Try again"
	again.pressed.connect(retry.emit)
	v.add_child(again)
	box.visible = false
	return box


func _on_panel_toggled(id: int) -> void:
	var popup := _panel_menu.get_popup()
	var i := popup.get_item_index(id)
	set_panel_visible(popup.get_item_text(i), not popup.is_item_checked(i))


func _theme(font_size: int) -> Theme:
	var t := Theme.new()
	t.default_font_size = font_size
	var panel := StyleBoxFlat.new()
	panel.bg_color = Color(0.11, 0.12, 0.15)
	panel.set_content_margin_all(6)
	panel.set_corner_radius_all(3)
	t.set_stylebox("panel", "PanelContainer", panel)
	return t

