"""`muybridge terrain`: make a terrain heightmap of gentle hills for the game and `kgts run
--terrain` (format: kgts/terrain.py)."""

from __future__ import annotations

import argparse
from pathlib import Path

from . import CommandResult, add_json_flag


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "terrain",
        help="make a terrain heightmap of gentle periodic hills (*.terrain.json)",
        description="Write a periodic terrain of gentle hills: cosine waves that tile a "
                    "square, scaled to a steepest grade, level near the origin where the "
                    "horse starts. The game plays on it with --terrain FILE; `kgts run "
                    "--trace --terrain FILE` plants the reference on it.",
    )
    p.add_argument("--out", type=Path, required=True, metavar="FILE.terrain.json")
    p.add_argument("--seed", type=int, default=1, help="wave directions and phases (1)")
    p.add_argument("--size", type=float, default=128.0, metavar="M",
                   help="side of the square tile in metres (128)")
    p.add_argument("--cell", type=float, default=1.0, metavar="M",
                   help="grid spacing in metres (1)")
    p.add_argument("--grade", type=float, default=0.12,
                   help="the steepest grade the waves can add up to (0.12: 12 %%; the "
                        "level start adds a little)")
    p.add_argument("--waves", type=int, default=4, help="number of cosine waves (4)")
    add_json_flag(p)
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> CommandResult:
    import numpy as np

    from ..errors import ConfigError
    from ..kgts.terrain import MAX_POINTS, hills, write_terrain

    if not 0.1 <= args.cell <= 10.0:
        raise ConfigError(f"--cell must be in [0.1, 10] m, got {args.cell}")
    if not (args.size > 0 and (args.size / args.cell + 1) ** 2 <= MAX_POINTS
            and abs(args.size / args.cell - round(args.size / args.cell)) < 1e-9):
        raise ConfigError(f"--size must be a positive whole number of cells with at most "
                          f"{MAX_POINTS} points, got {args.size} m at {args.cell} m")
    if not 0.0 <= args.grade <= 0.5:
        raise ConfigError(f"--grade must be in [0, 0.5], got {args.grade}")
    if not 1 <= args.waves <= 64:
        raise ConfigError(f"--waves must be in [1, 64], got {args.waves}")
    t = hills(seed=args.seed, size=args.size, cell=args.cell, grade=args.grade,
              waves=args.waves)
    write_terrain(t, args.out)
    h = t.heights
    gy, gx = np.gradient(h, t.cell)
    steepest = float(np.hypot(gx, gy).max())
    data = {"path": str(args.out), "columns": t.columns, "rows": t.rows, "cell": t.cell,
            "periodic": t.periodic, "min": float(h.min()), "max": float(h.max()),
            "steepest_grade": steepest}
    text = (f"terrain {args.out}: {t.columns} x {t.rows} points, {t.cell:g} m cells, "
            f"periodic; heights {h.min():+.2f} .. {h.max():+.2f} m, steepest grade "
            f"{100 * steepest:.1f} %")
    return CommandResult(data=data, text=text)
