"""Horse-dog hybrids for interspecies retargeting (thesis §9.1.1, Fig. 9.1): "each of which is
a linear interpolation between the horse and dog model".

`interpolate_models(source, target, t)` interpolates every number of two model files of the
same structure (segment and bone names and kinds, joints, limits): masses, lengths, radii,
widths, heights, stance angles and INTERSEGMENTJOINT offsets, each (1 - t) x source + t x
target; joints and limits must agree (the hybrid keeps them). `part_fractions` lets each body
part move on its own (the continuous system, §9.1.2, evolves them): keys `body` (trunk, neck
and head), `fore`, `hind`.

`morphology_distance(model, target)` measures how far a model is from the target (§9.1.2:
"how much the current model differs from the target"): the mean over every bone's mass,
length, radius, width and height of |ln(value / target value)|, a size-free measure that is 0
for the target and falls monotonically along a linear hybrid series (not linearly: the
interpolation is linear in the values, the distance is in their ratios).
"""

from __future__ import annotations

import math
from dataclasses import replace

from ..errors import MuybridgeError
from ..model.allometry import round_bone
from ..model.modelfile import BoneDef, JointDef, ModelFile

PARTS = ("body", "fore", "hind")
_NUMBERS = ("mass", "length", "radius", "width", "height", "angle")


class HybridError(MuybridgeError):
    """Two models that cannot be interpolated."""


def _part(seg_type: str, limb_type: str | None) -> str:
    if seg_type == "LIMB":
        return "fore" if limb_type == "FORELIMB" else "hind"
    return "body"


def _lerp(a: float | None, b: float | None, t: float) -> float | None:
    if a is None:
        return None
    return (1 - t) * a + t * b  # type: ignore[operator]


def _check(source: ModelFile, target: ModelFile) -> None:
    def shape(mf: ModelFile):
        return [(s.type, s.name, s.limb_type, s.side, [(b.kind, b.name) for b in s.bones],
                 [(j.name, j.articulation, j.bone1, j.bone2, j.limits) for j in s.joints])
                for s in mf.segments]

    if shape(source) != shape(target):
        raise HybridError("the two models differ in structure (segments, bones, joints or "
                          "limits); hybrids need the same skeleton", file=target.path)
    a = [(j.name, j.segment2, j.limits) for j in source.intersegment_joints]
    b = [(j.name, j.segment2, j.limits) for j in target.intersegment_joints]
    if a != b:
        raise HybridError("the two models join their segments differently", file=target.path)


def interpolate_models(source: ModelFile, target: ModelFile, t: float | None = None, *,
                       part_fractions: dict[str, float] | None = None,
                       name: str | None = None, kd_file: str | None = None) -> ModelFile:
    """The hybrid (1 - t) source + t target (per part with `part_fractions`)."""
    _check(source, target)
    if part_fractions is None:
        if t is None:
            raise ValueError("give t or part_fractions")
        part_fractions = dict.fromkeys(PARTS, float(t))
    for p, v in part_fractions.items():
        if p not in PARTS:
            raise HybridError(f"unknown body part {p!r}", hint=f"one of {', '.join(PARTS)}")
        if not (math.isfinite(v) and 0.0 <= v <= 1.0):
            raise HybridError(f"interpolation fraction of {p} must be in [0, 1], got {v}")
    frac = {p: float(part_fractions.get(p, 0.0)) for p in PARTS}
    segments = []
    for sa, sb in zip(source.segments, target.segments, strict=True):
        f = frac[_part(sa.type, sa.limb_type)]
        bones: list[BoneDef] = []
        for ba, bb in zip(sa.bones, sb.bones, strict=True):
            values = {k: _lerp(getattr(ba, k), getattr(bb, k), f) for k in _NUMBERS
                      if getattr(ba, k) is not None}
            bones.append(round_bone(replace(ba, **values)))
        segments.append(replace(sa, bones=tuple(bones)))
    inter: list[JointDef] = []
    by_name = {s.name: s for s in source.segments}
    for ja, jb in zip(source.intersegment_joints, target.intersegment_joints, strict=True):
        seg = by_name[ja.segment2]  # type: ignore[index]
        f = frac[_part(seg.type, seg.limb_type)]
        offset = tuple(_lerp(x, y, f) for x, y in zip(ja.offset, jb.offset, strict=True))  # type: ignore[arg-type]
        inter.append(replace(ja, offset=offset))  # type: ignore[arg-type]
    label = name or "HYBRID_" + "_".join(f"{p}{frac[p]:.3g}" for p in PARTS)
    return replace(source, model=label, segments=tuple(segments),
                   intersegment_joints=tuple(inter),
                   kd_file=kd_file if kd_file is not None else source.kd_file, path=None)


def _values(mf: ModelFile) -> list[float]:
    out = []
    for s in mf.segments:
        for b in s.bones:
            out += [v for k in ("mass", "length", "radius", "width", "height")
                    if (v := getattr(b, k)) is not None]
    return out


def morphology_distance(model: ModelFile, target: ModelFile) -> float:
    """Mean |ln(value / target value)| over every size number of the bones (module doc)."""
    _check(model, target)
    a, b = _values(model), _values(target)
    return float(sum(abs(math.log(x / y)) for x, y in zip(a, b, strict=True)) / len(a))


def hybrid_series(source: ModelFile, target: ModelFile, k: int) -> list[tuple[float, ModelFile]]:
    """(t, model) for the K hybrids strictly between source and target and the target itself:
    t = 1/(K+1), ..., K/(K+1), 1 (the retargeting sequence after the pure source)."""
    if k < 0:
        raise HybridError("the number of hybrids must be >= 0")
    ts = [(i + 1) / (k + 1) for i in range(k + 1)]
    return [(t, interpolate_models(source, target, t, name=f"HYBRID_{i + 1}_OF_{k}"
                                   if i < k else target.model))
            for i, t in enumerate(ts)]
