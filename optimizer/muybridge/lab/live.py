"""The Motion Lab's live physics horse (thesis §7.2, the MDDE): the `simulate` horse stepped one
step at a time, its motion and settings editable while it runs.

It is the same MJCF, spring-dampers, interlimb and intralimb controllers as `sim.simulator`
(so a motion tuned here scores the same in `muybridge simulate`), with three differences the
live tool needs:
- the gait clock is integrated (phase += f dt), so a Froude change speeds the cycle up
  smoothly instead of jumping to another phase;
- the target rate q*' is the slope of the tabulated curve (x f x ramp, plus the ramp's own
  slope), where the batch differentiates its precomputed target sequence; the two agree to the
  tabulation's resolution, and scoring always re-runs the batch path (`score_config`);
- a heading set-point: the yaw servo of the §7.2.2 balance system holds `heading` instead of 0,
  and a turn request moves it toward its target at TURN_RATE;
- each limb's first abduction axis is a hinge (`PhysicsSettings.abduction`, +-ABD_LIMIT), held
  at 0 by a spring-damper of its joint's flexion coefficients, for the thesis's other balance
  technique and its turning technique (§7.2.2), balance mode `placement`:
  - foot placement: a swinging limb abducts (right limbs) or adducts (left limbs) by
    PLACE_GAINS x (roll, roll rate, sideways velocity), so it lands under a trunk that tips or
    drifts to the side (Raibert's stepping rule, in the lateral plane); a limb in stance keeps
    the abduction it landed with. The pitch and roll torques stay, the yaw torque is off (the
    thesis: "a combination of balancing techniques including foot placement and minor
    correcting forces"). Measured on the Fr 0.75 trot over 10 s (results/lab/README.md): the
    balance torques' share of the joint torque 15-18 % against 18-21 % under `torques`, every
    run upright (`tools/lab_balance.py`); with the roll torque cut to a quarter, placement at
    twice these gains keeps the trunk within 9.3 degrees of roll on a straight line, where
    without it the horse rolls over in 2.4 s, but a turn then tips it over: so the roll torque
    stays whole.
  - turning: the stance limbs that push the body round (the right fore and left hind for a
    left turn) abduct away from the midline by TURN_GAIN x the heading error, and return
    toward it in their swing, so the horse turns by its hooves, with no yaw torque.
  The batch `simulate` welds the abduction axes as the model file says; in the other modes the
  Lab locks them at 0 with an equality, as it locks a joint at stance.

Motion is held as the MDDE holds it (§7.2.2, App. B.3.1): N data points per bone curve at
phases i/N, read through their periodic cubic B-spline (`motion.discrete`). A gait file in
another representation is sampled at those phases when loaded. `set_motion` drives the horse
with a motion exactly instead (an evolved one, `lab.evolve`), its points shown for reference,
until the next point edit turns it into points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .. import biomech
from ..errors import MuybridgeError
from ..model import DEFAULT_MODEL, Skeleton, load_skeleton
from ..model.drive import driven_slots
from ..model.skeleton import LIMBS, Box
from ..motion.bones import curve_names
from ..motion.discrete import DiscreteCurve
from ..motion.gaitfile import GaitMotion, load_gait
from ..sim.control import (
    CURVE_SAMPLES,
    _limb_of_dofs,
    _offsets,
    _sampled_curves,
    gait_offsets,
    gaits,
    motion_curves,
)
from ..sim.kd import load_kd
from ..sim.measure import CONTACT_FORCE_FRACTION, ValidityLimits
from ..sim.mjcf import GRAVITY, BalanceSettings, ContactSettings, PhysicsSettings, build_mjcf
from ..sim.simulator import SimConfig

LOCK_TIME = 0.25  # s at stance after a reset, as `simulate` (SimConfig.lock_time)
RAMP_CYCLES = 1.0  # the motion ramps in over one cycle, as `simulate`
FRAME_RATE = 60.0  # frames per second of simulation time
TURN_RATE = math.radians(30.0)  # rad/s the heading set-point moves at
ABD_LIMIT = math.radians(30.0)  # the abduction hinges' range either way (kgts.planting's too)
#: foot placement: rad of abduction per (rad of roll, rad/s of roll rate, m/s sideways)
PLACE_GAINS = (0.3, 0.03, 0.05)
TURN_GAIN = 1.0  # rad of stance abduction per rad of heading error (placement mode)
DEFAULT_POINTS = 20  # data points per curve (the MDDE's, App. B.3.1)

BALANCE_MODES = ("torques", "placement", "off")
VALIDITY = ValidityLimits()  # what `simulate` calls invalid motion, checked live per frame


class LabError(MuybridgeError):
    """An edit the Lab cannot apply (the message names what and why)."""


@dataclass
class LabSettings:
    """Everything a user edits, apart from the curves and the spring-dampers."""

    gait: str = "trot"
    froude: float = 1.0
    offsets: tuple[float, float, float, float] = (0.0, 0.5, 0.5, 0.0)
    balance: str = "torques"
    timestep: float = 0.002
    friction: float = 1.0
    profile: str = biomech.DEFAULT_PROFILE


@dataclass
class _Clock:
    """The run's own clock since the last reset."""

    phase: float = 0.0  # gait cycles since release
    heading: float = 0.0  # yaw set-point now (rad)
    heading_target: float = 0.0
    applied: list[int] = field(default_factory=list)  # message ids applied since last frame


