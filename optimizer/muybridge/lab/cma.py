"""The Lab's CMA mode (thesis §7.1, the Curve Modifier Application): the motion as piecewise
curves (START / MAX / MIN / WAVE / PLATEAU / END, §6.2.2), played kinematically with the trunk
held at its standing place ("the limb itself does not translate", §7.1.2), scored with the
kinematic CMA score across the gait's Froude range (`fitness.kinematic`) after every edit.

The pose is the skeleton's forward kinematics (the bone frames USD, Godot and the physics
share), joints driven by `model.drive` at the limb phases of the Lab's gait pattern and stride
frequency, so the CMA shows what the same curves do in the game's kinematic runtime.
"""

from __future__ import annotations

import math

import numpy as np

from ..fitness.kinematic import DEFAULT_SETTINGS, KinematicScoreError, cma_score
from ..model.drive import joint_offsets
from ..model.kinematics import Kinematics
from ..model.skeleton import LIMBS, Box
from ..motion.gaitfile import GaitMotion
from ..motion.piecewise import PiecewiseCurve, PiecewiseError, piecewise_features
from ..sim.control import motion_curves
from ..sim.record import matrix_to_quaternion
from .live import LabError, LivePhysics

FEATURE_SAMPLES = 100  # the CMA's 100 values per cycle (§7.1.2)
POSE_SAMPLES = 240  # poses per cycle tabulated for playback (4-5 per frame at 60 fps)


class CmaMode:
    """Piecewise curves of the Lab's motion, their kinematic pose and CMA score."""

    def __init__(self, lab: LivePhysics, limb: str = "FL") -> None:
        self.lab = lab
        self.kin = Kinematics(lab.skeleton)
        self.limb = _limb(limb)
        self.phase = 0.0
        self.time = 0.0
        self.from_motion(lab.gait_motion())
        hooves = [lab.skeleton.bone(f"{limb}_hoof") for limb in LIMBS]
        self._hoof_index = [lab.skeleton.bone_index(b.name) for b in hooves]
        self._sole = []
        for b in hooves:
            assert isinstance(b.geom, Box)
            (cx, cy, cz), (_, _, sz) = b.geom.center, b.geom.size
            self._sole.append(np.array([cx, cy, cz - sz / 2]))
        self._stand_z = [float(self.kin.rest_pose().to_world(lab.skeleton, b.name, s)[0, 2])
                         for b, s in zip(hooves, self._sole, strict=True)]

    def from_motion(self, motion: GaitMotion) -> None:
        """Piecewise curves of `motion` (features at its extrema, `piecewise_features`)."""
        grid = np.arange(FEATURE_SAMPLES) / FEATURE_SAMPLES
        self.curves: dict[str, PiecewiseCurve] = {
            name: c if isinstance(c, PiecewiseCurve) else piecewise_features(c.evaluate(grid))
            for name, c in motion.curves.items()}
        self._refresh()

    def set_limb(self, limb: str) -> None:
        self.limb = _limb(limb)

    def set_curve(self, name: str, text: str) -> None:
        if name not in self.curves:
            raise LabError(f"unknown curve {name!r}",
                           hint=f"curves: {', '.join(self.curves)}")
        try:
            curve = PiecewiseCurve.parse(text)
        except PiecewiseError as exc:
            raise LabError(f"{name}: {exc.message}", hint=exc.hint) from None
        self.curves[name] = curve
        self._refresh()

    def motion(self) -> GaitMotion:
        return GaitMotion("GAIT", "PIECE", self.lab.symmetry, dict(self.curves))

    def score(self) -> dict:
        """The kinematic CMA score of the curves as the Lab's gait (thesis §7.1, §10.2.1)."""
        try:
            s = cma_score(self.lab.settings.gait, self.motion(), skeleton=self.lab.skeleton,
                          settings=DEFAULT_SETTINGS)
        except KinematicScoreError as exc:
            raise LabError(exc.message) from None
        d = s.to_dict()
        return {"score": d["score"] if math.isfinite(d["score"]) else None,
                "valid": d["valid"], "froude": d["froude"], "per_froude": d["per_froude"],
                "duty": d["duty"], "extent": d["extent"], "gait": d["gait"]}

    def state(self) -> dict:
        return {"limb": self.limb,
                "curves": {k: c.to_text() for k, c in self.curves.items()}}

    # ---- the kinematic pose ----------------------------------------------------------
    def advance(self, seconds: float) -> None:
        self.time += seconds
        self.phase += self.lab.stride_frequency * seconds

    def frame(self) -> dict:
        offsets = tuple(self.lab.settings.offsets)
        if self._table is None or self._table[0] != offsets:
            self._table = (offsets, self._poses(np.asarray(offsets)))
        k = int(round((self.phase % 1.0) * POSE_SAMPLES)) % POSE_SAMPLES
        bones, hooves, contact, deg = self._table[1][k]
        limb_phase = np.mod(self.phase - np.asarray(offsets), 1.0)
        return {"v": 1, "type": "frame", "horse": "cma", "t": self.time,
                "phase": [float(x) for x in limb_phase], "bones": bones, "q": deg,
                "q_target": deg, "hooves": hooves, "contact": contact, "heading": 0.0,
                "speed": 0.0, "fallen": False, "invalid": None, "applied": []}

    def _poses(self, offsets: np.ndarray) -> list[tuple[list, list, list, list]]:
        """One cycle of poses at POSE_SAMPLES gait phases: bones, hooves, contact, degrees."""
        sk = self.lab.skeleton
        phase = np.arange(POSE_SAMPLES) / POSE_SAMPLES
        limb_phase = np.mod(phase[:, None] - offsets[None, :], 1.0)
        q = joint_offsets(sk, self._drive, limb_phase, phase)
        m = self.kin.forward(q).matrices()  # (S, n_bones, 4, 4)
        quats = matrix_to_quaternion(m[..., :3, :3])
        bones = np.concatenate([m[..., :3, 3], quats], axis=-1).tolist()
        hoof = m[:, self._hoof_index]  # (S, 4, 4, 4)
        soles = np.einsum("skij,kj->ski", hoof[..., :3, :3], np.asarray(self._sole)) \
            + hoof[..., :3, 3]
        contact = (soles[..., 2] - np.asarray(self._stand_z)
                   <= DEFAULT_SETTINGS.contact_threshold).tolist()
        deg = np.degrees(q[:, self.lab.horse.dof_index]).tolist()
        return list(zip(bones, soles.tolist(), contact, deg, strict=True))

    def _refresh(self) -> None:
        self._drive = {k: v.evaluate for k, v in motion_curves(self.motion()).items()}
        self._table: tuple[tuple[float, ...], list] | None = None


def _limb(limb: str) -> str:
    if limb not in LIMBS:
        raise LabError(f"unknown limb {limb!r}", hint="FL, FR, HL or HR")
    return limb
