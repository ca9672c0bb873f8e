## A terrain drawn around a point: 3 x 3 tiles of a periodic KgtsTerrain's mesh (exactly the
## surface the runtime plants on) recentred under `follow(at)`, or the one grid of a terrain
## that does not repeat. Used by the game's world and the herd scene.
extends Node3D

const GroundShader := preload("res://game/ground.gdshader")

var terrain: Object = null  # KgtsTerrain
var _step := Vector2.ZERO


## Draws `t` (null: nothing).
func set_terrain(t: Object) -> void:
	terrain = t
	for c in get_children():
		c.queue_free()
	if t == null:
		return
	var mesh: ArrayMesh = t.build_mesh()
	var mat := ShaderMaterial.new()
	mat.shader = GroundShader
	mat.set_shader_parameter("show_track", false)  # open ground: no sand track
	_step = t.get_tile_step()
	var n := 3 if t.is_periodic() else 1
	for i in n * n:
		var tile := MeshInstance3D.new()
		tile.name = "Terrain%d" % i
		tile.mesh = mesh
		tile.material_override = mat
		add_child(tile)
	follow(Vector3.ZERO)


func tiles() -> Array:
	return get_children().filter(func(c): return not c.is_queued_for_deletion())


## The tile `at` is on and its eight neighbours (a periodic terrain repeats).
func follow(at: Vector3) -> void:
	var all := tiles()
	if all.size() != 9:
		return
	var cx := floorf(at.x / _step.x)
	var cz := floorf(at.z / _step.y)
	for i in 9:
		all[i].position = Vector3((cx + i % 3 - 1) * _step.x, 0.0, (cz + floorf(i / 3.0) - 1) * _step.y)

