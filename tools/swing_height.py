"""Where the physics trot's high swing is, and what lowering it does (issue 14): markdown.

    .venv/bin/python tools/swing_height.py [--out results/swing-height/README.md] [--cycles 6]
                                           [--gait data/optimised/trot-3ms.gait]

A 3 m/s trot (default: the evolved data/optimised/trot-3ms.gait; horse profile, Fr 0.75) on
the default horse, MuJoCo:
1. Per twentieth of each limb's cycle (its curves' phase): the share of steps its hoof is in
   contact and the hoof's mean height, the evolved trot beside the published one
   (data/seed/trot.gait) posed kinematically with the trunk standing (what its joint angles
   lift the hooves to; the published trot falls in physics, so it has no physics row).
2. The swing lowered: every limb curve's swing part (from the curve phase of its pair's
   measured lift-off to the cycle's end) scaled by k about the straight line between its two
   ends, the stance untouched; per k: valid, hoof flight (`sim.measure`), duty factors,
   strides, speed.
3. How closely the spring-dampers track the targets in swing and stance (rms, max).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from muybridge import REPO_ROOT
from muybridge.fitness import kinematic
from muybridge.model import LIMBS
from muybridge.motion.gaitfile import load_gait
from muybridge.motion.slots import AdjustedMotion
from muybridge.sim.control import as_curve, motion_curves
from muybridge.sim.measure import ValidityLimits, invalid_reason
from muybridge.sim.simulator import SimConfig, Simulator

GAIT = REPO_ROOT / "data" / "optimised" / "trot-3ms.gait"
SEED = REPO_ROOT / "data" / "seed" / "trot.gait"
BINS = 20
SCALES = (1.0, 0.9, 0.8, 0.75, 0.7, 0.6)
TRACKED = ("FL_shoulder.flex", "FL_elbow.flex", "FL_carpus.flex", "FL_fetlock.flex",
           "HL_hip.flex", "HL_stifle.flex", "HL_hock.flex", "HL_fetlock.flex")


def swing_scaled(curves: dict, lift: dict[str, float], k: float) -> dict:
    """The curves with each limb curve's swing part scaled by k about its end-to-end line."""
    out = {}
    for key, curve in curves.items():
        pair = key[0] if key[0] in ("fore", "hind") else None
        if pair is None:
            out[key] = curve
            continue
        f, d = as_curve(curve), lift[pair]
        e0, e1 = float(f(np.array([d]))[0]), float(f(np.array([1.0]))[0])

        def scaled(p: np.ndarray, f=f, d=d, e0=e0, e1=e1) -> np.ndarray:
            p = np.mod(p, 1.0)
            v = np.array(f(p), dtype=float)
            sw = p >= d
            line = e0 + (p[sw] - d) / (1 - d) * (e1 - e0)
            v[sw] = line + k * (v[sw] - line)
            return v
        out[key] = scaled
    return out


def _shown(path: Path) -> str:
    path = path.resolve()
    return str(path.relative_to(REPO_ROOT)) if path.is_relative_to(REPO_ROOT) else str(path)


