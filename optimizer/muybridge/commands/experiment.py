"""`muybridge experiment NAME --runs R`: the chapter 8 experiment suite (thesis §8.2-8.4)."""

from __future__ import annotations

import argparse

from ..errors import ConfigError
from . import CommandResult, add_json_flag


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "experiment", help="run a chapter 8 experiment (grammars, weights, joint freedom, "
                           "terrain) and write its report",
        description="Run every variant of an experiment R times (seeds first_seed..), reusing "
                    "finished runs and resuming interrupted ones, then write summary.json, "
                    "report.md (Table 8.2 style) and the Fig. 8.3/8.7/8.8-style plots.")
    p.add_argument("name", metavar="NAME", nargs="?",
                   help="experiment (a name in data/experiments/ or a TOML path); "
                        "omit it to list them")
    p.add_argument("--runs", type=int, help="runs per variant (default: the experiment's)")
    p.add_argument("--workers", type=int, default=1,
                   help="runs in parallel local processes (default 1)")
    p.add_argument("--ray", metavar="ADDRESS", help="run on a Ray cluster ('local' starts one)")
    p.add_argument("--out", metavar="DIR", help="results directory (default results/NAME)")
    p.add_argument("--variants", metavar="A,B", help="only these variants")
    p.add_argument("--population", type=int, metavar="P",
                   help="population size of every variant (a cheaper version; the report "
                        "states the sizes)")
    p.add_argument("--generations", type=int, metavar="G",
                   help="generations of every variant; schedules (Tables 8.3/8.4) keep "
                        "their share of the run")
    p.add_argument("--finished-only", action="store_true",
                   help="run nothing: write the summary and report of the finished runs")
    add_json_flag(p)
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> CommandResult:
    from ..experiments.suite import experiment_names, load_experiment, run_experiment

    if not args.name:
        names = experiment_names()
        return CommandResult(data={"experiments": names},
                             text="experiments: " + ", ".join(names))
    if args.runs is not None and args.runs < 1:
        raise ConfigError("--runs must be >= 1")
    if args.workers < 1:
        raise ConfigError("--workers must be >= 1")
    for flag in ("population", "generations"):
        value = getattr(args, flag)
        if value is not None and value < 1:
            raise ConfigError(f"--{flag} must be >= 1")
    exp = load_experiment(args.name)
    variants = [v for v in (args.variants or "").split(",") if v]
    s = run_experiment(exp, runs=args.runs, out=args.out, workers=args.workers, ray=args.ray,
                       variants=variants, population=args.population,
                       generations=args.generations, finished_only=args.finished_only)
    lines = [f"{exp.name}: {exp.title} (up to {s['runs']} runs per variant)",
             f"  {'variant':28s} {'avg best':>10s} {'std err':>8s} {'avg avg':>10s}  "
             f"verified valid / within tolerance"]
    for r in s["variants"]:
        lines.append(f"  {r['label']:28s} {r['best']['mean']:10.2f} "
                     f"{r['best']['std_err']:8.2f} {r['average']['mean']:10.1f}  "
                     f"{r['verified_valid']}/{r['runs']} valid, "
                     f"{r['verified_pass']}/{r['runs']} within")
    if "traversal" in s:
        for t in s["traversal"]["results"]:
            tt = t["traversal_seconds"]
            lines.append(f"  traversal {t['motion']:32s} "
                         + (f"{tt:.2f} s" if tt is not None else "did not finish"))
    out = s["figures"][0]["path"].rsplit("/", 1)[0] if s["figures"] else "."
    lines.append(f"  report: {out}/report.md  plots: "
                 + ", ".join(f["path"] for f in s["figures"]))
    return CommandResult(data=s, text="\n".join(lines))
