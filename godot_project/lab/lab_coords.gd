## The model's frame (x forward, y left, z up, metres; quaternions w first) in Godot's Y-up
## frame, the same proper rotation the game uses (game/library_file.gd, native core pose.rs
## to_godot / quat_to_godot / size_to_godot): X = -y, Y = z, Z = -x. The horse at heading 0
## runs towards -Z, its left side towards -X.
extends RefCounted


static func point(v: Array) -> Vector3:
	return Vector3(-float(v[1]), float(v[2]), -float(v[0]))


## A rotation is a proper rotation of the axes, so its quaternion's vector part maps like a
## point: (w, x, y, z) -> Quaternion(-y, z, -x, w).
static func quat(w: float, x: float, y: float, z: float) -> Quaternion:
	return Quaternion(-y, z, -x, w).normalized()


## Box extents along the model's x, y, z -> along Godot's X, Y, Z.
static func size(v: Array) -> Vector3:
	return Vector3(float(v[1]), float(v[2]), float(v[0]))


## One bone of a frame, [x, y, z, qw, qx, qy, qz] (world, model frame), as a Godot transform.
static func bone(b: Array) -> Transform3D:
	return Transform3D(Basis(quat(b[3], b[4], b[5], b[6])), point(b))


## The model's heading (degrees about z, + = left) as a rotation about Godot's +Y.
static func heading_basis(degrees: float) -> Basis:
	return Basis(Vector3.UP, deg_to_rad(degrees))


## A world point relative to `origin` in the horse's heading frame, back in model axes:
## [forward, left, up] (metres), what the limb plots show.
static func in_heading_frame(p: Array, origin: Array, heading_deg: float) -> Vector3:
	var dx := float(p[0]) - float(origin[0])
	var dy := float(p[1]) - float(origin[1])
	var h := deg_to_rad(heading_deg)
	return Vector3(dx * cos(h) + dy * sin(h), -dx * sin(h) + dy * cos(h), float(p[2]) - float(origin[2]))
