## The spring-damper coefficients (eq 5.3, thesis §7.2.4) of every free DOF: k (N m/rad) and b
## (N m s/rad) as the server's state has them; editing one sends `set_kd` for that coefficient
## only. A filter narrows the list (e.g. "FL_", "elbow"); the DOF of the selected curve is
## highlighted, since the motion curve plot is what tells whether its spring is right.
extends VBoxContainer

const UI := preload("res://lab/panels/ui.gd")
const LabProtocol := preload("res://lab/lab_protocol.gd")
const HIGHLIGHT := Color(1.0, 0.85, 0.4)

signal request(msg: Dictionary)

var filter: LineEdit
var rows := {}  ## dof -> {row, label, k, b}
var _list: VBoxContainer
var _scroll: ScrollContainer
var _highlight := ""


func _ready() -> void:
	add_theme_constant_override("separation", 4)
	filter = LineEdit.new()
	filter.placeholder_text = "filter DOFs (FL_, elbow ...)"
	filter.clear_button_enabled = true
	filter.size_flags_horizontal = Control.SIZE_EXPAND_FILL
	filter.text_changed.connect(func(_t: String) -> void: _apply_filter())
	add_child(filter)
	var head := HBoxContainer.new()
	var name_head := UI.label("DOF", true)
	name_head.custom_minimum_size.x = 128
	head.add_child(name_head)
	var k_head := UI.label("k", true)
	k_head.custom_minimum_size.x = 84
	head.add_child(k_head)
	head.add_child(UI.label("b", true))
	add_child(head)
	_scroll = ScrollContainer.new()
	_scroll.custom_minimum_size.y = 112
	_scroll.size_flags_vertical = Control.SIZE_EXPAND_FILL
	_scroll.horizontal_scroll_mode = ScrollContainer.SCROLL_MODE_DISABLED
	_list = VBoxContainer.new()
	_list.size_flags_horizontal = Control.SIZE_EXPAND_FILL
	_scroll.add_child(_list)
	add_child(_scroll)


## One row per free DOF of the model.
func set_model(model: RefCounted) -> void:
	for child in _list.get_children():
		child.queue_free()
	rows.clear()
	for dof in model.dofs:
		var label := UI.label(dof)
		label.custom_minimum_size.x = 128
		label.clip_text = true
		label.tooltip_text = dof
		var k := UI.spin(0.0, 1e7, 1.0, "", 84)
		k.allow_greater = true
		k.value_changed.connect(func(v: float) -> void: request.emit(LabProtocol.set_kd(dof, v)))
		var b := UI.spin(0.0, 1e6, 0.1, "", 72)
		b.allow_greater = true
		b.value_changed.connect(func(v: float) -> void: request.emit(LabProtocol.set_kd(dof, -1.0, v)))
		var row := UI.row(_list, "", [label, k, b])
		rows[dof] = {"row": row, "label": label, "k": k, "b": b}
	_apply_filter()
	highlight(_highlight)


func apply_state(s: Dictionary) -> void:
	var kd: Dictionary = s.kd
	for dof in kd:
		if rows.has(dof):
			UI.set_spin(rows[dof].k, float(kd[dof][0]))
			UI.set_spin(rows[dof].b, float(kd[dof][1]))


## Marks the DOF of the selected curve and scrolls it into view.
func highlight(dof: String) -> void:
	_highlight = dof
	for d in rows:
		var label: Label = rows[d].label
		if d == dof:
			label.add_theme_color_override("font_color", HIGHLIGHT)
		else:
			label.remove_theme_color_override("font_color")
	if rows.has(dof):
		_reveal.call_deferred(rows[dof].row)


func _reveal(row: Control) -> void:
	if not is_inside_tree():
		return
	await get_tree().process_frame  # after the list has its layout
	if is_instance_valid(row):
		_scroll.ensure_control_visible(row)


func _apply_filter() -> void:
	var text := filter.text.strip_edges().to_lower()
	for d in rows:
		(rows[d].row as Control).visible = text == "" or d.to_lower().contains(text)
