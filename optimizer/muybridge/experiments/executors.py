"""Where fitness batches run: in this process, a local process pool, or a Ray cluster.

Every executor has the same contract, `evaluate(phenotypes, weights) -> [(score, details)]` in
the order given, and gives the same numbers: each simulated run is measured on its own (its
numbers do not depend on the batch it ran in, nor on the thread count; `muybridge.sim`), so a
batch split in contiguous chunks over any number of workers is scored exactly as in one piece.

- `InlineExecutor`: one `MotionFitness` here; its physics uses every core (`mujoco.rollout`).
- `PoolExecutor(workers=N)`: N worker processes (spawned, so no state leaks in), each with its
  own `MotionFitness` and cores / N physics threads.
- `RayExecutor(address, workers=N)`: N Ray actors, each with its own `MotionFitness`, spread
  over the cluster at `address` ("auto", "ray://host:10001" or "host:6379"; "local" starts a
  private one in-process); one lost with its node restarts on another. The package must be
  importable on the cluster's nodes (same checkout).

`make_executor(spec, workers, ray)` picks one: Ray when an address is given, the pool for
workers > 1, else inline.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Protocol

from .. import REPO_ROOT
from ..errors import ConfigError
from .fitness import FitnessSpec, MotionFitness

Result = tuple[float, dict]


class Executor(Protocol):
    workers: int

    def evaluate(self, phenotypes: Sequence[str],
                 weights: Mapping[str, float] | None = None) -> list[Result]: ...

    def close(self) -> None: ...


def chunks(items: Sequence[Any], n: int) -> list[list[Any]]:
    """`items` split into at most n contiguous, nearly equal, non-empty chunks (in order)."""
    n = max(1, min(n, len(items)))
    size, extra = divmod(len(items), n)
    out, start = [], 0
    for k in range(n):
        end = start + size + (1 if k < extra else 0)
        out.append(list(items[start:end]))
        start = end
    return [c for c in out if c]


def cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class InlineExecutor:
    def __init__(self, spec: FitnessSpec) -> None:
        self.workers = 1
        self.fitness = MotionFitness(spec)

    def evaluate(self, phenotypes: Sequence[str],
                 weights: Mapping[str, float] | None = None) -> list[Result]:
        return self.fitness.evaluate(list(phenotypes), weights) if phenotypes else []

    def close(self) -> None:
        self.fitness.close()


# ---- local process pool ---------------------------------------------------------------

_WORKER: MotionFitness | None = None


def _exit_with_parent(parent: int, period: float = 0.5) -> None:
    """End this worker soon after its parent is gone (a kill -9 of the optimiser alone would
    otherwise leave the pool's workers, and the resource tracker they keep open, running):
    once orphaned, a process's parent id changes."""
    def watch() -> None:
        while True:
            time.sleep(period)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def _pool_init(spec: FitnessSpec, parent: int) -> None:
    global _WORKER
    # `parent` comes from the parent itself: it may have died while this worker started
    _exit_with_parent(parent)
    _WORKER = MotionFitness(spec)


def _pool_evaluate(phenotypes: list[str], weights: dict | None) -> list[Result]:
    assert _WORKER is not None, "worker not initialised"
    return _WORKER.evaluate(phenotypes, weights)


class PoolExecutor:
    def __init__(self, spec: FitnessSpec, workers: int) -> None:

        self.workers = max(1, workers)
        threads = max(1, cores() // self.workers)
        self.pool = ProcessPoolExecutor(
            max_workers=self.workers, mp_context=multiprocessing.get_context("spawn"),
            initializer=_pool_init, initargs=(spec.with_threads(threads), os.getpid()))

    def evaluate(self, phenotypes: Sequence[str],
                 weights: Mapping[str, float] | None = None) -> list[Result]:
        w = dict(weights) if weights else None
        futures = [self.pool.submit(_pool_evaluate, c, w)
                   for c in chunks(list(phenotypes), self.workers)]
        return [r for f in futures for r in f.result()]

    def close(self) -> None:
        self.pool.shutdown(wait=True, cancel_futures=True)


# ---- Ray ------------------------------------------------------------------------------

def ray_init(address: str) -> Any:
    """Connect to (or, for "local", start) a Ray cluster; returns the ray module."""
    try:
        import ray
    except ImportError as exc:  # pragma: no cover - ray is a dependency

        raise ConfigError("--ray needs the ray package", hint="pip install ray") from exc
    if not ray.is_initialized():

        optimizer = str(REPO_ROOT / "optimizer")
        env = {"env_vars": {"PYTHONPATH": os.pathsep.join(
            [optimizer, *filter(None, [os.environ.get("PYTHONPATH")])])}}
        # WARNING: Ray's "connecting to..." INFO lines are not the user's business
        kw: dict[str, Any] = {"runtime_env": env, "log_to_driver": False,
                              "include_dashboard": False, "logging_level": "WARNING"}
        if address == "local":
            # address="local": a new private cluster even where one was `ray start`ed here
            # (without it ray.init joins that one and refuses num_cpus)
            ray.init(address="local", num_cpus=cores(), **kw)
        else:
            kw.pop("include_dashboard")
            ray.init(address=address, **kw)
    return ray


class _RayWorker:
    """A Ray actor holding one MotionFitness (decorated with ray.remote on use)."""

    def __init__(self, spec: FitnessSpec) -> None:
        self.fitness = MotionFitness(spec)

    def evaluate(self, phenotypes: list[str], weights: dict | None) -> list[Result]:
        return self.fitness.evaluate(phenotypes, weights)


class RayExecutor:
    def __init__(self, spec: FitnessSpec, address: str, workers: int) -> None:
        ray = ray_init(address)
        self.ray = ray
        self.workers = max(1, workers)
        total = max(1, int(ray.cluster_resources().get("CPU", 1)))
        threads = max(1, total // self.workers)
        # spread over the nodes; an actor lost with its node is restarted on another and its
        # batch evaluated again there (the same numbers: evaluation is pure)
        actor = ray.remote(num_cpus=0, scheduling_strategy="SPREAD", max_restarts=-1,
                           max_task_retries=-1)(_RayWorker)
        self.actors = [actor.remote(spec.with_threads(threads)) for _ in range(self.workers)]

    def evaluate(self, phenotypes: Sequence[str],
                 weights: Mapping[str, float] | None = None) -> list[Result]:
        w = dict(weights) if weights else None
        refs = [a.evaluate.remote(c, w)
                for a, c in zip(self.actors, chunks(list(phenotypes), self.workers))]
        return [r for part in self.ray.get(refs) for r in part]

    def close(self) -> None:
        for a in self.actors:
            self.ray.kill(a)
        self.actors = []


def make_executor(spec: FitnessSpec, workers: int = 1, ray: str | None = None) -> Executor:
    if ray:
        return RayExecutor(spec, ray, max(1, workers))
    if workers > 1:
        return PoolExecutor(spec, workers)
    return InlineExecutor(spec)
