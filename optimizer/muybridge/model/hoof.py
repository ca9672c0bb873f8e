"""The hoof's ground point: the hoof bone carries a box whose bottom face is the sole. Its
centre is where the hoof stands; its height above the ground is that of the sole's lowest
corner (a hoof tipping onto its toe is as high as the toe). Used by the realism measure, the
planting runtime and the exports alike."""

from __future__ import annotations

from typing import Protocol

import numpy as np

from ..errors import MuybridgeError
from .skeleton import LIMBS, Box, Skeleton


class HoofError(MuybridgeError):
    """A model whose hoof carries no box."""


class Ground(Protocol):
    """The ground a hoof stands on: its height (m) under world points (x, y)."""

    def height(self, x: np.ndarray, y: np.ndarray) -> np.ndarray: ...


def sole_corners(skeleton: Skeleton, limb: str) -> np.ndarray:
    """The four bottom corners of the limb's hoof box, in the hoof bone's frame (4, 3)."""
    hoof = skeleton.role_bone(limb, "hoof")
    box = hoof.geom
    if not isinstance(box, Box):
        raise HoofError(f"the {limb} hoof has no box to stand on")
    c, s = np.asarray(box.center), np.asarray(box.size) / 2
    return np.array([[c[0] + dx * s[0], c[1] + dy * s[1], c[2] - s[2]]
                     for dx in (-1, 1) for dy in (-1, 1)])


def hoof_points(skeleton: Skeleton, world: np.ndarray, ground: Ground | None = None
                ) -> tuple[np.ndarray, np.ndarray]:
    """(sole centres (n, 4, 3), heights of the lowest sole corner above the ground (n, 4))
    from bone world transforms (n, n_bones, 4, 4). `ground`: anything with `height(x, y)`
    (kgts/terrain.py), the plane z = 0 if None; each corner counts against the ground under
    it."""
    n = world.shape[0]
    centres = np.zeros((n, 4, 3))
    heights = np.zeros((n, 4))
    for k, limb in enumerate(LIMBS):
        T = world[:, skeleton.bone_index(skeleton.role_bone(limb, "hoof").name)]
        corners = sole_corners(skeleton, limb)
        pts = np.einsum("nij,cj->nci", T[:, :3, :3], corners) + T[:, None, :3, 3]
        centres[:, k] = pts.mean(axis=1)
        z = pts[..., 2] if ground is None else pts[..., 2] - ground.height(pts[..., 0],
                                                                           pts[..., 1])
        heights[:, k] = z.min(axis=1)
    return centres, heights


