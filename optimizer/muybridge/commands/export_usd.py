"""`muybridge export usd`: the horse as OpenUSD (UsdSkel) for DCC tools (thesis §10.3 output).

Registered under `muybridge export` by `commands/export.py` (it finds `register_export`).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from . import CommandResult, add_json_flag, add_session_flags, session_from_flags


def register_export(export_sub: argparse._SubParsersAction) -> None:
    p = export_sub.add_parser(
        "usd", help="UsdSkel stage: skeleton, skinned body with its coat, one cycle per gait",
        description="Write a UsdSkel stage (SkelRoot /Horse, Skeleton, SkelAnimations, the "
                    "smooth skinned body and its coat material) with one cycle of each "
                    "natural gait at its Table 10.2 Froude number (adjusted by "
                    "data/gaits/adjusters/ when present), optionally a "
                    "baked KGTS plan and a physics recording as animated rigid Xforms. The "
                    "stage is checked after writing. Layout: usd/README.md.")
    p.add_argument("--out", type=Path, required=True, help="file to write (.usda, .usdc, .usd)")
    p.add_argument("--record", type=Path, metavar="SIM.npz",
                   help="physics recording (muybridge simulate --record) as rigid Xforms")
    p.add_argument("--default", metavar="CLIP",
                   help="bound animation / default variant (default: plan, else session, else "
                        "trot)")
    add_clip_arguments(p)
    p.add_argument("--no-geometry", action="store_true", help="skeleton and animations only")
    add_json_flag(p)
    p.set_defaults(handler=run_usd)


def add_clip_arguments(p: argparse.ArgumentParser) -> None:
    """The clips to export (`export usd` and `export gltf`)."""
    p.add_argument("--plan", type=Path, metavar="PLAN",
                   help="bake this KGTS plan file (Table 10.2 format, e.g. "
                        "data/plans/table_10_2.toml) as the 'plan' animation")
    add_session_flags(p, "bake as the 'session' animation")
    p.add_argument("--gaits", default="walk,trot,canter,gallop",
                   help="comma-separated gaits to export one cycle of (default: all four)")
    p.add_argument("--fps", type=float, default=24.0,
                   help="time codes per second (24: Blender puts time code t on frame t)")
    p.add_argument("--model", type=Path, help="horse model file (default: the Dutch Warmblood)")
    p.add_argument("--motion-dir", type=Path, metavar="DIR",
                   help="per-gait motion data (default: data/gaits/motion)")
    p.add_argument("--adjuster-dir", type=Path, metavar="DIR",
                   help="gait adjusters (default: data/gaits/adjusters)")
    p.add_argument("--no-adjusters", action="store_true", help="export the unadjusted motion")


def clips_from_arguments(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    """(skeleton, clips) from `add_clip_arguments`' options."""
    from ..errors import ConfigError
    from ..export.usd import CYCLE_FROUDE, gait_cycle_clip, kgts_clip, kgts_data, plan_clip
    from ..model import DEFAULT_MODEL, load_skeleton
    from ..motion.gaitdata import NATURAL_GAITS, load_adjuster, load_gait_motion

    if not args.fps > 0:
        raise ConfigError(f"--fps must be positive, got {args.fps}")
    gaits = [g.strip() for g in args.gaits.split(",") if g.strip()]
    bad = [g for g in gaits if g not in NATURAL_GAITS]
    if bad:
        raise ConfigError(f"unknown gaits {bad}", hint=f"use {','.join(NATURAL_GAITS)}")
    skeleton = load_skeleton(args.model or DEFAULT_MODEL)
    # the reference KGTS's timing (stride frequency compensated for limb extent, §10.3), so
    # the one-cycle clips run at the speed the plan and the game use
    data = kgts_data(skeleton) if not (args.motion_dir or args.adjuster_dir
                                       or args.no_adjusters) else None
    clips = []
    for g in gaits:
        adjuster = None if args.no_adjusters else load_adjuster(g, args.adjuster_dir)
        f = None if data is None else data.stride_frequency(g, CYCLE_FROUDE[g])
        clips.append(gait_cycle_clip(skeleton, g, load_gait_motion(g, args.motion_dir),
                                     adjuster=adjuster, fps=args.fps, stride_frequency=f))
    if args.plan is not None:
        if data is None:
            raise ConfigError("--plan runs the KGTS on the repository's gait data",
                              hint="drop --motion-dir/--adjuster-dir/--no-adjusters")
        from ..kgts.plan import read_plan

        profile = read_plan(args.plan).profile  # a plan in another gait profile plays in it
        clips.append(plan_clip(skeleton, args.plan, fps=args.fps,
                               data=data if profile == "thesis" else kgts_data(skeleton,
                                                                               profile)))
    if args.session is not None:
        if data is None:
            raise ConfigError("--session runs the KGTS on the repository's gait data",
                              hint="drop --motion-dir/--adjuster-dir/--no-adjusters")
        kgts, end = session_from_flags(data, args)  # as `kgts run --session` replays it
        clips.append(kgts_clip(skeleton, kgts, float(end), data, "session",
                               {"session": str(args.session),
                                "thesis": "section 10.3.2 (the control surface)"}, args.fps))
    elif args.mode or args.auto_check or args.midi_map:
        raise ConfigError("--mode, --auto-check and --midi-map are for --session")
    if not clips:
        raise ConfigError("nothing to export", hint="give --gaits, --plan or --session")
    return skeleton, clips


