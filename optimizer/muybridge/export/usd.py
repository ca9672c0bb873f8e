"""OpenUSD export (UsdSkel) of the horse: skeleton, skinned geometry, gait animations and
physics recordings, in the form DCC tools (Blender) import.

Layout of an exported stage (`usd/README.md` has the full description)::

    /Horse                    SkelRoot (defaultPrim, kind component), variant set "animation"
      Skeleton                Skeleton: one joint per bone, rest + bind transforms
      Animations/             Scope
        walk trot canter gallop   SkelAnimation: one cycle of each gait
        plan                      SkelAnimation: a baked KGTS plan run (with --plan)
      Body                    Mesh: the smooth skinned body (muybridge.body), coat material
      Materials/coat          UsdPreviewSurface, diffuse = the displayColor primvar
    /PhysicsRecording         Xform (with --record): one animated Xform per body
      <bone>/geom             Mesh in the body's frame

Rules learnt from importing into Blender (see DESIGN.md "USD"): bind transforms for every
joint; translations, rotations and scales all authored on every SkelAnimation with the same
time samples (one missing and pxr and Blender show the rest pose); `skel:animationSource`
bound; joint weights normalised; unique leaf joint names (the bone names: FL_scapula ...); no
mirrored bind matrices (every transform here is a proper rotation). Blender ignores
`timeCodesPerSecond` and puts time code t on frame t, so 24 time codes per second is the
default.

Frames: the stage is Z-up, metres (the model's world: x forward, y left, z up). Joint i's
skeleton-space transform is bone i's frame (origin at its proximal joint, FK of
`muybridge.model.kinematics`); its local transform is relative to its parent bone's frame.
USD matrices are row-vector (translation in the last row): our column-vector 4x4 transposed.

A gait cycle's samples are at integer time codes 0, 1, ... plus one at the cycle's exact end
(a fractional time code equal in pose to 0), so the clip loops and its time is truthful.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import biomech
from ..body.mesh import cached_body
from ..errors import MuybridgeError
from ..fileio import write_bytes_atomic
from ..kgts.build import build_kgts_data
from ..kgts.plan import read_plan, run_plan
from ..kgts.planting import Planter
from ..model import DEFAULT_MODEL, load_skeleton
from ..model.drive import CurveFn, joint_offsets
from ..model.hoof import hoof_points
from ..model.kinematics import Kinematics
from ..model.skeleton import LIMBS, Box, Capsule, Skeleton
from ..motion.gaitdata import drive_curves
from ..motion.gaitfile import GaitMotion
from ..sim.record import FORMAT as SIM_RECORD_FORMAT
from ..sim.record import quaternion_to_matrix, read_record

DEFAULT_FPS = 24.0
ROOT_PRIM = "/Horse"
SKELETON_PRIM = "/Horse/Skeleton"
ANIMATIONS_PRIM = "/Horse/Animations"
BODY_PRIM = "/Horse/Body"
MATERIAL_PRIM = "/Horse/Materials/coat"
RECORDING_PRIM = "/PhysicsRecording"
VARIANT_SET = "animation"
#: The physics recording is placed this far to the horse's right (-y), beside the kinematic
#: horse rather than inside it.
RECORDING_OFFSET = (0.0, -1.5, 0.0)
#: Table 10.2's Froude number for each gait (the thesis's KGTS run) for the one-cycle clips.
CYCLE_FROUDE = {"walk": 1.0, "trot": 2.0, "canter": 3.0, "gallop": 4.0}

_COLOURS = {
    "trunk": (0.55, 0.33, 0.18), "neck": (0.55, 0.33, 0.18),
    "fore": (0.45, 0.27, 0.15), "hind": (0.45, 0.27, 0.15), "hoof": (0.12, 0.10, 0.09),
}
_BIOMECH_LIMB = {"FL": "fore_left", "FR": "fore_right", "HL": "hind_left", "HR": "hind_right"}


class UsdExportError(MuybridgeError):
    """Bad input to the USD export (a recording, a plan) or an export that fails its checks."""


# ------------------------------------------------------------------------------ clips


@dataclass
class SkelClip:
    """An animation of the skeleton: every bone frame in skeleton space at each time code."""

    name: str  # SkelAnimation prim name (a valid USD identifier)
    time_codes: np.ndarray  # (T,) increasing
    world: np.ndarray  # (T, n_bones, 4, 4) bone frame -> skeleton space (= world)
    info: dict[str, Any] = field(default_factory=dict)  # written as customData
    #: extra time-sampled attributes `muybridge:<name>` (floats -> double, strings -> token)
    channels: dict[str, Any] = field(default_factory=dict)

    @property
    def start(self) -> float:
        return float(self.time_codes[0])

    @property
    def end(self) -> float:
        return float(self.time_codes[-1])


def cycle_time_codes(period: float, fps: float) -> np.ndarray:
    """0, 1, ..., floor(period * fps) and the exact end period * fps (when not an integer)."""
    if not (period > 0 and math.isfinite(period)):
        raise UsdExportError(f"a cycle needs a positive period, got {period}")
    end = period * fps
    codes = np.arange(0.0, math.floor(end + 1e-9) + 1.0)
    if end - codes[-1] > 1e-6:
        codes = np.append(codes, end)
    else:
        codes[-1] = end
    return codes


def gait_offsets(gait: str) -> np.ndarray:
    """Table B.3 phase offsets of FL FR HL HR (fractions of a cycle)."""
    table = biomech.phase_offsets()
    if gait not in table:
        raise UsdExportError(f"unknown gait {gait!r}", hint=f"one of {', '.join(table)}")
    return np.array([table[gait][_BIOMECH_LIMB[limb]] for limb in LIMBS])


def gait_cycle_clip(
    skeleton: Skeleton,
    gait: str,
    motion: GaitMotion | Mapping[tuple[str, str], CurveFn],
    *,
    froude: float | None = None,
    adjuster: GaitMotion | None = None,
    stride_frequency: float | None = None,
    fps: float = DEFAULT_FPS,
    name: str | None = None,
) -> SkelClip:
    """One cycle of `gait` at `froude` (default: its Table 10.2 value), in place (the trunk
    stays at its standing position; `info` carries the velocity it would travel at).

    Limb L's phase at cycle phase p is p - offset_L (Table B.3); the neck follows the cycle.
    The stride frequency defaults to dynamic similarity (eq 4.2-4.4 with the model's hip
    height); `muybridge export usd` passes the reference KGTS's extent-compensated one."""
    froude = CYCLE_FROUDE.get(gait, 0.0) if froude is None else float(froude)
    hip = skeleton.hip_height
    pred = biomech.predict(froude, hip)
    if pred.gait != gait:
        raise UsdExportError(f"Froude number {froude:g} is a {pred.gait}, not a {gait}",
                             hint="pick a Froude number inside the gait's Table 4.1 range")
    f = pred.stride_frequency if stride_frequency is None else float(stride_frequency)
    curves = drive_curves(motion, adjuster, froude) if isinstance(motion, GaitMotion) \
        else dict(motion)
    codes = cycle_time_codes(1.0 / f, fps)
    phase = codes / codes[-1]
    limb_phase = phase[:, None] - gait_offsets(gait)[None, :]
    q = joint_offsets(skeleton, curves, limb_phase, neck_phase=phase)
    if not np.isfinite(q).all():
        raise UsdExportError(f"{gait}: the motion gives non-finite joint angles")
    world = Kinematics(skeleton).forward(q).matrices()
    info = {
        "gait": gait, "froude": froude, "stride_frequency_hz": f,
        "period_s": 1.0 / f, "velocity_m_s": pred.velocity,
        "stride_length_m": pred.velocity / f, "adjusted": adjuster is not None,
        "in_place": True, "phase_offsets": [float(x) for x in gait_offsets(gait)],
        "stride_frequency_source": "eq 4.4" if stride_frequency is None else "KGTS",
        "thesis": "Table 4.1, 4.2, B.3; section 10.3",
    }
    return SkelClip(name or gait, codes, world, info)


