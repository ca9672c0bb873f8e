"""The JSON gait library (format "muybridge-gait-library", version 2) for Godot and the Rust
KGTS runtime: `KgtsData` + the skeleton, validated against
`export/schema/gait-library.schema.json` (JSON Schema draft 2020-12) when written and read.

Layout (the schema is the contract; docs/kgts-runtime.md says how the runtime uses each part):
    format, format_version, provenance (generator, thesis, input files with sha256), units,
    gravity, hip_height,
    skeleton: name, frame, rest_root_position, dof_order, bones[] (name, parent, part, limb,
        role, file_name, mass, length, axis, rest_angle_deg, rest_origin, geometry, joint
        {name, articulation, anchor, lateral_sign, dofs[] {name, index, kind, lower_deg,
        upper_deg, locked}}), curve_slots[21] (slot -> bone, joint, DOF, published sign),
    gait_order, gaits.{walk,trot,canter,gallop}: symmetry, froude {lower, upper}, slider,
        phase_offsets_percent {FL FR HL HR}, power_laws, motion {source, block},
        adjuster {source, block}, kinematics {froude, stride_length, ...},
        trunk {source, curves[4] (heave, pitch, roll, tuck: expressions of t)},
    kgts: the runtime settings, planting {enabled, release, descent, iterations, damping,
        angle_scale, reach, clearance, lift} and steering {min_radius, lateral_accel, ramp,
        step, lookahead} (optional: absent in files written before steering, read as the
        defaults of kgts/path.py) included.
Version 2 added the trunk curves and the planting settings (kgts/planting.py); a version 1
file is refused with a message that says to regenerate it.
Motion and adjuster blocks are the gait-file JSON blocks of `muybridge.motion.gaitfile`
(expression text, JSON AST, sum of sinusoids); a gait without an adjuster file carries an
ADJUSTER block of zeros (source null).

Reading checks the schema first (a `LibraryError` names the path inside the document, e.g.
``$.gaits.trot.kinematics.froude[3]``), then what a schema cannot say (curve names and
expression/AST agreement, ascending Froude tables, equal lengths, gait order, slot/DOF
consistency).
"""

from __future__ import annotations

import json
import math
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import MuybridgeError
from ..fileio import read_user_json, write_json_atomic
from ..kgts.data import (
    GAIT_ORDER,
    LIMBS,
    TRUNK_CHANNELS,
    GaitData,
    KgtsData,
    KgtsSettings,
    KinematicsTable,
    Law,
)
from ..kgts.path import SteerSettings
from ..kgts.planting import PlantSettings
from ..model import Kinematics, Skeleton
from ..model.skeleton import PUBLISHED_JOINT, Box, Capsule
from ..motion.bones import curve_names
from ..motion.expr import ExpressionError, parse_expression
from ..motion.gaitfile import (
    ExprCurve,
    GaitFileError,
    GaitMotion,
    gait_blocks_from_json,
    gait_to_json,
)
from ..motion.slots import SLOT_INFO, SLOTS, slot_dofs, zero_adjuster

FORMAT = "muybridge-gait-library"
FORMAT_VERSION = 2
SCHEMA_PATH = Path(__file__).parent / "schema" / "gait-library.schema.json"


def game_library(profile: str = "thesis") -> Path:
    """The game's gait library of a gait profile (`muybridge export godot --profile P`
    writes it; godot_project/game/options.gd PROFILE_LIBRARIES names the same files)."""
    from .. import REPO_ROOT

    data = REPO_ROOT / "godot_project" / "data"
    return data / "horse.gaits.json" if profile == "thesis" else \
        data / "profiles" / f"{profile}.gaits.json"
FRAME = ("world x forward, y to the horse's left, z up, metres, ground z = 0; a bone's frame "
         "sits at its proximal joint; sagittal rotation q > 0 turns about -y (a hanging bone's "
         "distal end swings forward); joint offsets q are from the standing pose")
_PART = {"FL": "fore", "FR": "fore", "HL": "hind", "HR": "hind"}


class LibraryError(MuybridgeError):
    """A gait library that does not validate, or cannot be written."""


