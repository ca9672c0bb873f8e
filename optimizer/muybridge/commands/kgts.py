"""`muybridge kgts run PLAN` (the reference KGTS over a Table 10.2 plan) and `muybridge kgts
score` (the kinematic CMA score of a gait's motion and adjuster, §10.2.1)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from . import CommandResult, add_json_flag, add_profile_flag, add_session_flags, session_from_flags

_ROWS = ("FL", "HL", "HR", "FR")  # Table 10.3's column order


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("kgts", help="the Kinematic Gait Transition System (thesis ch. 10)")
    kinds = p.add_subparsers(dest="kgts_command", metavar="COMMAND", required=True)

    r = kinds.add_parser("run", help="run a plan (Table 10.2) or a controller session: "
                                     "transition stages, trace, Figs. 10.5/10.6")
    r.add_argument("plan", type=Path, nargs="?", default=None,
                   help="plan file (e.g. data/plans/table_10_2.toml)")
    add_session_flags(r, "instead of a plan")
    r.add_argument("--library", type=Path, default=None,
                   help="gait library JSON (default: built from the repository's data)")
    add_profile_flag(r, default=None, uses="the library built without --library",
                     unset="the plan's, else thesis (a --library carries its own)")
    r.add_argument("--trace", type=Path, default=None, metavar="OUT.jsonl",
                   help="write one JSON line per frame")
    r.add_argument("--fps", type=float, default=60.0, help="trace frames per second (60)")
    r.add_argument("--terrain", type=Path, default=None, metavar="FILE.terrain.json",
                   help="--trace: plant on this terrain (muybridge terrain) instead of the "
                        "flat ground")
    r.add_argument("--plot", type=Path, default=None, metavar="DIR",
                   help="write footfalls.png (Fig. 10.5), humerus.png (Fig. 10.6) and "
                        "kinematics.png")
    r.add_argument("--stride-frequency", choices=("no_slip", "eq_4_4"), default=None,
                   help="stride frequency rule (default: the library's, no_slip)")
    add_json_flag(r)
    r.set_defaults(handler=run_plan_command)

    s = kinds.add_parser("score", help="CMA score of a gait's motion (+ adjuster) over its "
                                       "Froude range (§10.2.1)")
    s.add_argument("--gait", required=True, choices=("walk", "trot", "canter", "gallop"))
    s.add_argument("--motion", type=Path, default=None,
                   help="gait file (default: data/gaits/motion/G.gait, else the trot seed)")
    s.add_argument("--adjuster", type=Path, default=None, help="gait file with an ADJUSTER "
                                                               "block (default: none)")
    s.add_argument("--froude", type=float, nargs="+", default=None,
                   help="Froude numbers (default: 5 midpoints of the gait's range)")
    s.add_argument("--threshold", type=float, default=None, metavar="M",
                   help="contact threshold above the ground plane (default 0.025 m)")
    add_profile_flag(s, uses="the Froude range and predictions")
    add_json_flag(s)
    s.set_defaults(handler=score_command)


def _stage_table(transitions: list[dict[str, Any]]) -> str:
    head = f"{'Transition':<20}" + "".join(f"{x:>12}" for x in
                                           ("Fore-left", "Hind-left", "Hind-right",
                                            "Fore-right"))
    lines = [head]
    for t in transitions:
        name = f"{t['from'].capitalize()} to {t['to'].capitalize()}"
        lines.append(f"{name:<20}" + "".join(f"{t['stages'][x]:>12g}" for x in _ROWS))
    return "\n".join(lines)


def run_plan_command(args: argparse.Namespace) -> CommandResult:
    import numpy as np

    from ..fileio import write_text_atomic
    from ..kgts.build import build_kgts_data
    from ..kgts.plan import read_plan, run_plan
    from ..model import DEFAULT_MODEL, load_skeleton

    if (args.plan is None) == (args.session is None):
        from ..kgts.data import KgtsError

        raise KgtsError("give a plan file or --session SESSION.mid (one of them)")
    plan = read_plan(args.plan) if args.plan is not None else None
    if args.library is not None:
        if args.profile is not None:
            from ..errors import ConfigError

            raise ConfigError("--profile builds a library from the repository's data; a "
                              "--library carries its own profile: give one of them")
        from ..export.library import read_library

        data = read_library(args.library)
    else:
        profile = args.profile or (plan.profile if plan is not None else "thesis")
        data = build_kgts_data(skeleton=load_skeleton(DEFAULT_MODEL), profile=profile)
    if args.stride_frequency:
        data = type(data)(data.gaits, data.hip_height, data.gravity,
                          data.settings.with_(stride_frequency=args.stride_frequency),
                          data.provenance)
    if not args.fps > 0:
        from ..kgts.data import KgtsError

        raise KgtsError(f"--fps must be positive, got {args.fps}")
    if args.terrain is not None and args.trace is None:
        from ..errors import ConfigError

        raise ConfigError("--terrain plants the --trace poses: give --trace too")
    if args.session is not None:
        kgts, duration = session_from_flags(data, args)
        end_sigma = float(kgts.sample([duration]).sigma[0])
    else:
        assert plan is not None
        kgts, _, end_sigma = run_plan(data, plan)
        duration = kgts.time_of(end_sigma)
    steps = plan.steps if plan is not None else []
    source = args.plan if plan is not None else args.session
    transitions = [{"from": c.source[0], "to": c.target[0], "cycle": c.cycle,
                    "time": c.time, "froude": [c.source[1], c.target[1]],
                    "stages": {limb: c.stages[limb] for limb in ("FL", "FR", "HL", "HR")}}
                   for c in kgts.changes if c.kind == "transition"]
    end_frame = kgts.sample([duration])
    data_out: dict[str, Any] = {
        "plan": str(source), "steps": plan.to_dict()["steps"] if plan is not None else [],
        "transitions": transitions,
        "changes": [c.to_dict() for c in kgts.changes],
        "cycles": end_sigma / kgts.S, "duration_s": duration,
        "distance_m": float(end_frame.root_x[0]),
        "stride_frequency_rule": data.settings.stride_frequency,
        "gaits": {g.name: {"motion": g.motion_source, "adjuster": g.adjuster_source,
                           "stride_frequency": {str(fr): data.stride_frequency(g.name, fr)
                                                for fr in sorted({s.froude for s in steps
                                                                  if s.gait == g.name})}}
                  for g in data.gaits.values()},
    }
    what = f"plan {source}: {len(steps)} steps" if plan is not None else \
        f"session {source}: {sum(1 for c in kgts.changes if c.kind == 'transition')} transitions"
    text = [f"KGTS {what}, {end_sigma / kgts.S:g} cycles, "
            f"{duration:.2f} s, {data_out['distance_m']:.1f} m "
            f"(stride frequency: {data.settings.stride_frequency})",
            "", "Transition cycle stages (thesis Table 10.3):", _stage_table(transitions)]
    if args.trace is not None:
        import json

        from ..kgts.planting import Planter, planted_records
        from ..kgts.terrain import load_terrain

        terrain = load_terrain(args.terrain) if args.terrain is not None else None
        times = np.arange(0.0, duration, 1.0 / args.fps)
        frames = kgts.sample(times)
        skeleton = load_skeleton(DEFAULT_MODEL)
        planted = Planter(kgts, skeleton, data.settings.planting, terrain).pose(times)
        records = planted_records(frames, planted, skeleton, terrain)
        lines = [json.dumps(r, allow_nan=False) for r in records]
        write_text_atomic(args.trace, "\n".join(lines) + "\n")
        data_out["trace"] = {"path": str(args.trace), "frames": len(frames), "fps": args.fps,
                             "planting": data.settings.planting.enabled,
                             "terrain": str(args.terrain) if args.terrain else None}
        text.append(f"\ntrace: {args.trace} ({len(frames)} frames at {args.fps:g} fps, "
                    f"planting {'on' if data.settings.planting.enabled else 'off'})")
    if args.plot is not None:
        from ..plots.kgts import plot_bone_rotation, plot_footfalls, plot_kinematics

        first_walk = next((s.froude for s in steps if s.gait == "walk"), None)
        unit = 1.0 / data.stride_frequency("walk", first_walk) if first_walk else None
        paths = [
            plot_footfalls(kgts, end_sigma, args.plot / "footfalls.png",
                           title=f"Footfalls: {(plan.title if plan else None) or source} "
                                 "(thesis Fig. 10.5)"),
            plot_bone_rotation(kgts, end_sigma, args.plot / "humerus.png", time_unit=unit),
            plot_kinematics(data, args.plot / "kinematics.png"),
        ]
        data_out["plots"] = [str(p) for p in paths]
        text.append("plots: " + ", ".join(str(p) for p in paths))
    return CommandResult(data=data_out, text="\n".join(text))


def score_command(args: argparse.Namespace) -> CommandResult:
    from dataclasses import replace

    from ..fitness.kinematic import DEFAULT_SETTINGS, cma_score
    from ..kgts.build import gait_sources, load_adjuster, load_motion

    motion_path = args.motion or gait_sources(args.gait)[0]
    motion, inner = load_motion(motion_path)
    adjuster = load_adjuster(args.adjuster) if args.adjuster else None
    settings = replace(DEFAULT_SETTINGS, profile=args.profile)
    if args.threshold is not None:
        settings = replace(settings, contact_threshold=args.threshold)
    s = cma_score(args.gait, motion, adjuster, froude=args.froude, settings=settings)
    data = {"gait": args.gait, "motion": str(motion_path),
            "adjuster": str(args.adjuster) if args.adjuster else None,
            "contact_threshold": settings.contact_threshold, **s.to_dict()}
    rows = [f"CMA score of {motion_path}"
            + (f" + {args.adjuster}" if args.adjuster else " (no adjuster)")
            + f" as a {args.gait}: {s.score:.2f} (0 is perfect; lower is better)",
            f"{'Fr':>6} {'duty F':>7} {'pred':>6} {'duty H':>7} {'pred':>6} "
            f"{'ext F':>7} {'ext H':>7} {'pred':>6} {'score':>8}"]
    for fr, d, e, p in zip(s.froude, s.duty, s.extent, s.per_froude, strict=True):
        rows.append(f"{fr:>6.3g} {d['fore']:>7.3f} {d['predicted_fore']:>6.3f} "
                    f"{d['hind']:>7.3f} {d['predicted_hind']:>6.3f} {e['fore']:>7.3f} "
                    f"{e['hind']:>7.3f} {e['predicted']:>6.3f} {p:>8.2f}")
    return CommandResult(data=data, text="\n".join(rows))