def run_usd(args: argparse.Namespace) -> CommandResult:
    from ..export.usd import UsdExportError, check_usd, read_recording, write_usd

    skeleton, clips = clips_from_arguments(args)
    names = [c.name for c in clips]
    default = args.default or next((n for n in ("plan", "session", "trot") if n in names),
                                   names[0])
    recording = read_recording(args.record, skeleton) if args.record else None
    summary = write_usd(args.out, skeleton, clips, default_clip=default, recording=recording,
                        fps=args.fps, geometry=not args.no_geometry)
    check = check_usd(args.out)
    summary["check"] = {"checker": check.checker, "errors": check.errors,
                        "warnings": check.warnings}
    if not check.ok:
        raise UsdExportError(f"the written stage fails its checks: {check.errors[0]}",
                             file=args.out, hint=f"{len(check.errors)} error(s)")
    lines = [f"wrote {summary['out']} ({summary['bytes'] / 1024:.0f} KiB): {summary['joints']} "
             f"joints, {args.fps:g} time codes/s, bound animation '{default}' "
             f"(time codes 0-{summary['end_time_code']:.2f})",
             f"{'clip':<8} {'gait':<7} {'Fr':>5} {'f (Hz)':>7} {'samples':>8} {'end':>7}  adjusted"]
    for c in summary["clips"]:
        if "gait" not in c:  # a baked plan
            lines.append(f"{c['name']:<8} {c.get('steps', '')}: {c.get('duration_s', 0):.2f} s, "
                         f"{c.get('distance_m', 0):.1f} m, {c['samples']} samples, end "
                         f"{c['end']:.2f}")
            continue
        lines.append(f"{c['name']:<8} {c.get('gait', '-'):<7} {c.get('froude', 0):>5.2f} "
                     f"{c.get('stride_frequency_hz', 0):>7.3f} {c['samples']:>8} "
                     f"{c['end']:>7.2f}  {'yes' if c.get('adjusted') else 'no'}")
    if summary["mesh"]:
        lines.append(f"body mesh: {summary['mesh']['points']} points, "
                     f"{summary['mesh']['faces']} triangles, skinned (<= 4 joints a vertex)")
    if recording is not None:
        r = summary["recording"]
        lines.append(f"physics recording: {r['bodies']} rigid bodies, {r['duration_s']:.2f} s "
                     f"from {r['source']}")
    lines.append(f"checks: {check.checker}: no errors"
                 + (f", {len(check.warnings)} warning(s)" if check.warnings else ""))
    return CommandResult(data=summary, text="\n".join(lines))
