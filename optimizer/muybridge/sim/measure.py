"""Gait measurements from a batch of sensor traces (thesis §8.1.2, §9.1.1), vectorised in numpy.

Definitions (all over the measured cycles only, unless "whole run"):
- Ground contact of a hoof: its touch sensor (normal force on the hoof) exceeds
  CONTACT_FORCE_FRACTION of the horse's weight. The signal is debounced: gaps shorter than
  DEBOUNCE_CYCLES of a cycle inside a contact are bounces (closed), contacts shorter than that
  are scuffs (dropped). Duty factor and footfalls both use the debounced signal.
- Duty factor of a limb, per gait cycle: the fraction of that cycle's time in contact (a whole
  cycle contains one whole stance of every limb, whatever its phase offset).
- Footfall: a debounced contact onset. Stride length: the forward (world x) distance between
  successive footfalls of the same hoof, measured at the sole centre. A hoof with fewer than two
  footfalls in the window (it never lifts, or lifts once) gets its forward displacement over the
  window divided by the cycles: a dragging hoof "strides" exactly as far as it slides.
- Distance: forward (x) displacement of the thoracic centre over the window; velocity =
  distance / window duration.
- Energy (§8.1.2): sum over steps and free joints of |tau| * |dtheta| (J), tau the spring-damper
  torque of the joint, dtheta its angle change over the step; per cycle = total / cycles. Split
  by part (FL FR HL HR neck trunk). The balance torques' work is the same sum over the root's
  corrected axes, reported apart (never part of `energy`).
- Motion-curve deviation (§9.1.1): per limb, the mean over the window and over the limb's free
  joints of |q - q*| in degrees.
- Hoof flight: per limb, how high its sole centre rises over the window above its median
  height while in contact (m): what the eye reads as a high-stepping swing.
- Whole run: trunk pitch / roll extremes (degrees; nose up, left side up positive), the trunk's
  up axis (flip when it points down), trunk height relative to its stance height above the
  ground under it (sag < 0, rise > 0), and simulation health (non-finite values, MuJoCo's reset
  after a diverging step — its clock jumps back —, absurd trunk speed). `first_tilt_time`: when
  each default validity limit was first crossed (pitch / roll 10 degrees, sag 0.2 m, rise
  0.25 m, upside down), None if never: how long a failing run survived.
- Validity (thesis §8.2.1: "unstable ... flip, fall or move vertically over some threshold"):
  `ValidityLimits` and `invalid_reason` over the whole-run trunk numbers.
- Early stopping (`stop_check`): a run may stop being simulated once (a) it is invalid under the
  limits — whole-run extremes only grow, so it stays invalid — and (b) its survival time is
  fixed — a default limit was crossed or it diverged, and later crossings cannot lower the
  earliest. Every score is then what the whole run gives (scores read only validity and
  survival of an invalid run); `Measurements.simulated_seconds` says where it stopped, and the
  rows after it repeat the last simulated one (the gait numbers of a stopped run describe a
  horse frozen where it fell; the invalid reason is that of the simulated part).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from ..model.skeleton import LIMBS
from .control import GaitPlan
from .mjcf import GRAVITY, HorseMjcf
from .terrain import Terrain

CONTACT_FORCE_FRACTION = 0.01  # of body weight
DEBOUNCE_CYCLES = 0.04  # fraction of a gait cycle
EXPLOSION_SPEED = 25.0  # m/s of the trunk: no horse, a diverging simulation

PARTS = ("FL", "FR", "HL", "HR", "neck", "trunk")


@dataclass(frozen=True)
class ValidityLimits:
    """When a run is invalid motion (worst score), over the whole run, lock and ramp included.
    A fall is defined strictly (notes/physics-on-cpu.md: the best unconstrained solutions of a
    search crouched 0.30 m, right at a loose threshold)."""

    max_sag: float = 0.20  # m: thoracic centre below its stance height over the ground -> fall
    max_rise: float = 0.25  # m above it -> vertical excursion (a bounce no trot makes)
    max_pitch_deg: float = 10.0  # trunk nose up / down -> fall
    max_roll_deg: float = 10.0  # trunk roll -> fall
    min_up_z: float = 0.0  # trunk up axis pointing below the horizon -> flip


@dataclass
class TrunkHealth:
    """The whole-run trunk numbers validity reads (a prefix of a run gives its own)."""

    exploded: bool
    explosion_time: float | None
    max_pitch_deg: float
    max_roll_deg: float
    max_yaw_deg: float
    min_up_z: float  # trunk up axis, world z component (< 0: upside down)
    min_height: float  # trunk height change vs stance, above the local ground (m)
    max_height: float
    first_tilt_time: dict[str, float | None]
    nonfinite_targets: bool = False


def invalid_reason(m: TrunkHealth | Measurements, limits: ValidityLimits) -> str | None:
    """Why a run is invalid motion, or None. Checked in this order: a curve that evaluates to
    NaN/inf, a diverging simulation, a flip, a fall (sag or tilt), a vertical excursion."""
    if m.nonfinite_targets:
        return "nonfinite_targets"
    if m.exploded:
        return "unstable"
    if not m.min_up_z > limits.min_up_z:
        return "flip"
    if not m.min_height >= -limits.max_sag:
        return "fall"
    if not (m.max_pitch_deg <= limits.max_pitch_deg and m.max_roll_deg <= limits.max_roll_deg):
        return "fall"
    if not m.max_height <= limits.max_rise:
        return "vertical_excursion"
    return None


@dataclass
class Measurements:
    """One simulated run, measured."""

    sim_seconds: float
    measured_seconds: float
    cycles: int
    # health (whole run)
    exploded: bool
    explosion_time: float | None
    nonfinite_targets: bool
    # trunk (whole run)
    max_pitch_deg: float
    max_roll_deg: float
    max_yaw_deg: float
    min_up_z: float  # trunk up axis, world z component (< 0: upside down)
    min_height: float  # trunk height change vs stance, above the local ground (m)
    max_height: float
    first_tilt_time: dict[str, float | None] = field(default_factory=dict)
    # gait (window)
    duty_factor: dict[str, float] = field(default_factory=dict)
    duty_factor_cycles: dict[str, list[float]] = field(default_factory=dict)
    stride_length: dict[str, float] = field(default_factory=dict)
    strides: dict[str, list[float]] = field(default_factory=dict)
    footfalls: dict[str, list[float]] = field(default_factory=dict)  # times (s)
    distance: float = 0.0
    velocity: float = 0.0
    lateral_drift: float = 0.0
    mean_pitch_deg: float = 0.0
    mean_roll_deg: float = 0.0
    energy: float = 0.0
    energy_per_cycle: float = 0.0
    energy_by_part: dict[str, float] = field(default_factory=dict)
    deviation_deg: dict[str, float] = field(default_factory=dict)  # FL FR HL HR neck
    hoof_flight: dict[str, float] = field(default_factory=dict)  # FL FR HL HR, m (module doc)
    balance_energy: float = 0.0
    balance_torque_share: float = 0.0  # sum |tau_balance| / sum |tau_joints|
    balance_peak_fraction: float = 0.0  # max |tau_balance| / its bound
    balance_saturated_fraction: float = 0.0  # of window steps at the bound
    simulated_seconds: float | None = None  # where an early-stopped run stopped (else None)

    @property
    def healthy(self) -> bool:
        return not self.exploded and not self.nonfinite_targets

    @property
    def survival(self) -> float:
        """Fraction of the simulated time before the run first crossed a validity limit
        (what the graded invalid scores rank by)."""
        times = [t for t in self.first_tilt_time.values() if t is not None]
        if self.explosion_time is not None:
            times.append(self.explosion_time)
        if not times or self.sim_seconds <= 0:
            return 1.0
        return max(0.0, min(1.0, min(times) / self.sim_seconds))

    def to_dict(self) -> dict:
        return _finite(asdict(self))


def _finite(x: object) -> object:
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_finite(v) for v in x]
    if isinstance(x, float | np.floating):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def _part_of_dofs(horse: HorseMjcf) -> list[str]:
    sk = horse.skeleton
    parts = []
    for name in horse.free_dofs:
        bone = sk.bone(sk.joint(name.split(".")[0]).child)
        parts.append(bone.limb or bone.part)
    return parts


def _runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end (exclusive) indices of the True runs of a 1-D bool array."""
    d = np.diff(np.concatenate(([False], mask, [False])).astype(np.int8))
    return np.flatnonzero(d == 1), np.flatnonzero(d == -1)


