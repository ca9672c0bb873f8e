"""Skeleton -> MJCF: the articulated physics horse of thesis §5.3.1 and App. B.1.4.

One generated MJCF serves both backends (MuJoCo directly, Newton through its MJCF importer).

Construction:
- Every bone is a body whose frame *is* the bone frame of `muybridge.model.skeleton` (origin at
  the proximal joint, stance orientation), so body transforms read back from the simulation are
  directly the bone transforms that `Kinematics.forward` computes, USD exports and Godot use.
- Geometry and mass from the Skeleton: capsules for long bones (carpal / tarsal gaps are already
  in the capsule's start), boxes for the two trunk segments and the hooves; explicit inertials
  (solid capsule / box of the bone's mass) so both importers agree.
- Joints: one hinge per free axis, flexion about the bone's right-pointing axis (-y), the second
  axis of a universal joint about +-x (`Joint.lateral_sign`); q = 0 is the stance (the file's
  angles), exactly the skeleton's convention. Locked axes (lo == hi in the model file: the
  lumbosacral and coffin joints, the second axes of the universals) get no joint at all, i.e.
  the bodies are welded: locking by construction is exact and costs nothing.
- Limits from the model file where they are narrower than a full turn.
- Spring-dampers (eq 5.3): per free axis a `position` actuator (kp = k, ctrl = q*) plus a
  `velocity` actuator (kv = b, ctrl = q*'), summing to T = -k(q - q*) - b(q' - q*'); with the
  `implicitfast` integrator the damping is integrated implicitly.
- Stance locks (§5.3.1): per free axis a joint equality `q = 0`, active only while the control
  schedule says so (MuJoCo's `eq_active`, part of the per-step controls of `mujoco.rollout`).
- Root: the thoracic box on three slides (x, y, z) and three hinges (yaw about z, pitch about
  -y: nose up positive, roll about x: left side up positive). The balance system of §7.2.2
  ("minor corrective forces") is a weak, torque-limited position servo on pitch and roll (and,
  optionally, yaw: the thesis walks in a straight line) toward upright; its torque is a
  separate sensor so the fitness can report it apart from the joint energy.
- Abduction (optional, `PhysicsSettings.abduction` > 0; the Motion Lab's foot placement and
  turning, §7.2.2): each limb's first abduction axis, which the model file locks (the
  shoulder's for a forelimb, the hip's for a hind limb), gets a hinge within +-that limit and
  a spring-damper of its joint's flexion coefficients (actuators after the balance ones, target
  0 unless a controller moves it) and a lock (an equality after the free DOFs' locks) that
  welds it again while active. Off by default: `simulate`, GE and every result have
  welded abduction, as the model file says.
- Contacts: every bone collides with the ground (the plane z = 0, or a terrain heightfield
  instead, which then is the whole ground); bones do not collide
  with each other (the B.1.4 gaps exist to keep neighbouring capsules apart; interference
  between limbs is not modelled).
- Sensors, in a fixed layout (`SensorLayout`): clock, trunk position / orientation / velocity,
  hoof sole positions, hoof touch (normal force), joint angles, joint spring-damper torques,
  root angles, balance torques.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from xml.sax.saxutils import quoteattr

import numpy as np

from ..biomech import gravity
from ..model.skeleton import LIMBS, Box, Capsule, Skeleton
from .terrain import Terrain

GRAVITY = gravity()  # m/s^2, Table B.2 (data/gaits/constants.toml)

ROOT_SLIDES = ("root_x", "root_y", "root_z")
ROOT_HINGES = ("root_yaw", "root_pitch", "root_roll")
_ROOT_AXES = {"root_x": "1 0 0", "root_y": "0 1 0", "root_z": "0 0 1",
              "root_yaw": "0 0 1", "root_pitch": "0 -1 0", "root_roll": "1 0 0"}


@dataclass(frozen=True)
class ContactSettings:
    """Ground contact. Table B.2 (ODE) used infinite friction and a 0.0001 surface layer; MuJoCo's
    soft contacts need a finite friction and a time constant of at least two time steps."""

    friction: float = 1.0
    solref: tuple[float, float] = (0.01, 1.0)  # time constant (s), damping ratio
    solimp: tuple[float, float, float] = (0.9, 0.95, 0.001)


@dataclass(frozen=True)
class BalanceSettings:
    """The §7.2.2 corrective trunk torques, in units of the model's m*g*h (weight x hip height)
    so that one setting suits any model size. Per axis: T = clip(-k*angle - c*rate, +-T_max)."""

    stiffness: float = 3.0  # m*g*h per radian
    damping: float = 0.3  # m*g*h per (rad/s)
    max_torque: float = 0.25  # m*g*h: the bound on each corrective torque
    heading: bool = True  # also correct yaw (keep the straight line of the thesis's runs)

    @property
    def enabled(self) -> bool:
        return self.stiffness > 0 or self.damping > 0


@dataclass(frozen=True)
class PhysicsSettings:
    timestep: float = 0.002
    iterations: int = 20
    ls_iterations: int = 10
    noslip_iterations: int = 3  # soft friction lets standing hooves creep apart 3 cm in 10 s
    armature: float = 0.1  # kg*m^2 on every limb / neck joint (numerical reflected inertia)
    contact: ContactSettings = field(default_factory=ContactSettings)
    balance: BalanceSettings = field(default_factory=BalanceSettings)
    abduction: float = 0.0  # rad: > 0 frees each limb's first abduction axis within +-this


@dataclass
class SensorLayout:
    """Slices into a sensordata row."""

    slices: dict[str, slice]
    size: int

    def __getitem__(self, name: str) -> slice:
        return self.slices[name]


@dataclass
class HorseMjcf:
    xml: str
    skeleton: Skeleton
    free_dofs: list[str]  # skeleton DOF names that have a joint (and actuators, and a lock)
    joint_names: list[str]  # MJCF hinge names of free_dofs
    dof_index: np.ndarray  # index of each free DOF in Skeleton.dof_names()
    kd: dict[str, tuple[float, float]]
    sensors: SensorLayout
    n_balance: int  # balance actuators (after the 2 * len(free_dofs) joint actuators)
    balance_axes: tuple[str, ...]
    balance_absolute: tuple[float, float, float]  # k (N*m/rad), c (N*m*s/rad), T_max (N*m)
    body_names: list[str] = field(default_factory=list)
    #: MJCF hinge names of the freed abduction axes, in LIMBS order (empty: welded); their
    #: position and velocity actuators follow the balance actuators, in that order
    abduction_joints: tuple[str, ...] = ()

    @property
    def n_free(self) -> int:
        return len(self.free_dofs)

    @property
    def n_actuators(self) -> int:
        return 2 * self.n_free + self.n_balance + 2 * len(self.abduction_joints)


def joint_name(dof_name: str) -> str:
    """MJCF hinge name of a skeleton DOF: `FL_shoulder.flex` -> `FL_shoulder`,
    `FL_shoulder.abd` -> `FL_shoulder_abd`."""
    joint, kind = dof_name.split(".")
    return joint if kind == "flex" else f"{joint}_{kind}"


def build_mjcf(
    skeleton: Skeleton,
    kd: dict[str, tuple[float, float]],
    settings: PhysicsSettings | None = None,
    terrain: Terrain | None = None,
) -> HorseMjcf:
    """The MJCF of `skeleton` with spring-damper coefficients `kd` (DOF name -> (k, b), every
    free DOF; see `KdFile.coefficients`)."""
    s = settings or PhysicsSettings()
    all_dofs = skeleton.dof_names()
    free: list[str] = []
    for j in skeleton.joints:
        for d in j.dofs:
            if not d.locked:
                free.append(f"{j.name}.{d.kind}")
    missing = [n for n in free if n not in kd]
    if missing:
        raise ValueError(f"no spring-damper coefficients for {missing}")
    abduction = _abduction_joints(skeleton) if s.abduction > 0 else []
    mgh = skeleton.total_mass * GRAVITY * skeleton.hip_height
    bal = s.balance
    balance_axes = (("root_yaw",) if bal.heading else ()) + ("root_pitch", "root_roll")
    if not bal.enabled:
        balance_axes = ()
    bal_abs = (bal.stiffness * mgh, bal.damping * mgh, bal.max_torque * mgh)

    out: list[str] = []
    w = out.append
    w(f'<mujoco model={quoteattr(skeleton.name)}>')
    w('  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>')
    w(f'  <option timestep="{s.timestep:g}" gravity="0 0 {-GRAVITY:g}" integrator="implicitfast"'
      f' solver="Newton" iterations="{s.iterations}" ls_iterations="{s.ls_iterations}"'
      f' noslip_iterations="{s.noslip_iterations}" cone="pyramidal"/>')
    c = s.contact
    w('  <default>')
    # gap="0" spelled out: Newton's importer otherwise gives every shape a 0.1 m gap, which
    # MuJoCo's heightfield collisions honour (the horse sank 0.8 m into the terrain)
    w(f'    <geom contype="2" conaffinity="1" condim="3" gap="0"'
      f' friction="{c.friction:g} 0.005 0.0001"'
      f' solref="{c.solref[0]:g} {c.solref[1]:g}"'
      f' solimp="{c.solimp[0]:g} {c.solimp[1]:g} {c.solimp[2]:g}"/>')
    w(f'    <joint armature="{s.armature:g}"/>')
    w('  </default>')
    if terrain is not None:
        w('  <asset>')
        w(_hfield_asset(terrain))
        w('  </asset>')
    w('  <worldbody>')
    if terrain is None:
        w('    <geom name="ground" type="plane" size="0 0 1" contype="1" conaffinity="2"'
          ' gap="0"/>')
    else:
        xs, _, _ = terrain.grid()
        cx = (xs[0] + xs[-1]) / 2
        w(f'    <geom name="terrain" type="hfield" hfield="terrain" pos="{cx:.6g} 0 0"'
          ' contype="1" conaffinity="2" gap="0"/>')

    children: dict[str, list[int]] = {}
    for i, b in enumerate(skeleton.bones[1:], start=1):
        children.setdefault(b.parent, []).append(i)  # type: ignore[arg-type]

    def body(i: int, depth: int) -> None:
        b = skeleton.bones[i]
        pad = "  " * depth
        if i == 0:
            x, y, z = skeleton.rest_root_position
            w(f'{pad}<body name="{b.name}" pos="{x:.9g} {y:.9g} {z:.9g}">')
            for name in ROOT_SLIDES:
                w(f'{pad}  <joint name="{name}" type="slide" axis="{_ROOT_AXES[name]}"'
                  ' armature="0"/>')
            for name in ROOT_HINGES:
                w(f'{pad}  <joint name="{name}" type="hinge" axis="{_ROOT_AXES[name]}"'
                  ' armature="0"/>')
        else:
            j = skeleton.joint_of(b.name)
            parent = skeleton.bone(b.parent)  # type: ignore[arg-type]
            rel = b.rest_angle - parent.rest_angle
            qw, qy = math.cos(rel / 2), -math.sin(rel / 2)  # rotation about -y by rel
            ax, ay, az = j.anchor
            w(f'{pad}<body name="{b.name}" pos="{ax:.9g} {ay:.9g} {az:.9g}"'
              f' quat="{qw:.12g} 0 {qy:.12g} 0">')
            for d in j.dofs:
                if d.locked and d.kind == "abd" and j.name in abduction:
                    w(f'{pad}  <joint name="{joint_name(f"{j.name}.abd")}" type="hinge"'
                      f' axis="{j.lateral_sign:g} 0 0"'
                      f' range="{-s.abduction:.9g} {s.abduction:.9g}"/>')
                if d.locked:
                    continue
                axis = "0 -1 0" if d.kind == "flex" else f"{j.lateral_sign:g} 0 0"
                rng = ""
                if d.lower > -math.pi + 1e-9 or d.upper < math.pi - 1e-9:
                    rng = f' range="{d.lower:.9g} {d.upper:.9g}"'
                w(f'{pad}  <joint name="{joint_name(f"{j.name}.{d.kind}")}" type="hinge"'
                  f' axis="{axis}"{rng}/>')
        pos, mass, inertia = _inertial(b.geom, b.mass)
        w(f'{pad}  <inertial pos="{_v(pos)}" mass="{mass:.9g}" diaginertia="{_v(inertia)}"/>')
        w(f'{pad}  {_geom(b.name, b.geom)}')
        if b.role == "hoof":
            assert isinstance(b.geom, Box)
            (cx_, cy_, cz_), (sx, sy, sz) = b.geom.center, b.geom.size
            sole = (cx_, cy_, cz_ - sz / 2)
            w(f'{pad}  <site name="{b.limb}_sole" pos="{_v(sole)}" size="0.005"/>')
            # touch counts contact points inside this volume: the hoof box grown by 2 mm and
            # reaching 8 mm below the sole (soft contacts sit slightly inside the ground)
            half = (sx / 2 + 0.002, sy / 2 + 0.002, sz / 2 + 0.004)
            centre = (cx_, cy_, cz_ - 0.004)
            w(f'{pad}  <site name="{b.limb}_touch" type="box" pos="{_v(centre)}"'
              f' size="{_v(half)}"/>')
        if i == 0:
            w(f'{pad}  <site name="trunk" pos="0 0 0" size="0.01"/>')
        for k in children.get(b.name, []):
            body(k, depth + 1)
        w(f'{pad}</body>')

    body(0, 2)
    w('  </worldbody>')

    jnames = [joint_name(n) for n in free]
    w('  <equality>')
    for jn in jnames:
        w(f'    <joint name="lock_{jn}" joint1="{jn}" polycoef="0 0 0 0 0"/>')
    abd_joints = tuple(joint_name(f"{name}.abd") for name in abduction)
    for jn in abd_joints:  # after the free DOFs' locks, so their eq_active columns keep place
        w(f'    <joint name="lock_{jn}" joint1="{jn}" polycoef="0 0 0 0 0"/>')
    w('  </equality>')
    w('  <actuator>')
    for n, jn in zip(free, jnames):
        w(f'    <position name="kp_{jn}" joint="{jn}" kp="{kd[n][0]:.9g}"/>')
    for n, jn in zip(free, jnames):
        w(f'    <velocity name="kv_{jn}" joint="{jn}" kv="{kd[n][1]:.9g}"/>')
    for axis in balance_axes:
        w(f'    <position name="balance_{axis[5:]}" joint="{axis}" kp="{bal_abs[0]:.9g}"'
          f' kv="{bal_abs[1]:.9g}" forcerange="{-bal_abs[2]:.9g} {bal_abs[2]:.9g}"/>')
    abd_kd = [kd[f"{name}.flex"] for name in abduction]
    for jn, (k, _) in zip(abd_joints, abd_kd):
        w(f'    <position name="kp_{jn}" joint="{jn}" kp="{k:.9g}"/>')
    for jn, (_, b) in zip(abd_joints, abd_kd):
        w(f'    <velocity name="kv_{jn}" joint="{jn}" kv="{b:.9g}"/>')
    w('  </actuator>')

    slices: dict[str, slice] = {}
    sens: list[str] = []
    cursor = 0

    def add(name: str, lines: list[str], width: int) -> None:
        nonlocal cursor
        sens.extend(lines)
        slices[name] = slice(cursor, cursor + width * len(lines))
        cursor += width * len(lines)

    add("clock", ['    <clock name="clock"/>'], 1)
    add("trunk_pos", ['    <framepos name="trunk_pos" objtype="site" objname="trunk"/>'], 3)
    add("trunk_quat", ['    <framequat name="trunk_quat" objtype="site" objname="trunk"/>'], 4)
    add("trunk_vel", ['    <framelinvel name="trunk_vel" objtype="site" objname="trunk"/>'], 3)
    add("hoof_pos", [f'    <framepos name="{limb}_sole" objtype="site" objname="{limb}_sole"/>'
                     for limb in LIMBS], 3)
    add("touch", [f'    <touch name="{limb}_touch" site="{limb}_touch"/>' for limb in LIMBS], 1)
    add("q", [f'    <jointpos name="q_{jn}" joint="{jn}"/>' for jn in jnames], 1)
    add("tau", [f'    <jointactuatorfrc name="tau_{jn}" joint="{jn}"/>' for jn in jnames], 1)
    add("root_angle", [f'    <jointpos name="q_{n}" joint="{n}"/>' for n in ROOT_HINGES], 1)
    add("balance_tau", [f'    <actuatorfrc name="tau_balance_{a[5:]}" actuator="balance_{a[5:]}"/>'
                        for a in balance_axes], 1)
    w('  <sensor>')
    out.extend(sens)
    w('  </sensor>')
    w('</mujoco>')

    index = {n: i for i, n in enumerate(all_dofs)}
    return HorseMjcf(
        xml="\n".join(out) + "\n", skeleton=skeleton, free_dofs=free, joint_names=jnames,
        dof_index=np.array([index[n] for n in free], dtype=int), kd={n: kd[n] for n in free},
        sensors=SensorLayout(slices, cursor), n_balance=len(balance_axes),
        balance_axes=balance_axes, balance_absolute=bal_abs,
        body_names=[b.name for b in skeleton.bones], abduction_joints=abd_joints,
    )


def _abduction_joints(skeleton: Skeleton) -> list[str]:
    """Each limb's first joint that has an abduction axis (the axis the kinematic runtime
    turns with, `kgts.planting.limb_chains`), where the model file locks it, in LIMBS order."""
    out = []
    for limb in LIMBS:
        for b in skeleton.bones:
            if b.limb != limb:
                continue
            j = skeleton.joint_of(b.name)
            abd = [d for d in j.dofs if d.kind == "abd"]
            if abd:
                if abd[0].locked:
                    out.append(j.name)
                break
    return out


def _v(v: tuple[float, ...] | np.ndarray) -> str:
    return " ".join(f"{float(x):.9g}" for x in v)


def _geom(name: str, g: Capsule | Box) -> str:
    if isinstance(g, Capsule):
        return (f'<geom name="{name}" type="capsule" fromto="{_v(g.start)} {_v(g.end)}"'
                f' size="{g.radius:.9g}"/>')
    half = tuple(x / 2 for x in g.size)
    return f'<geom name="{name}" type="box" pos="{_v(g.center)}" size="{_v(half)}"/>'


def _inertial(g: Capsule | Box, mass: float) -> tuple[np.ndarray, float, np.ndarray]:
    """Centre of mass and principal moments of a solid capsule / box of `mass` (the bone axes
    are the local x, y or z axis, so the principal frame is the body frame)."""
    if isinstance(g, Box):
        a, b, c = g.size
        inertia = mass / 12 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
        return np.asarray(g.center, dtype=float), mass, inertia
    start, end = np.asarray(g.start, dtype=float), np.asarray(g.end, dtype=float)
    axis = end - start
    length = float(np.linalg.norm(axis))
    r = g.radius
    # MuJoCo's capsule formula (cylinder plus two hemispheres), scaled to `mass`
    v_cyl, v_sph = math.pi * r * r * length, 4 / 3 * math.pi * r ** 3
    m_cyl, m_sph = mass * v_cyl / (v_cyl + v_sph), mass * v_sph / (v_cyl + v_sph)
    i_axial = m_cyl * r * r / 2 + 2 * m_sph * r * r / 5
    i_trans = (m_cyl * (3 * r * r + length * length) / 12 + 2 * m_sph * r * r / 5
               + m_sph * length * (3 * r + 2 * length) / 8)
    k = int(np.argmax(np.abs(axis))) if length > 0 else 2
    if length > 0 and not np.isclose(abs(axis[k]), length):
        raise ValueError("capsule bones must lie along a local axis")
    inertia = np.full(3, i_trans)
    inertia[k] = i_axial
    return (start + end) / 2, mass, inertia


def _hfield_asset(t: Terrain) -> str:
    xs, ys, heights = t.grid()
    lo, hi = float(heights.min()), float(heights.max())
    span = max(hi - lo, 1e-6)
    norm = (heights - lo) / span
    radius_x = (xs[-1] - xs[0]) / 2
    radius_y = (ys[-1] - ys[0]) / 2
    # MuJoCo: elevation in [0, 1] scaled by size[2], starting at the geom's z; base below it
    if lo != 0.0:
        raise ValueError("terrain heightfields must have their lowest point at z = 0")
    elev = " ".join(f"{v:.6g}" for v in norm.ravel())
    return (f'    <hfield name="terrain" nrow="{len(ys)}" ncol="{len(xs)}"'
            f' size="{radius_x:.6g} {radius_y:.6g} {span:.6g} 0.1" elevation="{elev}"/>')
