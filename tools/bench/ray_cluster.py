"""Benchmark: a study's throughput (runs per hour) on one machine and on local Ray clusters.

    .venv/bin/python tools/bench/ray_cluster.py [--runs 6] [--population 10] [--generations 6]

The committed trot-concatenating study made small (R runs, seeds 1..R) in fresh
directories, each through `muybridge experiment`:

1. baseline: one process, the runs one after another (`--workers 1`);
2. the local process pool, one worker per core (`--workers N`);
3. Ray, one node of one CPU (tools/ray-cluster.sh with no workers);
4. Ray, three nodes of one CPU each (a head and two workers: separate `ray start` trees).

Runs per hour count the experiment command only; a cluster's start-up is reported beside it.
Every configuration must give the first one's results (checked: per-generation statistics,
bests and verifications). On a machine with fewer cores than nodes the nodes share cores,
which is what the numbers then show.
"""

from __future__ import annotations

import argparse
import gzip
import json
import os
import platform
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CLUSTER = ROOT / "tools" / "ray-cluster.sh"


def config(directory: Path, population: int, generations: int, runs: int) -> Path:
    """The committed trot-concatenating study, made small through the variant's overrides."""
    p = directory / "exp.toml"
    p.write_text(f"""[experiment]
name = "bench"
base = "trot-concatenating"
runs = {runs}
[[variant]]
name = "a"
[variant.set.ge]
population_size = {population}
generations = {generations}
max_init_depth = 6
[variant.set.sim]
cycles = 1
[variant.set.verify]
cycles = 3
""")
    return p


def records(finished: Path) -> dict[str, dict]:
    out = {}
    for p in sorted(finished.glob("*.json.gz")):
        r = json.loads(gzip.decompress(p.read_bytes()))
        s = r["summary"]
        out[r["run"]] = {"stats": [{k: v for k, v in row.items() if "seconds" not in k}
                                   for row in r["stats"]],
                         "best": s["best"], "verify": s["verify"]["checks"]}
    return out


def experiment(exp: Path, out: Path, *args: str) -> float:
    env = dict(os.environ, PYTHONPATH=str(ROOT / "optimizer"))
    t0 = time.perf_counter()
    run = subprocess.run([sys.executable, "-m", "muybridge.cli", "experiment", str(exp),
                          "--out", str(out), *args], env=env, capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f"bench: experiment {' '.join(args)} failed:\n{run.stderr[-2000:]}")
    return time.perf_counter() - t0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def cluster(*args: str) -> str:
    run = subprocess.run(["bash", str(CLUSTER), *args], capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f"bench: ray-cluster {' '.join(args)} failed: {run.stderr[-1000:]}")
    return run.stdout.strip().splitlines()[-1] if run.stdout.strip() else ""


def on_cluster(exp: Path, out: Path, workers: int) -> tuple[float, float]:
    port = str(free_port())
    t0 = time.perf_counter()
    address = cluster("start", "--workers", str(workers), "--port", port)
    start = time.perf_counter() - t0
    try:
        return experiment(exp, out, "--ray", address), start
    finally:
        cluster("stop", "--port", port)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=6)
    ap.add_argument("--population", type=int, default=10)
    ap.add_argument("--generations", type=int, default=6)
    a = ap.parse_args()
    cores = len(os.sched_getaffinity(0))
    with tempfile.TemporaryDirectory(prefix="bench-ray-") as tmp:
        d = Path(tmp)
        exp = config(d, a.population, a.generations, a.runs)
        rows = []
        wall = experiment(exp, d / "one", "--workers", "1")
        rows.append(("baseline: 1 process, runs in turn", wall, None, "one"))
        wall = experiment(exp, d / "pool", "--workers", str(cores))
        rows.append((f"local pool, {cores} workers", wall, None, "pool"))
        wall, start = on_cluster(exp, d / "ray1", 0)
        rows.append(("Ray, 1 node x 1 CPU", wall, start, "ray1"))
        wall, start = on_cluster(exp, d / "ray3", 2)
        rows.append(("Ray, 3 nodes x 1 CPU (head + 2 workers)", wall, start, "ray3"))
        reference = records(d / "one" / "finished")
        same = {key: records(d / key / "finished") == reference for *_, key in rows}
    cpu = platform.processor() or platform.machine()
    print(f"# {a.runs} runs of {a.population} x {a.generations} (trot-concatenating, 1 measured "
          f"cycle + 2 warm-up, 3-cycle verification); {cpu}, {cores} cores, Python "
          f"{platform.python_version()}\n")
    print("| how | wall (s) | runs/h | vs baseline | cluster start (s) | same results |")
    print("|---|---|---|---|---|---|")
    base = rows[0][1]
    for name, wall, start, key in rows:
        print(f"| {name} | {wall:.1f} | {3600 * a.runs / wall:.0f} | {base / wall:.2f}x | "
              f"{'-' if start is None else f'{start:.0f}'} | {'yes' if same[key] else 'NO'} |")
    if not all(same.values()):
        sys.exit(1)


if __name__ == "__main__":
    main()