@lru_cache(maxsize=1)
def schema() -> dict[str, Any]:
    return json.loads(SCHEMA_PATH.read_text(encoding="utf-8"))


def _vec(v: Any) -> list[float]:
    return [float(x) for x in v]


# ----------------------------------------------------------------------------------- write


def skeleton_to_json(sk: Skeleton) -> dict[str, Any]:

    rest = Kinematics(sk).rest_pose()
    names = sk.dof_names()
    bones = []
    for i, b in enumerate(sk.bones):
        if isinstance(b.geom, Box):
            geom: dict[str, Any] = {"type": "box", "center": _vec(b.geom.center),
                                    "size": _vec(b.geom.size)}
        else:
            assert isinstance(b.geom, Capsule)
            geom = {"type": "capsule", "start": _vec(b.geom.start), "end": _vec(b.geom.end),
                    "radius": float(b.geom.radius)}
        joint = None
        if i:
            j = sk.joint_of(b.name)
            joint = {
                "name": j.name, "articulation": j.articulation, "anchor": _vec(j.anchor),
                "lateral_sign": int(j.lateral_sign),
                "dofs": [{"name": f"{j.name}.{d.kind}",
                          "index": names.index(f"{j.name}.{d.kind}"), "kind": d.kind,
                          "lower_deg": math.degrees(d.lower), "upper_deg": math.degrees(d.upper),
                          "locked": d.locked} for d in j.dofs],
            }
        bones.append({
            "name": b.name, "parent": b.parent, "part": b.part, "limb": b.limb, "role": b.role,
            "file_name": b.file_name, "mass": float(b.mass), "length": float(b.length),
            "axis": _vec(b.axis), "rest_angle_deg": math.degrees(b.rest_angle),
            "rest_origin": _vec(rest.origins[i]), "geometry": geom, "joint": joint,
        })
    slots = []
    for s, (dof, sign) in zip(SLOT_INFO, slot_dofs(sk), strict=True):
        part = "neck" if s.limb == "neck" else _PART[s.limb]
        bone = sk.role_bone(s.limb, s.role)
        slots.append({"slot": s.name, "limb": s.limb, "role": s.role, "bone": bone.name,
                      "joint": sk.joint_of(bone.name).name, "dof": names[dof],
                      "dof_index": dof, "published_joint": PUBLISHED_JOINT[(part, s.role)][0],
                      "sign": int(sign)})
    return {"name": sk.name, "frame": FRAME, "rest_root_position": _vec(sk.rest_root_position),
            "dof_order": names, "bones": bones, "curve_slots": slots}


def _block_json(block: GaitMotion) -> dict[str, Any]:
    return gait_to_json(block)["blocks"][0]


def _curve_json(curve: ExprCurve | None) -> dict[str, Any]:
    """A curve object of the schema (expression, AST, sinusoids) for a trunk channel."""
    c = curve if curve is not None else ExprCurve(parse_expression("0", variables=("t",)))
    block = GaitMotion("GAIT", "SIN", "SYM", {n: c for n in curve_names("SYM")})
    out = dict(_block_json(block)["curves"][0])
    out.pop("name")
    return out


def _gait_json(g: GaitData) -> dict[str, Any]:
    k = g.kinematics
    adjuster = g.adjuster if g.adjuster is not None else zero_adjuster(g.motion.symmetry)
    return {
        "symmetry": g.symmetry,
        "froude": {"lower": g.froude_lower, "upper": g.froude_upper},
        "slider": [float(g.slider[0]), float(g.slider[1])],
        "phase_offsets_percent": {limb: float(g.offsets[limb]) for limb in LIMBS},
        "power_laws": {name: {"coefficient": law.coefficient, "exponent": law.exponent}
                       for name, law in (("duty_factor_fore", g.duty_fore),
                                         ("duty_factor_hind", g.duty_hind),
                                         ("relative_stride_length", g.relative_stride_length))},
        "motion": {"source": g.motion_source, "block": _block_json(g.motion)},
        "adjuster": {"source": g.adjuster_source if g.adjuster is not None else None,
                     "block": _block_json(adjuster)},
        "trunk": {"source": g.trunk_source, "curves": [
            {"name": ch, **_curve_json(g.trunk.get(ch))} for ch in TRUNK_CHANNELS]},
        "kinematics": {
            "froude": list(k.froude), "stride_length": list(k.stride_length),
            "stride_length_source": list(k.stride_length_source),
            "stride_frequency": list(k.stride_frequency),
            "stride_frequency_eq_4_4": list(k.stride_frequency_eq_4_4),
            "duty_factor": {limb: list(k.duty[limb]) for limb in LIMBS},
            "extent": {limb: list(k.extent[limb]) for limb in LIMBS},
        },
    }


