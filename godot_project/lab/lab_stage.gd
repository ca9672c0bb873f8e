## The scene around the horse: a gridded ground that keeps under it (the grid is drawn in
## world coordinates, so it stays put while the plane follows), a sun with shadows and a sky.
extends Node3D

const GroundShader := preload("res://lab/lab_ground.gdshader")

var _ground: MeshInstance3D


func _ready() -> void:
	_ground = MeshInstance3D.new()
	_ground.name = "Ground"
	var plane := PlaneMesh.new()
	plane.size = Vector2(1200, 1200)  # its edge far beyond the fog
	_ground.mesh = plane
	var mat := ShaderMaterial.new()
	mat.shader = GroundShader
	_ground.material_override = mat
	add_child(_ground)
	var sun := DirectionalLight3D.new()
	sun.name = "Sun"
	sun.rotation_degrees = Vector3(-55, -35, 0)
	sun.light_energy = 1.1
	sun.shadow_enabled = true
	sun.directional_shadow_max_distance = 40.0
	add_child(sun)
	var sky_mat := ProceduralSkyMaterial.new()
	sky_mat.sky_top_color = Color(0.32, 0.48, 0.72)
	sky_mat.sky_horizon_color = Color(0.7, 0.76, 0.82)
	sky_mat.ground_horizon_color = Color(0.5, 0.5, 0.48)
	sky_mat.ground_bottom_color = Color(0.3, 0.3, 0.28)
	var sky := Sky.new()
	sky.sky_material = sky_mat
	var env := Environment.new()
	env.background_mode = Environment.BG_SKY
	env.sky = sky
	env.ambient_light_source = Environment.AMBIENT_SOURCE_SKY
	env.ambient_light_energy = 0.8
	# fog into the horizon's colour: no visible edge of the ground, and distance reads
	env.fog_enabled = true
	env.fog_light_color = sky_mat.sky_horizon_color
	env.fog_density = 0.015
	env.fog_sky_affect = 0.0
	var world_env := WorldEnvironment.new()
	world_env.environment = env
	add_child(world_env)


## Keeps the ground under `at` (Godot frame), in 10 m steps so the grid never jumps.
func follow(at: Vector3) -> void:
	_ground.position = Vector3(snappedf(at.x, 10.0), 0.0, snappedf(at.z, 10.0))