class LivePhysics:
    """One physics horse, stepped in real time by the caller (`advance`)."""

    def __init__(self, gait_file: str | Path | None = None, *, gait: str = "trot",
                 froude: float = 1.0, model: str | Path | None = None,
                 kd: str | Path | None = None, points: int = DEFAULT_POINTS,
                 profile: str = biomech.DEFAULT_PROFILE) -> None:
        import mujoco

        self._mj = mujoco
        self._args = {"model": model, "kd": kd, "points": points, "profile": profile}
        self.skeleton: Skeleton = load_skeleton(model or DEFAULT_MODEL)
        sk = self.skeleton
        if kd is None and sk.kd_file is None:
            raise LabError("the model names no KDFile and none was given")
        self.kd_file = load_kd(kd or sk.kd_file)  # type: ignore[arg-type]
        self.kd: dict[str, tuple[float, float]] = {
            k: (_round(v[0]), _round(v[1]))
            for k, v in self.kd_file.coefficients(sk).items()}
        self.points = int(points)
        if not 4 <= self.points <= 200:
            raise LabError("points per curve must lie in 4..200")
        self.gait_file = Path(gait_file) if gait_file else _seed_gait()
        motion = load_gait(self.gait_file)
        self.symmetry = motion.symmetry
        self.curves = sample_motion(motion, self.points)
        self.exact: GaitMotion | None = None  # a motion driven as it is (set_motion)
        self.settings = LabSettings(gait=gait, froude=froude, offsets=gait_offsets(gait),
                                    profile=profile)
        # the model is built once, with the balance servo on every axis; the Lab switches it
        # off by zeroing its gains, and edits spring-dampers in the compiled model
        self.horse = build_mjcf(sk, self.kd, PhysicsSettings(abduction=ABD_LIMIT))
        self.model = mujoco.MjModel.from_xml_string(self.horse.xml)
        self.data = mujoco.MjData(self.model)
        h, m = self.horse, self.model
        self.n_free = h.n_free
        self._kp = [m.actuator(f"kp_{jn}").id for jn in h.joint_names]
        self._kv = [m.actuator(f"kv_{jn}").id for jn in h.joint_names]
        self._balance = {a: m.actuator(f"balance_{a[5:]}").id for a in h.balance_axes}
        self._balance_gains = {a: (m.actuator_gainprm[i, 0], m.actuator_biasprm[i, 1],
                                   m.actuator_biasprm[i, 2])
                               for a, i in self._balance.items()}
        self._abd_kp = [m.actuator(f"kp_{jn}").id for jn in h.abduction_joints]
        self._abd_kv = [m.actuator(f"kv_{jn}").id for jn in h.abduction_joints]
        self._abd_qpos = [m.jnt_qposadr[m.joint(jn).id] for jn in h.abduction_joints]
        self._roll_dof = m.jnt_dofadr[m.joint("root_roll").id]
        self._body_ids = [m.body(b.name).id for b in sk.bones]
        self._sole = [m.site(f"{limb}_sole").id for limb in LIMBS]
        self._yaw_qpos = m.jnt_qposadr[m.joint("root_yaw").id]
        self._tilt_qpos = [m.jnt_qposadr[m.joint(n).id] for n in ("root_pitch", "root_roll")]
        self._dof_limb = np.asarray(_limb_of_dofs(sk))[h.dof_index]
        self._touch = h.sensors["touch"]
        self._contact_force = CONTACT_FORCE_FRACTION * sk.total_mass * GRAVITY
        self._stand_height = float(sk.rest_root_position[2])
        self.locks: set[str] = set()
        self.paused = False
        self._frame_debt = 0.0
        self._rebuild_table()
        self._refresh_frequency()
        self.reset()

    def clone(self) -> LivePhysics:
        """A second horse with this one's motion and settings, standing (a fresh run)."""
        other = LivePhysics(self.gait_file, gait=self.settings.gait,
                            froude=self.settings.froude, **self._args)  # type: ignore[arg-type]
        other.settings = replace(self.settings)
        other.set_balance(self.settings.balance)
        other.set_physics(self.settings.timestep, self.settings.friction)
        for dof, (k, b) in self.kd.items():
            other.set_kd(dof, k, b)
        other.curves = {k: v.copy() for k, v in self.curves.items()}
        other.exact = self.exact
        other.locks = set(self.locks)
        other._rebuild_table()
        other._refresh_frequency()
        return other

    # ---- description -------------------------------------------------------------------
    def model_info(self) -> dict:
        """The `welcome` message's `model`: what frames refer to."""
        sk, h = self.skeleton, self.horse
        bones = []
        for b in sk.bones:
            g = b.geom
            geom = ({"type": "box", "center": list(g.center), "size": list(g.size)}
                    if isinstance(g, Box) else
                    {"type": "capsule", "start": list(g.start), "end": list(g.end),
                     "radius": g.radius})
            bones.append({"name": b.name, "parent": b.parent, "limb": b.limb, "role": b.role,
                          "geom": geom})
        dof_names = sk.dof_names()
        free_index = {int(d): i for i, d in enumerate(h.dof_index)}
        curves: dict[str, list[dict]] = {name: [] for name in self.curves}
        for limb, role, dof, sign in driven_slots(sk):
            for name in _curves_of(self.symmetry, limb, role):
                curves[name].append({"dof": dof_names[dof], "index": free_index[dof],
                                     "limb": limb, "sign": sign})
        return {"bones": bones, "dofs": list(h.free_dofs), "curves": curves,
                "limbs": list(LIMBS), "gaits": list(gaits()), "points": self.points}

    def state(self) -> dict:
        s = self.settings
        pred = self.prediction()
        return {
            "gait": s.gait, "froude": s.froude, "offsets": list(s.offsets),
            "stride_frequency": pred.stride_frequency, "velocity": pred.velocity,
            "curves": {k: [float(x) for x in v] for k, v in self.curves.items()},
            "kd": {k: [v[0], v[1]] for k, v in self.kd.items()},
            "balance": s.balance, "timestep": s.timestep, "friction": s.friction,
            "locks": sorted(self.locks), "heading_target": math.degrees(self.clock.heading_target),
            "paused": self.paused, "points": self.points, "symmetry": self.symmetry,
            "profile": s.profile, "exact": self.exact is not None,
        }

    def prediction(self) -> biomech.Prediction:
        s = self.settings
        return biomech.predict_gait(s.gait, s.froude, self.skeleton.hip_height,
                                    profile=s.profile)

    # ---- edits ---------------------------------------------------------------------------
    def set_point(self, curve: str, index: int, value: float) -> None:
        values = self._curve(curve).copy()
        if isinstance(index, float) and index.is_integer():  # JSON 3.0 is the integer 3
            index = int(index)
        if not isinstance(index, int) or not 0 <= index < values.size:
            raise LabError(f"point index {index} outside 0..{values.size - 1}")
        values[index] = _finite(value, "value")
        self.set_curve(curve, values)

    def set_curve(self, curve: str, values: object) -> None:
        old = self._curve(curve)
        v = np.asarray(values, dtype=float)
        if v.shape != old.shape:
            raise LabError(f"{curve} needs {old.size} values, got {v.size}")
        if not np.isfinite(v).all() or (np.abs(v) > 360).any():
            raise LabError("curve values must be finite degrees within +-360")
        self.curves[curve] = v
        self.exact = None
        self._rebuild_table()

    def set_motion(self, motion: GaitMotion) -> None:
        """Drive the horse with `motion` exactly (its N points shown); a point edit later
        starts from those points."""
        if motion.symmetry != self.symmetry:
            raise LabError(f"a {motion.symmetry} motion for a {self.symmetry} Lab")
        self.curves = sample_motion(motion, self.points)
        self.exact = motion
        self._rebuild_table()

    def set_kd(self, dof: str, k: float | None = None, b: float | None = None) -> None:
        if dof not in self.kd:
            raise LabError(f"unknown free DOF {dof!r}")
        k0, b0 = self.kd[dof]
        k1 = k0 if k is None else _round(_finite(k, "k", 0.0))
        b1 = b0 if b is None else _round(_finite(b, "b", 0.0))
        self.kd[dof] = (k1, b1)
        i = self.horse.free_dofs.index(dof)
        m = self.model
        m.actuator_gainprm[self._kp[i], 0], m.actuator_biasprm[self._kp[i], 1] = k1, -k1
        m.actuator_gainprm[self._kv[i], 0], m.actuator_biasprm[self._kv[i], 2] = b1, -b1

    def set_gait(self, gait: str) -> None:
        if gait not in gaits():
            raise LabError(f"unknown gait {gait!r}", hint=f"one of {', '.join(gaits())}")
        self.settings = replace(self.settings, gait=gait, offsets=gait_offsets(gait))
        self._refresh_frequency()

    def set_offsets(self, offsets: object) -> None:
        o = tuple(float(x) for x in offsets)  # type: ignore[attr-defined]
        if len(o) != 4 or not all(0 <= x < 1 for x in o):
            raise LabError("offsets: four numbers in [0, 1) for FL FR HL HR")
        self.settings = replace(self.settings, offsets=o)  # type: ignore[arg-type]

    def set_froude(self, froude: float) -> None:
        f = _finite(froude, "froude")
        if not 0.05 <= f <= 6:
            raise LabError("froude must lie in 0.05..6")
        self.settings = replace(self.settings, froude=f)
        self._refresh_frequency()

    def set_balance(self, mode: str) -> None:
        if mode not in BALANCE_MODES:
            raise LabError(f"balance mode {mode!r}", hint=f"one of {', '.join(BALANCE_MODES)}")
        self.settings = replace(self.settings, balance=mode)
        m = self.model
        # placement keeps the pitch and roll torques, not the yaw's (module doc)
        on = {"torques": set(self._balance), "placement": {"root_pitch", "root_roll"},
              "off": set()}[mode]
        for axis, i in self._balance.items():
            kp, bias1, bias2 = self._balance_gains[axis] if axis in on else (0, 0, 0)
            m.actuator_gainprm[i, 0], m.actuator_biasprm[i, 1] = kp, bias1
            m.actuator_biasprm[i, 2] = bias2

    def set_physics(self, timestep: float | None = None, friction: float | None = None) -> None:
        s = self.settings
        if timestep is not None:
            dt = _finite(timestep, "timestep")
            if not 0.0005 <= dt <= 0.005:
                raise LabError("timestep must lie in 0.0005..0.005 s")
            s = replace(s, timestep=dt)
            self.model.opt.timestep = dt
        if friction is not None:
            mu = _finite(friction, "friction")
            if not 0.1 <= mu <= 3:
                raise LabError("friction must lie in 0.1..3")
            s = replace(s, friction=mu)
            self.model.geom_friction[:, 0] = mu
        self.settings = s

    def lock(self, target: str, locked: bool) -> None:
        dofs = self._lock_targets(target)
        self.locks = (self.locks | dofs) if locked else (self.locks - dofs)

    def turn(self, degrees: float) -> None:
        d = _finite(degrees, "degrees")
        if not -180 <= d <= 180:
            raise LabError("turn by -180..180 degrees")
        mode = self.settings.balance
        if mode == "torques" and "root_yaw" not in self._balance:
            raise LabError("this model's balance system does not hold a heading")
        if mode == "off":
            raise LabError("turning needs a balance system: set balance to torques (the yaw "
                           "servo turns) or placement (the stance limbs abduct)")
        self.clock.heading_target += math.radians(d)

    def reset(self) -> None:
        """Stand the horse up: the state `simulate` starts from, joints locked for LOCK_TIME."""
        self._mj.mj_resetData(self.model, self.data)
        self._mj.mj_forward(self.model, self.data)
        self.clock = _Clock()
        self._abd_landed = np.zeros(4)  # abduction each limb touched down with (placement)
        self._abd_stance = np.zeros(4, dtype=bool)
        self.invalid: str | None = None  # the first validity limit crossed since the reset

    def pause(self, paused: bool) -> None:
        self.paused = bool(paused)

    def mark_applied(self, message_id: int) -> None:
        self.clock.applied.append(int(message_id))

    # ---- stepping ---------------------------------------------------------------------
    def advance(self, seconds: float) -> None:
        """Simulate `seconds` (whole time steps; the remainder carries to the next call)."""
        if self.paused:
            return
        dt = self.settings.timestep
        self._frame_debt += seconds
        n = int(self._frame_debt / dt + 1e-9)
        self._frame_debt -= n * dt
        for _ in range(n):
            self.step()

    def step(self) -> None:
        m, d, c = self.model, self.data, self.clock
        dt = self.settings.timestep
        n = self.n_free
        released = d.time >= LOCK_TIME - 1e-9
        q, rate = self._targets(c.phase) if released else (np.zeros(n), np.zeros(n))
        if released:
            c.phase += self.stride_frequency * dt
        d.ctrl[:n] = q
        d.ctrl[n:2 * n] = rate
        # the heading set-point moves toward its target at TURN_RATE
        gap = c.heading_target - c.heading
        c.heading += math.copysign(min(abs(gap), TURN_RATE * dt), gap)
        if "root_yaw" in self._balance:
            d.ctrl[self._balance["root_yaw"]] = c.heading
        locked = np.array([not released or dof in self.locks for dof in self.horse.free_dofs])
        d.eq_active[:n] = locked
        # the abduction hinges are welded (as `simulate` has them) but for foot placement
        d.eq_active[n:] = self.settings.balance != "placement"
        # a locked joint's spring-damper aims at the stance too: a soft equality alone gives
        # way to a stiff spring pulling at the curve
        d.ctrl[:n][locked] = 0.0
        d.ctrl[n:2 * n][locked] = 0.0
        d.ctrl[self._abd_kp] = self._abduction_targets(released)
        self._mj.mj_step(m, d)

    def _abduction_targets(self, released: bool) -> np.ndarray:
        """Each limb's abduction target (rad, FL FR HL HR; + away from the midline): 0 but
        in balance mode `placement` (module doc: foot placement and turning)."""
        if self.settings.balance != "placement" or not released:
            self._abd_stance[:] = False
            return np.zeros(4)
        d, c = self.data, self.clock
        yaw = float(d.qpos[self._yaw_qpos])
        roll = float(d.qpos[self._tilt_qpos[1]])
        vx, vy = float(d.qvel[0]), float(d.qvel[1])
        rightward = math.sin(yaw) * vx - math.cos(yaw) * vy
        k_roll, k_rate, k_side = PLACE_GAINS
        place = k_roll * roll + k_rate * float(d.qvel[self._roll_dof]) + k_side * rightward
        error = c.heading - yaw  # the set-point moving toward the target at TURN_RATE
        out = np.zeros(4)
        for i, limb in enumerate(LIMBS):
            duty = self._duty[0] if limb[0] == "F" else self._duty[1]
            stance = (c.phase - self.settings.offsets[i]) % 1.0 < duty
            side = 1.0 if limb[1] == "R" else -1.0  # the right limbs abduct to the right
            if stance and not self._abd_stance[i]:
                self._abd_landed[i] = side * place  # it landed where its swing put it
            self._abd_stance[i] = stance
            if not stance:
                out[i] = side * place
                continue
            # a left turn (error > 0) pushes with the right fore and the left hind
            pushes = (limb in ("FR", "HL")) == (error > 0)
            out[i] = self._abd_landed[i] + (TURN_GAIN * abs(error) if pushes else 0.0)
        return np.clip(out, -ABD_LIMIT, ABD_LIMIT)

    def frame(self) -> dict:
        """The `frame` message of the present state."""
        d, c = self.data, self.clock
        bones = [[*d.xpos[i], *d.xquat[i]] for i in self._body_ids]
        sensors = d.sensordata
        q = sensors[self.horse.sensors["q"]]
        n = self.n_free
        touch = sensors[self._touch]
        released = d.time >= LOCK_TIME - 1e-12
        phase = ([float((c.phase - o) % 1.0) for o in self.settings.offsets] if released
                 else [-1.0] * 4)
        now = self._invalid_now()
        if self.invalid is None and now is not None:
            self.invalid = now
        vel = d.qvel[:2]
        frame = {
            "v": 1, "type": "frame", "t": float(d.time), "phase": phase,
            "bones": [[float(x) for x in b] for b in bones],
            "q": [math.degrees(x) for x in q],
            "q_target": [math.degrees(x) for x in d.ctrl[:n]],
            "hooves": [[float(x) for x in d.site_xpos[i]] for i in self._sole],
            "contact": [bool(f > self._contact_force) for f in touch],
            "heading": math.degrees(float(d.qpos[self._yaw_qpos])),
            "speed": float(math.hypot(vel[0], vel[1])),
            "fallen": now in ("unstable", "flip", "fall"), "invalid": self.invalid,
            "applied": c.applied,
        }
        c.applied = []
        return frame

    def _invalid_now(self) -> str | None:
        """Which of `simulate`'s validity limits (`sim.measure.ValidityLimits`) the trunk
        crosses at this instant, in their order: unstable, flip, fall, vertical_excursion."""
        d, lim = self.data, VALIDITY
        if not (np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()):
            return "unstable"
        w, x, y, z = d.xquat[self._body_ids[0]]
        if not 1 - 2 * (x * x + y * y) > lim.min_up_z:
            return "flip"
        height = float(d.xpos[self._body_ids[0], 2]) - self._stand_height
        pitch, roll = (abs(math.degrees(float(d.qpos[a]))) for a in self._tilt_qpos)
        if height < -lim.max_sag or pitch > lim.max_pitch_deg or roll > lim.max_roll_deg:
            return "fall"
        if height > lim.max_rise:
            return "vertical_excursion"
        return None

    # ---- what the score and the saved files use ---------------------------------------
    def gait_motion(self) -> GaitMotion:
        """The motion that drives the horse: its data points, or the exact motion."""
        if self.exact is not None:
            return self.exact
        return GaitMotion("GAIT", "DISC", self.symmetry,
                          {k: DiscreteCurve(v) for k, v in self.curves.items()})

    def score_config(self, cycles: int = 4, warmup: int = 2) -> SimConfig:
        """The `simulate` configuration of the present settings (its defaults otherwise)."""
        s = self.settings
        physics = PhysicsSettings(timestep=s.timestep,
                                  contact=ContactSettings(friction=s.friction))
        if s.balance == "off":
            physics = replace(physics, balance=BalanceSettings(stiffness=0.0, damping=0.0))
        offsets = None if s.offsets == gait_offsets(s.gait) else s.offsets
        return SimConfig(gait=s.gait, froude=s.froude, cycles=cycles, warmup_cycles=warmup,
                         ramp_cycles=min(1.0, warmup), physics=physics, threads=1,
                         profile=s.profile, offsets=offsets)

    # ---- internals -----------------------------------------------------------------------
    def _curve(self, name: str) -> np.ndarray:
        if name not in self.curves:
            raise LabError(f"unknown curve {name!r}",
                           hint=f"{self.symmetry} curves: {', '.join(self.curves)}")
        return self.curves[name]

    def _lock_targets(self, target: str) -> set[str]:
        free = self.horse.free_dofs
        if target == "all":
            return set(free)
        if target in free:
            return {target}
        if target in (*LIMBS, "neck"):
            part = {dof for dof, limb in zip(free, self._dof_limb, strict=True)
                    if (limb < 0 if target == "neck" else limb == LIMBS.index(target))}
            if target == "neck":
                part = {dof for dof in part if dof.startswith(("neck", "head", "poll"))}
            return part
        raise LabError(f"lock target {target!r}", hint="FL, FR, HL, HR, neck, all or a DOF")

    def _refresh_frequency(self) -> None:
        pred = self.prediction()
        self.stride_frequency = pred.stride_frequency
        self._duty = (pred.duty_factor_fore, pred.duty_factor_hind)  # placement's stance

    def _rebuild_table(self) -> None:
        """Target offsets (rad) of every free DOF at CURVE_SAMPLES phases of its own limb's
        cycle, with the first row repeated at the end (for interpolation)."""
        grid = np.arange(CURVE_SAMPLES) / CURVE_SAMPLES
        phases = np.repeat(grid[:, None], 4, axis=1)
        curves = _sampled_curves(motion_curves(self.gait_motion()))
        table = _offsets(self.horse, curves, phases)[:, self.horse.dof_index]
        self._table = np.vstack([table, table[:1]])

    def _targets(self, phase: float) -> tuple[np.ndarray, np.ndarray]:
        """q* and q*' of the free DOFs at gait phase `phase` (cycles since release)."""
        offsets = np.append(np.asarray(self.settings.offsets), 0.0)  # index -1: the neck
        limb_phase = phase - offsets[self._dof_limb]
        x = np.mod(limb_phase, 1.0) * CURVE_SAMPLES
        i = np.minimum(x.astype(np.int64), CURVE_SAMPLES - 1)
        f = x - i
        cols = np.arange(self.n_free)
        lo, hi = self._table[i, cols], self._table[i + 1, cols]
        value = lo + (hi - lo) * f
        slope = (hi - lo) * CURVE_SAMPLES * self.stride_frequency  # per second
        r = min(max(phase / RAMP_CYCLES, 0.0), 1.0)
        ramp = r * r * (3 - 2 * r)
        ramp_rate = 6 * r * (1 - r) * self.stride_frequency / RAMP_CYCLES
        return ramp * value, ramp * slope + ramp_rate * value