def debounce(contact: np.ndarray, min_steps: int) -> np.ndarray:
    """Close False runs shorter than min_steps that lie between contacts (bounces), then drop
    True runs shorter than min_steps (scuffs). contact (..., n) bool, runs along the last axis."""
    c = np.array(contact, dtype=bool, copy=True)
    if min_steps <= 1:
        return c
    flat = c.reshape(-1, c.shape[-1])
    n = flat.shape[1]
    for row in flat:
        for s, e in zip(*_runs(~row)):
            if e - s < min_steps and s > 0 and e < n:
                row[s:e] = True
        for s, e in zip(*_runs(row)):
            if e - s < min_steps:
                row[s:e] = False
    return flat.reshape(c.shape)


def measure_batch(
    horse: HorseMjcf,
    plan: GaitPlan,
    sensordata: np.ndarray,
    controls: np.ndarray,
    nonfinite_targets: np.ndarray | None = None,
    terrain: Terrain | None = None,
    simulated: np.ndarray | None = None,
) -> list[Measurements]:
    """Measurements of every run of a batch (sensordata (n_runs, n_steps, nsensor), controls
    as given to the backend, rows simulated per run). Each run is measured on its own, so a
    run's numbers do not depend on the batch it was simulated in (bit for bit)."""
    nb = sensordata.shape[0]
    if nonfinite_targets is None:
        nonfinite_targets = np.zeros(nb, dtype=bool)
    return [measure_run(horse, plan, sensordata[r], controls[r], bool(nonfinite_targets[r]),
                        terrain, None if simulated is None else int(simulated[r]))
            for r in range(nb)]


