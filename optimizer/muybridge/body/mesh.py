"""The skinned body mesh: the implicit surface of `body.shape` meshed by marching cubes
(scikit-image), with outward normals from the distance field's gradient, UVs, a coat colour
per vertex and linear-blend skinning weights (at most 4 bones a vertex, normalised).

Skinning: a vertex's weight for a bone falls off with how much further it is from that bone's
primitives than from the nearest bone's: exp(-(d_bone - d_min) / falloff), cut at 4 falloffs
and at the 4 largest, and only for the nearest bone and its parent and children. Deep inside
one primitive a vertex follows its bone rigidly; in a blend (the elbow, the stifle, the neck's
base) it moves with both sides.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import MuybridgeError
from ..model.kinematics import Kinematics
from ..model.skeleton import Skeleton
from .shape import REFERENCE_WITHERS, REGIONS, body_distance, body_primitives

#: sRGB colours of the coat regions (coat, points, hoof, eye, muzzle), by coat name
COATS: dict[str, dict[str, tuple[float, float, float]]] = {
    "bay": {"coat": (0.52, 0.28, 0.13), "points": (0.06, 0.05, 0.045),
            "hoof": (0.16, 0.15, 0.14), "eye": (0.02, 0.02, 0.02),
            "muzzle": (0.12, 0.08, 0.06)},
    "chestnut": {"coat": (0.62, 0.32, 0.14), "points": (0.55, 0.27, 0.11),
                 "hoof": (0.33, 0.29, 0.25), "eye": (0.02, 0.02, 0.02),
                 "muzzle": (0.35, 0.2, 0.12)},
    "black": {"coat": (0.07, 0.06, 0.06), "points": (0.04, 0.04, 0.04),
              "hoof": (0.12, 0.12, 0.12), "eye": (0.02, 0.02, 0.02),
              "muzzle": (0.1, 0.08, 0.07)},
    "grey": {"coat": (0.72, 0.72, 0.7), "points": (0.45, 0.45, 0.44),
             "hoof": (0.2, 0.2, 0.2), "eye": (0.02, 0.02, 0.02),
             "muzzle": (0.25, 0.24, 0.24)},
}
MAX_TRIANGLES = 30000
INFLUENCES = 4


class BodyError(MuybridgeError):
    pass


@dataclass
class BodyMesh:
    """A triangle mesh at the skeleton's standing pose (world: x forward, y left, z up, m)."""

    vertices: np.ndarray  # (V, 3)
    normals: np.ndarray  # (V, 3) unit, outward
    uvs: np.ndarray  # (V, 2)
    colours: np.ndarray  # (V, 3) linear RGB
    regions: np.ndarray  # (V,) index into REGIONS
    joints: np.ndarray  # (V, 4) bone indices
    weights: np.ndarray  # (V, 4) summing to 1
    faces: np.ndarray  # (F, 3) counter-clockwise seen from outside
    coat: str

    def volume(self, vertices: np.ndarray | None = None) -> float:
        """Enclosed volume (m^3) of the mesh (or of the same faces at other vertices)."""
        v = self.vertices if vertices is None else vertices
        a, b, c = v[self.faces[:, 0]], v[self.faces[:, 1]], v[self.faces[:, 2]]
        return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)

    def skinned(self, bind: np.ndarray, pose: np.ndarray) -> np.ndarray:
        """Vertices under linear-blend skinning: bone transforms `pose` (n_bones, 4, 4) against
        the bind (standing) transforms `bind`."""
        skin = pose @ np.linalg.inv(bind)  # (n_bones, 4, 4)
        m = np.einsum("vk,vkij->vij", self.weights, skin[self.joints])
        return np.einsum("vij,vj->vi", m[:, :3, :3], self.vertices) + m[:, :3, 3]


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    c = np.asarray(c, dtype=float)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def build_body(skeleton: Skeleton, *, coat: str = "bay", voxel: float | None = None,
               falloff: float | None = None) -> BodyMesh:
    """Mesh the body of `skeleton` (voxel: grid spacing in m, default 1.6 cm at the
    warmblood's size, coarsened until the mesh is within MAX_TRIANGLES)."""
    from skimage.measure import marching_cubes

    if coat not in COATS:
        raise BodyError(f"unknown coat {coat!r}", hint=f"one of {', '.join(COATS)}")
    scale = skeleton.wither_height / REFERENCE_WITHERS
    prims = body_primitives(skeleton)
    lo = np.min([p.bounds()[0] for p in prims], axis=0) - 0.03 * scale
    hi = np.max([p.bounds()[1] for p in prims], axis=0) + 0.03 * scale
    h = (0.016 if voxel is None else voxel) * scale
    for _ in range(8):
        shape = np.ceil((hi - lo) / h).astype(int) + 1
        axes = [lo[k] + h * np.arange(shape[k]) for k in range(3)]
        field = distance_grid(prims, axes)
        verts, faces, _, _ = marching_cubes(field, level=0.0, spacing=(h, h, h))
        if len(faces) <= MAX_TRIANGLES or voxel is not None:
            break
        h *= math.sqrt(len(faces) / MAX_TRIANGLES) * 1.02
    verts = verts + lo
    d, nearest = body_distance(prims, verts)
    # outward normals: the distance field's gradient (central differences)
    e = 0.25 * h
    grad = np.stack([body_distance(prims, verts + e * np.eye(3)[k])[0]
                     - body_distance(prims, verts - e * np.eye(3)[k])[0] for k in range(3)],
                    axis=1)
    normals = grad / np.maximum(np.linalg.norm(grad, axis=1, keepdims=True), 1e-12)
    faces = faces.astype(np.int64)
    # wind every face counter-clockwise seen from outside (its normal along the gradient)
    a, b, c = verts[faces[:, 0]], verts[faces[:, 1]], verts[faces[:, 2]]
    fn = np.cross(b - a, c - a)
    flip = np.einsum("ij,ij->i", fn, normals[faces].mean(axis=1)) < 0
    faces[flip] = faces[flip][:, ::-1]
    regions = np.array([REGIONS.index(prims[k].region) for k in nearest], dtype=np.int32)
    palette = {k: srgb_to_linear(v) for k, v in COATS[coat].items()}
    colours = np.array([palette[REGIONS[r]] for r in range(len(REGIONS))])[regions]
    joints, weights = skin_weights(skeleton, prims, verts,
                                   (0.02 if falloff is None else falloff) * scale)
    # a hoof is horn: rigid on its bone, so the sole is where the hoof box's bottom is
    hoof = regions == REGIONS.index("hoof")
    joints[hoof] = np.array([prims[k].bone for k in nearest[hoof]])[:, None]
    weights[hoof] = [1.0, 0.0, 0.0, 0.0]
    return BodyMesh(verts, normals, cylinder_uvs(verts), colours, regions, joints, weights,
                    faces, coat)