def library_to_json(data: KgtsData, skeleton: Skeleton) -> dict[str, Any]:
    """The library document (not yet validated: `write_library` validates)."""
    return {
        "format": FORMAT, "format_version": FORMAT_VERSION,
        "provenance": data.provenance,
        "units": {"length": "m", "time": "s", "velocity": "m/s", "gravity": "m/s^2",
                  "angles": "degrees (rest angles, limits); curve values are degrees from the "
                            "square-standing joint angle in the published sign convention",
                  "phase": "fraction of a cycle, [0, 1)", "froude": "Fr = v^2 / (g h), eq 4.2",
                  "phase_offsets": "percent of a cycle (Table B.3)"},
        "gravity": data.gravity, "hip_height": data.hip_height,
        "skeleton": skeleton_to_json(skeleton),
        "gait_order": list(data.order),
        "gaits": {name: _gait_json(g) for name, g in data.gaits.items()},
        "kgts": data.settings.to_dict(),
    }


def _clean(obj: Any) -> Any:
    """JSON-plain (numpy scalars to floats); refuses NaN/inf, which JSON cannot hold."""
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        raise LibraryError(f"a non-finite number ({obj}) cannot be written to the library")
    return obj


def write_library(path: str | Path, data: KgtsData, skeleton: Skeleton, *,
                  indent: int | None = None) -> dict[str, Any]:
    """Validate and write the library atomically; returns the document."""
    doc = _clean(library_to_json(data, skeleton))
    validate_library(doc, file=path)
    write_json_atomic(path, doc, indent=indent)
    return doc


# ------------------------------------------------------------------------------------ read


def _path(parts: Any) -> str:
    out = "$"
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else f".{p}"
    return out


@lru_cache(maxsize=1)
def _validator() -> Any:
    # jsonschema-rs: the same draft 2020-12 semantics as python-jsonschema (a test holds them
    # to the same verdicts), ~1000x faster on the recursive expression ASTs (2 ms vs 4 s)
    import jsonschema_rs

    return jsonschema_rs.validator_for(schema())


def validate_library(doc: Any, *, file: str | Path | None = None) -> None:
    """Raise `LibraryError` (naming the path inside the document) unless `doc` is a valid
    library: the schema, then the semantic checks of the module doc."""
    fname = str(file) if file is not None else "<gait library>"
    if isinstance(doc, dict) and doc.get("format") == FORMAT and \
            doc.get("format_version") != FORMAT_VERSION:
        old = doc.get("format_version") == 1
        raise LibraryError(f"$.format_version: {doc.get('format_version')!r} is not "
                           f"{FORMAT_VERSION} (this reader understands version "
                           f"{FORMAT_VERSION}" + ("; version 1 has no trunk curves or planting "
                                                 "settings" if old else "") + ")", file=fname,
                           hint="regenerate it with `muybridge export godot`")
    errors = list(_validator().iter_errors(doc))
    if errors:
        # the deepest error is the most specific (like python-jsonschema's best_match)
        error = max(errors, key=lambda e: len(e.instance_path))
        raise LibraryError(f"{_path(error.instance_path)}: {error.message}", file=fname,
                           hint="regenerate it with `muybridge export godot`")
    _semantic_checks(doc, fname)


def _fail(where: str, msg: str, fname: str) -> LibraryError:
    return LibraryError(f"{where}: {msg}", file=fname)