def joint_angle_clip(skeleton: Skeleton, name: str, times: np.ndarray, q: np.ndarray,
                     root: np.ndarray | None = None, *, fps: float = DEFAULT_FPS,
                     info: Mapping[str, Any] | None = None) -> SkelClip:
    """A clip from joint offsets q (T, n_dof) (and root 4x4s (T, 4, 4)) sampled at `times`
    (seconds from the clip's start); time codes are times * fps (e.g. a baked KGTS run)."""
    times = np.asarray(times, dtype=float)
    q = np.asarray(q, dtype=float)
    if q.shape != (len(times), skeleton.n_dof):
        raise UsdExportError(f"expected joint angles of shape ({len(times)}, "
                             f"{skeleton.n_dof}), got {q.shape}")
    if len(times) < 2 or np.any(np.diff(times) <= 0):
        raise UsdExportError("a clip needs at least two increasing times")
    world = Kinematics(skeleton).forward(q, root).matrices()
    return SkelClip(name, (times - times[0]) * fps, world, dict(info or {}))


def kgts_data(skeleton: Skeleton, profile: str = "thesis") -> Any:
    """The reference KGTS's data for `skeleton` (data/gaits tables, motion and adjusters) in
    gait profile `profile`."""
    return build_kgts_data(skeleton=skeleton, profile=profile)


def plan_clip(skeleton: Skeleton, plan: str | Path, *, fps: float = DEFAULT_FPS,
              data: Any | None = None, name: str = "plan") -> SkelClip:
    """A KGTS plan run (Table 10.2 format: gait, Froude number, cycles) baked at `fps` from
    time 0 to the plan's end, with its transitions; the trunk travels forward along x by the
    KGTS's distance, planted (hooves held where the KGTS flags contact, the trunk's heave,
    pitch and lumbosacral flexion from the legs: kgts/planting.py), as the game plays it.
    Time-sampled channels `gait`, `froude`, `transition` and `contact_FL` ... `contact_HR`
    say what the KGTS was doing at each sample."""
    steps = read_plan(plan)
    data = kgts_data(skeleton, steps.profile) if data is None else data
    kgts, _, end_sigma = run_plan(data, steps)
    info = {"plan": str(plan), "cycles": end_sigma / kgts.S,
            "steps": "; ".join(f"{s.gait} Fr {s.froude:g} x {s.cycles}" for s in steps.steps),
            "thesis": "section 10.3, Table 10.2"}
    return kgts_clip(skeleton, kgts, float(kgts.time_of(end_sigma)), data, name, info, fps)


def kgts_clip(skeleton: Skeleton, kgts: Any, end_t: float, data: Any, name: str,
              info: dict[str, Any], fps: float = DEFAULT_FPS) -> SkelClip:
    """A KGTS run (a plan's, or a controller session's replayed by
    `midi.session.session_kgts`: `export usd --session`) baked at `fps` from time 0 to
    `end_t`, planted, with the channels of `plan_clip`."""
    codes = cycle_time_codes(end_t, fps)
    times = codes / fps
    frames = kgts.sample(times)
    # the planted poses the game shows (kgts/planting.py): the same trunk and hooves
    planted = Planter(kgts, skeleton, data.settings.planting).pose(times)
    q, root = planted.q, planted.root
    transitions = [c for c in kgts.changes if c.kind == "transition"]
    info = {
        **info, "duration_s": end_t,
        "transitions": "; ".join(
            f"{c.source[0]}->{c.target[0]} at {c.time:.3f} s ("
            + " ".join(f"{limb} {n:g}" for limb, n in c.stages.items()) + " stages)"
            for c in transitions),
        "distance_m": float(frames.root_x[-1]), "in_place": False,
    }
    clip = joint_angle_clip(skeleton, name, times, q, root, fps=fps, info=info)
    clip.channels = {
        "gait": list(frames.gait),
        "froude": np.asarray(frames.froude, dtype=float),
        "transition": ["" if tr is None else f"{tr[0]}->{tr[1]}" for tr in frames.transition],
        **{f"contact_{limb}": frames.contact[:, k].astype(float)
           for k, limb in enumerate(LIMBS)},
    }
    clip.info["planting"] = data.settings.planting.enabled
    return clip