def _row(values: np.ndarray, fmt: str) -> str:
    return " | ".join(fmt % v for v in values)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "results" / "swing-height" /
                    "README.md")
    ap.add_argument("--cycles", type=int, default=6)
    ap.add_argument("--gait", type=Path, default=GAIT, help="the trot to measure")
    args = ap.parse_args()
    t0 = time.perf_counter()
    gait = load_gait(args.gait)
    config = SimConfig(gait="trot", froude=0.75, profile="horse", cycles=args.cycles, threads=1)
    lines = ["# Where the physics trot's hooves swing high, and lowering them (issue 14)", "",
             f"Made by `tools/swing_height.py` ({args.cycles} measured cycles a run, "
             f"`{_shown(args.gait)}` at 3.0 m/s under the horse profile, MuJoCo, "
             "default horse and spring-dampers).", ""]
    with Simulator(config=config) as sim:
        m, tr = sim.run_traced(gait)
        meas = sim.plan.measured(tr.t)
        phase = np.mod(sim.plan.limb_phases(tr.t)[meas], 1.0)
        bins = np.minimum((phase * BINS).astype(int), BINS - 1)
        contact, hoof_z = tr.contact[meas].astype(bool), tr.hoof[meas, :, 2]
        kin = kinematic.measure(AdjustedMotion(load_gait(SEED)), [1.0])
        seed_z = kin.hoof_height[0, 0]  # (4, 100) with the trunk standing
        heads = " | ".join(f"{100 * b // BINS}" for b in range(BINS))
        lines += ["## 1. The hooves over each limb's cycle", "",
                  "Columns: the limb's curve phase (% of its cycle, bin start). Contact: % of "
                  "the bin's steps with the hoof down; height: the hoof sole's mean height (cm). "
                  "The published trot: its kinematic hoof height with the trunk standing (its "
                  "lowest sole at 0).", "",
                  f"| limb | row | {heads} |", "|---|---|" + "---|" * BINS]
        for k, limb in ((0, "FL"), (2, "HL")):
            c = [100 * contact[bins[:, k] == b, k].mean() for b in range(BINS)]
            z = [100 * hoof_z[bins[:, k] == b, k].mean() for b in range(BINS)]
            s = seed_z[k, ::seed_z.shape[1] // BINS] - seed_z[k].min()
            lines += [f"| {limb} | evolved, contact % | {_row(np.array(c), '%.0f')} |",
                      f"| {limb} | evolved, height (cm) | {_row(np.array(z), '%.0f')} |",
                      f"| {limb} | published, kinematic (cm) | {_row(100 * s, '%.0f')} |"]
        lift = {"fore": float(np.mean([m.duty_factor["FL"], m.duty_factor["FR"]])),
                "hind": float(np.mean([m.duty_factor["HL"], m.duty_factor["HR"]]))}
        curves = motion_curves(gait)
        runs = sim.run([swing_scaled(curves, lift, k) for k in SCALES])
        lines += ["", "## 2. The swing scaled by k (the stance untouched)", "",
                  f"Each limb curve's part from the measured lift-off (fore {lift['fore']:.2f}, "
                  f"hind {lift['hind']:.2f} of the cycle) to the cycle's end, scaled by k about "
                  "the line between its two ends. Flight: the hoof's highest point above its "
                  "stance height (`sim.measure`, the flight component's measure; its limits "
                  "0.27 m fore, 0.17 m hind).", "",
                  "| k | valid | flight fore / hind (m) | duty FL FR HL HR | stride FL FR HL HR "
                  "(m) | speed (m/s) |", "|---|---|---|---|---|---|"]
        for k, r in zip(SCALES, runs, strict=True):
            why = invalid_reason(r, ValidityLimits())
            fl = (np.mean([r.hoof_flight[x] for x in ("FL", "FR")]),
                  np.mean([r.hoof_flight[x] for x in ("HL", "HR")]))
            duty = " ".join(f"{r.duty_factor[x]:.2f}" for x in LIMBS)
            stride = " ".join(f"{r.stride_length[x]:.2f}" for x in LIMBS)
            lines.append(f"| {k:g} | {'yes' if why is None else why} | {fl[0]:.2f} / "
                         f"{fl[1]:.2f} | {duty} | {stride} | "
                         f"{r.distance / r.measured_seconds:.2f} |")
        names = sim.skeleton.dof_names()
        lines += ["", "## 3. Tracking error of the spring-dampers (evolved trot)", "",
                  "| DOF | target range (deg) | stance rms | swing rms | swing max (deg) |",
                  "|---|---|---|---|---|"]
        for dof in TRACKED:
            i = names.index(dof)
            e = np.degrees(tr.q[meas, i] - tr.q_target[meas, i])
            swing = ~contact[:, 0 if dof.startswith("F") else 2]
            target = np.degrees(tr.q_target[meas, i])
            lines.append(f"| {dof} | {target.min():.0f} to {target.max():.0f} | "
                         f"{np.sqrt(np.mean(e[~swing] ** 2)):.1f} | "
                         f"{np.sqrt(np.mean(e[swing] ** 2)):.1f} | {np.abs(e[swing]).max():.1f} |")
    lines += ["", f"({time.perf_counter() - t0:.0f} s.)", ""]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
