"""`muybridge sd --out DIR`: the spring-damper study of thesis §9.2.3-9.2.4 (uniform scan, then
sequential vs parallel GE optimisation for VMS models I and II, averaged over R runs), its
Fig. 9.6-9.9-style plots, the averaged-coefficients check and a report table."""

from __future__ import annotations

import argparse
from pathlib import Path

from . import CommandResult, add_json_flag


def _floats(text: str) -> list[float]:
    return [float(x) for x in text.split(",") if x.strip()]


def add_study_options(p: argparse.ArgumentParser, *, population: int, generations: int) -> None:
    """Options shared by `sd`, `herd` and `retarget` (thesis defaults in brackets)."""
    p.add_argument("--base-gait", type=Path, default=None,
                   help="the motion optimised for the base model (default: "
                        "data/optimised/GAIT.gait when present, else data/morph/base_GAIT.gait, "
                        "else the seed)")
    p.add_argument("--gait", default="trot")
    p.add_argument("--froude", type=float, default=1.31)
    p.add_argument("--population", type=int, default=population,
                   help=f"GE population (thesis 75; default {population})")
    p.add_argument("--sd-generations", type=int, default=generations,
                   help=f"s-d GE generations (thesis 50; default {generations})")
    p.add_argument("--motion-generations", type=int, default=generations,
                   help=f"motion GE generations (thesis 50; default {generations})")
    p.add_argument("--cycles", type=int, default=4, help="measured gait cycles per evaluation")
    p.add_argument("--warmup", type=int, default=2, help="unmeasured cycles after release")
    p.add_argument("--invalid", choices=("graded", "thesis"), default="graded",
                   help="how invalid motion scores (thesis: all 10000)")
    p.add_argument("--scales", default=None, metavar="S,S,...",
                   help="the uniform s-d scan's scale factors (default 0.05 .. 1.0 by 0.05, "
                        "continued for models heavier than the base; retargeting: 24 "
                        "log-spaced from 0.01 to 1.5)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--threads", type=int, default=1, help="physics threads (default 1: the "
                                                          "machine is shared)")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")


def base_gait_path(args: argparse.Namespace) -> Path:
    """The motion optimised for the base model: --base-gait, else the physics-optimised
    data/optimised/GAIT.gait, else chapter 9's own data/morph/base_GAIT.gait, else the seed
    (which falls on the physics horse: its runs are invalid)."""
    from .. import DATA_DIR

    if args.base_gait is not None:
        return args.base_gait
    for candidate in (DATA_DIR / "optimised" / f"{args.gait}.gait",
                      DATA_DIR / "morph" / f"base_{args.gait}.gait"):
        if candidate.is_file():
            return candidate
    return DATA_DIR / "seed" / f"{args.gait}.gait"


def settings_from(args: argparse.Namespace, parallel_generations: int | None = None):
    from ..morph.study import StudySettings

    extra = {}
    if args.scales:
        extra["scales"] = tuple(_floats(args.scales))
    return StudySettings(**extra,
        gait=args.gait, froude=args.froude, population=args.population,
        sd_generations=args.sd_generations, motion_generations=args.motion_generations,
        parallel_generations=(parallel_generations if parallel_generations is not None
                              else args.motion_generations),
        cycles=args.cycles, warmup_cycles=args.warmup, invalid=args.invalid, seed=args.seed,
        threads=args.threads)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sd", help="spring-damper study: sequential vs parallel optimisation "
                                  "for VMS models I and II (thesis §9.2.3)")
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--ages", default="52,26", help="ages of models I, II (weeks)")
    p.add_argument("--sex", default="filly", help="one sex for all, or one per age")
    p.add_argument("--runs", type=int, default=3, help="runs per approach and model (thesis 30)")
    p.add_argument("--parallel-generations", type=int, default=None,
                   help="parallel GE generations (default: --motion-generations)")
    add_study_options(p, population=30, generations=20)
    add_json_flag(p)
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> CommandResult:
    from ..errors import ConfigError
    from ..morph.sd_study import run_sd_study

    ages = _floats(args.ages)
    sexes = args.sex.split(",")
    if len(sexes) == 1:
        sexes = sexes * len(ages)
    if len(sexes) != len(ages) or not ages:
        raise ConfigError("--sex gives one sex, or one per --ages entry")
    if args.runs < 1:
        raise ConfigError("--runs must be at least 1")
    result = run_sd_study(args.out, ages=ages, sexes=sexes, runs=args.runs,
                          base_gait=base_gait_path(args),
                          settings=settings_from(args, args.parallel_generations),
                          progress=not args.quiet)
    text = (args.out / "report.md").read_text(encoding="utf-8")
    return CommandResult(data=result, text=text)