# -------------------------------------------------------------------------- recordings


@dataclass
class Recording:
    """Rigid-body transforms over time (a physics run)."""

    times: np.ndarray  # (T,) seconds
    body_names: list[str]
    transforms: np.ndarray  # (T, n, 4, 4) body frame -> world
    source: str | None = None


def read_recording(path: str | Path, skeleton: Skeleton) -> Recording:
    """An npz of body transforms over time: what `muybridge simulate --record` writes (format
    "muybridge-sim-record", read by its one reader `sim.record.read_record`), or a plain npz
    with

    - ``t`` (T,) seconds, increasing;
    - either ``body_names`` (n,) and ``body_transforms`` (T, n, 4, 4) (body frame -> world,
      column-vector convention; bodies named as the skeleton's bones),
    - or ``q`` (T, n_dof) joint offsets in `Skeleton.dof_names()` order and ``root``
      (T, 4, 4), the thoracic frame (turned into body transforms by forward kinematics).
    """
    path = Path(path)

    def bad(msg: str, hint: str | None = None) -> UsdExportError:
        return UsdExportError(msg, file=path, hint=hint)

    try:
        with np.load(path, allow_pickle=False) as npz:
            data = {k: npz[k] for k in npz.files}
    except FileNotFoundError:
        raise bad("file not found") from None
    except (OSError, ValueError) as exc:
        raise bad(f"not a readable npz file ({exc})") from None
    if str(data.get("format", "")) == SIM_RECORD_FORMAT:
        rec = read_record(path)
        pos = np.asarray(rec["bone_position"], dtype=float)
        tf = np.zeros(pos.shape[:2] + (4, 4))
        tf[..., :3, :3] = quaternion_to_matrix(np.asarray(rec["bone_rotation"], dtype=float))
        tf[..., :3, 3] = pos
        tf[..., 3, 3] = 1.0
        data = {"t": rec["time"], "body_names": rec["bone_names"], "body_transforms": tf}
    if "t" not in data:
        raise bad("no 't' array (times in seconds)")
    t = np.asarray(data["t"], dtype=float)
    if t.ndim != 1 or len(t) < 2 or not np.all(np.diff(t) > 0) or not np.isfinite(t).all():
        raise bad("'t' must be at least two increasing, finite times")
    if "body_transforms" in data:
        names = [str(n) for n in data.get("body_names", [])]
        tf = np.asarray(data["body_transforms"], dtype=float)
        if tf.shape != (len(t), len(names), 4, 4):
            raise bad(f"body_transforms has shape {tf.shape}; expected "
                      f"({len(t)}, {len(names)}, 4, 4) for {len(names)} body_names")
        unknown = [n for n in names if n not in {b.name for b in skeleton.bones}]
        if unknown:
            raise bad(f"bodies {unknown[:3]} are not bones of {skeleton.name}",
                      hint="record with the same model file")
    elif "q" in data and "root" in data:
        q, root = np.asarray(data["q"], dtype=float), np.asarray(data["root"], dtype=float)
        if q.shape != (len(t), skeleton.n_dof) or root.shape != (len(t), 4, 4):
            raise bad(f"q {q.shape} / root {root.shape} do not match {len(t)} times and "
                      f"{skeleton.n_dof} degrees of freedom")
        names = [b.name for b in skeleton.bones]
        tf = Kinematics(skeleton).forward(q, root).matrices()
    else:
        raise bad("needs body_names + body_transforms, or q + root",
                  hint="write it with `muybridge simulate --record`")
    if not np.isfinite(tf).all():
        raise bad("the recording holds non-finite transforms (an exploded run?)")
    rot = tf[..., :3, :3]
    err = np.abs(np.einsum("...ji,...jk->...ik", rot, rot) - np.eye(3)).max()
    if err > 1e-4 or (np.linalg.det(rot) <= 0).any():
        raise bad(f"body rotations are not proper rotations (orthonormality error {err:.2g})")
    return Recording(t, names, tf, str(path))


