"""Contact-true kinematics: hooves planted where the KGTS says they touch, the back moving with
them (the reference the Rust runtime reproduces within 1e-9; rules in docs/kgts-runtime.md,
"Planting").

Everything here is a function of the global stage sigma (and of the clock only through the
trunk's forward position), so any sampling of a run gives the same poses: a pose does not
depend on the frames before it.

Per limb, its current cycle (a gait cycle or its transition cycle) runs from `start`
(touchdown: stage u = 0) to `end` (the next touchdown); the KGTS flags contact from `start` to
`lift` (u < duty). Five parts, each measured by the realism measure:

1. Trunk (heave, pitch, roll emerge from the legs). For each limb, e(u) is how far its
   kinematic sole centre is above the ground with the trunk at its standing pose (the motion
   data's own hoof height), negated, plus the ground's height under the limb's first joint
   at rest (its shoulder or hip on the path: flat z = 0 by default, a terrain heightmap in
   kgts/terrain.py), so the trunk climbs and pitches with a slope. Its offset d starts at
   e at touchdown and settles (smoothstep over STANCE_SETTLE stages) on the stance's mean
   e-bar (STANCE_SAMPLES midpoints of the stance), holds it to lift-off, and in swing blends
   smoothly from e-bar to e at the cycle's end (the ground term as now; the next touchdown's
   pose is the end of the current cycle's curves: gait cycles are periodic, transitional
   curves end on the next gait's first value). So d is smooth (C1) through touchdown and
   lift-off. Why the mean, not e itself: the motion data's hooves wander 5-10 cm within the
   stance and rise up to 20 cm before the flagged lift-off (the trot seed at Fr 2), and a
   trunk that followed them fell 4 cm in one frame at 60 fps and turned back up the next
   (results/realism/README.md, "The trunk's jolts"); a loaded leg is what the planted solve
   makes of it. Fore F
   and hind H offsets (means of left and right) set the heights of the shoulders and hips,
   hence the trunk's height and pitch; left L and right R the roll,
   about a line on the ground under the trunk (so hooves do not swing sideways). The gait's
   trunk curves (heave, pitch, roll, lumbosacral flexion: `GaitData.trunk`) are added, in the
   fore-left limb's cycle phase (the neck follows FL too), blended across transitions.
2. Plants. At touchdown the hoof's sole centre is where the kinematic limb puts it with the
   trunk at its pose then, dropped onto the ground (`Ground.height`, flat z = 0 by default);
   through the stance it is held there with the sole flat (on a terrain: lying on the
   ground's slope along the heading, `Planter.stand`, and raised where a side slope or the
   lean would put a corner under the ground, `_abduct`), the limb solved to reach it.
3. Reach guard. A planted limb may not have to reach further than `reach` times its
   straightened length (first joint to hoof joint, the sole flat under it): where the trunk
   of part 1 would stretch a limb further, the shoulders (fore) or hips (hind) come down by
   the largest shortfall of their two limbs; each of GUARD_PASSES passes takes up what the
   one before's pitch change moved. After lift-off a limb is held to its plant carried along
   with its shoulder or hip since lift-off, its share fading over GUARD_RELEASE stages, so the
   trunk rises back smoothly. The plants themselves are taken with the unguarded trunk (the guard
   moves the trunk, never the plants), so they do not depend on each other.
4. Swing. After lift-off the target moves from the plant to the kinematic hoof over
   `release` stages; over the last `descent` stages before the next touchdown it comes down
   to the ground and the sole turns flat (smoothstep blends), and its x-y moves from the
   kinematic hoof under the guarded trunk to the one under the unguarded trunk, so the hoof
   lands where the next plant will be, flat, at the instant the KGTS flags contact. The
   sole's lowest point stays above a floor: `clearance` times ease-outs (x (2 - x)) over
   `lift` stages after lift-off and before touchdown, so a lifted hoof leaves the ground at
   once (a dragging toe is the kinematic motion data going below it) and lands with a
   downward speed; and above `arc` times sin(pi u), u the swing's progress from lift-off to
   touchdown, so a hoof whose motion data barely lifts it (the trot seed's hind hooves)
   swings in an arc instead of riding the flat floor.
5. Flight. While no limb is in stance (stage past every limb's lift), the trunk rises and
   falls ballistically on top of part 1: g/2 (t - t_a)(t_b - t), from the last lift-off t_a
   to the next touchdown t_b (`Kgts.time_of`; g the library's gravity).

The limb solver (`solve_limb`): each limb is a planar chain in its trunk segment's sagittal
plane (thoracic for the fore limbs, sacral for the hind, whose frame turns with the
lumbosacral flexion); its free flexion DOFs (Table 5.1; locked ones stay put) start at the
kinematic angles and take `iterations` damped least-squares steps to the target sole centre
and sole angle (the angle error counted as `angle_scale` metres per radian), each DOF's
change weighted by its role (`ROLE_COST`: the fetlock gives most, the carpus least). A step
is taken only where it lowers the squared residual, else halved, up to `HALVINGS` times; a
frame that no step improves stops there, as does one whose residual is within `SOLVED` (a
swinging hoof on its kinematic path is solved before the first step). Why the halving: a
swing target beyond the limb's reach (a crouched physics-evolved trot's high hind swing coming
down in the last `descent` stages) puts the limb near its straight singularity, where a full
step of the lightly damped solve sent the joints round by 200 degrees and the hoof 1.5 m up
for a frame (data/gaits/motion/README.md). Python and Rust take the same steps, so the same
arithmetic.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..model import Kinematics, Skeleton
from ..model.hoof import Ground, hoof_points, sole_corners
from ..model.skeleton import LIMBS
from ..motion.slots import slot_values_to_q
from .path import lean

#: cost of changing a joint's angle, by the role of the bone it moves (higher: changes less).
#: The fetlock (pastern) yields most, as a loaded fetlock does; the carpus is held nearly
#: straight in stance, as a horse's is.
ROLE_COST = {"scapula": 1.0, "humerus": 1.0, "radius": 1.0, "metacarpus": 4.0, "pastern": 0.5,
             "femur": 1.0, "tibia": 1.0, "metatarsus": 1.0, "hoof": 1.0}


@dataclass(frozen=True)
class PlantSettings:
    """How the runtime plants (docs/kgts-runtime.md "Planting")."""

    enabled: bool = True
    release: float = 12.0  # stages after lift-off over which the hoof leaves its plant
    descent: float = 12.0  # stages before touchdown over which it comes down, sole flat
    iterations: int = 4  # damped least-squares steps of the limb solver
    damping: float = 1.0e-4  # m^2
    angle_scale: float = 0.1  # m per radian of sole angle error
    #: the share of a straightened limb's length (first joint to hoof joint) the reach guard
    #: lets a planted limb use: below 1 so the joints still bend to hold the sole flat
    #: (0.93: the largest share with every stance slide under 1.5 cm, results/realism)
    reach: float = 0.93
    #: the lowest sole point's floor in swing (m) and the stages over which it rises from
    #: the ground after lift-off and comes back before touchdown (part 4)
    clearance: float = 0.03
    lift: float = 3.0
    #: the peak (m) of a half-sine floor over the whole swing, lift-off to touchdown (part 4);
    #: a library without it reads as 0 (the flat floor alone, as before)
    arc: float = 0.08

    def to_dict(self) -> dict[str, float | int | bool]:
        return {"enabled": self.enabled, "release": self.release, "descent": self.descent,
                "iterations": self.iterations, "damping": self.damping,
                "angle_scale": self.angle_scale, "reach": self.reach,
                "clearance": self.clearance, "lift": self.lift, "arc": self.arc}


class FlatGround:
    def height(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.zeros(np.broadcast(np.asarray(x), np.asarray(y)).shape)


def smoothstep(x: np.ndarray) -> np.ndarray:
    """0 below 0, 1 above 1, 3x^2 - 2x^3 between."""
    c = np.clip(x, 0.0, 1.0)
    return c * c * (3.0 - 2.0 * c)


def ease_out(x: np.ndarray) -> np.ndarray:
    """0 below 0, 1 above 1, x (2 - x) between: leaves 0 with a speed, reaches 1 at rest."""
    c = np.clip(x, 0.0, 1.0)
    return c * (2.0 - c)


# ---- the planar limb chains ------------------------------------------------------------

@dataclass(frozen=True)
class LimbChain:
    """One limb as a planar chain in its trunk segment's x-z plane (`muybridge.model`
    conventions: a sagittal angle turns x towards z)."""

    limb: str
    segment: int  # bone index of the trunk segment it hangs from (thoracic or sacral)
    root: tuple[float, float, float]  # first joint in that segment's frame
    bones: tuple[int, ...]  # bone indices, proximal to the hoof
    rest: tuple[float, ...]  # each bone's rest angle relative to its parent's
    anchors: tuple[tuple[float, float], ...]  # bone k's joint in bone k-1's frame (x, z); k>0
    dofs: tuple[int | None, ...]  # each bone's flexion DOF (None: locked)
    cost: tuple[float, ...]  # per bone (ROLE_COST)
    sole: tuple[float, float]  # sole centre in the hoof frame (x, z)
    sole_x: tuple[float, float]  # heel and toe x of the sole in the hoof frame
    #: the abduction joint: (position in `bones`, DOF index, lateral sign), or None
    abd: tuple[int, int, float] | None = None
    half_width: float = 0.0  # half the sole's width (a rolled sole's edge drops by it)


def limb_chains(skeleton: Skeleton) -> list[LimbChain]:
    out = []
    kin = Kinematics(skeleton)
    for limb in LIMBS:
        bones = [i for i, b in enumerate(skeleton.bones) if b.limb == limb]
        first = skeleton.bones[bones[0]]
        segment = skeleton.bone_index(first.parent)  # type: ignore[arg-type]
        rest, anchors, dofs, cost = [], [], [], []
        abd = None
        for k, i in enumerate(bones):
            b = skeleton.bones[i]
            parent = skeleton.bone(b.parent)  # type: ignore[arg-type]
            rest.append(b.rest_angle - parent.rest_angle)
            a = kin.anchor[i]
            if k > 0:
                anchors.append((float(a[0]), float(a[2])))
            j = skeleton.joint_of(b.name)
            flex = j.dofs[0]
            dofs.append(None if flex.locked else skeleton.dof_index(j.name, "flex"))
            cost.append(ROLE_COST.get(b.role, 1.0))
            if abd is None and len(j.dofs) > 1 and j.dofs[1].kind == "abd":
                # the model locks abduction for the physics; the kinematic runtime turns
                # with it (the thesis's turning technique, kgts/path.py)
                abd = (k, skeleton.dof_index(j.name, "abd"), float(kin.lateral_sign[i]))
        corners = sole_corners(skeleton, limb)
        out.append(LimbChain(
            limb=limb, segment=segment, root=tuple(float(v) for v in kin.anchor[bones[0]]),
            bones=tuple(bones), rest=tuple(rest), anchors=tuple(anchors), dofs=tuple(dofs),
            cost=tuple(cost), sole=(float(corners[:, 0].mean()), float(corners[0, 2])),
            sole_x=(float(corners[:, 0].min()), float(corners[:, 0].max())),
            abd=abd, half_width=float(corners[:, 1].max() - corners[:, 1].min()) / 2))
    return out


def _rot(a: np.ndarray, x: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    c, s = np.cos(a), np.sin(a)
    return c * x - s * z, s * x + c * z


def chain_points(chain: LimbChain, base: tuple[np.ndarray, np.ndarray, np.ndarray],
                 q: np.ndarray) -> tuple[list[tuple[np.ndarray, np.ndarray]], np.ndarray,
                                         tuple[np.ndarray, np.ndarray]]:
    """(joint positions per bone, the hoof's angle, the sole centre), all (N,) arrays, in
    the frame `base` = (x, z, angle) of the limb's first joint is given in: the first joint
    at (x, z), the trunk segment turned by `angle`. q: (N, n_bones) flexion per bone."""
    x, z, ang = base
    joints = []
    a = ang
    for k in range(len(chain.bones)):
        if k > 0:
            ax, az = chain.anchors[k - 1]
            dx, dz = _rot(a, np.full_like(x, ax), np.full_like(x, az))
            x, z = x + dx, z + dz
        joints.append((x, z))
        a = a + chain.rest[k] + q[:, k]
    sx, sz = _rot(a, np.full_like(x, chain.sole[0]), np.full_like(x, chain.sole[1]))
    return joints, a, (x + sx, z + sz)


# residual (m; the sole angle's counted in angle_scale metres per radian) at which a limb
# counts as solved: 0.1 mm, 0.06 degree of sole angle, far below what a person sees or the
# realism measure's 1 cm slide bar; a third of the planted limbs get there a step early
# (Table 10.2 plan: 44 % of solves within it after 2 steps, 78 % after 3), which is 8 % of
# a herd frame (callgrind, 1000 horses). 1e-12 took every step a limb could.
SOLVED = 1e-4
#: times a step that does not lower the residual is halved before the frame stops (module doc)
HALVINGS = 5


def solve_limb(chain: LimbChain, base: tuple[np.ndarray, np.ndarray, np.ndarray],
               q0: np.ndarray, target: tuple[np.ndarray, np.ndarray], angle: np.ndarray,
               settings: PlantSettings) -> np.ndarray:
    """The limb's flexion (N, n_bones) that puts the sole centre at `target` (x, z) with the
    hoof at `angle`, from the kinematic `q0` (module doc: damped least squares, weighted)."""
    q = q0.copy()
    free = [k for k, d in enumerate(chain.dofs) if d is not None]
    w = np.array([1.0 / chain.cost[k] for k in free])
    L = settings.angle_scale
    lam = settings.damping
    solved = np.zeros(q.shape[0], dtype=bool)
    for _ in range(settings.iterations):
        joints, a, (ex, ez) = chain_points(chain, base, q)
        rx, rz, ra = target[0] - ex, target[1] - ez, L * (angle - a)
        # a solved frame takes no more steps (its residual cannot change after that)
        solved |= np.maximum(np.abs(rx), np.maximum(np.abs(rz), np.abs(ra))) <= SOLVED
        if solved.all():
            break
        err = rx * rx + rz * rz + ra * ra
        # J: per free DOF, d(sole x, z)/dq = (-(ez - jz), ex - jx), d(L angle)/dq = L
        jx = [-(ez - joints[k][1]) for k in free]
        jz = [ex - joints[k][0] for k in free]
        # A = J W J^T + lam I (3 x 3, symmetric), per frame
        a00 = lam + sum(w[i] * jx[i] * jx[i] for i in range(len(free)))
        a01 = sum(w[i] * jx[i] * jz[i] for i in range(len(free)))
        a02 = sum(w[i] * jx[i] * L for i in range(len(free)))
        a11 = lam + sum(w[i] * jz[i] * jz[i] for i in range(len(free)))
        a12 = sum(w[i] * jz[i] * L for i in range(len(free)))
        a22 = lam + sum(w[i] * L * L for i in range(len(free)))
        # y = A^-1 r by the adjugate
        c00 = a11 * a22 - a12 * a12
        c01 = a02 * a12 - a01 * a22
        c02 = a01 * a12 - a02 * a11
        c11 = a00 * a22 - a02 * a02
        c12 = a01 * a02 - a00 * a12
        c22 = a00 * a11 - a01 * a01
        det = a00 * c00 + a01 * c01 + a02 * c02
        y0 = (c00 * rx + c01 * rz + c02 * ra) / det
        y1 = (c01 * rx + c11 * rz + c12 * ra) / det
        y2 = (c02 * rx + c12 * rz + c22 * ra) / det
        step = [w[i] * (jx[i] * y0 + jz[i] * y1 + L * y2) for i in range(len(free))]
        # take the step where it lowers the residual, else halve it (module doc)
        pending = ~solved
        scale = np.ones(q.shape[0])
        for _h in range(HALVINGS + 1):
            trial = q.copy()
            for i, k in enumerate(free):
                trial[:, k] = q[:, k] + scale * step[i]
            _, at, (xt, zt) = chain_points(chain, base, trial)
            ux, uz, ua = target[0] - xt, target[1] - zt, L * (angle - at)
            better = pending & (ux * ux + uz * uz + ua * ua < err)
            q[better] = trial[better]
            pending &= ~better
            if not pending.any():
                break
            scale = scale * 0.5
        solved |= pending  # no step lowers its residual: it stops here
    return q


#: how far (m) the sole may miss because the plane was turned by the abduction the limb needed
#: before the pass's solve (which moves the abduction bone): another pass where the solved
#: limb needs an abduction that differs by more than this over the target's distance
ABD_TOLERANCE = 1e-4
#: stages after lift-off over which the reach guard lets go of a lifted limb (part 3)
GUARD_RELEASE = 30.0
#: part 1: the stance's mean sole height from this many midpoint samples, and the stages
#: after touchdown over which a limb's offset settles on it from its touchdown value
STANCE_SAMPLES = 8
STANCE_SETTLE = 12.0
#: the reach guard's passes (two left a planted hind limb 1.6 mm beyond a 0.85 reach once
#: part 1 took the stance's mean, tests/kgts/test_planting.py)
GUARD_PASSES = 3
#: passes at most
ABD_PASSES = 3
#: the largest abduction either way (rad): a limb that would need more (its target level with
#: or above its abduction joint: a limb that cannot reach) is held there
ABD_LIMIT = math.radians(30.0)


def _sole_drop(chain: LimbChain, a: np.ndarray, theta: np.ndarray, angle: np.ndarray,
               up: tuple[np.ndarray, np.ndarray, np.ndarray]) -> np.ndarray:
    """How far the sole's lowest corner is below its centre, the hoof at in-plane `angle` in
    a limb plane turned by `theta` about the axis at angle `a` (the abduction bone's),
    measured along `up` in the trunk's frame: the world z row of the trunk's rotation for
    flat ground, the ground's unnormalised normal on a slope (`Planter.stand`)."""
    d = angle - a
    sd, cd, st, ct, sa, ca = np.sin(d), np.cos(d), np.sin(theta), np.cos(theta), np.sin(a), \
        np.cos(a)
    # world z of the hoof's forward (x) and lateral (y) axes
    zx = up[0] * (ca * cd - sa * ct * sd) - up[1] * st * sd + up[2] * (sa * cd + ca * ct * sd)
    zy = -up[0] * sa * st + up[1] * ct + up[2] * ca * st
    heel, toe = chain.sole_x[0] - chain.sole[0], chain.sole_x[1] - chain.sole[0]
    return -np.minimum(heel * zx, toe * zx) + chain.half_width * np.abs(zy)


def _abduct(chain: LimbChain, base: tuple[np.ndarray, np.ndarray, np.ndarray], q: np.ndarray,
            target: tuple[np.ndarray, np.ndarray, np.ndarray], angle: np.ndarray,
            up: tuple[np.ndarray, np.ndarray, np.ndarray], need: np.ndarray,
            ground_up: tuple[np.ndarray, np.ndarray, np.ndarray]
            ) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray], np.ndarray]:
    """(abduction angle, the in-plane target (x, z), the target's distance from the joint)
    that bring the sole centre to `target` (x, y, z in the trunk's
    frame) with the limb below the abduction bone turned about that bone's forward axis (its
    direction from the flexion q). The target is first raised (along world z) by
    max(0, need + drop): `need` how far the lowest corner's floor is above the target
    centre, drop `_sole_drop` against the ground (`ground_up`: the lean, the abduction and a
    side slope tilt the sole against it)."""
    joints, _, _ = chain_points(chain, base, q)
    if chain.abd is None:
        m, a = 0, np.zeros_like(need)
        jx, jz = joints[0]
    else:
        m = chain.abd[0]
        a = base[2] + sum(chain.rest[j] + q[:, j] for j in range(m + 1))
        jx, jz = joints[m]
    ux, uz = np.cos(a), np.sin(a)
    theta = np.zeros_like(need)
    for _ in range(2):  # the drop depends on the angle; the angle barely on the drop
        lift = np.maximum(0.0, need + _sole_drop(chain, a, theta, angle, ground_up))
        tx, ty, tz = (target[i] + lift * up[i] for i in range(3))
        if chain.abd is None:
            return theta, (tx, tz), np.zeros_like(need)
        c = ty - chain.root[1]
        along = (tx - jx) * ux + (tz - jz) * uz
        across = -(tx - jx) * uz + (tz - jz) * ux  # along the bone's z (w = (-sin a, cos a))
        theta = np.clip(np.arctan2(c, -across), -ABD_LIMIT, ABD_LIMIT)
    # where the abduction stops at its limit the target is out of the turned plane's reach
    # sideways: keep its height below the joint (r cos theta = -across), not its distance, so
    # the hoof falls short inwards rather than low into the ground
    held = (np.abs(theta) >= ABD_LIMIT) & (across < 0.0)
    r = np.where(held, -across / np.cos(theta), np.hypot(across, c))
    return theta, (jx + along * ux + r * uz, jz + along * uz - r * ux), np.hypot(along, r)


