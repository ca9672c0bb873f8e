"""`muybridge herd --ages 26,52,84 --sex filly,colt --out DIR`: a herd of VMS horses (thesis
§9.2), each with spring-dampers and motion optimised for it by the sequential approach
(§9.2.3), exported as per-morphology gait libraries listed in DIR/herd.json (format
muybridge-herd 1) and USD; `--install` puts it where the Godot herd scene reads it."""

from __future__ import annotations

import argparse
from pathlib import Path

from . import CommandResult, add_json_flag
from .sd import _floats, add_study_options, base_gait_path, settings_from


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("herd", help="optimise and export a herd of horses of several ages and "
                                    "sexes (thesis §9.2)")
    p.add_argument("--ages", required=True, help="weeks, comma-separated (e.g. 26,52,84)")
    p.add_argument("--sex", default="filly,colt", help="colt, filly or both (comma-separated)")
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--count", type=int, default=4, help="horses of each morphology in the scene")
    p.add_argument("--install", nargs="?", const="godot", default=None, metavar="DIR",
                   help="also copy the herd into DIR (default: godot_project/data/herd)")
    p.add_argument("--no-usd", action="store_true", help="skip the USD stages")
    add_study_options(p, population=30, generations=20)
    add_json_flag(p)
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> CommandResult:
    from .. import REPO_ROOT
    from ..errors import ConfigError
    from ..model.allometry import SEXES
    from ..morph.herd import run_herd

    ages = _floats(args.ages)
    sexes = [s for s in args.sex.split(",") if s]
    bad = [s for s in sexes if s not in SEXES]
    if bad or not sexes or not ages:
        raise ConfigError(f"--sex takes {', '.join(SEXES)} (comma-separated), --ages weeks")
    install = None
    if args.install is not None:
        install = (REPO_ROOT / "godot_project" / "data" / "herd" if args.install == "godot"
                   else Path(args.install))
    result = run_herd(args.out, ages=ages, sexes=sexes, settings=settings_from(args),
                      base_gait=base_gait_path(args), count=args.count, usd=not args.no_usd,
                      install=install, progress=not args.quiet)
    lines = [f"herd of {result['horses']} horses, {len(result['members'])} morphologies: "
             f"{result['manifest']}"]
    for m in result["members"]:
        o = m["optimisation"]
        lines.append(f"  {m['label']:<16} hip {m['hip_height']:.3f} m (Table 9.1 "
                     f"{o['hip_height_predicted']:.3f}), {m['mass']:.0f} kg, x{m['count']}: "
                     f"scan x{o['scan_scale']:g}, s-d {o['sd_score']:.1f}, motion "
                     f"{o['motion_score']:.1f}; stands {o['stands']}, trots {o['trots']}, "
                     f"in range {o['in_range']}")
    if result["installed"]:
        lines.append(f"installed into {result['installed']}")
    return CommandResult(data=result, text="\n".join(lines))