def resample_recording(rec: Recording, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """(time codes 0..N, transforms (N+1, n, 4, 4)) at `fps`: translations interpolated
    linearly, rotations by spherical linear interpolation."""
    from scipy.spatial.transform import Rotation, Slerp

    t = rec.times - rec.times[0]
    codes = np.arange(0.0, math.floor(t[-1] * fps + 1e-9) + 1.0)
    ts = np.minimum(codes / fps, t[-1])
    out = np.zeros((len(codes), len(rec.body_names), 4, 4))
    out[..., 3, 3] = 1.0
    for i in range(len(rec.body_names)):
        m = rec.transforms[:, i]
        slerp = Slerp(t, Rotation.from_matrix(m[:, :3, :3]))
        out[:, i, :3, :3] = slerp(ts).as_matrix()
        for k in range(3):
            out[:, i, k, 3] = np.interp(ts, t, m[:, k, 3])
    return codes, out


# ---------------------------------------------------------------------------- geometry


def capsule_mesh(start: np.ndarray, end: np.ndarray, radius: float, segments: int = 12,
                 cap_rings: int = 3) -> tuple[np.ndarray, list[list[int]]]:
    """Points and faces (outward-facing, counter-clockwise) of a capsule."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    axis = end - start
    length = float(np.linalg.norm(axis))
    d = axis / length if length > 1e-12 else np.array([0.0, 0.0, -1.0])
    a = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(d, a)
    u /= np.linalg.norm(u)
    v = np.cross(d, u)  # (u, v, d) is right-handed
    profile = [(radius * math.sin(-math.pi / 2 + j * math.pi / 2 / cap_rings),
                radius * math.cos(-math.pi / 2 + j * math.pi / 2 / cap_rings))
               for j in range(1, cap_rings + 1)]
    profile += [(length + radius * math.sin(j * math.pi / 2 / cap_rings),
                 radius * math.cos(j * math.pi / 2 / cap_rings)) for j in range(cap_rings)]
    phis = 2 * math.pi * np.arange(segments) / segments
    ring_dirs = np.cos(phis)[:, None] * u + np.sin(phis)[:, None] * v
    points = [start - d * radius]
    for s, rho in profile:
        points.extend(start + d * s + rho * ring_dirs)
    points.append(end + d * radius)
    n_rings = len(profile)
    last = 1 + n_rings * segments

    def ring(i: int, k: int) -> int:
        return 1 + i * segments + k % segments

    faces = [[ring(0, k + 1), ring(0, k), 0] for k in range(segments)]
    for i in range(n_rings - 1):
        faces += [[ring(i, k), ring(i, k + 1), ring(i + 1, k + 1), ring(i + 1, k)]
                  for k in range(segments)]
    faces += [[ring(n_rings - 1, k), ring(n_rings - 1, k + 1), last] for k in range(segments)]
    return np.array(points), faces


def box_mesh(center: Sequence[float], size: Sequence[float]
             ) -> tuple[np.ndarray, list[list[int]]]:
    """Points and outward-facing quads of an axis-aligned box (corner index ix + 2iy + 4iz)."""
    c, s = np.asarray(center, float), np.asarray(size, float)
    points = np.array([c + (np.array([ix, iy, iz]) - 0.5) * s
                       for iz in (0, 1) for iy in (0, 1) for ix in (0, 1)])
    faces = [[0, 4, 6, 2], [1, 3, 7, 5], [0, 1, 5, 4], [2, 6, 7, 3], [0, 2, 3, 1],
             [4, 5, 7, 6]]
    return points, faces


def bone_mesh(skeleton: Skeleton, bone: str) -> tuple[np.ndarray, list[list[int]]]:
    """A bone's geometry in its own frame."""
    g = skeleton.bone(bone).geom
    if isinstance(g, Capsule):
        return capsule_mesh(np.array(g.start), np.array(g.end), g.radius)
    assert isinstance(g, Box)
    return box_mesh(g.center, g.size)


def _colour(skeleton: Skeleton, bone: str) -> tuple[float, float, float]:
    b = skeleton.bone(bone)
    return _COLOURS["hoof"] if b.role == "hoof" else _COLOURS[b.part]


# ----------------------------------------------------------------------------- writing


def joint_paths(skeleton: Skeleton) -> list[str]:
    """UsdSkel joint paths: 'trunk_thoracic', 'trunk_thoracic/FL_scapula', ..."""
    paths: dict[str, str] = {}
    for b in skeleton.bones:
        paths[b.name] = b.name if b.parent is None else f"{paths[b.parent]}/{b.name}"
    return [paths[b.name] for b in skeleton.bones]


def parent_indices(skeleton: Skeleton) -> np.ndarray:
    index = {b.name: i for i, b in enumerate(skeleton.bones)}
    return np.array([-1 if b.parent is None else index[b.parent] for b in skeleton.bones])


def local_transforms(skeleton: Skeleton, world: np.ndarray) -> np.ndarray:
    """Parent-relative transforms (..., n, 4, 4) from skeleton-space ones (the root keeps its
    skeleton-space transform)."""
    parent = parent_indices(skeleton)
    pw = world[..., parent[1:], :, :]
    rt = np.swapaxes(pw[..., :3, :3], -1, -2)
    inv = np.zeros_like(pw)
    inv[..., :3, :3] = rt
    inv[..., :3, 3] = -np.einsum("...ij,...j->...i", rt, pw[..., :3, 3])
    inv[..., 3, 3] = 1.0
    local = world.copy()
    local[..., 1:, :, :] = inv @ world[..., 1:, :, :]
    return local


def _quaternions(rot: np.ndarray) -> np.ndarray:
    """(T, n, 3, 3) -> (T, n, 4) x y z w, sign-continuous along T (slerp takes the short way)."""
    from scipy.spatial.transform import Rotation

    shape = rot.shape[:-2]
    q = Rotation.from_matrix(rot.reshape(-1, 3, 3)).as_quat().reshape(shape + (4,))
    for k in range(1, shape[0]):
        flip = np.sum(q[k] * q[k - 1], axis=-1) < 0
        q[k][flip] *= -1
    return q


def _gf_matrices(m: np.ndarray) -> Any:
    from pxr import Vt

    return Vt.Matrix4dArray.FromNumpy(np.ascontiguousarray(np.swapaxes(m, -1, -2)))


def _gf_matrix(m: np.ndarray) -> Any:
    from pxr import Gf

    return Gf.Matrix4d(*np.asarray(m, float).T.flatten().tolist())


def _custom(info: Mapping[str, Any]) -> dict[str, Any]:
    """customData must hold USD-typed values: numbers, strings, bools, lists of them."""
    out: dict[str, Any] = {}
    for k, v in info.items():
        if isinstance(v, bool | str):
            out[k] = v
        elif isinstance(v, int | np.integer):
            out[k] = int(v)
        elif isinstance(v, float | np.floating):
            out[k] = float(v)
        elif isinstance(v, list | tuple) and all(isinstance(x, int | float) for x in v):
            from pxr import Vt

            out[k] = Vt.DoubleArray([float(x) for x in v])
        elif v is not None:
            out[k] = str(v)
    return out


def write_usd(
    path: str | Path,
    skeleton: Skeleton,
    clips: Sequence[SkelClip],
    *,
    default_clip: str | None = None,
    recording: Recording | None = None,
    fps: float = DEFAULT_FPS,
    geometry: bool = True,
    comment: str = "",
) -> dict[str, Any]:
    """Write the stage (format from the suffix: .usda text, .usdc/.usd binary) atomically and
    return a summary. `default_clip` (default: the first) is the bound animation and the
    default variant; the stage's time range is that clip's plus the recording's."""
    from pxr import Gf, Kind, Sdf, Usd, UsdGeom, UsdSkel, Vt

    path = Path(path)
    if path.suffix not in (".usda", ".usdc", ".usd"):
        raise UsdExportError(f"unknown USD file type {path.suffix!r}",
                             hint="use .usda (text) or .usdc / .usd (binary)")
    if not clips:
        raise UsdExportError("nothing to export: no animation clips")
    names = [c.name for c in clips]
    if len(set(names)) != len(names) or not all(Sdf.Path.IsValidIdentifier(n) for n in names):
        raise UsdExportError(f"clip names must be unique USD identifiers, got {names}")
    default = default_clip or names[0]
    if default not in names:
        raise UsdExportError(f"default clip {default!r} is not one of {names}")
    n = len(skeleton.bones)
    for c in clips:
        if c.world.shape != (len(c.time_codes), n, 4, 4):
            raise UsdExportError(f"clip {c.name}: transforms of shape {c.world.shape}")

    # build in memory, then write the layer's text/binary atomically
    tmp_layer = Sdf.Layer.CreateAnonymous(path.suffix)
    stage = Usd.Stage.Open(tmp_layer)
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, UsdGeom.LinearUnits.meters)
    stage.SetTimeCodesPerSecond(fps)
    stage.SetFramesPerSecond(fps)

    root = UsdSkel.Root.Define(stage, ROOT_PRIM)
    stage.SetDefaultPrim(root.GetPrim())
    Usd.ModelAPI(root.GetPrim()).SetKind(Kind.Tokens.component)
    skel = UsdSkel.Skeleton.Define(stage, SKELETON_PRIM)
    joints = joint_paths(skeleton)
    skel.CreateJointsAttr(Vt.TokenArray(joints))
    skel.CreateJointNamesAttr(Vt.TokenArray([b.name for b in skeleton.bones]))
    rest_world = Kinematics(skeleton).rest_pose().matrices()
    skel.CreateBindTransformsAttr(_gf_matrices(rest_world))
    skel.CreateRestTransformsAttr(_gf_matrices(local_transforms(skeleton, rest_world)))
    skel_binding = UsdSkel.BindingAPI.Apply(skel.GetPrim())

    UsdGeom.Scope.Define(stage, ANIMATIONS_PRIM)
    for c in clips:
        anim = UsdSkel.Animation.Define(stage, f"{ANIMATIONS_PRIM}/{c.name}")
        anim.CreateJointsAttr(Vt.TokenArray(joints))
        local = local_transforms(skeleton, c.world)
        quats = _quaternions(local[..., :3, :3]).astype(np.float32)
        trans = local[..., :3, 3].astype(np.float32)
        scales = Vt.Vec3hArray(n, Gf.Vec3h(1.0, 1.0, 1.0))
        ta, ra, sa = (anim.CreateTranslationsAttr(), anim.CreateRotationsAttr(),
                      anim.CreateScalesAttr())
        for k, code in enumerate(c.time_codes):
            tc = Usd.TimeCode(float(code))
            ta.Set(Vt.Vec3fArray.FromNumpy(trans[k]), tc)
            ra.Set(Vt.QuatfArray.FromNumpy(quats[k]), tc)
            sa.Set(scales, tc)
        anim.GetPrim().SetCustomData(_custom({
            **c.info, "startTimeCode": c.start, "endTimeCode": c.end,
            "samples": len(c.time_codes)}))
        for key, values in c.channels.items():
            text = isinstance(values, list) and values and isinstance(values[0], str)
            attr = anim.GetPrim().CreateAttribute(
                f"muybridge:{key}", Sdf.ValueTypeNames.Token if text
                else Sdf.ValueTypeNames.Double, custom=True)
            for k, code in enumerate(c.time_codes):
                attr.Set(values[k] if text else float(values[k]), Usd.TimeCode(float(code)))

    # the bound animation, switchable through the variant set
    vset = root.GetPrim().GetVariantSets().AddVariantSet(VARIANT_SET)
    for c in clips:
        vset.AddVariant(c.name)
        vset.SetVariantSelection(c.name)
        with vset.GetVariantEditContext():
            skel_binding.CreateAnimationSourceRel().SetTargets(
                [Sdf.Path(f"{ANIMATIONS_PRIM}/{c.name}")])
    vset.SetVariantSelection(default)

    n_points = n_faces = 0
    if geometry:
        n_points, n_faces = _write_body(stage, skeleton, rest_world)

    end = next(c for c in clips if c.name == default).end
    if recording is not None:
        end = max(end, _write_recording(stage, skeleton, recording, fps))
    stage.SetStartTimeCode(0.0)
    stage.SetEndTimeCode(end)
    tmp_layer.documentation = comment or "Muybridge horse (UsdSkel), see usd/README.md"
    text = tmp_layer.ExportToString() if path.suffix == ".usda" else None
    if text is not None:
        write_bytes_atomic(path, text.encode("utf-8"))
    else:
        tmp = path.with_name(f".{path.name}.tmp{path.suffix}")
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp_layer.Export(str(tmp))
        write_bytes_atomic(path, tmp.read_bytes())
        tmp.unlink()
    return {
        "out": str(path), "bytes": path.stat().st_size, "joints": n, "fps": fps,
        "default": default, "start_time_code": 0.0, "end_time_code": end,
        "clips": [{"name": c.name, "samples": len(c.time_codes), "start": c.start,
                   "end": c.end, **{k: v for k, v in c.info.items()
                                    if isinstance(v, str | int | float | bool)}}
                  for c in clips],
        "mesh": {"points": n_points, "faces": n_faces} if geometry else None,
        "recording": None if recording is None else {
            "source": recording.source, "bodies": len(recording.body_names),
            "duration_s": float(recording.times[-1] - recording.times[0])},
    }