def distance_grid(prims, axes: list[np.ndarray], step: int = 4) -> np.ndarray:
    """The body's distance on the grid `axes` (x, y, z coordinates), exact within a narrow
    band of the surface: first on every `step`-th point, then on the points whose nearest
    coarse value is within 2 coarse spacings of the surface (elsewhere the coarse value: the
    same sign, and marching cubes only looks at the surface)."""
    def at(ix, iy, iz) -> np.ndarray:
        p = np.stack(np.meshgrid(axes[0][ix], axes[1][iy], axes[2][iz], indexing="ij"), -1)
        return body_distance(prims, p)[0]

    n = [len(a) for a in axes]
    coarse_idx = [np.arange(0, k, step) for k in n]
    coarse = at(*coarse_idx)
    h = float(axes[0][1] - axes[0][0])
    nearest = [np.minimum((np.arange(k) + step // 2) // step, len(c) - 1)
               for k, c in zip(n, coarse_idx)]
    field = coarse[np.ix_(*nearest)]
    band = np.abs(field) < 2 * step * h
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), -1)[band]
    for k in range(0, len(pts), 200000):
        chunk = pts[k:k + 200000]
        field[tuple(np.nonzero(band)[j][k:k + 200000] for j in range(3))] = \
            body_distance(prims, chunk)[0]
    return field


_CACHE: dict[tuple, BodyMesh] = {}


def cached_body(skeleton: Skeleton, coat: str = "bay") -> BodyMesh:
    """`build_body` at the defaults, once per skeleton and coat in a process (exports of
    several files, and the tests, mesh each body once)."""
    key = (skeleton.name, tuple(skeleton.bones), tuple(skeleton.joints), coat)
    if key not in _CACHE:
        _CACHE[key] = build_body(skeleton, coat=coat)
    return _CACHE[key]


def skin_weights(skeleton: Skeleton, prims, verts: np.ndarray, falloff: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """(joints, weights), (V, 4) each: module doc."""
    nb = len(skeleton.bones)
    per_bone = np.full((len(verts), nb), np.inf)
    for p in prims:
        per_bone[:, p.bone] = np.minimum(per_bone[:, p.bone], p.distance(verts))
    rel = per_bone - per_bone.min(axis=1, keepdims=True)
    # only the nearest bone and its neighbours in the skeleton (parent, children) share a
    # vertex: skin near the chest does not stay with the trunk when the forearm swings
    index = {b.name: i for i, b in enumerate(skeleton.bones)}
    parent = np.array([index.get(b.parent, -1) if b.parent else -1 for b in skeleton.bones])
    near = np.argmin(per_bone, axis=1)
    bones = np.arange(nb)[None, :]
    related = (bones == near[:, None]) | (bones == parent[near][:, None]) | \
        (parent[None, :] == near[:, None])
    w = np.where(related & (rel < 4 * falloff), np.exp(-rel / falloff), 0.0)
    order = np.argsort(-w, axis=1, kind="stable")[:, :INFLUENCES]
    top = np.take_along_axis(w, order, axis=1)
    top = top / top.sum(axis=1, keepdims=True)
    # unused influences: weight 0 on the first bone (glTF wants valid indices)
    joints = np.where(top > 0, order, order[:, :1])
    return joints.astype(np.int32), top


def cylinder_uvs(verts: np.ndarray) -> np.ndarray:
    """u along the body (x), v around it (the angle about the long axis through the mean):
    enough for a coat texture to run along the horse."""
    c = verts.mean(axis=0)
    u = (verts[:, 0] - verts[:, 0].min()) / max(np.ptp(verts[:, 0]), 1e-9)
    v = (np.arctan2(verts[:, 2] - c[2], verts[:, 1] - c[1]) + math.pi) / (2 * math.pi)
    return np.stack([u, v], axis=1)


def bind_transforms(skeleton: Skeleton) -> np.ndarray:
    """The standing pose's bone transforms (n_bones, 4, 4): the mesh's bind pose."""
    return Kinematics(skeleton).rest_pose().matrices()
