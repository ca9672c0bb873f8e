"""A study on a real three-node Ray cluster (tools/ray-cluster.sh: a head and two workers, one
CPU each, separate `ray start` process trees) that loses a worker node mid-study: it finishes,
the lost run is re-queued on a surviving node, and every result equals the run on one machine."""

from __future__ import annotations

import gzip
import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from helpers import tiny_config

from muybridge import REPO_ROOT

CLUSTER = REPO_ROOT / "tools" / "ray-cluster.sh"


def _muybridge(*args: str, **kw) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(REPO_ROOT / "optimizer"))
    return subprocess.Popen([sys.executable, "-m", "muybridge.cli", *args], env=env, **kw)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _cluster(*args: str, port: int, timeout: float = 300) -> str:
    run = subprocess.run(["bash", str(CLUSTER), *args, "--port", str(port)],
                         capture_output=True, text=True, timeout=timeout)
    assert run.returncode == 0, run.stderr[-2000:]
    return run.stdout.strip().splitlines()[-1] if run.stdout.strip() else ""


def _records(finished: Path) -> dict[str, dict]:
    """Each run's record without what may differ between machines (times, paths)."""
    out = {}
    for p in sorted(finished.glob("*.json.gz")):
        r = json.loads(gzip.decompress(p.read_bytes()))
        stats = [{k: v for k, v in row.items() if "seconds" not in k} for row in r["stats"]]
        s = r["summary"]
        out[r["run"]] = {"stats": stats, "best": s["best"], "selected": s["selected"],
                         "verify": s["verify"]["checks"]}
    return out


def _experiment(tmp: Path, runs: int) -> Path:
    # runs long enough (~10 s each) that the killed worker is still inside its run: with 5
    # generations (2 s) a run could finish between the poll and the kill, and nothing was lost
    base = tiny_config(tmp / "base.toml", population=8, generations=25, seed=1)
    p = tmp / "exp.toml"
    p.write_text(f'[experiment]\nname = "raynodes"\nbase = "{base}"\nruns = {runs}\n'
                 '[[variant]]\nname = "a"\n')
    return p


@pytest.mark.slow
def test_a_study_survives_losing_a_worker_node(tmp_path):
    exp = _experiment(tmp_path, runs=4)
    # the single-machine reference runs meanwhile (how busy the CPUs are changes no result)
    single = _muybridge("experiment", str(exp), "--out", str(tmp_path / "one"),
                        "--workers", "1", stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    port = _free_port()
    log = tmp_path / "cluster.log"
    study = None
    try:
        address = _cluster("start", "--workers", "2", port=port)
        with log.open("w") as err:
            study = _muybridge("experiment", str(exp), "--out", str(tmp_path / "cluster"),
                               "--ray", address, stderr=err, stdout=subprocess.DEVNULL)
        runs = tmp_path / "cluster" / "runs"
        # three runs under way and none finished: one on each one-CPU node, the killed
        # worker's among them
        deadline = time.monotonic() + 300
        while time.monotonic() < deadline:
            started = list(runs.glob("*/checkpoint.json"))
            if len(started) >= 3 and not list((tmp_path / "cluster" / "finished")
                                              .glob("*.json.gz")):
                break
            assert study.poll() is None, log.read_text()[-2000:]
            time.sleep(0.2)
        else:
            pytest.fail("three runs never ran at once:\n" + log.read_text()[-2000:])
        _cluster("kill-worker", "1", port=port)
        assert study.wait(timeout=900) == 0, log.read_text()[-3000:]
        assert single.wait(timeout=900) == 0, single.stderr.read().decode()[-2000:]
    finally:
        for p in (study, single):
            if p is not None and p.poll() is None:
                p.kill()
        _cluster("stop", port=port)
    text = log.read_text()
    assert "lost: its runs go back in the queue" in text, text[-2000:]
    assert "(1 lost)" in text
    assert text.count("seed ") >= 4
    one, cluster = _records(tmp_path / "one" / "finished"), _records(tmp_path / "cluster" /
                                                                      "finished")
    assert len(one) == 4
    assert cluster == one