def _write_body(stage: Any, skeleton: Skeleton, rest_world: np.ndarray) -> tuple[int, int]:
    """The smooth skinned body (`muybridge.body`) at the bind pose, up to 4 joints a vertex,
    with a UsdPreviewSurface whose diffuse colour reads the coat (displayColor primvar), so
    Blender and usdview render it coloured."""
    from pxr import Gf, Sdf, UsdGeom, UsdShade, UsdSkel, Vt

    body = cached_body(skeleton)
    pts = body.vertices
    mesh = UsdGeom.Mesh.Define(stage, BODY_PRIM)
    mesh.CreatePointsAttr(Vt.Vec3fArray.FromNumpy(pts.astype(np.float32)))
    mesh.CreateFaceVertexCountsAttr(Vt.IntArray([3] * len(body.faces)))
    mesh.CreateFaceVertexIndicesAttr(Vt.IntArray(body.faces.reshape(-1).tolist()))
    mesh.CreateNormalsAttr(Vt.Vec3fArray.FromNumpy(body.normals.astype(np.float32)))
    mesh.SetNormalsInterpolation(UsdGeom.Tokens.vertex)
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    mesh.CreateOrientationAttr(UsdGeom.Tokens.rightHanded)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    mesh.CreateExtentAttr(Vt.Vec3fArray([Gf.Vec3f(*lo.tolist()), Gf.Vec3f(*hi.tolist())]))
    # the coat: linear RGB per vertex, as displayColor is
    colour = mesh.CreateDisplayColorPrimvar(UsdGeom.Tokens.vertex)
    colour.Set(Vt.Vec3fArray.FromNumpy(body.colours.astype(np.float32)))
    UsdGeom.PrimvarsAPI(mesh).CreatePrimvar(
        "st", Sdf.ValueTypeNames.TexCoord2fArray, UsdGeom.Tokens.vertex).Set(
        Vt.Vec2fArray.FromNumpy(body.uvs.astype(np.float32)))
    binding = UsdSkel.BindingAPI.Apply(mesh.GetPrim())
    binding.CreateSkeletonRel().SetTargets([Sdf.Path(SKELETON_PRIM)])
    k = body.joints.shape[1]
    binding.CreateJointIndicesPrimvar(False, k).Set(Vt.IntArray(body.joints.reshape(-1).tolist()))
    binding.CreateJointWeightsPrimvar(False, k).Set(
        Vt.FloatArray(body.weights.reshape(-1).astype(np.float32).tolist()))
    binding.CreateGeomBindTransformAttr(Gf.Matrix4d(1.0))
    # the material: a rough, non-metallic surface coloured by the primvar
    material = UsdShade.Material.Define(stage, MATERIAL_PRIM)
    shader = UsdShade.Shader.Define(stage, f"{MATERIAL_PRIM}/PreviewSurface")
    shader.CreateIdAttr("UsdPreviewSurface")
    reader = UsdShade.Shader.Define(stage, f"{MATERIAL_PRIM}/CoatColour")
    reader.CreateIdAttr("UsdPrimvarReader_float3")
    reader.CreateInput("varname", Sdf.ValueTypeNames.String).Set("displayColor")
    reader.CreateOutput("result", Sdf.ValueTypeNames.Float3)
    shader.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).ConnectToSource(
        reader.ConnectableAPI(), "result")
    shader.CreateInput("roughness", Sdf.ValueTypeNames.Float).Set(0.8)
    shader.CreateInput("metallic", Sdf.ValueTypeNames.Float).Set(0.0)
    material.CreateSurfaceOutput().ConnectToSource(shader.ConnectableAPI(), "surface")
    UsdShade.MaterialBindingAPI.Apply(mesh.GetPrim()).Bind(material)
    return len(pts), len(body.faces)


