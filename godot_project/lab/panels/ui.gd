## Small builders for the Lab's control panels (labelled rows, spin boxes, toggle buttons) and
## updates that do not fight the user: a value from the server never overwrites a field that
## has the keyboard focus.
extends RefCounted

const LABEL_WIDTH := 74.0


static func row(parent: Control, text: String, controls: Array) -> HBoxContainer:
	var box := HBoxContainer.new()
	box.add_theme_constant_override("separation", 6)
	if text != "":
		var label := Label.new()
		label.text = text
		label.custom_minimum_size.x = LABEL_WIDTH
		box.add_child(label)
	for c in controls:
		box.add_child(c)
	parent.add_child(box)
	return box


static func spin(lo: float, hi: float, step: float, suffix: String = "", width: float = 78.0) -> SpinBox:
	var s := SpinBox.new()
	s.min_value = lo
	s.max_value = hi
	s.step = step
	s.suffix = suffix
	s.custom_minimum_size.x = width
	s.select_all_on_focus = true
	s.update_on_text_changed = false  # commit on Enter / focus loss, not per keystroke
	return s


static func button(text: String, toggle: bool = false) -> Button:
	var b := Button.new()
	b.text = text
	b.toggle_mode = toggle
	return b


static func option(items: PackedStringArray) -> OptionButton:
	var o := OptionButton.new()
	for it in items:
		o.add_item(it)
	return o


static func label(text: String = "", dim: bool = false) -> Label:
	var l := Label.new()
	l.text = text
	if dim:
		l.add_theme_color_override("font_color", Color(0.7, 0.72, 0.75))
	return l


## Sets a spin box from the server unless the user is typing in it.
static func set_spin(s: SpinBox, value: float) -> void:
	if not s.get_line_edit().has_focus():
		s.set_value_no_signal(value)


static func select_text(o: OptionButton, text: String) -> void:
	for i in o.item_count:
		if o.get_item_text(i) == text:
			o.select(i)
			return
