"""`muybridge demo`: the main job in a few minutes — a short concatenating-grammar optimisation
of the evolved Fr 0.75 trot on the physics horse, ending with where its results and plots are."""

from __future__ import annotations

import argparse
from pathlib import Path

from . import CommandResult, add_json_flag

DEMO_CONFIG = "demo"  # data/experiments/demo.toml


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "demo", help="a short GE optimisation of the trot on the physics horse (minutes)",
        description="Evolve the Fr 0.75 trot (data/optimised/trot-fr075.gait, itself evolved "
                    "from the published seed trot, which falls on the physics horse) with the "
                    "concatenating functions grammar (thesis Listing 8.1, with the stance phase "
                    "warp extension) for a few generations "
                    "on the default physics backend, re-simulate the best for 10 cycles, and "
                    "print where the gait file, statistics and plots are.")
    p.add_argument("--out", metavar="DIR", default="out/demo/optimise",
                   help="results directory (default out/demo/optimise)")
    p.add_argument("--seed", type=int, default=1, help="GE seed (default 1)")
    p.add_argument("--generations", type=int, help="override the demo's generations")
    p.add_argument("--population", type=int, help="override the demo's population size")
    p.add_argument("--config", default=DEMO_CONFIG,
                   help="optimisation config (default data/experiments/demo.toml)")
    p.add_argument("--resume", action="store_true", help="continue an interrupted demo")
    add_json_flag(p)
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> CommandResult:
    from ..experiments.config import load_config
    from ..experiments.runner import optimise
    from .optimise import describe

    out = Path(args.out)
    if args.resume:
        summary = optimise(None, out, resume=True)
    else:
        config = load_config(args.config)
        sizes = {k: v for k, v in (("generations", args.generations),
                                   ("population_size", args.population)) if v is not None}
        if sizes:
            config = config.with_ge(**sizes)
        summary = optimise(config, out, seed=args.seed)
    text = describe(summary)
    files = summary["files"]
    text += ("\n\ndemo results: " + str(out) + "\n"
             f"  best gait:    {files['best_gait']}  (muybridge simulate {files['best_gait']}"
             f" --froude {summary['verify']['predicted']['froude']:g} --cycles 10 --plot DIR)\n"
             f"  fitness plot: {files['fitness_plot']}\n"
             f"  statistics:   {files['stats']}\n"
             + (f"  gait plots:   {files['plots']}/footfall.png, joint_curves_fore.png, "
                f"joint_curves_hind.png, trunk.png\n" if "plots" in files else "")
             + f"  verification: {files.get('verify', '-')}")
    return CommandResult(data=summary, text=text)