def _write_recording(stage: Any, skeleton: Skeleton, rec: Recording, fps: float) -> float:
    """Animated rigid Xforms, one per body; returns the last time code."""
    from pxr import Gf, Usd, UsdGeom, Vt

    codes, tf = resample_recording(rec, fps)
    top = UsdGeom.Xform.Define(stage, RECORDING_PRIM)
    top.AddTranslateOp().Set(Gf.Vec3d(*RECORDING_OFFSET))
    top.GetPrim().SetCustomData(_custom({
        "source": rec.source, "duration_s": float(rec.times[-1] - rec.times[0]),
        "recorded_samples": len(rec.times), "note": "physics recording, rigid bodies; "
        f"offset {RECORDING_OFFSET} m from the kinematic horse"}))
    for i, name in enumerate(rec.body_names):
        x = UsdGeom.Xform.Define(stage, f"{RECORDING_PRIM}/{name}")
        op = x.AddTransformOp()
        for k, code in enumerate(codes):
            op.Set(_gf_matrix(tf[k, i]), Usd.TimeCode(float(code)))
        pts, faces = bone_mesh(skeleton, name)
        mesh = UsdGeom.Mesh.Define(stage, f"{RECORDING_PRIM}/{name}/geom")
        mesh.CreatePointsAttr(Vt.Vec3fArray.FromNumpy(pts.astype(np.float32)))
        mesh.CreateFaceVertexCountsAttr(Vt.IntArray([len(f) for f in faces]))
        mesh.CreateFaceVertexIndicesAttr(Vt.IntArray([k for f in faces for k in f]))
        mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        mesh.CreateExtentAttr(Vt.Vec3fArray([Gf.Vec3f(*lo.tolist()), Gf.Vec3f(*hi.tolist())]))
        mesh.CreateDisplayColorPrimvar(UsdGeom.Tokens.constant).Set(
            Vt.Vec3fArray([Gf.Vec3f(*_colour(skeleton, name))]))
    return float(codes[-1])


