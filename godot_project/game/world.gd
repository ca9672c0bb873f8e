## The ground and scenery around the horse: a ground plane that keeps under it (its shader
## draws in world coordinates, so the grid stays put while the plane moves), distance boards
## every 10 m along the track and trees beside it, recycled as the horse runs towards -Z.
## With a terrain (`set_terrain`, the game's --terrain) the plane gives way to hills: 3 x 3
## tiles of the terrain's mesh (exactly the surface the runtime plants on) recentred under
## the horse, and the boards, trees and hoof prints stand on them.
extends Node3D

const GroundShader := preload("res://game/ground.gdshader")
const TerrainTiles := preload("res://game/terrain_tiles.gd")
const BOARD_EVERY := 10.0
const BOARDS := 16
const TREE_CELL := 12.0
const TREE_CELLS := 26

var _ground: MeshInstance3D
var _boards: Array = []
var _trees: Array = []
var terrain: Object = null  # KgtsTerrain, or null: the flat plane
var _tiles: Node3D


func _ready() -> void:
	_ground = MeshInstance3D.new()
	_ground.name = "Ground"
	var plane := PlaneMesh.new()
	plane.size = Vector2(600, 600)
	_ground.mesh = plane
	var mat := ShaderMaterial.new()
	mat.shader = GroundShader
	_ground.material_override = mat
	add_child(_ground)
	_tiles = TerrainTiles.new()
	_tiles.name = "Terrain"
	add_child(_tiles)
	var post_mat := StandardMaterial3D.new()
	post_mat.albedo_color = Color(0.95, 0.95, 0.92)
	for i in BOARDS:
		var board := Node3D.new()
		var post := MeshInstance3D.new()
		var box := BoxMesh.new()
		box.size = Vector3(0.08, 1.1, 0.08)
		post.mesh = box
		post.material_override = post_mat
		post.position = Vector3(0, 0.55, 0)
		board.add_child(post)
		var label := Label3D.new()
		label.name = "Label"
		label.font_size = 96
		label.pixel_size = 0.004
		label.outline_size = 18
		label.modulate = Color(1, 1, 1)
		label.outline_modulate = Color(0.1, 0.1, 0.1)
		label.billboard = BaseMaterial3D.BILLBOARD_FIXED_Y
		label.position = Vector3(0, 1.35, 0)
		board.add_child(label)
		add_child(board)
		_boards.append(board)
	var trunk_mat := StandardMaterial3D.new()
	trunk_mat.albedo_color = Color(0.35, 0.25, 0.16)
	var leaf_mat := StandardMaterial3D.new()
	leaf_mat.albedo_color = Color(0.16, 0.33, 0.14)
	for i in TREE_CELLS * 2:
		var tree := Node3D.new()
		var trunk := MeshInstance3D.new()
		var cyl := CylinderMesh.new()
		cyl.top_radius = 0.12
		cyl.bottom_radius = 0.18
		cyl.height = 1.6
		trunk.mesh = cyl
		trunk.material_override = trunk_mat
		trunk.position = Vector3(0, 0.8, 0)
		tree.add_child(trunk)
		var crown := MeshInstance3D.new()
		var cone := CylinderMesh.new()
		cone.top_radius = 0.0
		cone.bottom_radius = 1.3
		cone.height = 3.6
		crown.mesh = cone
		crown.material_override = leaf_mat
		crown.position = Vector3(0, 3.0, 0)
		tree.add_child(crown)
		add_child(tree)
		_trees.append(tree)
	follow(Vector3.ZERO)


## Puts the scenery on a loaded KgtsTerrain (null: back to the flat plane).
func set_terrain(t: Object) -> void:
	terrain = t
	_ground.visible = terrain == null
	_tiles.set_terrain(t)
	follow(Vector3.ZERO)


## The ground's height (Godot Y) under `at`: the terrain's, or 0.
func ground_height(at: Vector3) -> float:
	return terrain.height_at(at) if terrain != null else 0.0