def reach_limb(chain: LimbChain, base: tuple[np.ndarray, np.ndarray, np.ndarray],
               q0: np.ndarray, target: tuple[np.ndarray, np.ndarray, np.ndarray],
               angle: np.ndarray, settings: PlantSettings,
               up: tuple[np.ndarray, np.ndarray, np.ndarray], need: np.ndarray,
               ground_up: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
    """(flexion (N, n_bones), abduction DOF value (N,)) putting the sole centre at `target`
    (x, y, z, the trunk's frame; raised so the sole's lowest corner is `need` or more above
    it, `_abduct`) with the hoof at `angle` in the limb's plane: the plane turned about the
    abduction bone so that the target lies in it, then `solve_limb` in it; again (up to
    ABD_PASSES) where the solved limb needs an abduction that would move the sole by more
    than ABD_TOLERANCE (the solve moves the abduction bone). `ground_up`: the ground's
    normal for the lowest corner (`_abduct`), `up` (flat ground) if None."""
    ground_up = up if ground_up is None else ground_up
    theta, plane, arm = _abduct(chain, base, q0, target, angle, up, need, ground_up)
    if chain.abd is None:
        return solve_limb(chain, base, q0, plane, angle, settings), theta
    sign = chain.abd[2]
    q = q0
    todo = np.ones(q.shape[0], dtype=bool)
    for p in range(ABD_PASSES):
        q = np.where(todo[:, None], solve_limb(chain, base, q, plane, angle, settings), q)
        if p == ABD_PASSES - 1:
            break
        theta2, plane2, _ = _abduct(chain, base, q, target, angle, up, need, ground_up)
        todo &= arm * np.abs(theta2 - theta) > ABD_TOLERANCE
        if not todo.any():
            break
        theta = np.where(todo, theta2, theta)
        plane = (np.where(todo, plane2[0], plane[0]), np.where(todo, plane2[1], plane[1]))
    return q, theta * sign


# ---- the planter -----------------------------------------------------------------------

@dataclass
class PlantedFrames:
    """Planted poses at n samples: root transforms (n, 4, 4), joint offsets q (n, n_dof),
    and what the trunk did (heave m above standing, pitch / roll / lumbosacral degrees)."""

    root: np.ndarray
    q: np.ndarray
    heave: np.ndarray
    pitch: np.ndarray
    roll: np.ndarray
    tuck: np.ndarray
    contact: np.ndarray
    plants: np.ndarray  # (n, 4, 3) the plant of each limb's current cycle
    extra: dict = field(default_factory=dict)


class Planter:
    """Plants the reference KGTS's poses (module doc)."""

    def __init__(self, kgts, skeleton: Skeleton, settings: PlantSettings | None = None,
                 ground: Ground | None = None) -> None:
        self.kgts = kgts
        self.skeleton = skeleton
        self.settings = settings or PlantSettings()
        self.ground = ground or FlatGround()
        self.chains = limb_chains(skeleton)
        kin = Kinematics(skeleton)
        self.z_rest = float(skeleton.rest_root_position[2])
        self.lumbosacral = skeleton.dof_index("trunk_lumbosacral") if any(
            j.name == "trunk_lumbosacral" for j in skeleton.joints) else None
        # the sacral frame in the thoracic one (origin, rest angle)
        self.sacral = next((i for i, b in enumerate(skeleton.bones) if b.role == "sacral"), None)
        if self.sacral is not None:
            s = skeleton.bones[self.sacral]
            self.sacral_anchor = (float(kin.anchor[self.sacral][0]),
                                  float(kin.anchor[self.sacral][2]))
            self.sacral_rest = s.rest_angle - skeleton.bones[0].rest_angle
        # the shoulder and hip lines in the thoracic frame at rest (pitch lever, roll track)
        roots = {c.limb: self._root_in_thoracic(c, np.zeros(1)) for c in self.chains}
        self.x_fore = float(np.mean([roots[k][0][0] for k in ("FL", "FR")]))
        self.x_hind = float(np.mean([roots[k][0][0] for k in ("HL", "HR")]))
        self.track = float(np.mean([abs(c.root[1]) for c in self.chains]))
        #: where each limb's share of the trunk's height reads the ground: under its first
        #: joint at rest (shoulder or hip), so the trunk follows a slope (part 1)
        self.ground_points = [(float(roots[c.limb][0][0]), float(c.root[1]))
                              for c in self.chains]
        #: how far each limb may reach from its first joint to its hoof joint: its length
        #: straightened times the settings' `reach` share (the reach guard)
        self.reach = [self.settings.reach * sum(math.hypot(ax, az) for ax, az in c.anchors)
                      for c in self.chains]

    def _root_in_thoracic(self, chain: LimbChain, tuck: np.ndarray
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, z, angle) of the chain's first joint and its segment's turn, thoracic frame."""
        rx, rz = chain.root[0], chain.root[2]
        n = tuck.shape
        if chain.segment == 0 or self.sacral is None:
            return np.full(n, rx), np.full(n, rz), np.zeros(n)
        a = self.sacral_rest + tuck
        dx, dz = _rot(a, np.full(n, rx), np.full(n, rz))
        return self.sacral_anchor[0] + dx, self.sacral_anchor[1] + dz, a

    # ---- per-limb kinematic values ---------------------------------------------------
    def _limb_q(self, limb: str, angles: np.ndarray) -> np.ndarray:
        """(N, n_bones) kinematic flexion of the limb's chain from slot angles (N, 21)."""
        q = slot_values_to_q(angles, self.skeleton)
        chain = next(c for c in self.chains if c.limb == limb)
        return np.stack([q[:, d] if d is not None else np.zeros(len(q)) for d in chain.dofs],
                        axis=1)

    def _sole_height_at_rest(self, chain: LimbChain, qc: np.ndarray, tuck: np.ndarray
                             ) -> np.ndarray:
        """Kinematic sole-centre z with the trunk standing (thoracic at rest height)."""
        base = self._root_in_thoracic(chain, tuck)
        _, _, (_, sz) = chain_points(chain, base, qc)
        return self.z_rest + sz

    def _cycle_sole(self, chain: LimbChain, at: np.ndarray, now: np.ndarray, tuck: np.ndarray,
                    end: bool = False) -> np.ndarray:
        """The chain's kinematic sole-centre z, trunk standing, at stages `at` of the cycles
        running at `now` (`end`: at their ends)."""
        angles = self.kgts.limb_angles_at(chain.limb, at, now, end=end)
        return self._sole_height_at_rest(chain, self._limb_q(chain.limb, angles), tuck)

    def pose(self, times: Sequence[float] | np.ndarray) -> PlantedFrames:
        """Planted poses at times (s)."""
        t = np.asarray(times, dtype=float).reshape(-1)
        return self.pose_frames(self.kgts.sample_any(t))

    def frames_at_sigma(self, sigma: np.ndarray):  # type: ignore[no-untyped-def]
        """KGTS frames exactly at stages `sigma` (no round trip through time)."""
        kg = self.kgts
        t = np.array([kg.time_of(float(v)) for v in sigma])
        x = np.array([kg.root_x_at(float(v)) for v in t])
        v = np.array([kg.velocity_at(float(u)) for u in t])
        return kg._frames(t, sigma, x, v, np.zeros(t.size))

    # ---- the track and the ground (kgts/path.py) ---------------------------------------
    def _ground(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Ground height under track points (x, y): queried where the path lays them."""
        wx, wy = self.kgts.path.bend(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        return self.ground.height(wx, wy)

    def stand(self, chain: LimbChain, wx: np.ndarray, wy: np.ndarray, heading: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, np.ndarray]]:
        """(height, slope, gradient) of the ground under a hoof whose sole centre is at world
        (wx, wy) facing `heading` (rad): the height under the centre, the slope along the
        heading (rad, toe up positive: the stance sole lies on it) and the gradient (dz/dx,
        dz/dy) against which the sole's lowest corner is kept out of the ground (part 2);
        central differences over half the sole's length. Flat ground: zeros."""
        zero = np.zeros(np.shape(wx))
        if isinstance(self.ground, FlatGround):
            return zero, zero, (zero, zero)
        e = 0.5 * (chain.sole_x[1] - chain.sole_x[0])
        g = self.ground.height
        sx = (g(wx + e, wy) - g(wx - e, wy)) / (2.0 * e)
        sy = (g(wx, wy + e) - g(wx, wy - e)) / (2.0 * e)
        along = sx * np.cos(heading) + sy * np.sin(heading)
        return g(wx, wy), np.arctan(along), (sx, sy)

    def _lean(self, frames) -> np.ndarray:  # type: ignore[no-untyped-def]
        """The lean into the turn (rad, roll convention) at the frames."""
        _, _, _, kbar = self.kgts.path.trunk_frame(frames.root_x, self.x_fore, self.x_hind)
        return lean(frames.velocity, kbar, self.kgts.data.gravity)

    def _to_world(self, root: np.ndarray, root_x: np.ndarray) -> np.ndarray:
        """Track root transforms (n, 4, 4) laid on the path: the trunk along its chord."""
        ox, oy, heading, _ = self.kgts.path.trunk_frame(root_x, self.x_fore, self.x_hind)
        c, sn = np.cos(heading), np.sin(heading)
        yaw = np.zeros((root.shape[0], 3, 3))
        yaw[:, 0, 0], yaw[:, 0, 1], yaw[:, 1, 0], yaw[:, 1, 1], yaw[:, 2, 2] = c, -sn, sn, c, 1.0
        out = root.copy()
        out[:, :3, :3] = yaw @ root[:, :3, :3]
        local = root[:, :3, 3].copy()
        local[:, 0] -= root_x
        out[:, :3, 3] = np.einsum("nij,nj->ni", yaw, local)
        out[:, 0, 3] += ox
        out[:, 1, 3] += oy
        return out

    def offsets(self, frames) -> tuple[np.ndarray, np.ndarray, dict]:  # type: ignore
        """(fore, hind) offsets of the shoulders and hips (part 1) and the trunk curves."""
        kg = self.kgts
        n = frames.sigma.size
        ev = kg.limb_cycles(frames.sigma)
        trunk_c = kg.trunk_curves(frames.sigma)
        tuck = np.radians(trunk_c["tuck"])
        d = np.zeros((n, 4))
        for k, chain in enumerate(self.chains):
            gx, gy = self.ground_points[k]
            ground = self._ground(frames.root_x + gx, np.full(n, gy))
            c = ev[chain.limb]
            span = c["lift"] - c["start"]
            mean = sum(self._cycle_sole(chain, c["start"] + (j + 0.5) / STANCE_SAMPLES * span,
                                        frames.sigma, tuck)
                       for j in range(STANCE_SAMPLES)) / STANCE_SAMPLES
            touch = self._cycle_sole(chain, c["start"], frames.sigma, tuck)
            end = self._cycle_sole(chain, c["end"], frames.sigma, tuck, end=True)
            settle = smoothstep((frames.sigma - c["start"])
                                / np.maximum(np.minimum(STANCE_SETTLE, span), 1e-9))
            s = smoothstep((frames.sigma - c["lift"]) / np.maximum(c["end"] - c["lift"], 1e-9))
            d[:, k] = ground - np.where(frames.sigma >= c["lift"], mean + (end - mean) * s,
                                        touch + (mean - touch) * settle)
        up = self.flight(frames.sigma, ev)
        return (d[:, 0] + d[:, 1]) / 2 + up, (d[:, 2] + d[:, 3]) / 2 + up, trunk_c

    def flight(self, sigma: np.ndarray, ev: dict) -> np.ndarray:
        """The trunk's ballistic rise (m) at stages `sigma` (part 5; 0 with a limb down)."""
        kg = self.kgts
        lifts = np.stack([ev[limb]["lift"] for limb in LIMBS], axis=1)
        ends = np.stack([ev[limb]["end"] for limb in LIMBS], axis=1)
        out = np.zeros(sigma.size)
        for i in np.flatnonzero((sigma[:, None] >= lifts).all(axis=1)):
            t = kg.time_of(float(sigma[i]))
            ta, tb = kg.time_of(float(lifts[i].max())), kg.time_of(float(ends[i].min()))
            out[i] = 0.5 * kg.data.gravity * (t - ta) * (tb - t)
        return out

    def trunk_from(self, fore: np.ndarray, hind: np.ndarray, trunk_c: dict,
                   root_x: np.ndarray, lean: np.ndarray) -> tuple[np.ndarray, ...]:
        """(root transforms (n, 4, 4) on the straight track, heave, pitch, roll (rad), tuck
        (rad)) from the shoulders' and hips' offsets, the gait's trunk curves and the lean
        into the turn (rad)."""
        n = root_x.size
        lever = self.x_fore - self.x_hind
        pitch = np.arctan2(fore - hind, lever) + np.radians(trunk_c["pitch"])
        heave = hind + (fore - hind) * (0.0 - self.x_hind) / lever + trunk_c["heave"]
        # roll only from the gait's curve: the legs' left-right differences are the motion
        # data's uneven hoof heights, not a roll (measured: +-20 degrees from them at a walk)
        roll = np.radians(trunk_c["roll"]) + lean
        tuck = np.radians(trunk_c["tuck"])
        z = self.z_rest + heave
        root = np.zeros((n, 4, 4))
        cp, sp, cr, sr = np.cos(pitch), np.sin(pitch), np.cos(roll), np.sin(roll)
        # R = pitch (turn x towards z) then roll (about the trunk's own x, left side up)
        root[:, 0, 0], root[:, 0, 1], root[:, 0, 2] = cp, -sp * sr, -sp * cr
        root[:, 1, 0], root[:, 1, 1], root[:, 1, 2] = 0.0, cr, -sr
        root[:, 2, 0], root[:, 2, 1], root[:, 2, 2] = sp, cp * sr, cp * cr
        root[:, 0, 3] = root_x
        root[:, 1, 3] = -z * sr  # rolled about the ground line under the trunk
        root[:, 2, 3] = z * cr
        root[:, 3, 3] = 1.0
        return root, heave, pitch, roll, tuck

    def trunk(self, frames) -> tuple[np.ndarray, ...]:  # type: ignore[no-untyped-def]
        """The trunk from the legs alone (no reach guard): where plants are taken from."""
        fore, hind, trunk_c = self.offsets(frames)
        return self.trunk_from(fore, hind, trunk_c, frames.root_x, self._lean(frames))

    def _limb_root_world(self, k: int, root: np.ndarray, tuck: np.ndarray) -> np.ndarray:
        bx, bz, _ = self._root_in_thoracic(self.chains[k], tuck)
        local = np.stack([bx, np.full_like(bx, self.chains[k].root[1]), bz], axis=1)
        return np.einsum("nij,nj->ni", root[:, :3, :3], local) + root[:, :3, 3]

    def _limb_roots_xy(self, world_root: np.ndarray, tuck: np.ndarray) -> np.ndarray:
        """(n, 4, 2) each limb's first joint (shoulder or hip) on the ground plane, the trunk
        at `world_root` (on the path)."""
        return np.stack([self._limb_root_world(k, world_root, tuck)[:, :2] for k in range(4)],
                        axis=1)

    def reach_drops(self, root: np.ndarray, tuck: np.ndarray, plants: np.ndarray,
                    weight: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(fore, hind) how far the shoulders and hips must come down so that every planted
        limb reaches its plant (the reach guard, module doc), weighted per limb (1 in stance,
        fading over the release). `root` and `plants` on the path (world)."""
        drop = np.zeros((root.shape[0], 4))
        heading = np.arctan2(root[:, 1, 0], root[:, 0, 0])
        for k in range(4):
            c = self.chains[k]
            r = self._limb_root_world(k, root, tuck)
            # the hoof joint over the plant, the sole flat, along the trunk's heading
            jx = plants[:, k, 0] - c.sole[0] * np.cos(heading)
            jy = plants[:, k, 1] - c.sole[0] * np.sin(heading)
            jz = plants[:, k, 2] - c.sole[1]
            dh2 = (jx - r[:, 0]) ** 2 + (jy - r[:, 1]) ** 2
            reach = self.reach[k]
            allowed = np.sqrt(np.maximum(reach * reach - dh2, 0.0))
            drop[:, k] = weight[:, k] * np.maximum(0.0, r[:, 2] - (jz + allowed))
        return np.maximum(drop[:, 0], drop[:, 1]), np.maximum(drop[:, 2], drop[:, 3])

    def pose_frames(self, frames) -> PlantedFrames:  # type: ignore[no-untyped-def]
        """Planted poses at KGTS frames (module doc)."""
        kg = self.kgts
        n = frames.sigma.size
        q = slot_values_to_q(frames.angles, self.skeleton)
        fore, hind, trunk_c = self.offsets(frames)
        lean_ = self._lean(frames)
        free = self.trunk_from(fore, hind, trunk_c, frames.root_x, lean_)
        root, heave, pitch, roll, tuck = free
        ev = kg.limb_cycles(frames.sigma)
        plants = np.zeros((n, 4, 3))
        if self.settings.enabled:
            for k, chain in enumerate(self.chains):
                plants[:, k] = self.plant(chain, ev[chain.limb]["start"], frames.sigma)
            px, py = kg.path.bend(plants[..., 0], plants[..., 1])
            on_path = np.stack([px, py, plants[..., 2]], axis=-1)
            # a lifted limb is held to its plant carried along with its shoulder or hip since
            # lift-off (its reach as it was then), its weight fading over GUARD_RELEASE
            # stages: the trunk comes back up smoothly, not as fast as the hoof leaves
            weight = np.ones((n, 4))
            hips = self._limb_roots_xy(self._to_world(root, frames.root_x), tuck)
            for k, chain in enumerate(self.chains):
                c = ev[chain.limb]
                swing = frames.sigma >= c["lift"]
                if not swing.any():
                    continue
                at = self.frames_at_sigma(c["lift"][swing])
                r_l, _, _, _, tuck_l = self.trunk(at)
                hip_l = self._limb_roots_xy(self._to_world(r_l, at.root_x), tuck_l)[:, k]
                on_path[swing, k, :2] += hips[swing, k] - hip_l
                weight[swing, k] = 1.0 - smoothstep((frames.sigma[swing] - c["lift"][swing])
                                                    / GUARD_RELEASE)
            # GUARD_PASSES passes: each takes up what the one before's pitch change moved
            for _ in range(GUARD_PASSES):
                down_f, down_h = self.reach_drops(self._to_world(root, frames.root_x), tuck,
                                                  on_path, weight)
                fore, hind = fore - down_f, hind - down_h
                root, heave, pitch, roll, tuck = self.trunk_from(fore, hind, trunk_c,
                                                                 frames.root_x, lean_)
        if self.lumbosacral is not None:
            q[:, self.lumbosacral] = tuck
        world = self._to_world(root, frames.root_x)
        wx, wy = kg.path.bend(plants[..., 0], plants[..., 1])
        out = PlantedFrames(root=world, q=q, heave=heave, pitch=np.degrees(pitch),
                            roll=np.degrees(roll), tuck=np.degrees(tuck),
                            contact=frames.contact.copy(),
                            plants=np.stack([wx, wy, plants[..., 2]], axis=-1))
        _, _, heading, kbar = kg.path.trunk_frame(frames.root_x, self.x_fore, self.x_hind)
        steer = [kg.steer_at(float(t)) for t in frames.time]
        out.extra.update(heading=np.degrees(heading), curvature=kbar,
                         steer=np.array([s[0] for s in steer]),
                         curvature_command=np.array([s[1] for s in steer]))
        if not self.settings.enabled:
            return out
        for k, chain in enumerate(self.chains):
            self._plant_limb(k, chain, frames, ev[chain.limb], out, tuck, root, free[0],
                             plants[:, k])
        return out

    def plant(self, chain: LimbChain, start: np.ndarray, now: np.ndarray) -> np.ndarray:
        """(n, 3) the plant of the cycles starting at stages `start` (part 2): the kinematic
        sole at touchdown with the trunk then, dropped onto the ground."""
        kg = self.kgts
        at = self.frames_at_sigma(start)
        root, _, _, _, tuck = self.trunk(at)
        angles = kg.limb_angles_at(chain.limb, start, now)
        px, py, _ = self._world_sole(chain, root, self._limb_q(chain.limb, angles), tuck)
        wx, wy = kg.path.bend(px, py)
        _, _, heading, _ = kg.path.trunk_frame(at.root_x, self.x_fore, self.x_hind)
        return np.stack([px, py, self.stand(chain, wx, wy, heading)[0]], axis=1)

    def _world_sole(self, chain: LimbChain, root: np.ndarray, qc: np.ndarray,
                    tuck: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Sole centre (x, y, z) of the chain posed by qc with the trunk at `root` (track
        coordinates for a track root)."""
        bx, bz, ba = self._root_in_thoracic(chain, tuck)
        _, _, (sx, sz) = chain_points(chain, (bx, bz, ba), qc)
        local = np.stack([sx, np.full_like(sx, chain.root[1]), sz], axis=1)
        w = np.einsum("nij,nj->ni", root[:, :3, :3], local) + root[:, :3, 3]
        return w[:, 0], w[:, 1], w[:, 2]

    def _plant_limb(self, k: int, chain: LimbChain, frames, c: dict, out: PlantedFrames,
                    tuck: np.ndarray, track_root: np.ndarray, free_root: np.ndarray,
                    plant: np.ndarray) -> None:
        """Solve limb k: its target on the track (plant, swing), laid on the path, in the
        trunk's frame (`out.root`, on the path); `track_root`/`free_root`: the planted and
        the unguarded trunk on the track."""
        st = self.settings
        sigma = frames.sigma
        qc = self._limb_q(chain.limb, frames.angles)
        px, py, pz = plant[:, 0], plant[:, 1], plant[:, 2]
        # kinematic sole with the planted trunk now; and with the trunk the plants are taken
        # from (no reach guard), where the coming touchdown's plant will be
        kx, ky, kz = self._world_sole(chain, track_root, qc, tuck)
        fx, fy, _ = self._world_sole(chain, free_root, qc, tuck)
        stance = sigma < c["lift"]
        s_lo = np.where(stance, 0.0, smoothstep((sigma - c["lift"]) / st.release))
        s_td = smoothstep((sigma - (c["end"] - st.descent)) / st.descent)
        s_td = np.where(stance, 0.0, s_td)
        kx = kx + (fx - kx) * s_td
        ky = ky + (fy - ky) * s_td
        tx = px + (kx - px) * s_lo
        ty = py + (ky - py) * s_lo
        tz = pz + (kz - pz) * s_lo
        # where a hoof standing under the target would be, and its sole's tilt (`stand`)
        wx, wy = self.kgts.path.bend(tx, ty)
        R = out.root[:, :3, :3]
        g, slope, (sx, sy) = self.stand(chain, wx, wy, np.arctan2(R[:, 1, 0], R[:, 0, 0]))
        tz = tz + (g - tz) * s_td
        # target sole angle (world): on the ground's slope in stance, the kinematic angle
        # in mid-swing
        bx, bz, ba = self._root_in_thoracic(chain, tuck)
        _, a_kin, _ = chain_points(chain, (bx, bz, ba), qc)
        pitch = np.arctan2(track_root[:, 2, 0], track_root[:, 0, 0])
        aim = slope + (a_kin + pitch - slope) * s_lo * (1.0 - s_td)
        # the sole's lowest corner stays on or above the ground (reach_limb raises the
        # target by what it lacks: `need` is the floor's height above the target centre)
        # (the larger of the flat floor and the swing's half-sine arc; both 0 in stance)
        flat = st.clearance * ease_out((sigma - c["lift"]) / st.lift) * ease_out(
            (c["end"] - sigma) / st.lift)
        u = np.clip((sigma - c["lift"]) / np.maximum(c["end"] - c["lift"], 1e-9), 0.0, 1.0)
        floor = np.maximum(flat, st.arc * np.sin(np.pi * u))
        need = g + floor - tz
        # the target on the path, in the trunk's frame (its x-z plane: the limb's sagittal
        # plane; off it, the limb abducts)
        rel = np.stack([wx, wy, tz], axis=1) - out.root[:, :3, 3]
        local = np.einsum("nji,nj->ni", R, rel)
        # the ground's upward normal (unnormalised: a corner's height above the sloping
        # ground is its offset dotted with it) in the trunk's frame
        ground_up = tuple(R[:, 2, i] - sx * R[:, 0, i] - sy * R[:, 1, i] for i in range(3))
        qs, abd = reach_limb(chain, (bx, bz, ba), qc, (local[:, 0], local[:, 1], local[:, 2]),
                             aim - pitch, st, (R[:, 2, 0], R[:, 2, 1], R[:, 2, 2]), need,
                             ground_up)
        for b, dof in enumerate(chain.dofs):
            if dof is not None:
                out.q[:, dof] = qs[:, b]
        if chain.abd is not None:
            out.q[:, chain.abd[1]] = abd


def planted_records(frames, planted: PlantedFrames, skeleton: Skeleton,
                    ground: Ground | None = None) -> list[dict]:
    """Trace lines: each KGTS frame record (`Frames.record`) with the planted pose: root
    [x, y, z], pitch, roll, lumbosacral, heading (degrees), heave (m), the path's curvature
    under the trunk, the steering command and the curvature it asks for (1/m; kgts/path.py),
    hooves {limb: sole centre
    [x, y, z]} and hoof_heights {limb: lowest sole point above the ground}, the joint offsets
    q (radians, `Skeleton.dof_names()` order)."""
    world = Kinematics(skeleton).forward(planted.q, planted.root).matrices()
    centres, heights = hoof_points(skeleton, world, ground)
    out = []
    for i in range(len(frames)):
        rec = frames.record(i)
        rec.update({
            "root": [float(v) for v in planted.root[i, :3, 3]],
            "pitch": float(planted.pitch[i]), "roll": float(planted.roll[i]),
            "lumbosacral": float(planted.tuck[i]), "heave": float(planted.heave[i]),
            "heading": float(planted.extra["heading"][i]),
            "curvature": float(planted.extra["curvature"][i]),
            "steer": float(planted.extra["steer"][i]),
            "curvature_command": float(planted.extra["curvature_command"][i]),
            "hooves": {limb: [float(v) for v in centres[i, k]] for k, limb in enumerate(LIMBS)},
            "hoof_heights": {limb: float(heights[i, k]) for k, limb in enumerate(LIMBS)},
            "q": [float(v) for v in planted.q[i]],
        })
        out.append(rec)
    return out