# -------------------------------------------------------------------------- validation


@dataclass
class UsdCheck:
    errors: list[str]
    warnings: list[str]
    checker: str  # which structural checker ran

    @property
    def ok(self) -> bool:
        return not self.errors


def check_usd(path: str | Path) -> UsdCheck:
    """Structural checks (pxr's ComplianceChecker where usd-core still ships it, else its
    successor, every registered UsdValidation validator) plus what both miss: each
    SkelAnimation's translations, rotations and scales authored with the same time samples
    and the joint count, bind transforms for every joint and none mirrored, unique leaf
    joint names, normalised joint weights in range."""
    from pxr import Usd, UsdGeom, UsdSkel, UsdUtils

    path = Path(path)
    errors: list[str] = []
    warnings: list[str] = []
    if hasattr(UsdUtils, "ComplianceChecker"):  # usd-core < 26
        checker = UsdUtils.ComplianceChecker(skipVariants=False)
        checker.CheckCompliance(str(path))
        errors += list(checker.GetErrors()) + list(checker.GetFailedChecks())
        warnings += list(checker.GetWarnings())
        name = "UsdUtils.ComplianceChecker"
    else:
        from pxr import UsdValidation

        stage = Usd.Stage.Open(str(path))
        ctx = UsdValidation.ValidationContext(
            UsdValidation.ValidationRegistry().GetOrLoadAllValidators())
        for e in ctx.Validate(stage):
            text = f"{e.GetValidator().GetMetadata().name}: {e.GetMessage()}"
            (errors if e.GetType() == UsdValidation.ValidationErrorType.Error
             else warnings).append(text)
        name = "UsdValidation (all registered validators)"

    stage = Usd.Stage.Open(str(path))
    if not stage.GetDefaultPrim():
        errors.append("no defaultPrim")
    if not stage.HasAuthoredTimeCodeRange():
        errors.append("no startTimeCode/endTimeCode")
    if UsdGeom.GetStageUpAxis(stage) not in ("Y", "Z"):
        errors.append("no upAxis")
    for prim in stage.Traverse():
        if prim.IsA(UsdSkel.Animation):
            errors += _check_animation(UsdSkel.Animation(prim))
        elif prim.IsA(UsdSkel.Skeleton):
            errors += _check_skeleton(UsdSkel.Skeleton(prim))
        elif prim.HasAPI(UsdSkel.BindingAPI) and prim.IsA(UsdGeom.Mesh):
            errors += _check_skinning(prim)
    return UsdCheck(errors, warnings, name)


def _check_animation(anim: Any) -> list[str]:
    where = anim.GetPrim().GetPath()
    joints = anim.GetJointsAttr().Get() or []
    attrs = {"translations": anim.GetTranslationsAttr(), "rotations": anim.GetRotationsAttr(),
             "scales": anim.GetScalesAttr()}
    samples = {k: a.GetTimeSamples() if a.HasAuthoredValue() else None
               for k, a in attrs.items()}
    out = [f"{where}: {k} not authored" for k, s in samples.items() if s is None]
    if out:
        return out
    if len({tuple(s) for s in samples.values()}) != 1:  # type: ignore[arg-type]
        out.append(f"{where}: translations, rotations and scales have different time "
                   f"samples ({', '.join(f'{k} {len(s)}' for k, s in samples.items())})")
    for k, a in attrs.items():
        for t in samples[k]:  # type: ignore[union-attr]
            if len(a.Get(t)) != len(joints):
                out.append(f"{where}: {k} at {t} has {len(a.Get(t))} values for "
                           f"{len(joints)} joints")
                break
    return out


def _check_skeleton(skel: Any) -> list[str]:
    where = skel.GetPrim().GetPath()
    joints = list(skel.GetJointsAttr().Get() or [])
    out = []
    leaves = [j.split("/")[-1] for j in joints]
    if len(set(leaves)) != len(leaves):
        out.append(f"{where}: leaf joint names are not unique")
    bind = skel.GetBindTransformsAttr().Get()
    if bind is None or len(bind) != len(joints):
        out.append(f"{where}: bindTransforms missing or not one per joint")
    else:
        dets = [m.ExtractRotationMatrix().GetDeterminant() for m in bind]
        if min(dets) <= 0:
            out.append(f"{where}: mirrored (negative determinant) bind transforms")
    from pxr import UsdSkel

    if not UsdSkel.BindingAPI(skel.GetPrim()).GetAnimationSource():
        out.append(f"{where}: no skel:animationSource")
    return out


def _check_skinning(prim: Any) -> list[str]:
    from pxr import UsdSkel

    where = prim.GetPath()
    b = UsdSkel.BindingAPI(prim)
    idx = np.asarray(b.GetJointIndicesPrimvar().Get() or [])
    w = np.asarray(b.GetJointWeightsPrimvar().Get() or [])
    size = b.GetJointIndicesPrimvar().GetElementSize()
    out = []
    if idx.shape != w.shape or idx.size == 0:
        return [f"{where}: jointIndices and jointWeights missing or of different sizes"]
    skel = b.GetSkeleton()
    n = len(skel.GetJointsAttr().Get()) if skel else 0
    if idx.min() < 0 or idx.max() >= n:
        out.append(f"{where}: joint indices outside 0..{n - 1}")
    sums = w.reshape(-1, size).sum(axis=1)
    if np.abs(sums - 1).max() > 1e-5:
        out.append(f"{where}: joint weights not normalised (sums {sums.min():.3g}-"
                   f"{sums.max():.3g})")
    return out