def _seed_gait() -> Path:
    from .. import DATA_DIR

    return DATA_DIR / "seed" / "trot.gait"


def sample_motion(motion: GaitMotion, points: int) -> dict[str, np.ndarray]:
    """The N data points of every curve: a DISC curve's own (resampled when N differs), any
    other curve sampled at phases i/N."""
    if motion.kind == "ADJUSTER":
        raise LabError("the Lab edits gait motion, not a gait adjuster")
    grid = np.arange(points) / points
    out = {}
    for name, curve in motion.curves.items():
        if isinstance(curve, DiscreteCurve) and curve.values.size == points:
            out[name] = np.array(curve.values, dtype=float)
        else:
            out[name] = np.asarray(curve.evaluate(grid), dtype=float)
    return out


def _curves_of(symmetry: str, limb: str, role: str) -> list[str]:
    """The curve name(s) that drive (limb, role) in a SYM or ASYM file."""
    names = set(curve_names(symmetry))
    if limb == "neck":
        return [role] if role in names else []
    part = "fore" if limb[0] == "F" else "hind"
    side = "left" if limb[1] == "L" else "right"
    for base in (role, f"{part}_{role}"):
        for name in (f"{base}_{side}", base):
            if name in names:
                return [name]
    return []


def _finite(x: object, what: str, lower: float | None = None) -> float:
    try:
        v = float(x)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise LabError(f"{what} must be a number") from None
    if not math.isfinite(v) or (lower is not None and v < lower):
        raise LabError(f"{what} must be finite" + (f" and >= {lower:g}" if lower is not None
                                                     else ""))
    return v


def _round(x: float) -> float:
    """Spring-damper values as the KD file writes them (6 significant digits), so a saved
    file gives back exactly the coefficients the Lab ran with."""
    return float(f"{float(x):g}")
