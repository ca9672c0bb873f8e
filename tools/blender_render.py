"""Render a Muybridge USD stage in Blender (Cycles, headless via the `bpy` wheel, which this
project does not install: `pip install bpy` in a Python of Blender's version), to see what an
animator sees after File > Import > USD.
    python tools/blender_render.py STAGE.usda OUT.png [--frame 60] [--samples 16]"""

from __future__ import annotations

import argparse
import math
import sys


def main(argv: list[str] | None = None) -> int:
    import bpy
    from mathutils import Vector

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("stage")
    p.add_argument("out")
    p.add_argument("--frame", type=int, default=60)
    p.add_argument("--samples", type=int, default=16)
    a = p.parse_args(argv)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.wm.usd_import(filepath=a.stage)
    scene = bpy.context.scene
    scene.frame_set(a.frame)
    meshes = [o for o in scene.objects if o.type == "MESH"]
    if not meshes:
        print("blender_render: the stage imported no mesh", file=sys.stderr)
        return 1
    body = max(meshes, key=lambda o: len(o.data.vertices))
    deps = bpy.context.evaluated_depsgraph_get()
    ev = body.evaluated_get(deps)
    pts = [ev.matrix_world @ v.co for v in ev.to_mesh().vertices]
    centre = sum(pts, Vector()) / len(pts)
    print(f"blender_render: {body.name}: {len(pts)} vertices, materials "
          f"{[m.name for m in body.data.materials]}, centre {tuple(round(c, 2) for c in centre)}")
    bpy.ops.mesh.primitive_plane_add(size=60, location=(centre.x, centre.y, 0))
    ground = bpy.context.object
    mat = bpy.data.materials.new("ground")
    mat.use_nodes = True
    mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.2, 0.3, 0.15, 1)
    ground.data.materials.append(mat)
    cam_data = bpy.data.cameras.new("cam")
    cam = bpy.data.objects.new("cam", cam_data)
    scene.collection.objects.link(cam)
    cam.location = centre + Vector((0.6, -5.5, 0.4))
    direction = centre + Vector((0, 0, -0.2)) - cam.location
    cam.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
    scene.camera = cam
    sun_data = bpy.data.lights.new("sun", type="SUN")
    sun_data.energy = 4.0
    sun = bpy.data.objects.new("sun", sun_data)
    sun.rotation_euler = (math.radians(50), 0, math.radians(-30))
    scene.collection.objects.link(sun)
    world = bpy.data.worlds.new("sky")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.55, 0.65, 0.8, 1)
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.8
    scene.world = world
    scene.render.engine = "CYCLES"
    scene.cycles.samples = a.samples
    scene.cycles.device = "CPU"
    scene.render.resolution_x, scene.render.resolution_y = 960, 540
    scene.render.filepath = a.out
    bpy.ops.render.render(write_still=True)
    print(f"blender_render: wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
