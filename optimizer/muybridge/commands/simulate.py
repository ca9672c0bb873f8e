"""`muybridge simulate GAIT_FILE`: run a gait on the physics horse (the PQS, thesis §8.1.2) and
score it."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from ..errors import ConfigError
from . import CommandResult, add_json_flag, add_profile_flag


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "simulate", help="simulate a gait on the physics horse and score it (thesis §8.1.2)",
        description="Lock the joints at stance, release, ramp the gait in, run the warm-up "
                    "cycles, then measure duty factors, stride lengths, distance, energy and "
                    "balance over the measured cycles and score them (eq 8.2-8.9).")
    p.add_argument("gait_file", metavar="GAIT_FILE", help="gait motion file (.gait or .json)")
    p.add_argument("--gait", default="trot", help="gait pattern: Table B.3 phase offsets and "
                   "the Table 4.2 symmetry (walk, trot, canter, gallop; default trot)")
    p.add_argument("--froude", type=float, default=1.0, help="Froude number (default 1.0)")
    p.add_argument("--offsets", metavar="FL,FR,HL,HR",
                   help="limb phase offsets in [0, 1) instead of the gait's Table B.3 pattern")
    add_profile_flag(p)
    p.add_argument("--cadence", type=float, default=1.0,
                   help="cycle frequency over the profile's predicted stride frequency "
                   "(default 1; the predictions scored against stay)")
    p.add_argument("--cycles", type=int, default=4, help="measured gait cycles (default 4)")
    p.add_argument("--warmup", type=int, default=2,
                   help="cycles after release not measured, the ramp inside (default 2)")
    p.add_argument("--backend", choices=("mujoco", "newton"), default="mujoco")
    p.add_argument("--terrain", metavar="T", help="terrain name in data/terrain/ or a file")
    p.add_argument("--model", metavar="FILE", help="horse model file (default: Dutch Warmblood)")
    p.add_argument("--kd", metavar="FILE", help="spring-damper file (default: the model's)")
    p.add_argument("--dt", type=float, default=0.002, help="time step (s, default 0.002)")
    p.add_argument("--friction", type=float, default=1.0,
                   help="ground friction coefficient (default 1.0)")
    p.add_argument("--threads", type=int, help="physics threads (default: every core)")
    p.add_argument("--no-balance", action="store_true",
                   help="switch off the §7.2.2 corrective trunk torques")
    p.add_argument("--weights", metavar="K=V,...",
                   help="fitness weights, e.g. stride=1,duty=1,energy=1,distance=3,deviation=0")
    p.add_argument("--record", metavar="OUT.npz", help="store body transforms over time")
    p.add_argument("--fps", type=float, default=60.0, help="frames per second of --record")
    p.add_argument("--plot", metavar="DIR", type=Path,
                   help="write footfall, joint-curve and trunk plots here")
    add_json_flag(p)
    p.set_defaults(handler=run)


def _weights(text: str | None):  # type: ignore[no-untyped-def]
    from ..fitness.physics import FitnessWeights

    if not text:
        return FitnessWeights()
    values: dict[str, float] = {}
    for part in text.split(","):
        key, sep, val = part.partition("=")
        key = key.strip()
        if not sep or key not in FitnessWeights.__dataclass_fields__:
            raise ConfigError(f"bad --weights entry {part!r}",
                              hint="keys: stride, duty, energy, distance, deviation")
        try:
            values[key] = float(val)
        except ValueError:
            raise ConfigError(f"--weights {key}: not a number: {val!r}") from None
    try:
        return FitnessWeights(**values)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None


def _offsets(text: str | None) -> tuple[float, float, float, float] | None:
    if text is None:
        return None
    try:
        values = tuple(float(x) for x in text.split(","))
    except ValueError:
        values = ()
    if len(values) != 4 or not all(0 <= v < 1 for v in values):
        raise ConfigError(f"--offsets {text!r}: four numbers in [0, 1), FL,FR,HL,HR")
    return values  # type: ignore[return-value]


def run(args: argparse.Namespace) -> CommandResult:
    from dataclasses import replace

    from ..fitness.physics import PhysicsFitness
    from ..motion.gaitfile import read_gait_blocks, read_gait_json_blocks
    from ..sim.mjcf import BalanceSettings, ContactSettings, PhysicsSettings
    from ..sim.simulator import SimConfig

    for name, value, ok in (("--froude", args.froude, args.froude > 0),
                            ("--cycles", args.cycles, args.cycles >= 1),
                            ("--warmup", args.warmup, args.warmup >= 1),
                            ("--dt", args.dt, 0 < args.dt <= 0.01),
                            ("--fps", args.fps, args.fps > 0),
                            ("--friction", args.friction, 0 < args.friction <= 10),
                            ("--cadence", args.cadence, 0.5 <= args.cadence <= 2)):
        if not ok:
            raise ConfigError(f"{name} {value} is out of range")
    offsets = _offsets(args.offsets)
    path = Path(args.gait_file)
    blocks = read_gait_json_blocks(path) if path.suffix == ".json" else read_gait_blocks(path)
    gait = blocks[0] if len(blocks) == 1 else blocks
    physics = PhysicsSettings(timestep=args.dt,
                              contact=ContactSettings(friction=args.friction))
    if args.no_balance:
        physics = replace(physics, balance=BalanceSettings(stiffness=0.0, damping=0.0))
    config = SimConfig(gait=args.gait, froude=args.froude, cycles=args.cycles,
                       warmup_cycles=args.warmup, ramp_cycles=min(1.0, args.warmup),
                       physics=physics, backend=args.backend, threads=args.threads,
                       terrain=args.terrain, profile=args.profile, offsets=offsets,
                       cadence=args.cadence)
    weights = _weights(args.weights)
    start = time.perf_counter()
    fitness = PhysicsFitness(config, weights, skeleton=args.model, kd=args.kd)
    try:
        sim = fitness.simulator
        t0 = time.perf_counter()
        measured, trace = sim.run_traced(gait)
        sim_wall = time.perf_counter() - t0
        ev = fitness.rescore(measured)
    finally:
        fitness.close()
    wall = time.perf_counter() - start
    m = measured
    pred = fitness.predictions
    data = {
        "gait_file": str(path), "gait": args.gait, "froude": args.froude,
        "profile": config.profile, "offsets": list(sim.plan.limb_offsets),
        "cadence": config.cadence, "stride_frequency": sim.plan.stride_frequency,
        "backend": args.backend, "terrain": args.terrain,
        "valid": ev.valid, "fitness": ev.fitness, "invalid_reason": ev.invalid_reason,
        "out_of_range": ev.out_of_range, "components": ev.components, "errors": ev.errors,
        "predicted": {"velocity": pred.velocity, "stride_frequency": pred.stride_frequency,
                      "stride_length": pred.stride_length, "duty_factor_fore": pred.duty_fore,
                      "duty_factor_hind": pred.duty_hind},
        "duty_factor": m.duty_factor, "stride_length": m.stride_length,
        "distance": m.distance, "velocity": m.velocity, "energy": m.energy,
        "energy_per_cycle": m.energy_per_cycle,
        "balance": {"energy": m.balance_energy, "torque_share": m.balance_torque_share,
                    "peak_fraction": m.balance_peak_fraction,
                    "saturated_fraction": m.balance_saturated_fraction},
        "trunk": {"max_pitch_deg": m.max_pitch_deg, "max_roll_deg": m.max_roll_deg,
                  "min_height": m.min_height, "max_height": m.max_height,
                  "lateral_drift": m.lateral_drift},
        "deviation_deg": m.deviation_deg,
        "sim_seconds": m.sim_seconds, "wall_seconds": wall, "physics_wall_seconds": sim_wall,
    }
    lines = [
        f"{path.name}: {args.gait} at Fr {args.froude:g} ({config.profile} profile) on "
        f"{args.backend}"
        + (f", terrain {args.terrain}" if args.terrain else ""),
        f"  fitness {ev.fitness:.3f}  " + ("valid" if ev.valid else
                                           f"INVALID ({ev.invalid_reason})")
        + (f"  out of range: {', '.join(ev.out_of_range)}" if ev.out_of_range else ""),
    ]
    if ev.components:
        lines.append("  components  " + "  ".join(f"{k} {v:.3f}"
                                                  for k, v in ev.components.items()))
    lines += [
        f"  predicted   v {pred.velocity:.2f} m/s  stride {pred.stride_length:.2f} m  duty "
        f"{pred.duty_fore:.3f}/{pred.duty_hind:.3f}  f {pred.stride_frequency:.3f} Hz"
        + (f"  (played at {sim.plan.stride_frequency:.3f} Hz, cadence {config.cadence:g})"
           if config.cadence != 1 else ""),
        "  duty factor " + "  ".join(f"{k} {v:.3f}" for k, v in m.duty_factor.items()),
        "  stride (m)  " + "  ".join(f"{k} {v:.3f}" for k, v in m.stride_length.items()),
        f"  distance {m.distance:.2f} m in {m.measured_seconds:.2f} s ({m.velocity:.2f} m/s), "
        f"energy {m.energy_per_cycle:.0f} J/cycle",
        f"  balance: {100 * m.balance_torque_share:.1f} % of the joint torque, "
        f"{m.balance_energy:.0f} J, peak {100 * m.balance_peak_fraction:.0f} % of its bound",
        f"  trunk: pitch <= {m.max_pitch_deg:.1f} deg, roll <= {m.max_roll_deg:.1f} deg, height "
        f"{m.min_height:+.3f} .. {m.max_height:+.3f} m",
        f"  simulated {m.sim_seconds:.2f} s in {sim_wall:.2f} s wall ({wall:.2f} s in all)",
    ]
    if args.record:
        from ..sim.record import write_record

        write_record(args.record, sim, trace, fps=args.fps,
                     extra_metadata={"gait_file": str(path)})
        data["record"] = args.record
        lines.append(f"  record: {args.record}")
    if args.plot:
        from ..plots.simulation import footfall_png, joint_curves_png, trunk_png

        args.plot.mkdir(parents=True, exist_ok=True)
        title = f"{path.stem}: {args.gait}, Fr {args.froude:g}"
        plots = [
            footfall_png(args.plot / "footfall.png", trace, sim.plan, f"{title}: hoof contact"),
            joint_curves_png(args.plot / "joint_curves_fore.png", trace, sim.plan,
                             sim.skeleton, limbs=("FL", "FR"), title=f"{title}: fore limbs"),
            joint_curves_png(args.plot / "joint_curves_hind.png", trace, sim.plan,
                             sim.skeleton, limbs=("HL", "HR", "neck"),
                             title=f"{title}: hind limbs and neck"),
            trunk_png(args.plot / "trunk.png", trace, sim.plan,
                      sim.skeleton.rest_root_position[2], f"{title}: trunk"),
        ]
        data["plots"] = [str(p) for p in plots]
        lines.append(f"  plots: {', '.join(str(p) for p in plots)}")
    return CommandResult(data=data, text="\n".join(lines))
