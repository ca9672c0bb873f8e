"""The full-size node-loss trial (issue 18): thesis-size chapter-8 runs on a three-node Ray
cluster on this machine, one worker node killed mid-study, every record compared with the
committed single-machine record of the same run.

    .venv/bin/python tools/ray_trial.py [--variant free] [--first-seed 6] [--runs 4]
                                        [--out results/ray-trial]

1. writes an experiment of one `ch8-grammars` variant (75 x 50, its committed config: the
   runs' keys are those of `results/finished/`) for seeds first..first+runs-1;
2. starts `tools/ray-cluster.sh start --workers 2` (a head and two one-CPU workers);
3. runs `muybridge experiment ... --ray ADDRESS` into a scratch directory, kills worker 1 once
   three runs are under way (one a node), waits for the study to finish, stops the cluster;
4. compares every record (per-generation statistics without times, best, selection,
   verification) with `results/finished/` and writes OUT/README.md: the timeline, the lost
   node's re-queue, runs per hour, and whether every run is identical.
"""

from __future__ import annotations

import argparse
import gzip
import json
import os
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CLUSTER = ROOT / "tools" / "ray-cluster.sh"
PORT = "6391"  # not the default, so a cluster someone started by hand is left alone


def records(finished: Path, names: set[str] | None = None) -> dict[str, dict]:
    """Each run's record without what may differ between machines (times, paths)."""
    out = {}
    for p in sorted(finished.glob("*.json.gz")):
        r = json.loads(gzip.decompress(p.read_bytes()))
        if names is not None and r["run"] not in names:
            continue
        stats = [{k: v for k, v in row.items() if "seconds" not in k} for row in r["stats"]]
        s = r["summary"]
        out[r["run"]] = {"stats": stats, "best": s["best"], "selected": s["selected"],
                         "verify": s["verify"]["checks"]}
    return out


def cluster(*args: str) -> str:
    run = subprocess.run(["bash", str(CLUSTER), *args, "--port", PORT], capture_output=True,
                         text=True, timeout=600)
    if run.returncode != 0:
        sys.exit(f"ray_trial: tools/ray-cluster.sh {' '.join(args)}: {run.stderr[-600:]}")
    return run.stdout.strip().splitlines()[-1] if run.stdout.strip() else ""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", default="free")
    ap.add_argument("--first-seed", type=int, default=6)
    ap.add_argument("--runs", type=int, default=4)
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "ray-trial")
    args = ap.parse_args()
    scratch = Path(tempfile.mkdtemp(prefix="muybridge-ray-trial-"))
    exp = scratch / "trial.toml"
    grammars = tomllib.loads((ROOT / "data" / "experiments" / "ch8-grammars.toml").read_text())
    variant = next((v for v in grammars["variant"] if v["name"] == args.variant), None)
    if variant is None:
        sys.exit(f"ray_trial: ch8-grammars has no variant {args.variant!r}")
    # the variant's overrides as they are (simple values: JSON spells them as TOML does)
    text = [f'[experiment]\nname = "ray-trial"\nbase = "{grammars["experiment"]["base"]}"',
            f"runs = {args.runs}\nfirst_seed = {args.first_seed}",
            f'[[variant]]\nname = "{args.variant}"']
    for section, table in variant.get("set", {}).items():
        text.append(f"[variant.set.{section}]")
        text += [f"{k} = {json.dumps(v)}" for k, v in table.items()]
    exp.write_text("\n".join(text) + "\n")
    log = scratch / "study.log"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "optimizer"))
    timeline: list[tuple[float, str]] = []
    t0 = time.monotonic()

    def mark(what: str) -> None:
        timeline.append((time.monotonic() - t0, what))
        print(f"[ray_trial] {timeline[-1][0]:7.1f} s  {what}", flush=True)

    address = cluster("start", "--workers", "2")
    mark(f"cluster up at {address}: a head and two workers, 1 CPU each")
    study = None
    try:
        with log.open("w") as err:
            study = subprocess.Popen(
                [sys.executable, "-m", "muybridge.cli", "experiment", str(exp), "--out",
                 str(scratch / "cluster"), "--ray", address], env=env, stderr=err,
                stdout=subprocess.DEVNULL, cwd=ROOT)
        mark(f"study started: {args.runs} runs of {args.variant}, seeds "
             f"{args.first_seed}-{args.first_seed + args.runs - 1}, 75 x 50")
        runs = scratch / "cluster" / "runs"
        while len(list(runs.glob("*/checkpoint.json"))) < 3:
            if study.poll() is not None:
                sys.exit("ray_trial: the study ended before three runs were under way:\n"
                         + log.read_text()[-2000:])
            time.sleep(1)
        mark("three runs under way (one on each node)")
        time.sleep(60)  # a minute into them, so the killed node holds real work
        cluster("kill-worker", "1")
        mark("worker node 1 killed (SIGKILL of its whole process tree)")
        code = study.wait()
        mark(f"study finished (exit {code})")
    finally:
        if study is not None and study.poll() is None:
            study.kill()
        cluster("stop")
        mark("cluster stopped")
    text = log.read_text()
    trial = records(scratch / "cluster" / "finished")
    committed = records(ROOT / "results" / "finished", set(trial))
    same = {k: trial[k] == committed.get(k) for k in trial}
    wall = next(t for t, w in timeline if w.startswith("study finished")) - \
        next(t for t, w in timeline if w.startswith("study started"))
    progress = [line.strip() for line in text.replace("\r", "\n").splitlines()]
    lost = [line for line in progress if "lost:" in line]
    last = next((line for line in reversed(progress) if line.startswith("runs [")), "")
    args.out.mkdir(parents=True, exist_ok=True)
    lines = [
        "# Node-loss trial at the thesis's size (issue 18)",
        "",
        f"Made by `tools/ray_trial.py --variant {args.variant} --first-seed {args.first_seed} "
        f"--runs {args.runs}` on this machine ({os.cpu_count()} cores): the `{args.variant}` "
        "grammar of `ch8-grammars` (75 x 50, its committed config), on a three-node local "
        "Ray cluster (`tools/ray-cluster.sh`: a head and two workers, one CPU each, separate "
        "`ray start` process trees), worker node 1 killed with SIGKILL a minute after three "
        "runs were under way. Every record is compared with the committed single-machine "
        "record of the same run (`results/finished/`: same run key).",
        "",
        "| time (s) | event |", "|---|---|",
        *[f"| {t:.0f} | {w} |" for t, w in timeline],
        "",
        "| run | identical to the committed single-machine record |", "|---|---|",
        *[f"| {k} | {'yes' if v else 'NO'} |" for k, v in sorted(same.items())],
        "",
        f"Study wall time {wall:.0f} s for {len(trial)} runs: {3600 * len(trial) / wall:.1f} "
        "runs per hour on three one-CPU nodes sharing this machine's cores, one of them "
        "lost.",
        "",
        "The study's own report of the loss, and its last progress line:",
        "",
        *[f"    {line[:160]}" for line in [*lost[:3], last]],
        "",
    ]
    (args.out / "README.md").write_text("\n".join(lines))
    print(f"[ray_trial] {sum(same.values())} of {len(same)} runs identical; "
          f"{args.out / 'README.md'}")
    return 0 if same and all(same.values()) and lost and code == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
