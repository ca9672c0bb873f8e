## Open ground (--terrain): the game draws the terrain's hills, the runtime plants the hooves
## on them (the same surface), and a bad terrain file is a clear one-line error.
extends "res://tests/test_case.gd"

const H := preload("res://tests/support/game_helpers.gd")
const HILLS := "res://data/hills.terrain.json"
const LIMBS := ["FL", "FR", "HL", "HR"]


func test_the_horse_plants_on_the_drawn_hills() -> void:
	var missing := H.native_missing()
	if missing != "":
		skip(missing)
		return
	var game := H.start_game(self, {"terrain": HILLS, "froude": 2.0})
	await frames(2)
	if not check_eq(game.error, "", "game error"):
		return
	game.controls.steer = 0.6  # a turn, over the hills
	var tiles: Array = game.world.get_node("Terrain").tiles()
	check_eq(tiles.size(), 9, "a periodic terrain is drawn as 3 x 3 tiles")
	var worst_stance := INF
	var highest_stance := -INF
	var ground_range := Vector2(INF, -INF)
	for i in 360:  # 6 s
		await frames(1)
		var hh: Array = game.rig.hoof_heights(game.terrain)
		for k in 4:
			if game.frame.limbs[LIMBS[k]][6]:
				worst_stance = minf(worst_stance, hh[k])
				highest_stance = maxf(highest_stance, hh[k])
		var g: float = game.world.ground_height(game.rig.nodes[0].global_position)
		ground_range = Vector2(minf(ground_range.x, g), maxf(ground_range.y, g))
	check(ground_range.y - ground_range.x > 0.1, "the horse went over hills: ground %s" % ground_range)
	# the stance hooves stand on the terrain (its lowest sole corner within 5 mm of it)
	check(worst_stance > -0.005 and highest_stance < 0.005,
		"stance hoof heights %.4f .. %.4f m above the hills" % [worst_stance, highest_stance])
	# the mesh drawn is the surface the runtime plants on: a ray down hits it where
	# height_at says
	var mesh: ArrayMesh = tiles[4].mesh  # the middle tile: the one under the horse
	var faces := mesh.get_faces()
	var p: Vector3 = game.rig.nodes[0].global_position
	check(faces.size() > 1000, "the terrain mesh has its triangles")
	var tri := TriangleMesh.new()
	tri.create_from_faces(faces)
	var local: Vector3 = tiles[4].global_transform.affine_inverse() * Vector3(p.x, 50.0, p.z)
	var hit: Dictionary = tri.intersect_ray(local, Vector3.DOWN)
	if check(not hit.is_empty(), "a ray down from the horse meets its tile"):
		var y: float = (tiles[4].global_transform * hit.position).y
		check_near(y, game.terrain.height_at(p), 1e-4, "drawn height = runtime height")
	check_near(game.camera.ground_height, game.world.ground_height(p), 1e-6,
		"the camera keeps its height above the ground")


func test_a_bad_terrain_file_is_one_line_with_the_file() -> void:
	var missing := H.native_missing()
	if missing != "":
		skip(missing)
		return
	var path := "user://t_bad.terrain.json"
	H.write_text(path, '{"format": "muybridge-terrain", "format_version": 1, "origin": [0, 0], "cell": 1, "columns": 2, "rows": 2, "heights": [0, 0, 0]}')
	var game := H.start_game(self, {"terrain": path})
	await frames(3)
	check(game.error.contains("t_bad.terrain.json") and game.error.contains("4 numbers, got 3"),
		game.error)
	check(not game.error.contains("\n"), "one line")
	check(game.hud.error_text() != "", "an error is on screen")
