"""Motion control of the physics horse (thesis §5.3.1, §5.3.2, §8.1.2), as open-loop arrays.

Everything the thesis's controllers do is a function of time alone, so it is precomputed for a
whole batch of candidate gaits at once and handed to the physics as per-step controls:

- Timeline: the joints are locked at stance for `lock_time` seconds (§5.3.1: the locks hold the
  model up without torques while contacts settle), then released; the gait clock starts at the
  release. The motion ramps in (smoothstep of amplitude) over `ramp_cycles` gait cycles:
  starting at full speed from rest drops the trunk (measured, notes/physics-on-cpu.md).
  `warmup_cycles` cycles after the release (the ramp included) are left out of every
  measurement; the following `cycles` cycles are measured.
- Interlimb controller: limb phase = gait phase - the gait's Table B.3 offset (FL FR HL HR):
  a limb starts its cycle (initial ground contact, its curves' phase 0) at its offset.
- Intralimb controllers: target joint offset q*(t) = ramp(t) * curve(limb phase), through
  `muybridge.model.drive` (published sign convention -> our joint axes); target rates q*'(t)
  by central differences of the target itself, so the ramp's own rate is included.
- Stride frequency from the Froude number: eq 4.2 -> v, Table 4.2 -> relative stride length
  (the column of the chosen gait's symmetry, Table 4.1), eq 4.3 (x the model's hip height),
  eq 4.4 f = v / stride length; fixed for the run (the thesis's PQS does the same; when it is
  left free an optimiser slows the gait to cut errors).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .. import biomech
from ..model.drive import driven_slots, joint_offsets
from ..model.skeleton import LIMBS, Skeleton
from ..motion.bones import CURVE_INFO
from .mjcf import HorseMjcf

#: phase in [0, 1) -> degrees; or an object with .evaluate(phase) (e.g. motion.SumOfSinusoids)
Curve = Callable[[np.ndarray], np.ndarray]
#: one gait: curves keyed (part or limb, role) as `model.drive` expects, a motion GaitMotion,
#: or a sequence of those (successive cycles; see `gait_blocks`)
Gait = object

_BIOMECH_LIMB = {"FL": "fore_left", "FR": "fore_right", "HL": "hind_left", "HR": "hind_right"}


def gaits() -> tuple[str, ...]:
    return tuple(biomech.phase_offsets())


def gait_offsets(gait: str) -> tuple[float, float, float, float]:
    """Table B.3 phase offsets (fraction of a cycle) of FL FR HL HR."""
    table = biomech.phase_offsets()
    if gait not in table:
        raise biomech.BiomechError(f"unknown gait {gait!r}", hint=f"one of {', '.join(table)}")
    return tuple(table[gait][_BIOMECH_LIMB[limb]] for limb in LIMBS)  # type: ignore[return-value]


def gait_symmetry(gait: str) -> str:
    """'symmetrical' or 'asymmetrical' (Table 4.1), which picks the Table 4.2 column."""
    for r in biomech.froude_ranges():
        if r.name == gait:
            return r.symmetry
    raise biomech.BiomechError(f"unknown gait {gait!r}")


@dataclass(frozen=True)
class GaitPlan:
    """Timing of one simulated run (shared by every candidate of a batch)."""

    gait: str
    froude: float
    stride_frequency: float  # Hz
    limb_offsets: tuple[float, float, float, float]  # Table B.3, fraction of a cycle
    timestep: float = 0.002
    cycles: int = 4  # measured gait cycles
    warmup_cycles: int = 2  # cycles after release, not measured (the ramp is inside)
    ramp_cycles: float = 1.0
    lock_time: float = 0.25  # s

    def __post_init__(self) -> None:
        if self.cycles < 1:
            raise ValueError("cycles must be >= 1")
        if self.warmup_cycles < 0 or self.ramp_cycles < 0 or self.lock_time < 0:
            raise ValueError("warmup_cycles, ramp_cycles and lock_time must be >= 0")
        if self.ramp_cycles > self.warmup_cycles and self.warmup_cycles > 0:
            raise ValueError("the ramp must end inside the warm-up cycles")
        if not (self.stride_frequency > 0 and math.isfinite(self.stride_frequency)):
            raise ValueError("stride frequency must be positive")

    @classmethod
    def for_froude(cls, skeleton: Skeleton, gait: str, froude: float,
                   profile: str = biomech.DEFAULT_PROFILE,
                   offsets: Sequence[float] | None = None, cadence: float = 1.0,
                   **kw: object) -> GaitPlan:
        """`offsets`: limb phase offsets FL FR HL HR instead of the gait's Table B.3 ones;
        `cadence`: the cycle frequency over the predicted stride frequency."""
        if not (cadence > 0 and math.isfinite(cadence)):
            raise ValueError(f"cadence must be a positive number, got {cadence}")
        if offsets is None:
            offsets = gait_offsets(gait)
        else:
            offsets = tuple(float(o) for o in offsets)
            if len(offsets) != 4 or not all(0 <= o < 1 for o in offsets):
                raise ValueError("limb phase offsets: four numbers in [0, 1) (FL FR HL HR)")
        f = biomech.predict_gait(gait, froude, skeleton.hip_height,
                                 profile=profile).stride_frequency * cadence
        return cls(gait=gait, froude=froude, stride_frequency=f, limb_offsets=offsets,
                   **kw)  # type: ignore[arg-type]

    # ---- derived timing ----------------------------------------------------------------
    @property
    def period(self) -> float:
        return 1.0 / self.stride_frequency

    @property
    def release_time(self) -> float:
        return self.lock_time

    @property
    def measure_start(self) -> float:
        return self.lock_time + self.warmup_cycles * self.period

    @property
    def end_time(self) -> float:
        return self.lock_time + (self.warmup_cycles + self.cycles) * self.period

    @property
    def n_steps(self) -> int:
        return int(math.ceil(self.end_time / self.timestep - 1e-9)) + 1

    def times(self) -> np.ndarray:
        """Time of each control row / sensor row (the state before step k)."""
        return np.arange(self.n_steps) * self.timestep

    def gait_phase(self, t: np.ndarray) -> np.ndarray:
        """Cycles since release (negative while locked)."""
        return (np.asarray(t) - self.lock_time) * self.stride_frequency

    def limb_phases(self, t: np.ndarray) -> np.ndarray:
        """(..., 4) unwrapped per-limb phases FL FR HL HR (0 = the limb's ground contact)."""
        return self.gait_phase(t)[..., None] - np.asarray(self.limb_offsets)

    def ramp(self, t: np.ndarray) -> np.ndarray:
        """Motion amplitude in [0, 1]: 0 while locked, smoothstep over the ramp cycles."""
        p = self.gait_phase(t)
        if self.ramp_cycles == 0:
            return (p >= 0).astype(float)
        x = np.clip(p / self.ramp_cycles, 0.0, 1.0)
        return x * x * (3 - 2 * x)

    def locked(self, t: np.ndarray) -> np.ndarray:
        return np.asarray(t) < self.lock_time

    def measured(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t)
        return (t >= self.measure_start - 1e-9) & (t < self.end_time - 1e-9)


def as_curve(c: object) -> Curve:
    """A curve callable from a callable or an object with `.evaluate(phase)`."""
    if hasattr(c, "evaluate"):
        return c.evaluate  # type: ignore[no-any-return, attr-defined]
    if callable(c):
        return c  # type: ignore[return-value]
    raise TypeError(f"not a curve: {c!r}")


_SIDE = {("fore", "left"): "FL", ("fore", "right"): "FR", ("hind", "left"): "HL",
         ("hind", "right"): "HR"}


def motion_curves(motion: object) -> dict[tuple[str, str], object]:
    """The curves of a `muybridge.motion.GaitMotion` block keyed as `model.drive` wants them:
    (fore | hind | FL ... HR | neck, role)."""

    out: dict[tuple[str, str], object] = {}
    for name, curve in motion.curves.items():  # type: ignore[attr-defined]
        info = CURVE_INFO[name]
        if info.limb is None:
            out[("neck", name)] = curve
            continue
        base = name.removesuffix(f"_{info.side}") if info.side else name
        role = base.removeprefix(f"{info.limb}_")
        key = _SIDE[(info.limb, info.side)] if info.side else info.limb
        out[(key, role)] = curve
    return out


def gait_blocks(gait: object) -> list[Mapping[tuple[str, str], object]]:
    """One gait as a list of per-cycle curve sets. A gait is a curve mapping, a motion
    GaitMotion, or a sequence of either (successive cycles, as the thesis's terrain runs use:
    block i drives measured cycle i, the first block also the warm-up, the last block every
    cycle after the sequence ends)."""
    if isinstance(gait, Mapping):
        return [gait]
    if hasattr(gait, "curves") and hasattr(gait, "symmetry"):
        return [motion_curves(gait)]
    if isinstance(gait, Sequence) and gait and not isinstance(gait, str | bytes):
        return [b for g in gait for b in gait_blocks(g)]
    raise TypeError(f"not a gait: {type(gait).__name__}")


#: Samples per cycle at which a curve is evaluated; targets interpolate linearly between them
#: (the thesis's PQS steps through 100 points per cycle). At 512 the interpolation error of the
#: seed trot's curves is below 0.01 degree, and a population's control arrays cost a fraction
#: of the physics.
CURVE_SAMPLES = 512


class _Sampled:
    """A periodic curve tabulated on CURVE_SAMPLES phases, read by linear interpolation."""

    def __init__(self, curve: Curve) -> None:
        grid = np.arange(CURVE_SAMPLES) / CURVE_SAMPLES
        values = _safe(curve)(grid)
        self.values = np.append(values, values[0])

    def __call__(self, phase: np.ndarray) -> np.ndarray:
        x = np.mod(phase, 1.0) * CURVE_SAMPLES
        i = np.minimum(x.astype(np.int64), CURVE_SAMPLES - 1)
        f = x - i
        with np.errstate(all="ignore"):  # a NaN / inf curve stays NaN / inf, silently
            return self.values[i] * (1.0 - f) + self.values[i + 1] * f


def _sampled_curves(block: Mapping[tuple[str, str], object]) -> dict[tuple[str, str], Curve]:
    cache: dict[int, _Sampled] = {}  # a SYM curve drives two limbs: tabulate it once
    out = {}
    for key, value in block.items():
        if id(value) not in cache:
            cache[id(value)] = _Sampled(as_curve(value))
        out[key] = cache[id(value)]
    return out


_PART = {"FL": "fore", "FR": "fore", "HL": "hind", "HR": "hind", "neck": "neck"}


def _offsets(horse: HorseMjcf, curves: Mapping[tuple[str, str], Curve],
             phases: np.ndarray) -> np.ndarray:
    """`model.drive.joint_offsets` with the slot table computed once per model (it walks the
    skeleton, which costs more than the arithmetic for a population). Same result."""
    slots = horse.__dict__.get("_driven_slots")
    if slots is None:
        slots = horse.__dict__["_driven_slots"] = driven_slots(horse.skeleton)
    q = np.zeros(phases.shape[:-1] + (horse.skeleton.n_dof,))
    for limb, role, dof, sign in slots:
        curve = curves.get((limb, role)) or curves.get((_PART[limb], role))
        if curve is None:
            return joint_offsets(horse.skeleton, curves, phases)  # its KeyError names it
        phase = phases[..., 0] if limb == "neck" else phases[..., LIMBS.index(limb)]
        q[..., dof] = sign * np.radians(curve(phase))
    return q


def targets(horse: HorseMjcf, plan: GaitPlan, gait: object,
            t: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Target offsets q* and rates q*' (nstep, n_free) of the free DOFs for one gait."""
    t = plan.times() if t is None else t
    blocks = gait_blocks(gait)
    phases = plan.limb_phases(t)
    q = None
    if len(blocks) == 1:
        q = _offsets(horse, _sampled_curves(blocks[0]), phases)
    else:
        # which block drives each limb (and the neck, on the cycle phase) at each step
        index = np.clip(np.floor(phases).astype(int) - plan.warmup_cycles, 0, len(blocks) - 1)
        neck_index = np.clip(np.floor(plan.gait_phase(t)).astype(int) - plan.warmup_cycles, 0,
                             len(blocks) - 1)
        limb_of_dof = _limb_of_dofs(horse.skeleton)
        q = np.zeros((len(t), horse.skeleton.n_dof))
        for b, block in enumerate(blocks):
            qb = _offsets(horse, _sampled_curves(block), phases)
            for dof, limb in enumerate(limb_of_dof):
                sel = (neck_index == b) if limb < 0 else (index[:, limb] == b)
                q[sel, dof] = qb[sel, dof]
    with np.errstate(all="ignore"):  # a bad curve's NaN / inf is reported, not warned about
        q = q[:, horse.dof_index] * plan.ramp(t)[:, None]
        rate = np.gradient(q, plan.timestep, axis=0) if len(t) > 1 else np.zeros_like(q)
    return q, rate


def _limb_of_dofs(skeleton: Skeleton) -> list[int]:
    """Index into FL FR HL HR of each DOF's limb, -1 for neck and trunk."""
    out = []
    for j in skeleton.joints:
        limb = skeleton.bone(j.child).limb
        out += [LIMBS.index(limb) if limb else -1] * len(j.dofs)
    return out


def _safe(curve: Curve) -> Curve:
    def f(phase: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            v = np.asarray(curve(phase), dtype=float)
        return np.broadcast_to(v, np.shape(phase))
    return f


def control_arrays(horse: HorseMjcf, plan: GaitPlan,
                   gaits: Sequence[Gait]) -> tuple[np.ndarray, np.ndarray]:
    """Per-step controls (n_gaits, n_steps, nu + neq) in mjSTATE_CTRL | mjSTATE_EQ_ACTIVE
    order: [position targets | velocity targets | balance (0 = upright) | abduction targets
    and rates (0) | locks active, the free DOFs' then any abduction hinges' (always: welded)],
    and which gaits had a non-finite target somewhere (their rows are zeroed; the caller marks
    them invalid rather than feeding NaN to the physics)."""
    t = plan.times()
    n = horse.n_free
    nu = horse.n_actuators
    out = np.zeros((len(gaits), len(t), nu + n + len(horse.abduction_joints)))
    out[:, :, nu:nu + n] = plan.locked(t)[None, :, None]
    out[:, :, nu + n:] = 1.0
    bad = np.zeros(len(gaits), dtype=bool)
    for i, gait in enumerate(gaits):
        try:
            q, rate = targets(horse, plan, gait, t)
        except (ArithmeticError, ValueError):  # a curve that cannot be evaluated: invalid
            bad[i] = True
            continue
        if not (np.isfinite(q).all() and np.isfinite(rate).all()):
            bad[i] = True
            continue
        out[i, :, :n] = q
        out[i, :, n:2 * n] = rate
    return out, bad
