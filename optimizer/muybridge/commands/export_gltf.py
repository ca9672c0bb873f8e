"""`muybridge export gltf`: the skinned horse and its animations as glTF 2.0 (.glb), for game
engines (Godot imports it) and DCC tools. Registered under `muybridge export` by
`commands/export.py`.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from . import CommandResult, add_json_flag
from .export_usd import add_clip_arguments, clips_from_arguments


def register_export(export_sub: argparse._SubParsersAction) -> None:
    p = export_sub.add_parser(
        "gltf", help="glTF 2.0 (.glb): the skinned body, its skeleton, one animation per clip",
        description="Write the horse as binary glTF 2.0: the smooth skinned body generated "
                    "from the model file (muybridge.body: implicit surface, marching cubes, "
                    "<= 4 bone influences a vertex, coat as vertex colour), the skeleton as "
                    "nodes, and one animation per gait cycle and per baked plan (planted, as "
                    "in export usd). The file is read back and checked after writing.")
    p.add_argument("--out", type=Path, required=True, help="file to write (.glb)")
    p.add_argument("--coat", default="bay", help="coat colour: bay, chestnut, black, grey")
    p.add_argument("--voxel", type=float, metavar="M",
                   help="meshing grid spacing at the warmblood's size (default 0.016 m, "
                        "coarsened to stay within 30k triangles; coarser is faster)")
    add_clip_arguments(p)
    add_json_flag(p)
    p.set_defaults(handler=run_gltf)


def run_gltf(args: argparse.Namespace) -> CommandResult:
    import numpy as np

    from ..body.mesh import build_body
    from ..export.gltf import GltfExportError, read_gltf, to_gltf, write_gltf

    skeleton, clips = clips_from_arguments(args)
    from ..errors import ConfigError

    if args.voxel is not None and not 0.005 <= args.voxel <= 0.1:
        raise ConfigError(f"--voxel must be within 0.005..0.1 m, got {args.voxel}")
    body = build_body(skeleton, coat=args.coat, voxel=args.voxel)
    summary = write_gltf(args.out, skeleton, body, clips, fps=args.fps)
    # read it back with an independent reader: every joint where the clip puts it
    back = read_gltf(args.out)
    worst = 0.0
    for c in clips:
        want = to_gltf(c.world)
        for k in sorted({0, len(c.time_codes) // 2, len(c.time_codes) - 1}):
            got = back.world(c.name, k)
            worst = max(worst, float(np.abs(got[:, :3, 3] - want[k][:, :3, 3]).max()))
    summary["check"] = {"joint_position_error_m": worst}
    if worst > 1e-4:
        raise GltfExportError(f"the written file poses the joints {worst * 1e3:.2f} mm away "
                              "from the clips", file=args.out)
    mesh = summary["mesh"]
    lines = [f"wrote {summary['out']} ({summary['bytes'] / 1024:.0f} KiB): {summary['joints']} "
             f"joints, body {mesh['vertices']} vertices / {mesh['triangles']} triangles "
             f"({mesh['coat']})"]
    lines += [f"  {c['name']:<8} {c['samples']:>5} samples  {c['duration_s']:.2f} s"
              for c in summary["clips"]]
    lines.append(f"read back (pygltflib): joints within {worst * 1e3:.3f} mm of the clips")
    return CommandResult(data=summary, text="\n".join(lines))
