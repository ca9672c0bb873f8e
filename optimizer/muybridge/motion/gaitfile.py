"""Gait motion data files (thesis App. C.1.1), their JSON equivalent, and the curve types.

Text form, one item per line::

    # comments (anything after '#') and blank lines are ignored
    GAIT | TRANSITION | ADJUSTER   gait or transition motion data, or a gait adjuster
    SIN | PIECE | DISC       sum-of-sinusoids expressions, piecewise strings, or discrete
                             data points (N numbers per curve, phases i/N, read through their
                             periodic cubic B-spline: the MDDE's representation, §7.2.2)
    SYM | ASYM               12 curves (one per fore/hind bone) or 21 (left and right)
    <one curve per line, in the order of muybridge.motion.bones>
    ENDGAIT                  (ENDADJUSTER for an ADJUSTER block)
    ... more GAIT/TRANSITION blocks may follow (e.g. successive cycles) ...
    END_OF_FILE

A SIN curve is any expression of `muybridge.motion.expr` in the variable t (GE phenotypes
append sin/cos functions to the seed); a PIECE curve is a `PiecewiseCurve` string. An
ADJUSTER block (thesis §10.2, Fig. 10.1: added to a gait's curves, a function of the phase t
and the Froude number Fr) is always SIN and its expressions may use Fr as well. Every error is
a `GaitFileError` naming the file and line.

JSON form (``muybridge gait`` format, version 1)::

    {"format": "muybridge-gait", "format_version": 1, "comments": [...],
     "blocks": [{"kind": "GAIT", "representation": "SIN", "symmetry": "SYM",
                 "curves": [{"name": "scapula", "expression": "...", "ast": {...},
                             "sinusoids": {"offset": ..., "terms": [{"amplitude": ...,
                                           "harmonic": ..., "phase": ...}]} | null}, ...]}]}

PIECE curves carry ``"piecewise": "START ... END"`` instead of expression/ast/sinusoids, DISC
curves ``"values": [...]``. The
reader takes the AST (what the Rust runtime evaluates) and checks that the text agrees.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike

from ..errors import MuybridgeError
from ..fileio import read_user_json, read_user_text, write_json_atomic, write_text_atomic
from .bones import curve_names
from .discrete import DiscreteCurve
from .expr import Expr, ExpressionError, parse_expression
from .piecewise import PiecewiseCurve, PiecewiseError
from .sinusoids import SumOfSinusoids

KINDS = ("GAIT", "TRANSITION", "ADJUSTER")
REPRESENTATIONS = ("SIN", "PIECE", "DISC")
SYMMETRIES = ("SYM", "ASYM")
END_BLOCK = "ENDGAIT"
END_ADJUSTER = "ENDADJUSTER"
END_FILE = "END_OF_FILE"
JSON_FORMAT = "muybridge-gait"
JSON_VERSION = 1


class GaitFileError(MuybridgeError):
    """A malformed gait motion file (text or JSON)."""


def block_end(kind: str) -> str:
    return END_ADJUSTER if kind == "ADJUSTER" else END_BLOCK


def curve_variables(kind: str) -> tuple[str, ...]:
    """Variables a block's SIN expressions may use."""
    return ("t", "Fr") if kind == "ADJUSTER" else ("t",)


class Curve(Protocol):
    def evaluate(self, phase: ArrayLike) -> np.ndarray: ...

    def to_text(self) -> str: ...


@dataclass(frozen=True)
class ExprCurve:
    """A SIN curve: an expression of the phase t (degrees)."""

    expr: Expr

    def evaluate(self, phase: ArrayLike, froude: ArrayLike | None = None) -> np.ndarray:
        if froude is None:
            if "Fr" in self.expr.variables:
                raise ValueError("this curve depends on Fr: pass froude=")
            return self.expr.evaluate(t=phase)
        return self.expr.evaluate(t=phase, Fr=froude)

    def to_text(self) -> str:
        return self.expr.to_text()

    @property
    def sinusoids(self) -> SumOfSinusoids | None:
        """The sum of sinusoids (numbers exactly as written when the text is in the thesis
        form, else the simplifier's canonical form), or None if the expression is not one."""
        try:
            return SumOfSinusoids.from_expr(self.expr)
        except ExpressionError:
            return None

    @classmethod
    def from_sinusoids(cls, s: SumOfSinusoids, decimals: int | None = None) -> ExprCurve:
        return cls(parse_expression(s.to_text(decimals), variables=("t",)))


