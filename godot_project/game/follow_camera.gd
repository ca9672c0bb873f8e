## Follows the horse's root along its path (the horse runs towards -Z) with a smoothed,
## framed view; V cycles the views (three-quarter, side like thesis Fig. 10.7, chase, front),
## the right mouse button orbits and the wheel zooms.
extends Camera3D

const VIEWS := [
	{"name": "three-quarter", "yaw": deg_to_rad(-35.0), "pitch": deg_to_rad(11.0), "distance": 5.6},
	{"name": "side", "yaw": deg_to_rad(-90.0), "pitch": deg_to_rad(4.0), "distance": 6.0},
	{"name": "chase", "yaw": deg_to_rad(-168.0), "pitch": deg_to_rad(14.0), "distance": 7.0},
	{"name": "front", "yaw": deg_to_rad(20.0), "pitch": deg_to_rad(8.0), "distance": 6.0},
]

var target: Node3D
## the ground's height under the target (hills): the view keeps the same height above it
var ground_height := 0.0
## the horse's heading (rad, about +Y; 0 = running towards -Z): the views turn with it
var heading := 0.0
var _heading := 0.0  # smoothed
var view := 0
var yaw := 0.0  # about +Y; 0 = camera ahead of the horse (on -Z) looking back
var pitch := 0.2
var distance := 6.5
var _focus := Vector3(0, 1.1, 0)
var _dragging := false


func _ready() -> void:
	set_view(0)


func set_view(i: int) -> void:
	view = posmod(i, VIEWS.size())
	yaw = VIEWS[view].yaw
	pitch = VIEWS[view].pitch
	distance = VIEWS[view].distance


func next_view() -> String:
	set_view(view + 1)
	return VIEWS[view].name


## Jumps to the target (no smoothing), e.g. on the first frame.
func snap() -> void:
	_heading = heading
	if target:
		_focus = _focus_of(target)
	_place()


func _focus_of(t: Node3D) -> Vector3:
	var p := t.global_position
	return Vector3(p.x, 1.05 + ground_height, p.z - 0.15)


func _process(delta: float) -> void:
	if target:
		var want := _focus_of(target)
		# stiff on the ground (the horse can do 7 m/s, and turns), soft in height
		_focus = _focus.lerp(want, 1.0 - exp(-delta * 8.0))
		_focus.x = lerpf(_focus.x, want.x, 1.0 - exp(-delta * 20.0))
		_focus.z = lerpf(_focus.z, want.z, 1.0 - exp(-delta * 20.0))
	# the view turns with the horse, a little behind it (a chase camera through turns)
	_heading = lerp_angle(_heading, heading, 1.0 - exp(-delta * 3.0))
	_place()


func _place() -> void:
	var offset := Vector3(sin(yaw) * cos(pitch), sin(pitch), -cos(yaw) * cos(pitch)) * distance
	offset = offset.rotated(Vector3.UP, _heading)
	look_at_from_position(_focus + offset, _focus, Vector3.UP)


func _unhandled_input(event: InputEvent) -> void:
	if event is InputEventMouseButton:
		if event.button_index == MOUSE_BUTTON_RIGHT:
			_dragging = event.pressed
		elif event.button_index == MOUSE_BUTTON_WHEEL_UP and event.pressed:
			distance = maxf(2.5, distance * 0.9)
		elif event.button_index == MOUSE_BUTTON_WHEEL_DOWN and event.pressed:
			distance = minf(30.0, distance * 1.1)
	elif event is InputEventMouseMotion and _dragging:
		yaw -= event.relative.x * 0.006
		pitch = clampf(pitch + event.relative.y * 0.004, deg_to_rad(-5.0), deg_to_rad(75.0))
