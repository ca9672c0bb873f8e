#!/usr/bin/env python3
"""Footfall order of every verified best of an experiment, against Table B.3 (issue 14: "canter
and gallop: valid over 10 cycles with the Table B.3 footfall order").

Each run's best is re-simulated as its verification was (the run's own config, the
verification length, from standing); each hoof's touchdowns (`sim.measure` footfalls) are put
on the gait cycle (phase 0: the release, as the controller's clock), averaged on the circle,
and ordered. A limb's commanded offset is its Table B.3 phase (where its curves start: ground
contact by the data's convention), so the "lag" of a limb is its measured touchdown phase less
that offset, and the order matches when the measured touchdowns come in the commanded order.

    tools/footfall_order.py results/ch14-canter [--markdown OUT.md]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "optimizer"))

from muybridge.experiments.config import parse_config  # noqa: E402
from muybridge.experiments.fitness import MotionFitness  # noqa: E402
from muybridge.model.skeleton import LIMBS  # noqa: E402
from muybridge.motion.gaitfile import load_gait  # noqa: E402


def circular_mean(phases: list[float]) -> float | None:
    if not phases:
        return None
    x = sum(math.cos(2 * math.pi * p) for p in phases)
    y = sum(math.sin(2 * math.pi * p) for p in phases)
    return (math.atan2(y, x) / (2 * math.pi)) % 1.0


def order(phases: dict[str, float | None], start: float) -> str:
    """Limbs by phase from `start` (the first commanded touchdown); ties within 0.03 of a
    cycle joined by '+' (a diagonal pair)."""
    known = sorted(((p - start) % 1.0, limb) for limb, p in phases.items() if p is not None)
    groups: list[list[str]] = []
    last = None
    for p, limb in known:
        if last is not None and p - last < 0.03:
            groups[-1].append(limb)
        else:
            groups.append([limb])
        last = p
    return " ".join("+".join(g) for g in groups)


def run_row(run: dict) -> dict:
    out = REPO / run["out"]
    config = parse_config(json.loads((out / "config.json").read_text())["config"],
                          source=str(out / "config.json"))
    spec = config.verify_spec()
    with MotionFitness(spec) as fit:
        ev = fit.evaluate_gaits([load_gait(REPO / run["best_gait"])], early_stop=False)[0]
        plan = fit.physics.simulator.plan
    m = ev.measurements
    phases = {limb: circular_mean([(t - plan.lock_time) * plan.stride_frequency % 1.0
                                   for t in m.footfalls.get(limb, [])]) for limb in LIMBS}
    offsets = dict(zip(LIMBS, plan.limb_offsets, strict=True))
    first = min(offsets.values())
    lag = {limb: None if phases[limb] is None else
           ((phases[limb] - offsets[limb] + 0.5) % 1.0) - 0.5 for limb in LIMBS}
    return {"valid": ev.valid, "invalid": ev.invalid_reason, "speed": m.velocity,
            "commanded": order(offsets, first), "measured": order(phases, first),
            "lag": lag, "gait": plan.gait}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("results", type=Path, help="an experiment's results folder (summary.json)")
    p.add_argument("--markdown", type=Path, help="also write the table here")
    a = p.parse_args(argv)
    summary = json.loads((a.results / "summary.json").read_text())
    lines = ["| variant | seed | valid | speed (m/s) | Table B.3 order | measured order | "
             "touchdown lag FL / FR / HL / HR (cycle) |", "|---|---|---|---|---|---|---|"]
    for v in summary["variants"]:
        for run in v["per_run"]:
            r = run_row(run)
            lag = " / ".join("-" if r["lag"][k] is None else f"{r['lag'][k]:+.2f}"
                             for k in LIMBS)
            lines.append(f"| {v['label']} | {run['seed']} | "
                         f"{'yes' if r['valid'] else r['invalid']} | {r['speed']:.2f} | "
                         f"{r['commanded']} | {r['measured']} | {lag} |")
            print(lines[-1], flush=True)
    if a.markdown:
        a.markdown.write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