@dataclass(frozen=True)
class GaitMotion:
    """One GAIT or TRANSITION block: a curve per bone, in `bones.curve_names(symmetry)` order."""

    kind: str
    representation: str
    symmetry: str
    curves: dict[str, Curve] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}")
        if self.representation not in REPRESENTATIONS:
            raise ValueError(f"representation must be one of {REPRESENTATIONS}")
        names = curve_names(self.symmetry)
        if tuple(self.curves) != names:
            missing = [n for n in names if n not in self.curves]
            extra = [n for n in self.curves if n not in names]
            raise ValueError(f"{self.symmetry} needs curves {list(names)} in that order"
                             + (f"; missing {missing}" if missing else "")
                             + (f"; unexpected {extra}" if extra else ""))
        if self.kind == "ADJUSTER" and self.representation != "SIN":
            raise ValueError("an ADJUSTER block holds SIN curves")
        want = {"SIN": ExprCurve, "PIECE": PiecewiseCurve,
                "DISC": DiscreteCurve}[self.representation]
        for name, curve in self.curves.items():
            if not isinstance(curve, want):
                raise ValueError(f"{name}: a {self.representation} block holds "
                                 f"{want.__name__} curves, not {type(curve).__name__}")

    def evaluate(self, phase: ArrayLike, froude: ArrayLike | None = None
                 ) -> dict[str, np.ndarray]:
        """Every curve at `phase` (degrees); adjusters also need the Froude number."""
        if froude is None:
            return {name: curve.evaluate(phase) for name, curve in self.curves.items()}
        return {name: curve.evaluate(phase, froude)  # type: ignore[call-arg]
                for name, curve in self.curves.items()}


# ----------------------------------------------------------------------------- text form


def _strip(line: str) -> str:
    return line.split("#", 1)[0].strip()


def parse_gait_blocks(text: str, *, file: str | Path | None = None) -> list[GaitMotion]:
    """Every GAIT/TRANSITION block of a gait file's text."""
    fname = str(file) if file is not None else "<gait>"
    lines = [(n, _strip(raw)) for n, raw in enumerate(text.splitlines(), start=1)]
    lines = [(n, s) for n, s in lines if s]
    last_line = len(text.splitlines()) or 1

    def fail(msg: str, line: int, hint: str | None = None) -> GaitFileError:
        return GaitFileError(msg, file=fname, line=line, hint=hint)

    def keyword(i: int, allowed: Sequence[str], what: str) -> str:
        if i >= len(lines):
            raise fail(f"file ends where {what} ({' or '.join(allowed)}) is expected", last_line)
        n, word = lines[i]
        if word not in allowed:
            hint = "keywords are upper case" if word.upper() in allowed else None
            raise fail(f"expected {what} ({' or '.join(allowed)}), found {word!r}", n, hint)
        return word

    blocks: list[GaitMotion] = []
    i = 0
    while True:
        if i >= len(lines):
            raise fail(f"missing {END_FILE}", last_line, hint=f"end the file with {END_FILE}")
        if lines[i][1] == END_FILE:
            if not blocks:
                raise fail("no GAIT or TRANSITION block before END_OF_FILE", lines[i][0])
            if i + 1 < len(lines):
                raise fail(f"text after {END_FILE}: {lines[i + 1][1][:40]!r}", lines[i + 1][0])
            return blocks
        kind = keyword(i, KINDS, "a block keyword")
        rep = keyword(i + 1, ("SIN",) if kind == "ADJUSTER" else REPRESENTATIONS,
                      "the representation")
        sym = keyword(i + 2, SYMMETRIES, "the symmetry")
        i += 3
        end = block_end(kind)
        names = curve_names(sym)
        curves: dict[str, Curve] = {}
        for name in names:
            if i >= len(lines):
                raise fail(f"file ends after {len(curves)} of {len(names)} {sym} curves",
                           last_line, hint=f"next curve: {name}; then {END_BLOCK}")
            n, body = lines[i]
            if body in (END_BLOCK, END_ADJUSTER, END_FILE, *KINDS):
                raise fail(f"{body} after {len(curves)} curves: a {sym} block needs "
                           f"{len(names)} curves ({', '.join(names)})", n,
                           hint=f"missing from {name} on")
            curves[name] = _parse_curve(body, rep, fname, n, name, curve_variables(kind))
            i += 1
        if i >= len(lines):
            raise fail(f"missing {end} after the {len(names)} curves", last_line)
        n, body = lines[i]
        if body != end:
            if body in (END_BLOCK, END_ADJUSTER):
                raise fail(f"a {kind} block ends with {end}, not {body}", n)
            if body in (END_FILE, *KINDS):
                raise fail(f"missing {end} before {body}", n)
            raise fail(f"expected {end} after {len(names)} {sym} curves, found another "
                       f"line (too many curves?)", n)
        i += 1
        blocks.append(GaitMotion(kind, rep, sym, curves))


