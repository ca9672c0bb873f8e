"""Physics backends behind one interface: run a batch of open-loop control schedules on the
generated horse MJCF and return the sensor trace of every run in the layout of
`mjcf.SensorLayout`.

- `mujoco` (default): MuJoCo's C engine through `mujoco.rollout` — the whole batch in one call,
  threads over all cores, preallocated arrays, no Python in the step loop.
- `newton`: NVIDIA Newton on Warp, loading the same MJCF through Newton's importer and stepping
  with `SolverMuJoCo` (see `newton_backend.py` for why that solver).

A backend is deterministic: the same controls give bit-identical sensor traces whatever the
number of threads (every run starts from the same full state and warm start).
"""

from __future__ import annotations

import os
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence

import numpy as np

from ..errors import MuybridgeError
from .mjcf import HorseMjcf

BACKENDS = ("mujoco", "newton")


class BackendError(MuybridgeError):
    """A physics backend that cannot run here (missing package, bad model)."""


class PhysicsBackend(ABC):
    name: str = ""

    def __init__(self, horse: HorseMjcf, threads: int | None = None) -> None:
        self.horse = horse
        self.threads = max(1, threads or os.cpu_count() or 1)

    @abstractmethod
    def run(self, controls: np.ndarray, kd: Sequence[Mapping[str, tuple[float, float]]] | None
            = None) -> np.ndarray:
        """controls (n_runs, n_steps, nu + n_locks) -> sensordata (n_runs, n_steps, nsensor);
        row k of both is the state at time k * dt (controls act from there to k + 1).
        `kd`: optionally other spring-damper coefficients per run ({free DOF: (k, b)}, as
        `HorseMjcf.kd`), e.g. for a spring-damper optimisation (thesis §9.2.3)."""

    def close(self) -> None:  # noqa: B027 - optional hook
        pass


class MujocoBackend(PhysicsBackend):
    name = "mujoco"

    def __init__(self, horse: HorseMjcf, threads: int | None = None) -> None:
        super().__init__(horse, threads)
        import mujoco
        from mujoco import rollout

        self._mj = mujoco
        try:
            self.model = mujoco.MjModel.from_xml_string(horse.xml)
        except ValueError as exc:
            raise BackendError(f"MuJoCo rejected the generated model: {exc}") from None
        m = self.model
        if m.nsensordata != horse.sensors.size or m.nu != horse.n_actuators:
            raise BackendError("generated MJCF and its layout disagree (internal error)")
        self.datas = [mujoco.MjData(m) for _ in range(self.threads)]
        d = self.datas[0]
        mujoco.mj_resetData(m, d)
        mujoco.mj_forward(m, d)
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.initial_state = np.empty(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, self.initial_state, spec)
        self.control_spec = int(mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_EQ_ACTIVE)
        self.n_control = mujoco.mj_stateSize(m, self.control_spec)
        self._pool = rollout.Rollout(nthread=self.threads if self.threads > 1 else 0)

    def with_kd(self, kd: Mapping[str, tuple[float, float]]):
        """A copy of the compiled model with other spring-damper coefficients: the same
        numbers the MJCF's `position` (kp) and `velocity` (kv) actuators would compile to."""
        import copy

        m = copy.copy(self.model)
        h = self.horse
        for dof, jn in zip(h.free_dofs, h.joint_names, strict=True):
            k, b = (float(v) for v in kd[dof])
            kp, kv = m.actuator(f"kp_{jn}"), m.actuator(f"kv_{jn}")
            kp.gainprm[0], kp.biasprm[1] = k, -k
            kv.gainprm[0], kv.biasprm[2] = b, -b
        return m

    def run(self, controls: np.ndarray, kd: Sequence[Mapping[str, tuple[float, float]]] | None
            = None) -> np.ndarray:
        controls = np.ascontiguousarray(controls, dtype=np.float64)
        n_runs, n_steps, width = controls.shape
        if width != self.n_control:
            raise ValueError(f"controls have {width} columns, the model takes {self.n_control}")
        m = self.model
        if kd is not None and len(kd) != n_runs:
            raise ValueError(f"{len(kd)} spring-damper sets for {n_runs} runs")
        models = [m] * n_runs if kd is None else [self.with_kd(c) for c in kd]
        sensordata = np.empty((n_runs, n_steps, m.nsensordata))
        state0 = np.ascontiguousarray(np.broadcast_to(self.initial_state,
                                                      (n_runs, self.initial_state.size)))
        warm = np.zeros((n_runs, m.nv))
        # a diverging candidate makes MuJoCo print a warning and reset that run (the clock
        # starts again, which the measurements detect); in a population that is routine, so
        # the warnings are counted, not printed
        previous = self._mj.get_mju_user_warning()
        self._mj.set_mju_user_warning(self._count_warning)
        try:
            # one run per chunk keeps the thread assignment irrelevant to the results
            self._pool.rollout(models, self.datas, state0, controls,
                               control_spec=self.control_spec, skip_checks=True,
                               nstep=n_steps, initial_warmstart=warm, state=None,
                               sensordata=sensordata, chunk_size=1)
        finally:
            self._mj.set_mju_user_warning(previous)
        return sensordata

    warnings = 0

    def _count_warning(self, message: str) -> None:
        self.warnings += 1

    def close(self) -> None:
        if self._pool is not None:
            self._pool.close()
            self._pool = None  # type: ignore[assignment]


def make_backend(name: str, horse: HorseMjcf, threads: int | None = None) -> PhysicsBackend:
    if name == "mujoco":
        return MujocoBackend(horse, threads)
    if name == "newton":
        from .newton_backend import NewtonBackend

        return NewtonBackend(horse, threads)
    raise BackendError(f"unknown physics backend {name!r}", hint=f"one of {', '.join(BACKENDS)}")