## Keeps the ground under the horse at `at` (Godot frame) wherever it turns, and the track's
## boards and trees (along -Z from the start) around its distance down the track.
func follow(at: Vector3) -> void:
	var z := at.z
	_ground.position = Vector3(snappedf(at.x, 50.0), 0, snappedf(z, 50.0))
	_tiles.follow(at)
	if terrain != null:
		_scatter_trees(at)
		return
	var base := floorf(-z / BOARD_EVERY) - 4.0
	for i in BOARDS:
		var k := base + i
		var b: Node3D = _boards[i]
		b.position = Vector3(2.4, 0, -k * BOARD_EVERY)
		b.position.y = ground_height(b.position)
		b.visible = k >= 0
		b.get_node("Label").text = "%d m" % int(k * BOARD_EVERY)
	var cell0 := floorf(-z / TREE_CELL) - 8.0
	for i in TREE_CELLS:
		var k := cell0 + i
		for side in 2:
			var tree: Node3D = _trees[i * 2 + side]
			var h := _hash(k * 2.0 + side)
			var sgn := -1.0 if side == 0 else 1.0
			tree.position = Vector3(sgn * (11.0 + 16.0 * h), 0, -(k + _hash(k + 17.3 * side)) * TREE_CELL)
			tree.position.y = ground_height(tree.position) - 0.1  # the trunk's foot in the slope
			var s := 0.8 + 0.6 * _hash(k * 3.1 + side)
			tree.scale = Vector3(s, s, s)
			tree.visible = true


## Open ground: one tree per 16 m cell of a 7 x 7 block around the horse, at a place hashed
## from the cell (so a tree stays where it is as the block moves), on the slope; none within
## 6 m of the horse (no track keeps them off its path). The distance boards belong to the
## straight track: hidden.
func _scatter_trees(at: Vector3) -> void:
	const CELL := 16.0
	for b in _boards:
		b.visible = false
	var cx := floorf(at.x / CELL) - 3.0
	var cz := floorf(at.z / CELL) - 3.0
	for i in _trees.size():
		var tree: Node3D = _trees[i]
		if i >= 49:
			tree.visible = false
			continue
		var kx := cx + i % 7
		var kz := cz + floorf(i / 7.0)
		var seed := kx * 31.7 + kz * 7.13
		var p := Vector3((kx + _hash(seed)) * CELL, 0.0, (kz + _hash(seed + 3.3)) * CELL)
		p.y = ground_height(p) - 0.1
		tree.position = p
		var s := 0.8 + 0.6 * _hash(seed + 5.1)
		tree.scale = Vector3(s, s, s)
		tree.visible = Vector2(p.x - at.x, p.z - at.z).length() > 6.0


static func _hash(x: float) -> float:
	return fposmod(sin(x * 12.9898) * 43758.5453, 1.0)


# ---- hoof prints: where each hoof touched down; they stay put if the hoof does not slide ----
const PRINTS := 64
const PRINT_LIFE := 5.0
var _prints: Array = []
var _next_print := 0


func print_hoof(at: Vector3) -> void:
	if _prints.is_empty():
		var mesh := QuadMesh.new()
		mesh.size = Vector2(0.12, 0.14)
		mesh.orientation = PlaneMesh.FACE_Y
		for i in PRINTS:
			var mi := MeshInstance3D.new()
			mi.mesh = mesh
			var m := StandardMaterial3D.new()
			m.albedo_color = Color(0.25, 0.18, 0.12, 0.0)
			m.transparency = BaseMaterial3D.TRANSPARENCY_ALPHA
			m.shading_mode = BaseMaterial3D.SHADING_MODE_UNSHADED
			mi.material_override = m
			mi.visible = false
			mi.set_meta("age", PRINT_LIFE)
			add_child(mi)
			_prints.append(mi)
	var p: MeshInstance3D = _prints[_next_print]
	_next_print = (_next_print + 1) % PRINTS
	p.position = Vector3(at.x, ground_height(at) + 0.004, at.z)
	if terrain != null:
		# lie on the slope: the ground's normal from its heights 5 cm either side
		var e := 0.05
		var dx: float = ground_height(at + Vector3(e, 0, 0)) - ground_height(at - Vector3(e, 0, 0))
		var dz: float = ground_height(at + Vector3(0, 0, e)) - ground_height(at - Vector3(0, 0, e))
		var up := Vector3(-dx, 2.0 * e, -dz).normalized()
		var fwd := Vector3.FORWARD.slide(up).normalized()
		p.basis = Basis.looking_at(fwd, up)
	p.set_meta("age", 0.0)
	p.visible = true


func _process(delta: float) -> void:
	for p in _prints:
		if not p.visible:
			continue
		var age: float = p.get_meta("age") + delta
		p.set_meta("age", age)
		p.material_override.albedo_color.a = 0.7 * clampf(1.0 - age / PRINT_LIFE, 0.0, 1.0)
		p.visible = age < PRINT_LIFE
