"""The herd manifest (format "muybridge-herd", version 1): a list of horse morphologies, each
with its own gait library, model, spring-damper file and USD stage (thesis §9.2.5 herd scenes).

Why a manifest and not a new library version: a gait library (`export/library.py`, format
version 1) describes one skeleton, and the Godot runtime (`KgtsLibrary`, `KgtsHerd`) runs one
library per herd; a herd of different morphologies is therefore several libraries, each valid
in the unchanged single-horse format, listed here. Paths are relative to the manifest. The
schema is `export/schema/herd.schema.json`; reading checks it, then that every file listed
exists and every library validates.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

from ..errors import MuybridgeError
from ..export.library import read_library
from ..fileio import write_json_atomic

FORMAT = "muybridge-herd"
FORMAT_VERSION = 1
SCHEMA_PATH = Path(__file__).resolve().parents[1] / "export" / "schema" / "herd.schema.json"


class HerdError(MuybridgeError):
    """A herd manifest that does not validate, or a herd that cannot be built."""


@dataclass
class HerdMember:
    name: str  # file stem: filly_26w
    label: str  # "26-week filly"
    age_weeks: float | None
    sex: str  # colt | filly | adult
    library: str  # paths relative to the manifest
    model: str
    kd: str
    hip_height: float
    mass: float
    count: int = 4  # horses of this morphology in the herd scene
    colour: tuple[float, float, float] = (0.55, 0.3, 0.15)
    motion: str | None = None
    usd: str | None = None
    body: str | None = None  # the skinned body (.glb) the herd scene draws it with
    optimisation: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "label": self.label, "age_weeks": self.age_weeks,
                "sex": self.sex, "library": self.library, "model": self.model, "kd": self.kd,
                "motion": self.motion, "usd": self.usd, "body": self.body,
                "hip_height": self.hip_height,
                "mass": self.mass, "count": self.count, "colour": list(self.colour),
                "optimisation": self.optimisation}


@lru_cache(maxsize=1)
def _validator() -> Any:
    import jsonschema_rs

    return jsonschema_rs.validator_for(json.loads(SCHEMA_PATH.read_text(encoding="utf-8")))


def _path(parts: Any) -> str:
    out = "$"
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else f".{p}"
    return out


def herd_document(members: list[HerdMember], *, gait: str, froude: float,
                  provenance: dict[str, Any]) -> dict[str, Any]:
    return {"format": FORMAT, "format_version": FORMAT_VERSION,
            "provenance": {"generator": "muybridge herd",
                           "thesis": "Murphy 2011, ch. 9 (§9.2.2 VMS, §9.2.3 sequential "
                                     "s-d + motion optimisation, §9.2.5 herd scenes)",
                           **provenance},
            "gait": gait, "froude": float(froude),
            "members": [m.to_json() for m in members]}


def validate_herd(doc: Any, *, file: str | Path | None = None, check_files: bool = True) -> None:
    fname = str(file) if file is not None else "<herd manifest>"
    if isinstance(doc, dict) and doc.get("format") == FORMAT and \
            doc.get("format_version") != FORMAT_VERSION:
        raise HerdError(f"$.format_version: {doc.get('format_version')!r} is not "
                        f"{FORMAT_VERSION}", file=fname)
    errors = list(_validator().iter_errors(doc))
    if errors:
        error = max(errors, key=lambda e: len(e.instance_path))
        raise HerdError(f"{_path(error.instance_path)}: {error.message}", file=fname,
                        hint="regenerate it with `muybridge herd`")
    names = [m["name"] for m in doc["members"]]
    for i, n in enumerate(names):
        if names.index(n) != i:
            raise HerdError(f"$.members[{i}].name: {n!r} appears twice", file=fname)
    if not check_files or file is None:
        return

    root = Path(file).parent
    for i, m in enumerate(doc["members"]):
        for key in ("library", "model", "kd", "motion", "usd", "body"):
            if m.get(key) and not (root / m[key]).is_file():
                raise HerdError(f"$.members[{i}].{key}: {m[key]} does not exist", file=fname)
        read_library(root / m["library"])


def write_herd(path: str | Path, members: list[HerdMember], *, gait: str, froude: float,
               provenance: dict[str, Any] | None = None) -> dict[str, Any]:
    doc = herd_document(members, gait=gait, froude=froude, provenance=provenance or {})
    doc = json.loads(json.dumps(doc))  # plain JSON types (tuples -> lists)
    validate_herd(doc, file=path, check_files=False)
    write_json_atomic(path, doc)
    validate_herd(doc, file=path)
    return doc


def read_herd(path: str | Path) -> dict[str, Any]:
    p = Path(path)
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise HerdError("herd manifest not found", file=p) from None
    except json.JSONDecodeError as exc:
        raise HerdError(f"invalid JSON: {exc.msg}", file=p, line=exc.lineno) from None
    validate_herd(doc, file=p)
    return doc
