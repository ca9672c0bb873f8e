# Placeholder main scene until the KGTS game arrives: a lit ground with a few primitives, and a
# label that says whether the native runtime loaded. Frames the camera on the scene.
extends Node3D

@onready var _camera: Camera3D = $Camera3D
@onready var _label: Label = $HUD/Status


func _ready() -> void:
	_camera.look_at_from_position(Vector3(7.0, 4.5, 9.0), Vector3(0.0, 0.8, 0.0))
	_label.text = "Muybridge — Godot %s\n%s" % [Engine.get_version_info().string, native_status()]


## One line about the Rust runtime, for the HUD and the logs.
static func native_status() -> String:
	if not ClassDB.class_exists("MuybridgeRuntime"):
		return "native runtime not loaded (build it: tools/build-native.sh)"
	return "native runtime %s" % ClassDB.class_call_static("MuybridgeRuntime", "version")
