## The Lab's camera (thesis §7.2.1 B: "dynamically selectable predefined viewpoints"): side,
## front, top and three-quarter views that follow the trunk and turn with the heading, and a
## free orbit: drag with the left or right mouse button to orbit, the wheel to zoom. A drag
## starts from the view on screen, so the orbit is a fine-tuning of a predefined view.
extends Camera3D

const VIEWS := [
	{"name": "side", "yaw": -90.0, "pitch": 5.0, "distance": 4.6},
	{"name": "front", "yaw": 0.0, "pitch": 8.0, "distance": 4.8},
	{"name": "top", "yaw": -90.0, "pitch": 88.0, "distance": 5.5},
	{"name": "three-quarter", "yaw": -40.0, "pitch": 14.0, "distance": 5.0},
]

## the trunk's position (Godot frame), set every frame
var target := Vector3(0, 1.2, 0)
## the horse's heading (degrees about +Y; 0 = towards -Z): the views turn with it
var heading := 0.0
var view := 0
var yaw := -90.0  ## degrees about +Y from straight ahead of the horse
var pitch := 6.0
var distance := 5.5
var _focus := Vector3(0, 1.2, 0)
var _heading := 0.0
var _dragging := false


func _ready() -> void:
	set_view(0)
	snap()


func set_view(i: int) -> void:
	view = posmod(i, VIEWS.size())
	yaw = VIEWS[view].yaw
	pitch = VIEWS[view].pitch
	distance = VIEWS[view].distance


func view_name() -> String:
	return VIEWS[view].name


## Jumps to the target without smoothing (first frame, after a reset).
func snap() -> void:
	_focus = target
	_heading = heading
	_place()


func _process(delta: float) -> void:
	# stiff along the ground (the horse can gallop), soft in height (the trunk bobs)
	_focus.x = lerpf(_focus.x, target.x, 1.0 - exp(-delta * 12.0))
	_focus.z = lerpf(_focus.z, target.z, 1.0 - exp(-delta * 12.0))
	_focus.y = lerpf(_focus.y, target.y, 1.0 - exp(-delta * 2.0))
	_heading = rad_to_deg(lerp_angle(deg_to_rad(_heading), deg_to_rad(heading), 1.0 - exp(-delta * 3.0)))
	_place()


func _place() -> void:
	var y := deg_to_rad(yaw + _heading)
	var p := deg_to_rad(pitch)
	var offset := Vector3(sin(y) * cos(p), sin(p), -cos(y) * cos(p)) * distance
	# looking straight down, "up" on screen is the horse's forward direction
	var up := Vector3.UP if pitch < 80.0 else Vector3(-sin(deg_to_rad(_heading)), 0, -cos(deg_to_rad(_heading)))
	look_at_from_position(_focus + offset, _focus, up)


func _unhandled_input(event: InputEvent) -> void:
	if event is InputEventMouseButton:
		var button := event as InputEventMouseButton
		if button.button_index in [MOUSE_BUTTON_LEFT, MOUSE_BUTTON_RIGHT]:
			_dragging = button.pressed
		elif button.button_index == MOUSE_BUTTON_WHEEL_UP and button.pressed:
			distance = maxf(1.5, distance * 0.9)
		elif button.button_index == MOUSE_BUTTON_WHEEL_DOWN and button.pressed:
			distance = minf(40.0, distance * 1.1)
	elif event is InputEventMouseMotion and _dragging:
		var motion := event as InputEventMouseMotion
		yaw -= motion.relative.x * 0.35
		pitch = clampf(pitch + motion.relative.y * 0.25, -5.0, 88.0)
