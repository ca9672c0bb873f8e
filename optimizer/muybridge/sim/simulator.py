"""The Physics-based Quadruped Simulation (PQS, thesis §8.1.2): model + controls + backend +
measurements, for one gait or a whole population in one call."""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..model import DEFAULT_MODEL, Kinematics, Skeleton, load_skeleton
from .backend import PhysicsBackend, make_backend
from .control import Gait, GaitPlan, control_arrays
from .kd import KdFile, KdFileError, load_kd
from .measure import (
    CONTACT_FORCE_FRACTION,
    DEBOUNCE_CYCLES,
    Measurements,
    ValidityLimits,
    debounce,
    measure_batch,
    stop_check,
)
from .mjcf import GRAVITY, HorseMjcf, PhysicsSettings, build_mjcf
from .terrain import Terrain, load_terrain


@dataclass(frozen=True)
class SimConfig:
    gait: str = "trot"
    froude: float = 1.0
    cycles: int = 4  # measured gait cycles
    warmup_cycles: int = 2  # after release, not measured (the ramp is inside them)
    ramp_cycles: float = 1.0
    lock_time: float = 0.25  # s at stance with the joints locked
    physics: PhysicsSettings = field(default_factory=PhysicsSettings)
    backend: str = "mujoco"
    threads: int | None = None  # default: every core
    chunk: int = 16  # runs per backend call: pipelining grain; memory ~ chunk x steps x 140 x 8 B
    terrain: str | None = None  # name in data/terrain/ or a path
    profile: str = "thesis"  # gait profile of the predictions (biomech.profiles)
    # limb phase offsets FL FR HL HR instead of the gait's Table B.3 pattern (novel patterns,
    # the Motion Lab's phase edits); the gait still picks the Table 4.2 stride law
    offsets: tuple[float, float, float, float] | None = None
    # the motion's cycle frequency over the profile's stride frequency (eq 4.4 or the
    # profile's law): 1 plays the prediction; above 1 a faster cadence, so that a limb whose
    # stance sweep cannot reach the predicted stride can still reach the predicted speed
    # (results/speed-cap/README.md). The predictions scored against do not change.
    cadence: float = 1.0

    def with_(self, **kw: object) -> SimConfig:
        return replace(self, **kw)  # type: ignore[arg-type]


@dataclass
class Trace:
    """Per-step record of one run (for plots and --record). Angles in radians."""

    t: np.ndarray  # (T,)
    q: np.ndarray  # (T, n_dof) every skeleton DOF (locked ones 0), Skeleton.dof_names() order
    q_target: np.ndarray  # (T, n_dof)
    root: np.ndarray  # (T, 4, 4) thoracic frame -> world
    contact: np.ndarray  # (T, 4) debounced hoof contact FL FR HL HR
    touch: np.ndarray  # (T, 4) hoof normal force (N)
    hoof: np.ndarray  # (T, 4, 3) sole centres
    tau: np.ndarray  # (T, n_free) spring-damper torque per free DOF
    balance_tau: np.ndarray  # (T, n_balance)