def _semantic_checks(doc: dict[str, Any], fname: str) -> None:
    order = doc["gait_order"]
    if list(doc["gaits"]) != order:
        raise _fail("$.gait_order", f"{order} does not list the gaits {list(doc['gaits'])} "
                    "in their order", fname)
    if [g for g in GAIT_ORDER if g in order] != order:
        raise _fail("$.gait_order", f"{order} is not in walk-trot-canter-gallop order", fname)
    sk = doc["skeleton"]
    dofs = sk["dof_order"]
    for i, b in enumerate(sk["bones"]):
        where = f"$.skeleton.bones[{i}]"
        # the first bone is the root; every other names an earlier bone (forward kinematics
        # walks parents first), as the Rust reader requires
        if (b["parent"] is None) != (i == 0):
            raise _fail(f"{where}.parent", f"parent {b['parent']!r}: only the first bone is "
                        "the root", fname)
        earlier = [c["name"] for c in sk["bones"][:i]]
        if b["parent"] is not None and b["parent"] not in earlier:
            raise _fail(f"{where}.parent", f"parent {b['parent']!r} is not a bone listed "
                        f"before {b['name']!r}", fname)
        for k, d in enumerate((b["joint"] or {}).get("dofs", [])):
            if d["index"] >= len(dofs) or dofs[d["index"]] != d["name"]:
                raise _fail(f"{where}.joint.dofs[{k}]", f"index {d['index']} is not "
                            f"{d['name']!r} in dof_order", fname)
    if [s["slot"] for s in sk["curve_slots"]] != list(SLOTS):
        raise _fail("$.skeleton.curve_slots", f"slots must be {list(SLOTS)} in that order",
                    fname)
    for i, s in enumerate(sk["curve_slots"]):
        if s["dof_index"] >= len(dofs) or dofs[s["dof_index"]] != s["dof"]:
            raise _fail(f"$.skeleton.curve_slots[{i}]", f"dof_index {s['dof_index']} is not "
                        f"{s['dof']!r}", fname)
    for name, g in doc["gaits"].items():
        where = f"$.gaits.{name}"
        if not g["froude"]["lower"] < g["froude"]["upper"]:
            raise _fail(f"{where}.froude", "lower must be below upper", fname)
        if not g["slider"][0] <= g["slider"][1]:
            raise _fail(f"{where}.slider", "[low, high] with low <= high", fname)
        k = g["kinematics"]
        n = len(k["froude"])
        for key in ("stride_length", "stride_length_source", "stride_frequency",
                    "stride_frequency_eq_4_4"):
            if len(k[key]) != n:
                raise _fail(f"{where}.kinematics.{key}", f"has {len(k[key])} values for "
                            f"{n} Froude numbers", fname)
        for key in ("duty_factor", "extent"):
            for limb, vals in k[key].items():
                if len(vals) != n:
                    raise _fail(f"{where}.kinematics.{key}.{limb}", f"has {len(vals)} values "
                                f"for {n} Froude numbers", fname)
        fr = k["froude"]
        for i in range(1, n):
            if not fr[i] > fr[i - 1]:
                raise _fail(f"{where}.kinematics.froude[{i}]", f"{fr[i]} is not above "
                            f"{fr[i - 1]}: the table must ascend", fname)
        for part in ("motion", "adjuster"):
            try:
                blocks = gait_blocks_from_json({"format": "muybridge-gait", "format_version": 1,
                                                "blocks": [g[part]["block"]]})
            except GaitFileError as exc:
                msg, here = exc.message, f"{where}.{part}.block"
                msg = (here + msg[len("blocks[0]"):] if msg.startswith("blocks[0]")
                       else f"{here}: {msg}")
                raise LibraryError(msg, file=fname) from None
            if part == "adjuster" and blocks[0].kind != "ADJUSTER":
                raise _fail(f"{where}.adjuster.block", "must be an ADJUSTER block", fname)
        names = [c["name"] for c in g["trunk"]["curves"]]
        if names != list(TRUNK_CHANNELS):
            raise _fail(f"{where}.trunk.curves", f"names {names} must be "
                        f"{list(TRUNK_CHANNELS)} in that order", fname)
        for i, c in enumerate(g["trunk"]["curves"]):
            try:
                _trunk_curve(c)
            except (ExpressionError, GaitFileError) as exc:
                raise _fail(f"{where}.trunk.curves[{i}]", exc.message, fname) from None
    s = doc["kgts"]
    if not s["froude_min"] < s["froude_max"]:
        raise _fail("$.kgts", f"froude_min {s['froude_min']:g} must be below froude_max "
                    f"{s['froude_max']:g}", fname)