def _parse_curve(body: str, rep: str, fname: str, line: int, name: str,
                 variables: tuple[str, ...] = ("t",)) -> Curve:
    try:
        if rep == "SIN":
            return ExprCurve(parse_expression(body, variables=variables, file=fname, line=line))
        if rep == "DISC":
            return DiscreteCurve.parse(body)
        return PiecewiseCurve.parse(body, file=fname, line=line)
    except (ExpressionError, PiecewiseError) as exc:
        raise GaitFileError(f"curve {name}: {exc.message}", file=fname, line=line,
                            hint=exc.hint) from None
    except ValueError as exc:  # DISC data points
        raise GaitFileError(f"curve {name}: {exc}", file=fname, line=line,
                            hint="a DISC curve is N >= 4 finite numbers") from None


def parse_gait(text: str, *, file: str | Path | None = None) -> GaitMotion:
    """A gait file's text with exactly one block."""
    blocks = parse_gait_blocks(text, file=file)
    if len(blocks) != 1:
        raise GaitFileError(f"expected one GAIT/TRANSITION block, found {len(blocks)}",
                            file=str(file) if file else "<gait>", line=1,
                            hint="use read_gait_blocks for multi-block files")
    return blocks[0]


def format_gait(gait: GaitMotion | Sequence[GaitMotion], *,
                comments: Sequence[str] = ()) -> str:
    blocks = [gait] if isinstance(gait, GaitMotion) else list(gait)
    out = [f"# {c}" if c else "#" for line in comments for c in line.splitlines() or [""]]
    for block in blocks:
        out += [block.kind, block.representation, block.symmetry]
        out += [curve.to_text() for curve in block.curves.values()]
        out.append(block_end(block.kind))
    out.append(END_FILE)
    return "\n".join(out) + "\n"


def read_gait_blocks(path: str | Path) -> list[GaitMotion]:
    path = Path(path)
    return parse_gait_blocks(read_user_text(path, "gait file", GaitFileError), file=path)


def read_gait(path: str | Path) -> GaitMotion:
    blocks = read_gait_blocks(path)
    if len(blocks) != 1:
        raise GaitFileError(f"expected one GAIT/TRANSITION block, found {len(blocks)}",
                            file=path, line=1)
    return blocks[0]


def write_gait(path: str | Path, gait: GaitMotion | Sequence[GaitMotion], *,
               comments: Sequence[str] = ()) -> Path:
    return write_text_atomic(path, format_gait(gait, comments=comments))


# ----------------------------------------------------------------------------- JSON form


def _curve_json(name: str, curve: Curve) -> dict[str, Any]:
    if isinstance(curve, ExprCurve):
        s = curve.sinusoids
        return {
            "name": name,
            "expression": curve.to_text(),
            "ast": curve.expr.to_json(),
            "sinusoids": None if s is None else {
                "offset": s.offset,
                "terms": [{"amplitude": t.amplitude, "harmonic": t.harmonic, "phase": t.phase}
                          for t in s.terms],
            },
        }
    if isinstance(curve, PiecewiseCurve):
        return {"name": name, "piecewise": curve.to_text()}
    if isinstance(curve, DiscreteCurve):
        return {"name": name, "values": [float(v) for v in curve.values]}
    raise TypeError(f"unknown curve type {type(curve).__name__}")