class Simulator:
    """Builds the physics horse once; evaluates batches of gaits on it."""

    def __init__(self, skeleton: Skeleton | str | Path | None = None,
                 kd: KdFile | dict[str, tuple[float, float]] | str | Path | None = None,
                 config: SimConfig | None = None) -> None:
        self.config = cfg = config or SimConfig()
        if skeleton is None or isinstance(skeleton, str | Path):
            skeleton = load_skeleton(skeleton or DEFAULT_MODEL)
        self.skeleton = skeleton
        if kd is None:
            if skeleton.kd_file is None:

                raise KdFileError("the model names no KDFile and none was given",
                                  file=skeleton.source)
            kd = load_kd(skeleton.kd_file)
        elif isinstance(kd, str | Path):
            kd = load_kd(kd)
        self.kd_source = kd.path if isinstance(kd, KdFile) else None
        coeffs = kd.coefficients(skeleton) if isinstance(kd, KdFile) else dict(kd)
        self.terrain: Terrain | None = load_terrain(cfg.terrain) if cfg.terrain else None
        self.horse: HorseMjcf = build_mjcf(skeleton, coeffs, cfg.physics, self.terrain)
        self.plan = GaitPlan.for_froude(
            skeleton, cfg.gait, cfg.froude, cfg.profile, timestep=cfg.physics.timestep,
            cycles=cfg.cycles,
            warmup_cycles=cfg.warmup_cycles, ramp_cycles=cfg.ramp_cycles,
            lock_time=cfg.lock_time, offsets=cfg.offsets, cadence=cfg.cadence)
        self.backend: PhysicsBackend = make_backend(cfg.backend, self.horse, cfg.threads)

    def close(self) -> None:
        self.backend.close()

    def __enter__(self) -> Simulator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ---- running ----------------------------------------------------------------------
    def run(self, gaits: Sequence[Gait],
            kd: Sequence[dict[str, tuple[float, float]]] | None = None,
            stop: ValidityLimits | None = None) -> list[Measurements]:
        """Measurements of every gait, in order. Never raises for a bad gait: a diverging
        simulation or a curve that gives NaN comes back with `exploded` / `nonfinite_targets`.
        `kd`: optional spring-damper coefficients per gait ({free DOF: (k, b)}, every free DOF
        of the model), instead of the simulator's own (mujoco backend). `stop`: stop a run's
        simulation once it is invalid under these limits and its survival time is settled
        (`measure` module doc; a curve giving NaN stops at the first check).

        Runs in chunks, pipelined: while the physics (which releases the GIL) steps one chunk
        on every core, this thread builds the next chunk's controls and measures the last."""

        out: list[Measurements] = []
        if kd is not None:
            if len(kd) != len(gaits):
                raise ValueError(f"{len(kd)} spring-damper sets for {len(gaits)} gaits")
            free = set(self.horse.free_dofs)
            for c in kd:
                if set(c) != free:

                    missing = sorted(free - set(c))
                    raise KdFileError("a spring-damper set must cover every free DOF"
                                      + (f"; missing {', '.join(missing)}" if missing else ""))
        size = max(1, self.config.chunk)
        check = None if stop is None else stop_check(self.horse, self.plan, stop, self.terrain)
        pending = None
        with ThreadPoolExecutor(max_workers=1, thread_name_prefix="physics") as pool:
            for start in range(0, len(gaits), size):
                controls, bad = control_arrays(self.horse, self.plan, gaits[start:start + size])
                chunk_kd = None if kd is None else kd[start:start + size]
                stops = None if check is None else [_stop_at_once if b else check for b in bad]
                job = pool.submit(self.backend.run, controls, chunk_kd, stops)
                if pending is not None:
                    out.extend(self._measure(*pending))
                pending = (job, controls, bad)
            if pending is not None:
                out.extend(self._measure(*pending))
        return out

    def _measure(self, job: Any, controls: np.ndarray, bad: np.ndarray) -> list[Measurements]:
        sensors, simulated = job.result()
        return measure_batch(self.horse, self.plan, sensors, controls, bad, self.terrain,
                             simulated)

    def run_traced(self, gait: Gait) -> tuple[Measurements, Trace]:
        controls, bad = control_arrays(self.horse, self.plan, [gait])
        sensors, _ = self.backend.run(controls)
        m = measure_batch(self.horse, self.plan, sensors, controls, bad, self.terrain)[0]
        return m, self._trace(sensors[0], controls[0])

    def _trace(self, s: np.ndarray, c: np.ndarray) -> Trace:
        h, sk, L = self.horse, self.skeleton, self.horse.sensors
        T = s.shape[0]
        n = h.n_free
        q = np.zeros((T, sk.n_dof))
        q[:, h.dof_index] = s[:, L["q"]]
        qt = np.zeros((T, sk.n_dof))
        qt[:, h.dof_index] = c[:, :n]
        root = np.zeros((T, 4, 4))
        root[:, :3, :3] = _quat_to_matrix(s[:, L["trunk_quat"]])
        root[:, :3, 3] = s[:, L["trunk_pos"]]
        root[:, 3, 3] = 1.0
        touch = s[:, L["touch"]]
        raw = touch > CONTACT_FORCE_FRACTION * sk.total_mass * GRAVITY
        steps = int(round(DEBOUNCE_CYCLES * self.plan.period / self.plan.timestep))
        contact = debounce(raw.T, steps).T
        return Trace(t=self.plan.times()[:T], q=q, q_target=qt, root=root, contact=contact,
                     touch=touch, hoof=s[:, L["hoof_pos"]].reshape(T, 4, 3),
                     tau=s[:, L["tau"]], balance_tau=s[:, L["balance_tau"]])

    def body_transforms(self, trace: Trace) -> np.ndarray:
        """World transforms of every bone frame (T, n_bones, 4, 4), from the traced joint
        angles and root pose (the MJCF bodies are the skeleton's bone frames)."""
        return Kinematics(self.skeleton).forward(trace.q, trace.root).matrices()


def _stop_at_once(rows: np.ndarray) -> bool:
    """A curve that gives NaN scores the worst whatever the physics does."""
    return True


def _quat_to_matrix(q: np.ndarray) -> np.ndarray:
    w, x, y, z = (q[..., i] for i in range(4))
    n = np.sqrt(w * w + x * x + y * y + z * z)
    n = np.where(n > 0, n, 1.0)
    w, x, y, z = w / n, x / n, y / n, z / n
    r = np.empty(q.shape[:-1] + (3, 3))
    r[..., 0, 0] = 1 - 2 * (y * y + z * z)
    r[..., 0, 1] = 2 * (x * y - w * z)
    r[..., 0, 2] = 2 * (x * z + w * y)
    r[..., 1, 0] = 2 * (x * y + w * z)
    r[..., 1, 1] = 1 - 2 * (x * x + z * z)
    r[..., 1, 2] = 2 * (y * z - w * x)
    r[..., 2, 0] = 2 * (x * z - w * y)
    r[..., 2, 1] = 2 * (y * z + w * x)
    r[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return r
