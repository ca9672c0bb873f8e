"""A study's runs on a Ray cluster (`muybridge experiment NAME --ray ADDRESS`), surviving the
loss of nodes.

Each run is one Ray task asking for one CPU, so Ray places it on any node with a CPU free.
When a node dies mid-run (a crashed machine, a killed `ray start`), Ray puts the task back in
the queue (`MAX_RETRIES` times) and a surviving node takes it: where the run directories are
on storage the nodes share (one machine, NFS) the new attempt resumes from the run's last
checkpoint, elsewhere it starts the run afresh; both end exactly where the uninterrupted run
ends (a run is deterministic for its seed and resumes exactly, `ge.search`). The task returns
what the caller's `run` returns for the job (the bytes of the run's compact record: the driver
writes them into its own results/finished, so the report never reads a worker's disk).

The progress line shows the runs finished and running, the nodes alive (and lost) and the
throughput in runs per hour; a lost node is named when it goes.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

from ..errors import MuybridgeError
from ..progress import ProgressBar
from .executors import ray_init

MAX_RETRIES = 5  # attempts after the first when a node dies under a run
POLL_SECONDS = 2.0  # how often the driver looks at the nodes while it waits


def _on_node(run: Callable[[Any], Any], job: Any) -> tuple[Any, str]:
    """One run on a worker node: what `run` returns, and the node it ran on."""
    import ray

    return run(job), ray.get_runtime_context().get_node_id()


def _nodes(ray: Any) -> dict[str, bool]:
    """Every node the cluster has known: id -> alive."""
    return {n["NodeID"]: bool(n["Alive"]) for n in ray.nodes()}


def run_on_ray(jobs: Sequence[Any], address: str, run: Callable[[Any], Any],
               done: Callable[[int, Any, str], None], progress: bool = True) -> None:
    """`run(job)` for every job (a `suite.Job`), each as a Ray task; `done(k, what run
    returned, node id)` as each finishes. `run` must be a module-level function (Ray sends it
    by reference)."""
    ray = ray_init(address)
    task = ray.remote(num_cpus=1, max_retries=MAX_RETRIES, retry_exceptions=False)(_on_node)
    # one physics thread a task: the task holds one CPU
    refs = {task.remote(run, replace(j, threads=1)): k for k, j in enumerate(jobs)}
    pending = list(refs)
    bar = ProgressBar(len(jobs), "runs", enabled=progress, min_interval=10.0)
    t0 = time.monotonic()
    seen = _nodes(ray)
    lost: set[str] = set()
    finished = 0
    while pending:
        ready, pending = ray.wait(pending, num_returns=1, timeout=POLL_SECONDS)
        for ref in ready:
            k = refs[ref]
            try:
                result, node = ray.get(ref)
            except ray.exceptions.RayTaskError as exc:  # the run itself failed: its error
                if isinstance(exc.cause, BaseException):
                    raise exc.cause from None
                raise
            except ray.exceptions.RayError as exc:  # lost more often than MAX_RETRIES
                raise MuybridgeError(f"{jobs[k].variant} seed {jobs[k].seed}: lost with its "
                                     f"node {MAX_RETRIES + 1} times ({type(exc).__name__})",
                                     file=jobs[k].out,
                                     hint="is the cluster losing every node?") from None
            finished += 1
            done(k, result, node)
        now = _nodes(ray)
        for node, alive in now.items():
            if not alive and seen.get(node, True) and node not in lost:
                lost.add(node)
                if progress:
                    sys.stderr.write(f"  node {node[:12]} lost: its runs go back in the "
                                     f"queue\n")
        seen = now
        hours = (time.monotonic() - t0) / 3600.0
        alive = sum(now.values())
        bar.update(finished, f"on {alive} node{'s' * (alive != 1)}"
                             + (f" ({len(lost)} lost)" if lost else "")
                             + f", {len(pending)} queued or running"
                             + (f", {finished / hours:.1f} runs/h" if finished else ""))