def gait_to_json(gait: GaitMotion | Sequence[GaitMotion], *,
                 comments: Sequence[str] = ()) -> dict[str, Any]:
    blocks = [gait] if isinstance(gait, GaitMotion) else list(gait)
    return {
        "format": JSON_FORMAT,
        "format_version": JSON_VERSION,
        "comments": list(comments),
        "units": "degrees from the square-standing joint angle; phase t in [0, 1); "
                 "ADJUSTER curves also take the Froude number Fr",
        "blocks": [{
            "kind": b.kind, "representation": b.representation, "symmetry": b.symmetry,
            "curves": [_curve_json(n, c) for n, c in b.curves.items()],
        } for b in blocks],
    }


def gait_blocks_from_json(obj: Any, *, file: str | Path | None = None) -> list[GaitMotion]:
    fname = str(file) if file is not None else "<gait json>"

    def fail(msg: str) -> GaitFileError:
        return GaitFileError(msg, file=fname)

    if not isinstance(obj, Mapping) or obj.get("format") != JSON_FORMAT:
        raise fail(f"not a gait JSON file (expected \"format\": \"{JSON_FORMAT}\")")
    if obj.get("format_version") != JSON_VERSION:
        raise fail(f"format_version {obj.get('format_version')!r} is not {JSON_VERSION}")
    raw_blocks = obj.get("blocks")
    if not isinstance(raw_blocks, list) or not raw_blocks:
        raise fail("'blocks' must be a non-empty list")
    blocks = []
    for bi, b in enumerate(raw_blocks):
        where = f"blocks[{bi}]"
        if not isinstance(b, Mapping):
            raise fail(f"{where} must be an object")
        kind, rep, sym = b.get("kind"), b.get("representation"), b.get("symmetry")
        if kind not in KINDS or rep not in REPRESENTATIONS or sym not in SYMMETRIES:
            raise fail(f"{where}: kind/representation/symmetry must be one of "
                       f"{KINDS}/{REPRESENTATIONS}/{SYMMETRIES}")
        names = curve_names(sym)
        raw_curves = b.get("curves")
        if not isinstance(raw_curves, list) or len(raw_curves) != len(names):
            raise fail(f"{where}: a {sym} block needs {len(names)} curves")
        curves: dict[str, Curve] = {}
        for ci, (c, name) in enumerate(zip(raw_curves, names, strict=True)):
            cw = f"{where}.curves[{ci}]"
            if not isinstance(c, Mapping) or c.get("name") != name:
                raise fail(f"{cw}: expected the curve named {name!r}")
            try:
                if rep == "SIN":
                    variables = curve_variables(kind)
                    expr = Expr.from_json(c.get("ast"), variables=variables)
                    text = c.get("expression")
                    if text is not None and parse_expression(text, variables=variables) != expr:
                        raise fail(f"{cw} ({name}): 'expression' and 'ast' disagree")
                    curves[name] = ExprCurve(expr)
                elif rep == "DISC":
                    values = c.get("values")
                    if not (isinstance(values, list) and all(
                            isinstance(v, int | float) and not isinstance(v, bool)
                            for v in values)):
                        raise fail(f"{cw} ({name}): needs a 'values' list of numbers")
                    try:
                        curves[name] = DiscreteCurve(np.asarray(values, dtype=float))
                    except ValueError as exc:
                        raise fail(f"{cw} ({name}): {exc}") from None
                else:
                    text = c.get("piecewise")
                    if not isinstance(text, str):
                        raise fail(f"{cw} ({name}): needs a 'piecewise' string")
                    curves[name] = PiecewiseCurve.parse(text)
            except (ExpressionError, PiecewiseError) as exc:
                raise fail(f"{cw} ({name}): {exc.message}") from None
        blocks.append(GaitMotion(kind, rep, sym, curves))
    return blocks


def read_gait_json_blocks(path: str | Path) -> list[GaitMotion]:
    path = Path(path)
    return gait_blocks_from_json(read_user_json(path, "gait file", GaitFileError), file=path)


def write_gait_json(path: str | Path, gait: GaitMotion | Sequence[GaitMotion], *,
                    comments: Sequence[str] = ()) -> Path:
    return write_json_atomic(path, gait_to_json(gait, comments=comments))


def load_gait(path: str | Path) -> GaitMotion:
    """A single-block gait from a .gait text file or its .json equivalent."""
    path = Path(path)
    blocks = read_gait_json_blocks(path) if path.suffix == ".json" else read_gait_blocks(path)
    if len(blocks) != 1:
        raise GaitFileError(f"expected one GAIT/TRANSITION block, found {len(blocks)}",
                            file=path, line=1)
    return blocks[0]
