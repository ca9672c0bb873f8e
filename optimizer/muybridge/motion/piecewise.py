"""The piecewise motion representation (thesis §6.2.2), for acyclical (transition) curves.

String form, whitespace separated, positions as phases in [0, 1]::

    START value
    MAX value position          curve up to value (eq 6.1); value >= previous value
    MIN value position          curve down to value (eq 6.2); value <= previous value
    WAVE value position         curve either way
    PLATEAU value start end     a WAVE to value at `start` (added automatically), then constant
    END

e.g. ``START 0 MAX 10 0.25 PLATEAU 4 0.5 0.6 MIN -10 0.8 WAVE 0 1 END``.

Each segment starts at the previous segment's value and end position; positions strictly
increase (a PLATEAU may start exactly where the previous segment ends only when it keeps that
value, since its joining WAVE would have zero length). Every segment eases in and out:
    s(u) = (sin(u*PI - PI/2) + 1) / 2       u = (t - p0) / (p1 - p0) in [0, 1]    (eq 6.1)
    y(t) = y0 + (y1 - y0) * s(u)
which for a falling segment is the same curve as y1 + (y0 - y1) * (sin(u*PI + PI/2) + 1)/2
(eq 6.2). Before 0 the curve holds the START value, after the last position its last value.
MIN/MAX/WAVE differ only in the constraint they impose (§6.2.2: they keep an optimiser's
edits within the feature's meaning).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..errors import MuybridgeError
from .sinusoids import format_decimal

KINDS = ("MAX", "MIN", "WAVE", "PLATEAU")
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")


class PiecewiseError(MuybridgeError):
    """A malformed or constraint-breaking piecewise curve string."""

    def __init__(self, message: str, *, column: int | None = None, file: str | None = None,
                 line: int | None = None, hint: str | None = None) -> None:
        if column is not None:
            message = f"column {column}: {message}"
        super().__init__(message, file=file, line=line, hint=hint)
        self.column = column


@dataclass(frozen=True, slots=True)
class Segment:
    kind: str  # MAX, MIN, WAVE, PLATEAU
    value: float
    position: float  # end position; for PLATEAU its start position
    end_position: float | None = None  # PLATEAU only


def ease(u: ArrayLike) -> np.ndarray:
    """Eq 6.1: s(u) = (sin(u*pi - pi/2) + 1) / 2, rising from 0 to 1 on [0, 1]."""
    return (np.sin(np.asarray(u, dtype=np.float64) * math.pi - math.pi / 2) + 1.0) / 2.0


def _check(start: float, segments: tuple[Segment, ...]) -> str | None:
    """The first broken constraint, as a message naming the segment, or None."""
    if not math.isfinite(start):
        return "START value must be finite"
    prev_value, prev_end = start, 0.0
    for i, seg in enumerate(segments, start=1):
        where = f"segment {i} ({seg.kind})"
        if seg.kind not in KINDS:
            return f"{where}: unknown segment type"
        numbers = [seg.value, seg.position] + ([seg.end_position] if seg.kind == "PLATEAU"
                                               else [])
        if any(v is None or not math.isfinite(v) for v in numbers):
            return f"{where}: numbers must be finite"
        if (seg.kind == "PLATEAU") != (seg.end_position is not None):
            return f"{where}: only PLATEAU has an end position"
        if seg.kind == "MIN" and seg.value > prev_value:
            return f"{where}: MIN value {seg.value:g} is above the previous value {prev_value:g}"
        if seg.kind == "MAX" and seg.value < prev_value:
            return f"{where}: MAX value {seg.value:g} is below the previous value {prev_value:g}"
        joins_flat = seg.kind == "PLATEAU" and seg.value == prev_value
        if not (seg.position > prev_end or (joins_flat and seg.position == prev_end)):
            return (f"{where}: position {seg.position:g} must be after the previous position "
                    f"{prev_end:g}")
        end = seg.position
        if seg.kind == "PLATEAU":
            if not seg.end_position > seg.position:  # type: ignore[operator]
                return f"{where}: end position must be after its start {seg.position:g}"
            end = seg.end_position  # type: ignore[assignment]
        if end > 1.0:
            return f"{where}: position {end:g} is beyond the end of the cycle (1)"
        prev_value, prev_end = seg.value, end
    return None


@dataclass(frozen=True, slots=True)
class PiecewiseCurve:
    """START value plus segments; evaluate over phase t in [0, 1]."""

    start: float
    segments: tuple[Segment, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "segments", tuple(self.segments))
        problem = _check(self.start, self.segments)
        if problem:
            raise PiecewiseError(problem)

    def knots(self) -> tuple[np.ndarray, np.ndarray]:
        """(positions, values) the ease segments run between; a PLATEAU gives two knots."""
        xs, ys = [0.0], [self.start]
        for seg in self.segments:
            if seg.kind == "PLATEAU":
                if seg.position > xs[-1]:
                    xs.append(seg.position)
                    ys.append(seg.value)
                xs.append(seg.end_position)  # type: ignore[arg-type]
                ys.append(seg.value)
            else:
                xs.append(seg.position)
                ys.append(seg.value)
        return np.array(xs), np.array(ys)

    def evaluate(self, phase: ArrayLike) -> np.ndarray:
        t = np.asarray(phase, dtype=np.float64)
        xs, ys = self.knots()
        if xs.size == 1:
            return np.full(t.shape, self.start)
        i = np.clip(np.searchsorted(xs, t, side="right") - 1, 0, xs.size - 2)
        x0, x1, y0, y1 = xs[i], xs[i + 1], ys[i], ys[i + 1]
        u = np.clip((t - x0) / (x1 - x0), 0.0, 1.0)
        return y0 + (y1 - y0) * ease(u)

    @property
    def end_value(self) -> float:
        return self.segments[-1].value if self.segments else self.start

    def to_text(self, decimals: int | None = None) -> str:
        def f(v: float) -> str:
            return format_decimal(v, decimals)

        parts = [f"START {f(self.start)}"]
        for seg in self.segments:
            if seg.kind == "PLATEAU":
                parts.append(f"PLATEAU {f(seg.value)} {f(seg.position)} "
                             f"{f(seg.end_position)}")  # type: ignore[arg-type]
            else:
                parts.append(f"{seg.kind} {f(seg.value)} {f(seg.position)}")
        parts.append("END")
        return " ".join(parts)

    @classmethod
    def parse(cls, text: str, *, file: str | None = None, line: int | None = None
              ) -> PiecewiseCurve:
        """Read the string form; `PiecewiseError` names the column (and file/line if given)."""
        toks = [(m.group(), m.start() + 1) for m in re.finditer(r"\S+", text)]
        pos = 0

        def fail(msg: str, col: int | None, hint: str | None = None) -> PiecewiseError:
            return PiecewiseError(msg, column=col, file=file, line=line, hint=hint)

        def end_col() -> int:
            return len(text.rstrip()) + 1

        def number(what: str) -> float:
            nonlocal pos
            if pos >= len(toks):
                raise fail(f"{what}: expected a number, found end of text", end_col(),
                           hint="the curve must end with END")
            tok, col = toks[pos]
            if not _NUMBER.fullmatch(tok):
                raise fail(f"{what}: expected a number, found {tok!r}", col)
            value = float(tok)
            if not math.isfinite(value):
                raise fail(f"{what}: number {tok} is out of range", col)
            pos += 1
            return value

        if not toks:
            raise fail("empty piecewise curve", 1, hint="START value ... END")
        if toks[0][0] != "START":
            raise fail(f"expected START, found {toks[0][0]!r}", toks[0][1])
        pos = 1
        start = number("START")
        segments: list[Segment] = []
        prev = cls(start, ())
        while True:
            if pos >= len(toks):
                raise fail("missing END", end_col())
            kw, col = toks[pos]
            pos += 1
            if kw == "END":
                break
            if kw not in KINDS:
                hint = "keywords are upper case" if kw.upper() in (*KINDS, "END") else \
                    f"one of {', '.join(KINDS)}, END"
                raise fail(f"unknown segment type {kw!r}", col, hint=hint)
            value = number(kw)
            position = number(kw)
            end = number(kw) if kw == "PLATEAU" else None
            seg = Segment(kw, value, position, end)
            problem = _check(prev.start, (*prev.segments, seg))
            if problem:
                raise fail(problem.split(": ", 1)[1], col)
            segments.append(seg)
            prev = cls(start, tuple(segments))
        if pos < len(toks):
            raise fail(f"text after END: {toks[pos][0]!r}", toks[pos][1])
        return prev


def piecewise_features(values: ArrayLike, decimals: int = 2, tolerance: float = 1.0,
                       max_segments: int = 16) -> PiecewiseCurve:
    """The piecewise description of one periodic cycle sampled at phases i/N (the CMA's
    starting point when a curve comes from another representation).

    START holds the phase-0 value; a knot goes at every local extremum of the samples, then,
    while some sample is more than `tolerance` degrees off and there are fewer than
    `max_segments` segments, at the sample worst off (the eased segments of eq 6.1 cannot
    follow a shoulder between two extrema); a closing WAVE returns to the START value at phase
    1 so the cycle joins up. Knots are MAX when they rise from the previous one, else MIN.
    Values and positions are rounded to `decimals` (what a person edits)."""
    y = np.asarray(values, dtype=np.float64)
    if y.ndim != 1 or y.size < 4 or not np.isfinite(y).all():
        raise PiecewiseError("need at least 4 finite samples of one cycle")
    n = y.size
    phase = np.arange(n) / n
    # local extrema of the periodic samples; a flat run counts once, at its start
    d = np.sign(np.diff(np.append(y, y[0])))
    for i in range(n):  # a flat step keeps the previous step's direction
        if d[i] == 0:
            d[i] = d[i - 1]
    knots = {i for i in range(1, n) if d[i] != d[i - 1] and d[i] != 0}

    def build(indices: set[int]) -> PiecewiseCurve:
        start = round(float(y[0]), decimals)
        segments: list[Segment] = []
        prev_value, prev_pos = start, 0.0
        for i in sorted(indices):
            pos, value = round(i / n, decimals), round(float(y[i]), decimals)
            if pos <= prev_pos or pos >= 1.0:
                continue
            segments.append(Segment("MAX" if value >= prev_value else "MIN", value, pos))
            prev_value, prev_pos = value, pos
        segments.append(Segment("WAVE", start, 1.0))
        return PiecewiseCurve(start, tuple(segments))

    curve = build(knots)
    while len(curve.segments) < max_segments:
        error = np.abs(curve.evaluate(phase) - y)
        worst = int(np.argmax(error))
        if error[worst] <= tolerance or worst == 0 or worst in knots:
            break
        knots.add(worst)
        curve = build(knots)
    return curve
