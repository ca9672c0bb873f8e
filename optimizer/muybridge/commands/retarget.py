"""`muybridge retarget --hybrids K --out DIR`: interspecies motion retargeting horse -> dog
(thesis §9.1): discrete (K hybrids, each optimisation seeded by the previous best through the
Grammar Writer) and continuous (model, s-d and motion in one grammar), with a per-model table
of validity, fitness, duty factor and stride errors."""

from __future__ import annotations

import argparse
from pathlib import Path

from . import CommandResult, add_json_flag
from .sd import add_study_options, base_gait_path, settings_from


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("retarget", help="retarget the horse's motion to a dog through hybrids "
                                        "(thesis §9.1)")
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--hybrids", type=int, default=3, help="K intermediate models")
    p.add_argument("--mode", choices=("discrete", "continuous", "both"), default="both")
    p.add_argument("--source", type=Path, default=None, help="default: the Dutch Warmblood")
    p.add_argument("--target", type=Path, default=None,
                   help="default: data/dog/german_shepherd.horse")
    p.add_argument("--continuous-generations", type=int, default=None)
    p.add_argument("--morph-weight", type=float, default=1.0,
                   help="weight of the morphology-distance component (continuous)")
    add_study_options(p, population=30, generations=20)
    add_json_flag(p)
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> CommandResult:
    from ..errors import ConfigError
    from ..model import DEFAULT_MODEL
    from ..morph.dog import DOG_MODEL
    from ..morph.retarget import run_retarget

    if args.hybrids < 0:
        raise ConfigError("--hybrids must be >= 0")
    result = run_retarget(args.out, source_path=args.source or DEFAULT_MODEL,
                          target_path=args.target or DOG_MODEL, k=args.hybrids,
                          base_gait=base_gait_path(args), settings=settings_from(args),
                          mode=args.mode, continuous_generations=args.continuous_generations,
                          morph_weight=args.morph_weight, progress=not args.quiet)
    return CommandResult(data=result, text=result["report"])
