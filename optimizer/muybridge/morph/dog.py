"""The dog model of the retargeting experiments (thesis §9.1) from `data/dog/sources.toml`.

The dog keeps the horse's structure (segments, bones, joints and their limits, the
INTERSEGMENTJOINT offsets of App. B.1.3), so that horse-dog hybrids are plain linear
interpolations of the two files' numbers (`morph.hybrid`). Its numbers come from the sources
file, where each is marked published (with its source) or approximated (with how); this module
only does the arithmetic the file describes.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import replace
from pathlib import Path
from typing import Any

from .. import DATA_DIR
from ..errors import MuybridgeError
from ..model import DEFAULT_MODEL, ModelFile, parse_model_file
from ..model.allometry import round_bone
from ..model.modelfile import BoneDef

DOG_DIR = DATA_DIR / "dog"
DOG_SOURCES = DOG_DIR / "sources.toml"
DOG_MODEL = DOG_DIR / "german_shepherd.horse"
DOG_KD = DOG_DIR / "german_shepherd.kd"

# Table B.1 / B.1.3 horse masses (kg), the "horse's share" of every segment
_HORSE = parse_model_file  # (read lazily: the base file is the source of truth)


class DogModelError(MuybridgeError):
    """A sources file the dog model cannot be built from."""


def _value(table: dict[str, Any], key: str, where: str) -> float:
    try:
        v = table[key]["value"] if isinstance(table[key], dict) else table[key]
    except KeyError:
        raise DogModelError(f"[{where}] needs {key}", file=DOG_SOURCES) from None
    if not isinstance(v, int | float) or not math.isfinite(v):
        raise DogModelError(f"[{where}] {key} must be a number", file=DOG_SOURCES)
    return float(v)


def load_sources(path: str | Path = DOG_SOURCES) -> dict[str, Any]:
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise DogModelError(f"cannot read dog sources: {exc}", file=p) from None
    for section in ("body", "fore", "hind", "paw", "neck_head"):
        for key, entry in data.get(section, {}).items():
            if not isinstance(entry, dict) or entry.get("kind") not in ("published",
                                                                       "approximated"):
                raise DogModelError(f"[{section}] {key}: every number needs kind = "
                                    "\"published\" or \"approximated\"", file=p)
            if entry["kind"] == "published" and entry.get("source") not in data["sources"]:
                raise DogModelError(f"[{section}] {key}: a published number names one of "
                                    "[sources]", file=p)
            if entry["kind"] == "approximated" and not entry.get("basis"):
                raise DogModelError(f"[{section}] {key}: an approximated number says its "
                                    "basis", file=p)
    return data


def dog_dimensions(src: dict[str, Any]) -> dict[str, Any]:
    """Every length, angle and mass of the dog, from the sources (module doc)."""
    body, fore, hind, paw, nh = (src[k] for k in ("body", "fore", "hind", "paw", "neck_head"))
    humerus = _value(fore, "humerus", "fore")
    foreleg = humerus / _value(fore, "humerus_fraction", "fore")
    scapula = _value(fore, "scapula_fraction", "fore") * foreleg
    radius = _value(fore, "radius_per_humerus", "fore") * humerus
    rest = foreleg - scapula - humerus - radius
    if rest <= 0:
        raise DogModelError("the foreleg fractions leave nothing for metacarpus and digits",
                            file=DOG_SOURCES)
    share = _value(fore, "metacarpus_share", "fore")
    metacarpus, fore_pastern = share * rest, (1 - share) * rest
    femur = _value(hind, "femur_per_humerus", "hind") * humerus
    tibia = _value(hind, "tibia_per_radius", "hind") * radius
    metatarsus = _value(hind, "metatarsus", "hind")
    hind_pastern = _value(hind, "pastern", "hind")
    pad = _value(paw, "pad_height", "paw")
    fa, ha, na = fore["angles"], hind["angles"], nh["angles"]

    def height(parts: list[tuple[float, float]]) -> float:
        return pad + sum(length * math.cos(math.radians(a)) for length, a in parts)

    hip = height([(femur, ha["femur"]), (tibia, ha["tibia"]), (metatarsus, ha["metatarsus"]),
                  (hind_pastern, ha["pastern"])])
    # the sacral box is half as deep as the thoracic one (the horse's 0.2604 : 0.5208) and the
    # hips sit under it (B.1.3 offset -0.5): withers = hip + d/4 + d/2 = hip + 0.75 d with
    # d = chest_depth_per_withers x withers
    k = _value(body, "chest_depth_per_withers", "body")
    withers = hip / (1 - 0.75 * k)
    depth = k * withers
    length = _value(body, "body_length_per_withers", "body") * withers
    neck = _value(nh, "neck_length", "neck_head")
    return {
        "foreleg": foreleg, "hip_height": hip, "withers": withers,
        "lengths": {
            "THORACIC": length * 1.2 / 1.56, "SACRAL": length * 0.36 / 1.56,
            "PROXNECK": neck * 0.35 / 0.57, "DISTNECK": neck * 0.22 / 0.57,
            "HEAD": _value(nh, "head_length", "neck_head"),
            ("FORE", "SCAPULA"): scapula, ("FORE", "HUMERUS"): humerus,
            ("FORE", "RADIUS"): radius, ("FORE", "METACARPUS"): metacarpus,
            ("FORE", "PASTERN"): fore_pastern, ("FORE", "HOOF"): pad,
            ("HIND", "FEMUR"): femur, ("HIND", "TIBIA"): tibia,
            ("HIND", "METATARSUS"): metatarsus, ("HIND", "PASTERN"): hind_pastern,
            ("HIND", "HOOF"): pad,
        },
        "box": {"THORACIC": (_value(body, "chest_width", "body"), depth),
                "SACRAL": (_value(body, "sacral_width", "body"), depth / 2)},
        "angles": {("FORE", r.upper()): float(fa[r]) for r in
                   ("scapula", "humerus", "radius", "metacarpus", "pastern")}
        | {("HIND", r.upper()): float(ha[r]) for r in ("femur", "tibia", "metatarsus",
                                                         "pastern")}
        | {"PROXNECK": float(na["proximal_neck"]), "DISTNECK": float(na["distal_neck"]),
           "HEAD": float(na["head"])},
        "radii": {"PROXNECK": _value(nh, "neck_radius", "neck_head"),
                  "DISTNECK": _value(nh, "neck_radius", "neck_head"),
                  "HEAD": _value(nh, "head_radius", "neck_head")},
        "mass": _value(body, "mass", "body"),
        "paw_fraction": {"FORE": _value(fore, "paw_mass_fraction", "fore"),
                         "HIND": _value(hind, "paw_mass_fraction", "hind")},
    }


def build_dog_model(sources: str | Path = DOG_SOURCES, horse: str | Path = DEFAULT_MODEL,
                    kd_file: str | None = DOG_KD.name) -> ModelFile:
    """The dog model file: the horse file's structure with the dog's numbers."""
    src = load_sources(sources)
    dims = dog_dimensions(src)
    base = parse_model_file(horse)
    horse_mass = sum(b.mass for s in base.segments for b in s.bones)
    scale = dims["mass"] / horse_mass
    segments = []
    for seg in base.segments:
        part = {"FORELIMB": "FORE", "HINDLIMB": "HIND"}.get(seg.limb_type or "")
        bones: list[BoneDef] = []
        if part is not None:
            limb_mass = sum(b.mass for b in seg.bones) * scale
            paw_mass = dims["paw_fraction"][part] * dims["mass"]
            upper = [b for b in seg.bones if b.name not in ("PASTERN", "HOOF")]
            upper_horse = sum(b.mass for b in upper)
            for b in seg.bones:
                if b.name == "PASTERN":
                    mass = 0.6 * paw_mass
                elif b.name == "HOOF":
                    mass = 0.4 * paw_mass
                else:
                    mass = b.mass / upper_horse * (limb_mass - paw_mass)
                key = (part, b.name)
                if b.kind == "HBONE":
                    bones.append(replace(b, mass=mass, height=dims["lengths"][key],
                                         angle=b.angle))
                    continue
                length = dims["lengths"][key]
                # the horse's density of the same bone (sources: limb_radius_rule)
                rho = b.mass / (math.pi * b.radius ** 2 * b.length)  # type: ignore[operator]
                radius = math.sqrt(mass / (math.pi * rho * length))
                bones.append(replace(b, mass=mass, length=length, radius=radius,
                                     angle=dims["angles"][key]))
        elif seg.type == "TRUNK":
            for b in seg.bones:
                width, height = dims["box"][b.name]
                bones.append(replace(b, mass=b.mass * scale, length=dims["lengths"][b.name],
                                     width=width, height=height))
        else:
            for b in seg.bones:
                bones.append(replace(b, mass=b.mass * scale, length=dims["lengths"][b.name],
                                     radius=dims["radii"][b.name],
                                     angle=dims["angles"][b.name]))
        segments.append(replace(seg, bones=tuple(round_bone(b) for b in bones)))
    return replace(base, model="DOG_GERMAN_SHEPHERD", segments=tuple(segments),
                   kd_file=kd_file, path=None)


def dog_header(sources: str | Path = DOG_SOURCES) -> str:
    """The comment block written at the top of the dog model file."""
    src = load_sources(sources)
    lines = [
        "Dog model (German Shepherd-sized) for the retargeting experiments of thesis 9.1.",
        "Written by tools/build_dog_model.py from data/dog/sources.toml: every number there is",
        "marked published (with its source) or approximated (with its basis). The thesis used",
        "Amit et al. 2009 (Vet. J. 182:94-99), whose tables were not reachable here.",
        "Structure, joints and offsets are the horse's (App. B.1.3), so hybrids interpolate.",
        "Sources:",
    ]
    lines += [f"  [{k}] {v}" for k, v in src["sources"].items()]
    return "\n".join(f"# {line}" for line in lines) + "\n"
