#!/usr/bin/env python3
"""The Motion Lab's two §7.2.2 balance techniques side by side (results/lab/README.md).

The live physics horse (`muybridge.lab.live`) trots (data/optimised/trot-fr075.gait, Fr 0.75)
for 10 s under each balance mode, straight on and with a 30 degree turn either way requested
at 2 s; then the two foot-placement experiments that say why `placement` keeps the roll torque
whole: the roll torque cut to a quarter, with and without placement (at twice the shipped
gains; "without": gains 0, the stance limbs still turning). Prints one table: heading 6
cycles after the request and at the end, the balance torques' share of the joint torque (as
`simulate`'s `balance.torque_share`), the largest roll, and the first validity limit crossed
(`simulate`'s, checked live).

    tools/lab_balance.py [--seconds 10]      (about a minute)
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "optimizer"))

from muybridge.lab import live  # noqa: E402
from muybridge.lab.live import LOCK_TIME, LivePhysics  # noqa: E402

TROT = REPO / "data" / "optimised" / "trot-fr075.gait"


def run(mode: str, turn: float, seconds: float, roll_scale: float = 1.0,
        gains: tuple[float, float, float] | None = None) -> dict:
    saved = live.PLACE_GAINS
    if gains is not None:
        live.PLACE_GAINS = gains
    try:
        lab = LivePhysics(TROT, froude=0.75)
        lab.set_balance(mode)
        if roll_scale != 1.0:  # the experiment: a weaker roll servo (gain, damping and bound)
            i, m = lab._balance["root_roll"], lab.model
            m.actuator_gainprm[i, 0] *= roll_scale
            m.actuator_biasprm[i, 1:3] *= roll_scale
            m.actuator_forcerange[i] *= roll_scale
        sens = lab.horse.sensors
        dt = lab.settings.timestep
        after = 2.0 + 6 / lab.stride_frequency
        balance = joint = 0.0
        heading6, roll, invalid = None, 0.0, None
        for k in range(int(round(seconds / dt))):
            if turn and abs(lab.data.time - 2.0) < dt / 2:
                lab.turn(turn)
            lab.step()
            s = lab.data.sensordata
            if lab.data.time > LOCK_TIME + 1:  # after the release and the ramp, as measured
                balance += float(np.abs(s[sens["balance_tau"]]).sum())
                joint += float(np.abs(s[sens["tau"]]).sum())
            roll = max(roll, abs(math.degrees(float(lab.data.qpos[lab._tilt_qpos[1]]))))
            if heading6 is None and lab.data.time >= after:
                heading6 = math.degrees(float(lab.data.qpos[lab._yaw_qpos]))
            if invalid is None and k % 10 == 0:
                f = lab.frame()
                if f["invalid"]:
                    invalid = f"{f['invalid']} at {f['t']:.2f} s"
        end = lab.frame()["heading"]
        return {"heading6": heading6, "heading": end, "share": balance / (balance + joint),
                "roll": roll, "invalid": invalid or "-"}
    finally:
        live.PLACE_GAINS = saved


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=10.0)
    a = p.parse_args(argv)
    double = tuple(2 * g for g in live.PLACE_GAINS)
    rows = [(f"{m}, turn {t:+g}", dict(mode=m, turn=t))
            for m in ("torques", "placement") for t in (0, 30, -30)]
    rows += [("off", dict(mode="off", turn=0)),
             ("placement with no placement (gains 0), roll torque x 0.25",
              dict(mode="placement", turn=0, roll_scale=0.25, gains=(0.0, 0.0, 0.0))),
             ("placement x 2 gains, roll torque x 0.25",
              dict(mode="placement", turn=0, roll_scale=0.25, gains=double)),
             ("placement x 2 gains, roll torque x 0.25, turn +30",
              dict(mode="placement", turn=30, roll_scale=0.25, gains=double))]
    print("| balance | heading 6 cycles after (°) | heading at the end (°) | balance share | "
          "largest roll (°) | first limit crossed |")
    print("|---|---|---|---|---|---|")
    for label, kw in rows:
        r = run(seconds=a.seconds, **kw)  # type: ignore[arg-type]
        h6 = "-" if r["heading6"] is None else f"{r['heading6']:.1f}"
        print(f"| {label} | {h6} | {r['heading']:.1f} | {r['share']:.1%} | {r['roll']:.1f} | "
              f"{r['invalid']} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
