"""Open ground: a terrain heightmap the hooves plant on (the planter's `Ground`; the Rust
runtime reads the same files with the same rule, docs/kgts-runtime.md "Terrain").

A terrain is a grid of heights over the model's world x-y plane (x the start heading, y to
the left, z up; metres): `columns` points along x from `origin[0]`, `rows` along y from
`origin[1]`, `cell` apart. Between grid points the ground is the triangle mesh a game draws:
each cell is split along its diagonal from (i, j) to (i + 1, j + 1), so the height is exact
on the rendered surface, not an interpolation near it. Outside the grid the edge heights
continue; a `periodic` terrain (last row and column equal to the first) repeats instead, so
a small file gives endless hills.

File (`*.terrain.json`): {"format": "muybridge-terrain", "format_version": 1, "origin":
[x, y], "cell": m, "columns": nx, "rows": ny, "periodic": bool, "heights": [nx * ny numbers,
row by row (y), each row along x]}.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import MuybridgeError
from ..fileio import read_user_json, write_text_atomic

FORMAT = "muybridge-terrain"
FORMAT_VERSION = 1
#: the most grid points a terrain may have (a 1000 m square at 1 m cells)
MAX_POINTS = 1_002_001
#: heights a horse can stand on (m): beyond this a file is a unit mistake
MAX_HEIGHT = 1000.0


class TerrainError(MuybridgeError):
    """A terrain file that cannot be read."""


@dataclass(frozen=True)
class Terrain:
    origin: tuple[float, float]
    cell: float
    heights: np.ndarray  # (rows, columns)
    periodic: bool = False

    @property
    def columns(self) -> int:
        return int(self.heights.shape[1])

    @property
    def rows(self) -> int:
        return int(self.heights.shape[0])

    def height(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Ground height (m) at world points (x, y), any broadcastable shapes."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        fx = self._grid(x, self.origin[0], self.columns)
        fy = self._grid(y, self.origin[1], self.rows)
        i = np.minimum(np.floor(fx), self.columns - 2).astype(int)
        j = np.minimum(np.floor(fy), self.rows - 2).astype(int)
        u, v = fx - i, fy - j
        h = self.heights
        h00, h10, h01, h11 = h[j, i], h[j, i + 1], h[j + 1, i], h[j + 1, i + 1]
        lower = h00 + u * (h10 - h00) + v * (h11 - h10)  # u >= v: the triangle under the diagonal
        upper = h00 + v * (h01 - h00) + u * (h11 - h01)
        return np.where(u >= v, lower, upper)

    def _grid(self, w: np.ndarray, origin: float, points: int) -> np.ndarray:
        """World coordinates as grid coordinates in [0, points - 1]."""
        f = (w - origin) / self.cell
        span = points - 1
        if self.periodic:
            r = np.fmod(f, span)
            return np.where(r < 0.0, r + span, r)
        return np.clip(f, 0.0, span)

    def to_json(self) -> dict:
        return {"format": FORMAT, "format_version": FORMAT_VERSION,
                "origin": [float(self.origin[0]), float(self.origin[1])], "cell": self.cell,
                "columns": self.columns, "rows": self.rows, "periodic": self.periodic,
                "heights": [float(v) for v in self.heights.reshape(-1)]}


def _number(doc: dict, key: str, path: Path) -> float:
    v = doc.get(key)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise TerrainError(f"'{key}' must be a finite number, got {json.dumps(v)[:40]}",
                           file=path)
    return float(v)


def _count(doc: dict, key: str, path: Path) -> int:
    v = doc.get(key)
    if isinstance(v, bool) or not isinstance(v, int) or v < 2:
        raise TerrainError(f"'{key}' must be an integer of at least 2, got "
                           f"{json.dumps(v)[:40]}", file=path)
    return v


def terrain_from_json(doc: object, path: Path) -> Terrain:
    """A terrain from its parsed file (module doc), or TerrainError on one line."""
    if not isinstance(doc, dict):
        raise TerrainError("a terrain file is a JSON object", file=path)
    if doc.get("format") != FORMAT:
        raise TerrainError(f"not a terrain file (format must be \"{FORMAT}\")", file=path)
    if doc.get("format_version") != FORMAT_VERSION:
        raise TerrainError(f"terrain format_version {json.dumps(doc.get('format_version'))} "
                           f"is not {FORMAT_VERSION}", file=path)
    known = {"format", "format_version", "origin", "cell", "columns", "rows", "periodic",
             "heights"}
    unknown = sorted(set(doc) - known)
    if unknown:
        raise TerrainError(f"unknown field '{unknown[0]}'", file=path)
    origin = doc.get("origin")
    if (not isinstance(origin, list) or len(origin) != 2
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                       and math.isfinite(v) for v in origin)):
        raise TerrainError("'origin' must be two finite numbers [x, y]", file=path)
    cell = _number(doc, "cell", path)
    if not 0.01 <= cell <= 100.0:
        raise TerrainError(f"'cell' must be in [0.01, 100] m, got {cell}", file=path)
    nx, ny = _count(doc, "columns", path), _count(doc, "rows", path)
    if nx * ny > MAX_POINTS:
        raise TerrainError(f"{nx} x {ny} points is more than {MAX_POINTS}", file=path)
    periodic = doc.get("periodic", False)
    if not isinstance(periodic, bool):
        raise TerrainError("'periodic' must be true or false", file=path)
    heights = doc.get("heights")
    if not isinstance(heights, list) or len(heights) != nx * ny:
        got = len(heights) if isinstance(heights, list) else type(heights).__name__
        raise TerrainError(f"'heights' must be {nx} x {ny} = {nx * ny} numbers, got {got}",
                           file=path)
    for k, v in enumerate(heights):
        if (isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v)
                or abs(v) > MAX_HEIGHT):
            raise TerrainError(f"heights[{k}] must be a finite number within "
                               f"+-{MAX_HEIGHT:g} m, got {json.dumps(v)[:40]}", file=path)
    h = np.array(heights, dtype=float).reshape(ny, nx)
    if periodic and not (np.array_equal(h[0], h[-1]) and np.array_equal(h[:, 0], h[:, -1])):
        raise TerrainError("a periodic terrain's last row and column must equal its first",
                           file=path)
    return Terrain(origin=(float(origin[0]), float(origin[1])), cell=cell, heights=h,
                   periodic=periodic)


def load_terrain(path: str | Path) -> Terrain:
    path = Path(path)
    return terrain_from_json(read_user_json(path, "terrain file", TerrainError), path)


def write_terrain(terrain: Terrain, path: str | Path) -> Path:
    return write_text_atomic(path, json.dumps(terrain.to_json(), separators=(",", ":")) + "\n")


def hills(seed: int = 1, size: float = 128.0, cell: float = 1.0, grade: float = 0.12,
          waves: int = 4, flat_start: float = 6.0) -> Terrain:
    """Gentle periodic hills: `waves` cosines whose wave numbers fit the square `size` whole
    (so it tiles), amplitudes falling with the wave number (long swells, few ripples) and
    scaled so the steepest possible grade is `grade` (the sum of
    amplitude x wave number bounds the slope), heights to 0.1 mm. The ground within
    `flat_start` m of the origin is eased to 0 (the horse starts on the level). Seeded."""
    rng = np.random.default_rng(seed)
    n = int(round(size / cell)) + 1
    xs = np.arange(n) * cell
    X, Y = np.meshgrid(xs, xs)
    z = np.zeros_like(X)
    slope = 0.0
    for _ in range(waves):
        m, k = rng.integers(-3, 4, size=2)
        if m == 0 and k == 0:
            m = 1
        kv = 2.0 * math.pi * math.hypot(m, k) / size
        a = rng.uniform(0.4, 1.0) / math.hypot(m, k)  # long waves higher: hills, not ripples
        z += a * np.cos(2.0 * math.pi * (m * X + k * Y) / size + rng.uniform(0, 2 * math.pi))
        slope += a * kv
    z *= grade / slope
    # level at the origin: the whole ground shifted so it is 0 there, then eased to 0 within
    # `flat_start` over a ring twice as wide (periodic distance, keeping the tiling exact)
    z -= z[0, 0]
    d = np.hypot(np.minimum(X, size - X), np.minimum(Y, size - Y))
    s = np.clip((d / flat_start - 1.0) / 2.0, 0.0, 1.0)
    z *= s * s * (3.0 - 2.0 * s)
    z = np.round(z, 4) + 0.0  # + 0.0: no negative zeros in the file
    z[-1, :], z[:, -1] = z[0, :], z[:, 0]
    return Terrain(origin=(0.0, 0.0), cell=cell, heights=z, periodic=True)
