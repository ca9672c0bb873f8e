"""The horse's body as an implicit surface: a smooth union of primitives hung on the skeleton's
bones at its standing pose, so that any model file (the warmblood, the VMS foals, the German
shepherd) gets a body that follows its own bone lengths and angles.

Why primitives on bones rather than the model file's boxes and capsules: those are the
thesis's *mass* segments (Table B.1: e.g. a thoracic box 0.29 m wide, leg capsules 3.3 cm in
radius from the shoulder to the hoof), not the outline of a horse. The outline below follows a
warmblood's conformation: the barrel's depth ~45 % of the withers height (girth ~1.9 m at
1.64 m), the scapula and humerus buried in the shoulder muscles so the leg leaves the body at
the elbow and stifle, the neck deep at its base and carried below its crest line (the model's
neck bones run along the crest), tapered limbs with knobbly carpus, hock and fetlocks. Radii
scale with the withers height (so a foal or a dog is the same shape at its size), positions
come from the bones; the hoof keeps the model's hoof box exactly at the ground (its bottom is
the hoof's ground point everywhere in Muybridge, docs/kgts-runtime.md).

A primitive is a round cone (two spheres and the cone tangent to both: an exact distance), an
ellipsoid (the usual bound), or a rounded box; the union is the polynomial smooth minimum with
a blend radius per primitive. Each primitive names its bone (which bone moves it: skinning)
and its coat region (colour).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.kinematics import Kinematics
from ..model.skeleton import LIMBS, Box, Skeleton

#: withers height of the warmblood of Table B.1 (m): the sizes below are for it
REFERENCE_WITHERS = 1.6358

REGIONS = ("coat", "points", "hoof", "eye", "muzzle")


@dataclass(frozen=True)
class Primitive:
    bone: int  # index into skeleton.bones
    region: str  # one of REGIONS
    kind: str  # "cone" | "ellipsoid" | "box"
    a: np.ndarray  # cone: first centre; ellipsoid / box: centre (world, standing pose)
    b: np.ndarray  # cone: second centre; ellipsoid: semi-axes along `frame`; box: half-sizes
    ra: float = 0.0  # cone radii; box: rounding
    rb: float = 0.0
    frame: np.ndarray | None = None  # ellipsoid / box axes (rows), world
    blend: float = 0.03  # smooth-union radius with what came before

    def distance(self, p: np.ndarray) -> np.ndarray:
        """Signed distance (negative inside) at points p (..., 3)."""
        if self.kind == "cone":
            return _round_cone(p, self.a, self.b, self.ra, self.rb)
        local = (p - self.a) @ (np.eye(3) if self.frame is None else self.frame).T
        if self.kind == "ellipsoid":
            r = self.b
            k0 = np.linalg.norm(local / r, axis=-1)
            k1 = np.linalg.norm(local / (r * r), axis=-1)
            return k0 * (k0 - 1.0) / np.maximum(k1, 1e-12)
        q = np.abs(local) - self.b + self.ra
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
        return outside + np.minimum(q.max(axis=-1), 0.0) - self.ra

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        if self.kind == "cone":
            r = max(self.ra, self.rb)
            return np.minimum(self.a, self.b) - r, np.maximum(self.a, self.b) + r
        r = float(np.linalg.norm(self.b))
        return self.a - r, self.a + r


def _round_cone(p: np.ndarray, a: np.ndarray, b: np.ndarray, ra: float, rb: float
                ) -> np.ndarray:
    """Exact distance to the round cone between spheres (a, ra) and (b, rb) (I. Quilez)."""
    ba = b - a
    l2 = float(ba @ ba)
    rr = ra - rb
    a2 = l2 - rr * rr
    il2 = 1.0 / l2
    pa = p - a
    y = pa @ ba
    z = y - l2
    xv = pa * l2 - y[..., None] * ba
    x2 = np.einsum("...i,...i->...", xv, xv)
    y2 = y * y * l2
    z2 = z * z * l2
    k = np.sign(rr) * rr * rr * x2
    d_cone = (np.sqrt(x2 * a2 * il2) + y * rr) * il2 - ra
    d_a = np.sqrt(x2 + y2) * il2 - ra
    d_b = np.sqrt(x2 + z2) * il2 - rb
    return np.where(np.sign(z) * a2 * z2 > k, d_b, np.where(np.sign(y) * a2 * y2 < k, d_a,
                                                            d_cone))


def smooth_min(a: np.ndarray, b: np.ndarray, k: float) -> np.ndarray:
    """Polynomial smooth minimum: min(a, b) rounded over a blend of width k."""
    if k <= 0:
        return np.minimum(a, b)
    h = np.maximum(k - np.abs(a - b), 0.0) / k
    return np.minimum(a, b) - h * h * k * 0.25


class _Bones:
    """World points on the standing skeleton's bones: P(bone, t, v, y) is t of the way along
    the bone plus v along its sagittal normal (the bone's direction turned -90 degrees in the
    x-z plane: caudal for a hanging limb bone, ventral for the neck) and y to the left, v and
    y in metres at the warmblood's size (times `scale`)."""

    def __init__(self, skeleton: Skeleton, scale: float) -> None:
        self.sk = skeleton
        self.scale = scale
        m = Kinematics(skeleton).rest_pose().matrices()
        self.rot = m[:, :3, :3]
        self.origin = m[:, :3, 3]

    def index(self, name: str) -> int:
        return self.sk.bone_index(name)

    def direction(self, name: str) -> np.ndarray:
        i = self.index(name)
        return self.rot[i] @ np.asarray(self.sk.bones[i].axis, dtype=float)

    def P(self, name: str, t: float, v: float = 0.0, y: float = 0.0) -> np.ndarray:
        i = self.index(name)
        d = self.direction(name)
        n = np.array([d[2], 0.0, -d[0]])
        return (self.origin[i] + t * self.sk.bones[i].length * d
                + self.scale * (v * n + np.array([0.0, y, 0.0])))