# ---- reading a stage back for the realism measure -----------------------------------------

def usd_hoof_track(path: str | Path, clip: str | None = None,
                   skeleton: Skeleton | None = None) -> dict[str, Any]:
    """Per time code of the stage's `clip` (default: its `plan` animation, else its
    `session` one): root transforms (T, 4, 4), sole centres (T, 4, 3)
    of the hoof boxes, the height of the lowest skinned mesh vertex of each hoof (T, 4), the
    KGTS's contact flags and labels (the clip's `muybridge:contact_LIMB`, `gait`,
    `transition` channels); time in seconds (`realism.read_usd_track`)."""
    from pxr import Usd, UsdSkel

    path = Path(path)
    skeleton = skeleton or load_skeleton(DEFAULT_MODEL)
    stage = Usd.Stage.Open(str(path))
    if stage is None:
        raise UsdExportError("cannot open the stage", file=path)
    if clip is None:
        has_plan = UsdSkel.Animation.Get(stage, f"{ANIMATIONS_PRIM}/plan")
        clip = "plan" if has_plan else "session"
    anim = UsdSkel.Animation.Get(stage, f"{ANIMATIONS_PRIM}/{clip}")
    if not anim:
        raise UsdExportError(f"the stage has no {clip!r} animation", file=path,
                             hint="export it with --plan or --session")
    codes = np.array(anim.GetTranslationsAttr().GetTimeSamples(), dtype=float)
    fps = stage.GetTimeCodesPerSecond()
    joints = [str(j) for j in anim.GetJointsAttr().Get()]
    order = [joints.index(p) for p in joint_paths(skeleton)]
    parent = parent_indices(skeleton)
    T, n = len(codes), len(skeleton.bones)
    world = np.zeros((T, n, 4, 4))
    for k, code in enumerate(codes):
        tc = Usd.TimeCode(float(code))
        tr = np.asarray(anim.GetTranslationsAttr().Get(tc), dtype=float)[order]
        q = np.asarray([[r.GetImaginary()[0], r.GetImaginary()[1], r.GetImaginary()[2],
                         r.GetReal()] for r in anim.GetRotationsAttr().Get(tc)])[order]
        local = np.zeros((n, 4, 4))
        local[:, :3, :3] = _rotation_matrices(q)
        local[:, :3, 3] = tr
        local[:, 3, 3] = 1.0
        for i in range(n):
            world[k, i] = local[i] if parent[i] < 0 else world[k, parent[i]] @ local[i]
    sole, _ = hoof_points(skeleton, world)
    height = _lowest_hoof_vertices(stage, skeleton, world)
    prim = anim.GetPrim()

    def channel(name: str) -> list[Any]:
        attr = prim.GetAttribute(f"muybridge:{name}")
        if not attr:
            raise UsdExportError(f"the {clip!r} animation has no muybridge:{name} channel",
                                 file=path, hint="export it again with this muybridge")
        return [attr.Get(Usd.TimeCode(float(c))) for c in codes]

    contact = np.stack([np.asarray(channel(f"contact_{limb}"), float) > 0.5
                        for limb in LIMBS], axis=1)
    gaits, trans = channel("gait"), channel("transition")
    label = [str(t) if t else str(g) for g, t in zip(gaits, trans, strict=True)]
    return {"time": codes / fps, "root": world[:, 0].copy(), "sole": sole, "height": height,
            "contact": contact, "label": label}


def _rotation_matrices(q: np.ndarray) -> np.ndarray:
    """Unit quaternions (n, 4) x y z w -> (n, 3, 3)."""
    x, y, z, w = (q[:, i] for i in range(4))
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)],
        axis=1)


def _lowest_hoof_vertices(stage: Any, skeleton: Skeleton, world: np.ndarray) -> np.ndarray:
    """Per time and hoof, the lowest point of the body mesh's vertices that the hoof joint
    moves most (linear blend skinning as UsdSkel defines it)."""
    from pxr import UsdGeom, UsdSkel

    mesh = UsdGeom.Mesh.Get(stage, BODY_PRIM)
    binding = UsdSkel.BindingAPI(mesh.GetPrim())
    pts = np.asarray(mesh.GetPointsAttr().Get(), dtype=float)
    idx_pv, w_pv = binding.GetJointIndicesPrimvar(), binding.GetJointWeightsPrimvar()
    size = idx_pv.GetElementSize()
    idx = np.asarray(idx_pv.Get(), dtype=int).reshape(-1, size)
    wts = np.asarray(w_pv.Get(), dtype=float).reshape(-1, size)
    skel = UsdSkel.Skeleton.Get(stage, SKELETON_PRIM)
    bind = np.swapaxes(np.asarray(skel.GetBindTransformsAttr().Get(), dtype=float), -1, -2)
    geom = np.asarray(binding.GetGeomBindTransformAttr().Get(), dtype=float).T
    p = np.c_[pts, np.ones(len(pts))] @ geom.T  # bind-space points
    inv_bind = np.linalg.inv(bind)
    out = np.zeros((world.shape[0], 4))
    for k, limb in enumerate(LIMBS):
        j = skeleton.bone_index(skeleton.role_bone(limb, "hoof").name)
        mine = idx[np.arange(len(idx)), np.argmax(wts, axis=1)] == j
        if not mine.any():
            raise UsdExportError(f"no mesh vertex follows the {limb} hoof")
        pi, ii, wi = p[mine], idx[mine], wts[mine]
        for t in range(world.shape[0]):
            M = world[t] @ inv_bind  # (n, 4, 4) skinning matrices
            moved = np.einsum("vkij,vj,vk->vi", M[ii], pi, wi)
            out[t, k] = moved[:, 2].min()
    return out