def library_from_json(doc: Any, *, file: str | Path | None = None) -> KgtsData:
    """Validate a library document and turn it into the `KgtsData` the runtime uses."""
    validate_library(doc, file=file)
    gaits: dict[str, GaitData] = {}
    for name in doc["gait_order"]:
        g = doc["gaits"][name]
        motion = _block(g["motion"]["block"])
        adjuster = _block(g["adjuster"]["block"])
        k = g["kinematics"]
        laws = {key: Law(float(v["coefficient"]), float(v["exponent"]))
                for key, v in g["power_laws"].items()}
        gaits[name] = GaitData(
            name=name, symmetry=g["symmetry"], froude_lower=float(g["froude"]["lower"]),
            froude_upper=float(g["froude"]["upper"]),
            slider=(float(g["slider"][0]), float(g["slider"][1])),
            offsets={limb: float(g["phase_offsets_percent"][limb]) for limb in LIMBS},
            duty_fore=laws["duty_factor_fore"], duty_hind=laws["duty_factor_hind"],
            relative_stride_length=laws["relative_stride_length"],
            motion=motion, adjuster=adjuster,
            kinematics=KinematicsTable(
                froude=tuple(float(x) for x in k["froude"]),
                stride_length=tuple(float(x) for x in k["stride_length"]),
                stride_length_source=tuple(k["stride_length_source"]),
                duty={limb: tuple(float(x) for x in k["duty_factor"][limb]) for limb in LIMBS},
                extent={limb: tuple(float(x) for x in k["extent"][limb]) for limb in LIMBS},
                stride_frequency=tuple(float(x) for x in k["stride_frequency"]),
                stride_frequency_eq_4_4=tuple(float(x) for x in k["stride_frequency_eq_4_4"]),
            ),
            motion_source=g["motion"]["source"], adjuster_source=g["adjuster"]["source"],
            trunk={c["name"]: _trunk_curve(c) for c in g["trunk"]["curves"]},
            trunk_source=g["trunk"]["source"],
        )
    s = doc["kgts"]
    settings = KgtsSettings(mode=s["mode"], auto_check=s["auto_check"],
                            stride_frequency=s["stride_frequency"],
                            stages_per_cycle=float(s["stages_per_cycle"]),
                            transition_samples=int(s["transition_samples"]),
                            froude_min=float(s["froude_min"]), froude_max=float(s["froude_max"]),
                            # `arc` is optional (added later): without it, the flat floor alone
                            planting=PlantSettings(**{"arc": 0.0, **s["planting"]}),
                            # optional in version 2 (added with steering): the defaults
                            steering=SteerSettings(**s.get("steering", {})))
    return KgtsData(gaits=gaits, hip_height=float(doc["hip_height"]),
                    gravity=float(doc["gravity"]), settings=settings,
                    provenance=dict(doc["provenance"]))


def _trunk_curve(obj: dict[str, Any]) -> ExprCurve:
    """A trunk curve object: its expression (of t), which must agree with its AST."""
    block = {"kind": "GAIT", "representation": "SIN", "symmetry": "SYM",
             "curves": [{**obj, "name": n} for n in curve_names("SYM")]}
    return _block(block).curves["scapula"]  # type: ignore[return-value]


def _block(obj: dict[str, Any]) -> GaitMotion:
    return gait_blocks_from_json({"format": "muybridge-gait", "format_version": 1,
                                  "blocks": [obj]})[0]


def read_library(path: str | Path) -> KgtsData:
    """Read and validate a library file."""
    path = Path(path)
    if not path.exists():
        raise LibraryError("gait library not found", file=path,
                           hint="write one with `muybridge export godot --out FILE`")
    return library_from_json(read_user_json(path, "gait library", LibraryError), file=path)