def trunk_health(horse: HorseMjcf, plan: GaitPlan, S: np.ndarray,
                 terrain: Terrain | None = None) -> tuple[TrunkHealth, np.ndarray]:
    """The trunk numbers of the rows S (n, nsensor) — a whole run or the start of one — and
    the rows with everything after a divergence frozen at the last good row."""
    sk = horse.skeleton
    L = horse.sensors
    nstep = S.shape[0]
    dt = plan.timestep
    t = plan.times()[:nstep]
    with np.errstate(all="ignore"):
        finite = np.isfinite(np.add.reduce(S, axis=1))  # NaN / inf anywhere in a row
        vel = S[:, L["trunk_vel"]]
        speed_bad = np.einsum("ij,ij->i", vel, vel) > EXPLOSION_SPEED ** 2
    clock_bad = np.abs(S[:, L["clock"].start] - t) > dt / 2
    bad = ~finite | clock_bad | speed_bad
    exploded = bool(bad.any())
    first_bad = int(bad.argmax()) if exploded else nstep
    Sf = S
    if exploded:  # after a divergence every reading is garbage: freeze at the last good row
        Sf = S.copy()
        k = max(first_bad - 1, 0)
        if not np.isfinite(Sf[k]).all():
            Sf[k] = 0.0
        Sf[k:] = Sf[k]
    pos = Sf[:, L["trunk_pos"]]
    quat = Sf[:, L["trunk_quat"]]
    root = Sf[:, L["root_angle"]]  # yaw, pitch, roll
    yaw, pitch, roll = (np.degrees(root[:, i]) for i in range(3))
    up_z = 1 - 2 * (quat[:, 1] ** 2 + quat[:, 2] ** 2)
    ground = terrain.height(pos[:, 0]) if terrain is not None else 0.0
    height = pos[:, 2] - ground - sk.rest_root_position[2]
    health = TrunkHealth(
        exploded=exploded, explosion_time=float(t[first_bad]) if exploded else None,
        max_pitch_deg=float(np.abs(pitch).max()), max_roll_deg=float(np.abs(roll).max()),
        max_yaw_deg=float(np.abs(yaw).max()), min_up_z=float(up_z.min()),
        min_height=float(height.min()), max_height=float(height.max()),
        first_tilt_time={
            "pitch_10deg": _first(t, np.abs(pitch) > 10),
            "roll_10deg": _first(t, np.abs(roll) > 10),
            "sag_0.2m": _first(t, height < -0.2),
            "rise_0.25m": _first(t, height > 0.25),
            "upside_down": _first(t, up_z <= 0),
        })
    return health, Sf


def stop_check(horse: HorseMjcf, plan: GaitPlan, limits: ValidityLimits,
               terrain: Terrain | None = None):  # type: ignore[no-untyped-def]
    """The early-stopping check of one run (module doc): rows so far -> stop?"""

    def check(S: np.ndarray) -> bool:
        h, _ = trunk_health(horse, plan, S, terrain)
        settled = h.exploded or any(v is not None for v in h.first_tilt_time.values())
        return settled and invalid_reason(h, limits) is not None

    return check


