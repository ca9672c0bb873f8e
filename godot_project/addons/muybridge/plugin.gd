@tool
## Registers nothing by hand: KgtsHorse is a global class (class_name), so it is in the
## "Add Node" dialog as soon as the addon is in the project; enabling the plugin only says so.
extends EditorPlugin


func _enter_tree() -> void:
	print("Muybridge: add a KgtsHorse node (Node3D) to a scene")
