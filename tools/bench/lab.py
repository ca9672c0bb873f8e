"""Benchmark: the Motion Lab service (`muybridge lab serve`) — stream rate, edit latency and the
physics's share of one core.

Targets (issue 16): edit -> applied in the physics <= 50 ms; 60 frames/s with the physics in
real time on one core. The server runs pinned to one core (`taskset -c 0` where it exists);
the client runs here. Baseline in the same run: the batch physics (`mujoco.rollout`, what
`simulate` and the optimiser use) on the same motion, per simulated second.

    .venv/bin/python tools/bench/lab.py [--seconds 10] [--edits 200]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from websockets.sync.client import connect

from muybridge.lab.live import LivePhysics


def percentiles(ms: list[float]) -> str:
    a = np.asarray(ms)
    return f"{np.median(a):7.1f} {np.percentile(a, 95):7.1f} {a.max():7.1f}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--edits", type=int, default=200)
    args = ap.parse_args()

    # ---- physics cost per simulated second, in this process (one core) -----------------
    lab = LivePhysics()
    lab.advance(1.0)
    t0 = time.perf_counter()
    for _ in range(300):
        lab.advance(1 / 60)
        lab.frame()
    live_cost = (time.perf_counter() - t0) / 5.0  # s of wall per s simulated
    from muybridge.sim.simulator import SimConfig, Simulator

    with Simulator(config=SimConfig(threads=1)) as sim:
        sim.run([lab.gait_motion()])
        t0 = time.perf_counter()
        m = sim.run([lab.gait_motion()])[0]
        batch_cost = (time.perf_counter() - t0) / max(m.sim_seconds, 1e-9)

    # ---- the service, pinned to one core ---------------------------------------------
    tmp = Path(tempfile.mkdtemp(prefix="lab-bench-"))
    info = tmp / "info.json"
    exe = Path(sys.executable).with_name("muybridge")
    cmd = [str(exe), "lab", "serve", "--info-file", str(info), "--save-dir", str(tmp)]
    if shutil.which("taskset"):
        cmd = ["taskset", "-c", "0", *cmd]
    server = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        end = time.monotonic() + 60
        while not info.exists() and time.monotonic() < end:
            time.sleep(0.05)
        conf = json.loads(info.read_text())
        with connect(conf["url"], max_size=None) as ws:
            ws.send(json.dumps({"v": 1, "type": "hello", "token": conf["token"]}))
            assert json.loads(ws.recv(timeout=10))["type"] == "welcome"
            t_warm = time.monotonic() + 1.0  # let the clock settle after the hello
            while time.monotonic() < t_warm:
                ws.recv(timeout=5)
            # stream rate, and the server's CPU time over the same window
            cpu0, wall0 = _cpu_seconds(server.pid), time.monotonic()
            arrivals, sim_t = [], []
            t_end = time.monotonic() + args.seconds
            while time.monotonic() < t_end:
                msg = json.loads(ws.recv(timeout=5))
                if msg["type"] == "frame":
                    arrivals.append(time.monotonic())
                    sim_t.append(msg["t"])
            cpu1, wall1 = _cpu_seconds(server.pid), time.monotonic()
            fps = (len(arrivals) - 1) / (arrivals[-1] - arrivals[0])
            gaps = np.diff(arrivals) * 1000
            realtime = (sim_t[-1] - sim_t[0]) / (arrivals[-1] - arrivals[0])
            # edit latency: send -> ack, send -> first frame computed with the edit
            acks, applied = [], []
            k, b = lab.kd["FL_elbow.flex"]
            for i in range(args.edits):
                sent = time.monotonic()
                ws.send(json.dumps({"v": 1, "type": "set_kd", "dof": "FL_elbow.flex",
                                    "k": k * (1 + 0.01 * (i % 2)), "id": i}))
                got_ack = None
                while True:
                    msg = json.loads(ws.recv(timeout=5))
                    if msg["type"] == "ack" and msg.get("id") == i:
                        got_ack = time.monotonic()
                    if msg["type"] == "frame" and i in msg["applied"]:
                        applied.append((time.monotonic() - sent) * 1000)
                        break
                acks.append((got_ack - sent) * 1000)
    finally:
        server.terminate()
        server.wait(10)
        shutil.rmtree(tmp, ignore_errors=True)

    print(f"Motion Lab service, {os.cpu_count()} cores here, server pinned to one "
          f"({'taskset' if shutil.which('taskset') else 'no taskset: not pinned'})")
    print()
    print("| measure | value |")
    print("|---|---|")
    print(f"| frames per second received | {fps:.1f} |")
    print(f"| frame interval ms (median / p95 / max) | {percentiles(list(gaps))} |")
    print(f"| simulated s per wall s | {realtime:.3f} |")
    print(f"| edit -> ack ms (median / p95 / max) | {percentiles(acks)} |")
    print(f"| edit -> first frame with it ms (median / p95 / max) | {percentiles(applied)} |")
    if cpu0 is not None and cpu1 is not None:
        print(f"| server CPU while streaming, share of one core | "
              f"{100 * (cpu1 - cpu0) / (wall1 - wall0):.0f} % |")
    print(f"| live physics + frames: wall s per simulated s (one core) | {live_cost:.3f} |")
    print(f"| baseline, batch rollout (simulate): wall s per simulated s | {batch_cost:.3f} |")
    return 0


def _cpu_seconds(pid: int) -> float | None:
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return None


if __name__ == "__main__":
    sys.exit(main())
