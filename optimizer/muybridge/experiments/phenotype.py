"""GE phenotype -> gait motion: the glue between a grammar's output and the physics horse.

A motion phenotype (thesis App. C.1.1: "a single summation of sinusoids string for each
movable bone") is text, one curve expression of the phase ``t`` per line in the bone order of
`muybridge.motion.bones` (12 curves for SYM, 21 for ASYM). The multi-cycle phenotypes of the
terrain grammar (Listing 8.3) hold several such sets separated by a line ``T``; each set drives
one gait cycle (see `muybridge.sim.control.gait_blocks`).

Extension lines (not in the thesis) may precede a curve set:

``WARP fore hind``
    (in force for its cycle and every later one, until the next WARP line)
    the stance phase warp (`grammars/stance_warp.bnf`): every fore-limb curve c(t) becomes
    c(u_fore(t)) and every hind-limb curve c(u_hind(t)), with
    ``u(t) = t + d * (1 - cos(2*PI*t)) / 2``. u keeps phase 0 (ground contact) and the cycle
    length, and moves the seed's half-cycle point by d: d < 0 spends longer in the first half
    of the cycle (stance, as the seed data's phase 0 is initial ground contact), d > 0 less.
    u is monotonic for |d| < 1/PI; warps are limited to |d| <= MAX_WARP. The warped curve is
    written out as a plain expression of t (t replaced by the warp expression), so gait files
    with warped curves are ordinary gait files for every consumer (KGTS, the Rust runtime).

Parsing uses the project's expression parser (`muybridge.motion.expr`), never ``eval``.
A phenotype that is not a valid motion raises `PhenotypeError`; the fitness turns that into
the worst score.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

from ..errors import MuybridgeError
from ..motion.bones import CURVE_INFO, curve_names
from ..motion.expr import ExpressionError, parse_expression
from ..motion.gaitfile import ExprCurve, GaitMotion, format_gait

CYCLE_SEPARATOR = "T"
WARP_KEYWORD = "WARP"
MAX_WARP = 0.3  # |d| below 1/PI keeps the warp monotonic (u' >= 1 - PI |d| > 0.05)

_T_TOKEN = re.compile(r"(?<![A-Za-z_0-9.])t(?![A-Za-z_0-9])")


class PhenotypeError(MuybridgeError):
    """A phenotype that is not a motion (wrong curve count, bad expression, bad extension)."""


@dataclass(frozen=True)
class Warp:
    """Stance phase warp per limb pair (d of `u(t) = t + d (1 - cos 2 PI t) / 2`)."""

    fore: float = 0.0
    hind: float = 0.0

    def expression(self, limb: str) -> str | None:
        d = self.fore if limb == "fore" else self.hind
        if d == 0:
            return None
        return f"(t+{_num(d)}*(1-cos(2*PI*t))/2)"


def warp_phase(t: float, d: float) -> float:
    """u(t) of the stance warp (for tests and plots)."""
    return t + d * (1 - math.cos(2 * math.pi * t)) / 2


def _num(value: float) -> str:
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


def warp_curve_text(text: str, expression: str | None) -> str:
    """The curve text with every ``t`` replaced by the warp expression."""
    if expression is None:
        return text
    return _T_TOKEN.sub(expression, text)


def split_cycles(phenotype: str) -> list[list[str]]:
    """The phenotype's lines per cycle (separator lines removed, blank lines dropped)."""
    cycles: list[list[str]] = [[]]
    for raw in phenotype.splitlines():
        line = raw.strip()
        if not line:
            continue
        if line == CYCLE_SEPARATOR:
            cycles.append([])
        else:
            cycles[-1].append(line)
    return cycles


def _parse_warp(line: str) -> Warp:
    parts = line.split()
    if len(parts) != 3:
        raise PhenotypeError(f"a WARP line needs two numbers (fore, hind), got {line!r}")
    try:
        fore, hind = float(parts[1]), float(parts[2])
    except ValueError:
        raise PhenotypeError(f"WARP values must be numbers, got {line!r}") from None
    for v in (fore, hind):
        if not (math.isfinite(v) and abs(v) <= MAX_WARP):
            raise PhenotypeError(f"WARP values must lie within +-{MAX_WARP}, got {line!r}")
    return Warp(fore, hind)


def phenotype_curves(phenotype: str, symmetry: str = "SYM") -> list[list[str]]:
    """Per cycle, the curve texts with every extension applied (plain expressions of t)."""
    names = curve_names(symmetry)
    out = []
    warp = Warp()
    for k, lines in enumerate(split_cycles(phenotype)):
        if lines and lines[0].split()[0] == WARP_KEYWORD:
            warp = _parse_warp(lines[0])
            lines = lines[1:]
        if len(lines) != len(names):
            raise PhenotypeError(
                f"cycle {k + 1}: {len(lines)} curve lines, a {symmetry} motion needs "
                f"{len(names)} ({', '.join(names)})")
        texts = []
        for name, text in zip(names, lines, strict=True):
            limb = CURVE_INFO[name].limb
            texts.append(warp_curve_text(text, warp.expression(limb) if limb else None))
        out.append(texts)
    return out


def phenotype_motion(phenotype: str, symmetry: str = "SYM") -> list[GaitMotion]:
    """The phenotype as gait motion blocks (one per cycle)."""
    names = curve_names(symmetry)
    blocks = []
    for k, texts in enumerate(phenotype_curves(phenotype, symmetry)):
        curves = {}
        for name, text in zip(names, texts, strict=True):
            try:
                curves[name] = ExprCurve(parse_expression(text, variables=("t",)))
            except ExpressionError as exc:
                raise PhenotypeError(f"cycle {k + 1}, curve {name}: {exc.message}") from None
        blocks.append(GaitMotion("GAIT", "SIN", symmetry, curves))
    return blocks


def phenotype_gait_text(phenotype: str, symmetry: str = "SYM",
                        comments: Sequence[str] = ()) -> str:
    """A gait file (App. C.1.1) holding the phenotype's motion, one GAIT block per cycle."""
    return format_gait(phenotype_motion(phenotype, symmetry), comments=comments)


def phenotype_warp(phenotype: str) -> list[Warp]:
    """The warp in force in each cycle (zero before the first WARP line)."""
    out = []
    warp = Warp()
    for lines in split_cycles(phenotype):
        if lines and lines[0].split()[0] == WARP_KEYWORD:
            warp = _parse_warp(lines[0])
        out.append(warp)
    return out
