"""The shared reject vectors (tests/vectors/library-reject.json): every malformed library there
is refused by the Python reader at the case's place and with its class of message, as the Rust
core (core/tests/library.rs) and Godot (test_library_reject.gd) refuse it."""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path

import pytest

from muybridge.export.library import LibraryError, read_library

VECTORS = Path(__file__).resolve().parents[1] / "vectors"
REJECT = json.loads((VECTORS / "library-reject.json").read_text(encoding="utf-8"))
PLACE = re.compile(r"^(\$[^: ]*)")  # the path an error names first


def _parts(pointer: str) -> list[str]:
    return [p.replace("~1", "/").replace("~0", "~") for p in pointer.split("/")[1:]]


def _get(doc, parts):
    for p in parts:
        doc = doc[int(p)] if isinstance(doc, list) else doc[p]
    return doc


def apply_patch(doc, patch):
    """RFC 6902 add / remove / replace / copy (what the vectors use)."""
    for op in patch:
        parts = _parts(op["path"])
        value = copy.deepcopy(_get(doc, _parts(op["from"]))) if op["op"] == "copy" \
            else copy.deepcopy(op.get("value"))
        if not parts:
            doc = value
            continue
        parent, key = _get(doc, parts[:-1]), parts[-1]
        if isinstance(parent, list):
            k = len(parent) if key == "-" else int(key)
            if op["op"] == "remove":
                del parent[k]
            elif op["op"] == "replace":
                parent[k] = value
            else:
                parent.insert(k, value)
        elif op["op"] == "remove":
            del parent[key]
        else:
            parent[key] = value
    return doc


@pytest.mark.parametrize("case", REJECT["cases"], ids=[c["name"] for c in REJECT["cases"]])
def test_every_reject_vector_is_refused_at_its_place(case, tmp_path):
    base = json.loads((VECTORS / REJECT["input"]["library"]).read_text(encoding="utf-8"))
    path = tmp_path / "lib.json"
    path.write_text(json.dumps(apply_patch(base, case["patch"])))
    with pytest.raises(LibraryError) as err:
        read_library(path)
    text = str(err.value)
    assert text.startswith(f"{path}: ")
    message = text[len(f"{path}: "):]
    assert PLACE.match(message).group(1) == case["where"], message
    assert any(w in message for w in REJECT["classes"][case["class"]]["python"]), message


def test_the_patch_applier_does_what_rfc_6902_says():
    doc = {"a": [1, 2, 3], "b": {"c": 1}}
    out = apply_patch(copy.deepcopy(doc), [
        {"op": "remove", "path": "/a/0"}, {"op": "add", "path": "/a/-", "value": 9},
        {"op": "replace", "path": "/b/c", "value": 2}, {"op": "copy", "from": "/b",
                                                        "path": "/d"}])
    assert out == {"a": [2, 3, 9], "b": {"c": 2}, "d": {"c": 2}}
    assert apply_patch(doc, [{"op": "replace", "path": "", "value": []}]) == []
