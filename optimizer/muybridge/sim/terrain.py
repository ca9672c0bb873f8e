"""Ground for the physics horse: flat, or a heightfield terrain from `data/terrain/` (thesis §8.4).

A terrain file is TOML:

    [terrain]
    name = "step"
    description = "..."
    x = [-5.0, 4.0, 4.3, 60.0]     # metres along the direction of travel (increasing)
    z = [ 0.0, 0.0, 0.1,  0.1]     # ground height there; piecewise linear, constant across y
    width = 4.0                    # lateral extent (m), centred on y = 0
    resolution = 0.025             # heightfield grid spacing (m)

The horse starts standing at x = 0 (thoracic centre), so the ground must be level at z = 0 for
|x| <= 2 m, and heights are >= 0. The heightfield is the whole ground: outside its x range and
width there is nothing to stand on (a horse that gets there falls and scores worst). The
thesis built its terrain as an ODE triangle mesh; a MuJoCo heightfield is the same surface
with cheaper collisions, and Newton's MJCF importer reads it too.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import DATA_DIR
from ..errors import MuybridgeError
from ..named_files import find_named, names_in

TERRAIN_DIR = DATA_DIR / "terrain"
START_CLEARANCE = 2.0  # m either side of the start where the ground must be z = 0


class TerrainError(MuybridgeError):
    """A malformed terrain file."""


@dataclass(frozen=True)
class Terrain:
    name: str
    x: tuple[float, ...]
    z: tuple[float, ...]
    width: float
    resolution: float
    description: str = ""
    path: str | None = None

    def height(self, x: np.ndarray | float, y: np.ndarray | float | None = None) -> np.ndarray:
        """Ground height at world x (and y: the profile is constant across y inside `width`)."""
        x = np.asarray(x, dtype=float)
        h = np.interp(x, self.x, self.z, left=0.0, right=0.0)
        outside = (x < self.x[0]) | (x > self.x[-1])
        if y is not None:
            outside = outside | (np.abs(np.asarray(y, dtype=float)) > self.width / 2)
        return np.where(outside, 0.0, h)

    def grid(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(xs, ys, heights[nrow=len(ys), ncol=len(xs)]) sampled at `resolution`."""
        ncol = int(math.ceil((self.x[-1] - self.x[0]) / self.resolution)) + 1
        nrow = int(math.ceil(self.width / self.resolution)) + 1
        xs = np.linspace(self.x[0], self.x[-1], ncol)
        ys = np.linspace(-self.width / 2, self.width / 2, nrow)
        heights = np.broadcast_to(np.interp(xs, self.x, self.z), (nrow, ncol)).copy()
        return xs, ys, heights


def resolve_terrain(name_or_path: str | Path) -> Path:
    """A terrain argument: a file path, or a name in data/terrain/ (with or without .toml)."""
    found = find_named(name_or_path, TERRAIN_DIR, ".toml")
    if found is None:
        raise TerrainError(f"no terrain {str(name_or_path)!r}",
                           hint=f"known terrains: {names_in(TERRAIN_DIR, '.toml')}")
    return found


def load_terrain(name_or_path: str | Path) -> Terrain:
    path = resolve_terrain(name_or_path)
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        found = re.search(r"\(at line (\d+), column \d+\)", str(exc))
        line = int(found.group(1)) if found else None
        raise TerrainError(f"not valid TOML: {exc}", file=path, line=line) from None
    t = doc.get("terrain")
    if not isinstance(t, dict):
        raise TerrainError("missing [terrain] table", file=path)

    def need(key: str, kind: type | tuple[type, ...]) -> object:
        if key not in t:
            raise TerrainError(f"[terrain] needs `{key}`", file=path, line=_line_of(path, key))
        v = t[key]
        if not isinstance(v, kind) or isinstance(v, bool):
            raise TerrainError(f"`{key}` has the wrong type", file=path, line=_line_of(path, key))
        return v

    xs = [float(v) for v in need("x", list)]  # type: ignore[attr-defined]
    zs = [float(v) for v in need("z", list)]  # type: ignore[attr-defined]
    width = float(need("width", (int, float)))  # type: ignore[arg-type]
    res = float(need("resolution", (int, float)))  # type: ignore[arg-type]
    if len(xs) != len(zs) or len(xs) < 2:
        raise TerrainError("`x` and `z` need the same length, at least 2", file=path,
                           line=_line_of(path, "z"))
    if any(b <= a for a, b in zip(xs, xs[1:])):
        raise TerrainError("`x` must increase strictly", file=path, line=_line_of(path, "x"))
    if any(v < 0 for v in zs):
        raise TerrainError("heights `z` must be >= 0", file=path, line=_line_of(path, "z"))
    if not all(math.isfinite(v) for v in xs + zs) or width <= 0 or res <= 0:
        raise TerrainError("values must be finite, width and resolution > 0", file=path)
    if (xs[-1] - xs[0]) / res > 20000 or width / res > 2000:
        raise TerrainError("heightfield too fine (over 20000 x 2000 samples)", file=path,
                           line=_line_of(path, "resolution"), hint="raise `resolution`")
    terrain = Terrain(name=str(t.get("name", path.stem)), x=tuple(xs), z=tuple(zs), width=width,
                      resolution=res, description=str(t.get("description", "")), path=str(path))
    probe = np.linspace(-START_CLEARANCE, START_CLEARANCE, 81)
    if np.any(np.abs(terrain.height(probe)) > 1e-9):
        raise TerrainError(f"the ground must be level at z = 0 within {START_CLEARANCE} m of "
                           "x = 0, where the horse starts", file=path, line=_line_of(path, "z"))
    return terrain


def _line_of(path: Path, key: str) -> int | None:
    for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        if line.split("=")[0].strip() == key:
            return i
    return None