def measure_run(horse: HorseMjcf, plan: GaitPlan, S: np.ndarray, controls: np.ndarray,
                nonfinite_targets: bool = False, terrain: Terrain | None = None,
                simulated: int | None = None) -> Measurements:
    """Measurements of one run: sensordata (n_steps, nsensor), controls (n_steps, ncontrol);
    `simulated`: the rows actually simulated when the run was stopped early (the rest repeat
    the last of them)."""
    sk = horse.skeleton
    L = horse.sensors
    nstep = S.shape[0]
    dt = plan.timestep
    t = plan.times()[:nstep]
    n = horse.n_free
    stopped = simulated is not None and 0 < simulated < nstep
    health, Sf = trunk_health(horse, plan, S[:simulated] if stopped else S, terrain)
    if stopped:
        Sf = np.concatenate([Sf, np.broadcast_to(Sf[-1], (nstep - Sf.shape[0], Sf.shape[1]))])
    pos = Sf[:, L["trunk_pos"]]
    root = Sf[:, L["root_angle"]]  # yaw, pitch, roll
    pitch, roll = np.degrees(root[:, 1]), np.degrees(root[:, 2])

    w = plan.measured(t)
    w_idx = np.flatnonzero(w)
    k0, k1 = int(w_idx[0]), int(w_idx[-1])
    window_time = (k1 - k0) * dt  # from the first measured sample to the last
    cycle_of_step = np.floor(plan.gait_phase(t) + 1e-9).astype(int) - plan.warmup_cycles

    weight = sk.total_mass * GRAVITY
    raw = Sf[:, L["touch"]] > CONTACT_FORCE_FRACTION * weight  # (nstep, 4)
    min_steps = int(round(DEBOUNCE_CYCLES * plan.period / dt))
    contact = debounce(raw.T, min_steps)  # (4, nstep)
    hoof = Sf[:, L["hoof_pos"]].reshape(nstep, 4, 3)

    q = Sf[:, L["q"]]
    tau = Sf[:, L["tau"]]
    kk = w_idx[w_idx < k1]  # the steps k -> k + 1 inside the window
    work = np.abs(tau[kk]) * np.abs(q[kk + 1] - q[kk])  # (nw, n)
    parts = _part_of_dofs(horse)
    dev = np.degrees(np.abs(q[w_idx] - controls[w_idx, :n])).mean(axis=0)  # (n,)

    m = Measurements(
        sim_seconds=nstep * dt, measured_seconds=window_time, cycles=plan.cycles,
        exploded=health.exploded, explosion_time=health.explosion_time,
        nonfinite_targets=nonfinite_targets,
        max_pitch_deg=health.max_pitch_deg, max_roll_deg=health.max_roll_deg,
        max_yaw_deg=health.max_yaw_deg, min_up_z=health.min_up_z,
        min_height=health.min_height, max_height=health.max_height,
        first_tilt_time=health.first_tilt_time,
        simulated_seconds=simulated * dt if stopped else None,
    )
    cyc_w = np.clip(cycle_of_step[w_idx], 0, plan.cycles - 1)
    per_cycle_steps = np.bincount(cyc_w, minlength=plan.cycles)
    for li, limb in enumerate(LIMBS):
        c = contact[li]
        in_contact = np.bincount(cyc_w, weights=c[w_idx], minlength=plan.cycles)
        m.duty_factor_cycles[limb] = [float(v) for v in in_contact / per_cycle_steps]
        m.duty_factor[limb] = float(in_contact.sum() / per_cycle_steps.sum())
        onset = np.flatnonzero(c[1:] & ~c[:-1]) + 1
        onset = onset[(onset >= k0) & (onset <= k1)]
        m.footfalls[limb] = [float(t[i]) for i in onset]
        strides = np.diff(hoof[onset, li, 0])
        m.strides[limb] = [float(x) for x in strides]
        if strides.size:
            m.stride_length[limb] = float(strides.mean())
        else:
            m.stride_length[limb] = float((hoof[k1, li, 0] - hoof[k0, li, 0]) / plan.cycles)
        z = hoof[w_idx, li, 2]
        down = c[w_idx]
        m.hoof_flight[limb] = float(z.max() - (np.median(z[down]) if down.any() else z.min()))
    m.distance = float(pos[k1, 0] - pos[k0, 0])
    m.velocity = m.distance / window_time
    m.lateral_drift = float(pos[k1, 1] - pos[k0, 1])
    m.mean_pitch_deg = float(pitch[w_idx].mean())
    m.mean_roll_deg = float(roll[w_idx].mean())
    m.energy = float(work.sum())
    m.energy_per_cycle = m.energy / plan.cycles
    for p in PARTS:
        cols = [i for i, x in enumerate(parts) if x == p]
        if cols:
            m.energy_by_part[p] = float(work[:, cols].sum())
            if p != "trunk":
                m.deviation_deg[p] = float(dev[cols].mean())

    axis_col = {"root_yaw": 0, "root_pitch": 1, "root_roll": 2}
    bcols = [axis_col[a] for a in horse.balance_axes]
    tmax = horse.balance_absolute[2]
    if bcols:
        btau = np.abs(Sf[:, L["balance_tau"]])
        m.balance_energy = float((btau[kk] * np.abs(root[kk + 1][:, bcols] - root[kk][:, bcols]))
                                 .sum())
        b = btau[w_idx]
        m.balance_torque_share = float(b.sum() / max(float(np.abs(tau[w_idx]).sum()), 1e-12))
        if tmax > 0:
            m.balance_peak_fraction = float(b.max() / tmax)
            m.balance_saturated_fraction = float((b >= 0.999 * tmax).any(axis=1).mean())
    return m


def _first(t: np.ndarray, mask: np.ndarray) -> float | None:
    i = np.flatnonzero(mask)
    return float(t[i[0]]) if i.size else None
