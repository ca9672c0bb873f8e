"""Compare JSON documents: structure, strings and booleans exactly, numbers within a
tolerance (committed vectors regenerated on another CPU may differ in the last bits)."""

from __future__ import annotations

import math
from typing import Any


def assert_json_close(a: Any, b: Any, path: str = "$", *, rel: float = 1e-12,
                      abs_: float = 1e-12) -> None:
    if isinstance(a, bool) or isinstance(b, bool) or a is None or b is None:
        assert a == b, f"{path}: {a!r} != {b!r}"
    elif isinstance(a, int | float) and isinstance(b, int | float):
        assert math.isclose(a, b, rel_tol=rel, abs_tol=abs_), f"{path}: {a!r} != {b!r}"
    elif isinstance(a, dict) and isinstance(b, dict):
        assert list(a) == list(b), f"{path}: keys {list(a)} != {list(b)}"
        for k in a:
            assert_json_close(a[k], b[k], f"{path}.{k}", rel=rel, abs_=abs_)
    elif isinstance(a, list) and isinstance(b, list):
        assert len(a) == len(b), f"{path}: length {len(a)} != {len(b)}"
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_json_close(x, y, f"{path}[{i}]", rel=rel, abs_=abs_)
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"