def body_primitives(skeleton: Skeleton) -> list[Primitive]:
    """The body of `skeleton` (module doc): primitives in union order."""
    s = skeleton.wither_height / REFERENCE_WITHERS
    B = _Bones(skeleton, s)
    out: list[Primitive] = []

    def cone(bone: str, a, b, ra: float, rb: float, region: str = "coat",
             blend: float = 0.03) -> None:
        out.append(Primitive(B.index(bone), region, "cone", np.asarray(a, float),
                             np.asarray(b, float), ra * s, rb * s, blend=blend * s))

    def ellipsoid(bone: str, centre, semi, region: str = "coat", blend: float = 0.05,
                  frame=None) -> None:
        out.append(Primitive(B.index(bone), region, "ellipsoid", np.asarray(centre, float),
                             np.asarray(semi, float) * s, frame=frame, blend=blend * s))

    # trunk: barrel, withers, chest, loins (thoracic); croup and quarters (sacral)
    th = skeleton.bones[0]
    o = B.origin[0]
    L = th.length
    ellipsoid(th.name, o + [0.04 * L, 0, -0.09 * s], [0.50 * L, 0.27, 0.35], blend=0.0)
    ellipsoid(th.name, o + [0.34 * L, 0, 0.16 * s], [0.24 * L, 0.12, 0.16])
    ellipsoid(th.name, o + [0.47 * L, 0, -0.2 * s], [0.17 * L, 0.25, 0.3], blend=0.1)
    cone(th.name, o + [0.1 * L, 0, 0.12 * s], o + [-0.5 * L, 0, 0.09 * s], 0.17, 0.2,
         blend=0.08)
    sac = next(b for b in skeleton.bones if b.role == "sacral")
    ellipsoid(sac.name, B.P(sac.name, 0.55, 0, 0) + [0, 0, -0.05 * s], [0.34, 0.27, 0.29],
              blend=0.08)
    ellipsoid(sac.name, B.P(sac.name, 1.0) + [0.02 * s, 0, -0.2 * s], [0.13, 0.22, 0.27],
              blend=0.06)

    # neck and head (the neck bones run along the crest: the neck hangs below them)
    nb = [b.name for b in skeleton.bones if b.part == "neck"]
    if len(nb) == 3:
        prox, dist, head = nb
        cone(prox, B.P(prox, 0.05, 0.2), B.P(prox, 1.0, 0.08), 0.25, 0.13, blend=0.1)
        cone(prox, B.P(prox, -0.05, 0.02), B.P(prox, 1.0, 0.0), 0.1, 0.08)
        cone(dist, B.P(dist, 0.0, 0.06), B.P(dist, 1.0, 0.04), 0.12, 0.1, blend=0.04)
        cone(head, B.P(head, 0.05, 0.04), B.P(head, 0.45, 0.02), 0.1, 0.075, blend=0.04)
        cone(head, B.P(head, 0.45, 0.02), B.P(head, 0.95, 0.03), 0.075, 0.06, blend=0.03)
        ellipsoid(head, B.P(head, 0.2, 0.08), [0.09, 0.07, 0.09], blend=0.04)
        cone(head, B.P(head, 0.93, 0.04), B.P(head, 1.02, 0.05), 0.06, 0.05, "muzzle",
             blend=0.02)
        up = np.array([-0.25, 0.0, 1.0]) / np.hypot(0.25, 1.0)
        for side in (1.0, -1.0):
            base = B.P(head, 0.04, -0.06, 0.045 * side)
            cone(head, base, base + up * 0.14 * s + [0, 0.02 * side * s, 0], 0.028, 0.008,
                 blend=0.015)
            eye = B.P(head, 0.33, -0.02, 0.083 * side)
            out.append(Primitive(B.index(head), "eye", "ellipsoid", eye,
                                 np.array([0.022, 0.016, 0.018]) * s, blend=0.01 * s))
        # mane: a thin ridge above the crest, and the forelock
        for bone, t0, t1 in ((prox, -0.1, 1.0), (dist, 0.0, 1.0)):
            cone(bone, B.P(bone, t0, -0.075), B.P(bone, t1, -0.07), 0.035, 0.03, "points",
                 blend=0.02)
        cone(head, B.P(head, 0.0, -0.07), B.P(head, 0.12, -0.1), 0.03, 0.015, "points",
             blend=0.015)

    # limbs: the upper bones buried in the shoulder and quarters, tapered below
    for limb in LIMBS:
        bones = [b for b in skeleton.bones if b.limb == limb]
        roles = {b.role: b.name for b in bones}
        fore = limb[0] == "F"
        if fore:
            sc, hu, ra_, mc, pa = (roles[r] for r in ("scapula", "humerus", "radius",
                                                       "metacarpus", "pastern"))
            cone(sc, B.P(sc, 0.05), B.P(sc, 0.95), 0.09, 0.1, blend=0.08)
            cone(hu, B.P(hu, 0.0), B.P(hu, 0.9, 0.02), 0.085, 0.07, blend=0.08)
            cone(ra_, B.P(ra_, 0.0, 0.01), B.P(ra_, 0.88), 0.07, 0.042, blend=0.06)
            cone(ra_, B.P(ra_, 0.0, 0.05), B.P(ra_, 0.1, 0.03), 0.04, 0.04, blend=0.04)
            cone(ra_, B.P(ra_, 0.88), B.P(ra_, 1.04), 0.045, 0.042, "points", blend=0.015)
            cone(mc, B.P(mc, 0.05), B.P(mc, 0.92, 0.005), 0.034, 0.032, "points", blend=0.015)
        else:
            fe, ti, mc, pa = (roles[r] for r in ("femur", "tibia", "metatarsus", "pastern"))
            cone(fe, B.P(fe, -0.1, 0.04), B.P(fe, 1.0, 0.02), 0.16, 0.11, blend=0.07)
            cone(ti, B.P(ti, 0.0, 0.02), B.P(ti, 0.85, 0.01), 0.1, 0.05, blend=0.05)
            cone(ti, B.P(ti, 0.05, 0.06), B.P(ti, 0.6, 0.06), 0.07, 0.04, blend=0.04)
            cone(ti, B.P(ti, 0.85), B.P(ti, 1.02, 0.03), 0.05, 0.04, blend=0.02)
            cone(ti, B.P(ti, 0.92, 0.07), B.P(ti, 0.98, 0.075), 0.03, 0.03, blend=0.02)
            cone(mc, B.P(mc, 0.06), B.P(mc, 0.92, 0.005), 0.035, 0.032, "points", blend=0.015)
        cone(pa, B.P(pa, -0.08, 0.01), B.P(pa, 0.15, 0.01), 0.044, 0.04, "points", blend=0.015)
        cone(pa, B.P(pa, 0.15), B.P(pa, 0.95), 0.036, 0.038, "points", blend=0.015)
        # the hoof: the model's hoof box (its bottom is the ground point), wider as a hoof is
        hoof = roles["hoof"]
        i = B.index(hoof)
        g = skeleton.bones[i].geom
        assert isinstance(g, Box)
        centre = B.rot[i] @ np.asarray(g.center) + B.origin[i]
        half = np.array([g.size[0] / 2, max(g.size[1] / 2, 0.055 * s), g.size[2] / 2])
        out.append(Primitive(i, "hoof", "box", centre, half, ra=0.02 * s, frame=B.rot[i].T,
                             blend=0.02 * s))

    # tail: the dock and the hair hanging from the top of the quarters
    root = B.P(sac.name, 1.0) + [0.0, 0, 0.07 * s]
    pts = [root, root + np.array([-0.12, 0, -0.12]) * s, root + np.array([-0.2, 0, -0.45]) * s,
           root + np.array([-0.2, 0, -0.8]) * s]
    radii = [0.05, 0.06, 0.07, 0.035]
    for k in range(3):
        cone(sac.name, pts[k], pts[k + 1], radii[k], radii[k + 1], "points", blend=0.03)
    return out


def body_distance(prims: list[Primitive], p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The body's signed distance at points p (..., 3) and, per point, which primitive is
    nearest (its colour region)."""
    d = prims[0].distance(p)
    nearest = np.zeros(d.shape, dtype=np.int32)
    best = d.copy()
    for k, prim in enumerate(prims[1:], start=1):
        dk = prim.distance(p)
        d = smooth_min(d, dk, prim.blend)
        closer = dk < best
        nearest[closer] = k
        best = np.minimum(best, dk)
    return d, nearest
