"""GE phenotype -> gait motion (and the chapter-9 model and spring-damper lines): the one
parser of phenotype text, for the chapter-8 optimiser and the chapter-9 studies alike.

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

``SWING k_fore p_fore k_hind p_hind``
    (in force like WARP, and applied after it) the swing gain (`grammars/swing_gain.bnf`):
    every fore (hind) limb curve c(t) becomes ``m + (c(t) - m) (1 - (1 - k) w(t))``, m its
    mean over the cycle and ``w(t) = ((1 + cos(2 PI (t - p))) / 2)^2`` a smooth bump of
    height 1 at phase p, 0 half a cycle away: the curve's excursion is scaled by k at p and
    less on either side. Why: GE's trots lift their hooves highest late in the swing (a
    second hump at 85-90 % of the cycle, results/swing-height), and the seed gains can only
    scale a whole curve. k = 1 leaves the curve as it is; 0 < k <= MAX_SWING_GAIN. Written
    out as a plain expression of t, as the warp is.

Chapter 9's lines (thesis §9.1-9.2), before the curves:

``MORPH f1 f2 ...``
    (first line only) the model: each body part's fraction of the way from the source model
    to the target (`morph.hybrid`); the morph layer checks their number.
``KD SELECTOR k b``
    spring-damper coefficients (a KD file rule, `sim.kd`), as many as the grammar writes.

A phenotype without curve lines is one of the spring-damper grammars' (its motion is fixed by
the study). Parsing uses the project's expression parser (`muybridge.motion.expr`), never
``eval``; numbers are ASCII decimals (`float` would read other scripts' digits). A phenotype
that is no such text raises `PhenotypeError`; the fitness turns that into the worst score.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import MuybridgeError
from ..motion.bones import CURVE_INFO, curve_names
from ..motion.expr import ExpressionError, parse_expression
from ..motion.gaitfile import ExprCurve, GaitMotion, format_gait

CYCLE_SEPARATOR = "T"
WARP_KEYWORD = "WARP"
SWING_KEYWORD = "SWING"
MORPH_KEYWORD = "MORPH"
KD_KEYWORD = "KD"
MAX_LINES = 10_000  # a phenotype is a few dozen lines; anything longer is not a motion
MAX_WARP = 0.3  # |d| below 1/PI keeps the warp monotonic (u' >= 1 - PI |d| > 0.05)
MAX_SWING_GAIN = 2.0  # k of a SWING line in (0, MAX_SWING_GAIN]
#: samples of a cycle at which a SWING line takes a curve's mean
SWING_MEAN_SAMPLES = 512

_T_TOKEN = re.compile(r"(?<![A-Za-z_0-9.])t(?![A-Za-z_0-9])")
_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?\Z", re.ASCII)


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


@dataclass(frozen=True)
class Swing:
    """Swing gain per limb pair (k, p of the module doc); k = 1 changes nothing."""

    k_fore: float = 1.0
    p_fore: float = 0.85
    k_hind: float = 1.0
    p_hind: float = 0.85

    def apply(self, text: str, limb: str) -> str:
        """The curve text (already warped) with the swing gain written out."""
        k, p = (self.k_fore, self.p_fore) if limb == "fore" else (self.k_hind, self.p_hind)
        if k == 1:
            return text
        try:
            values = parse_expression(text, variables=("t",)).evaluate(
                t=np.arange(SWING_MEAN_SAMPLES) / SWING_MEAN_SAMPLES)
        except ExpressionError:
            return text  # `motion` names the bad curve when it parses the text
        mean = float(np.mean(values))
        if not math.isfinite(mean):
            return text  # a non-finite curve stays one (the fitness scores it the worst)
        m = _num(mean)
        bump = f"((1+cos(2*PI*(t-{_num(p)})))/2)"
        return f"({m}+(({text})-{m})*(1-{_num(round(1 - k, 12))}*{bump}*{bump}))"


def swing_factor(t: np.ndarray, k: float, p: float) -> np.ndarray:
    """1 - (1 - k) w(t) of the swing gain (for tests and plots)."""
    w = ((1 + np.cos(2 * np.pi * (np.asarray(t) - p))) / 2) ** 2
    return 1 - (1 - k) * w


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


def ascii_number(word: str, what: str) -> float:
    """A finite ASCII decimal (`float()` alone accepts '٣', 'nan', 'inf' and '1_0')."""
    if not _NUMBER.match(word):
        raise PhenotypeError(f"{what}: {word!r} is not a number")
    value = float(word)
    if not math.isfinite(value):
        raise PhenotypeError(f"{what}: {word!r} is out of range")
    return value


@dataclass(frozen=True)
class Cycle:
    """One gait cycle's curve lines as written and the warp and swing gain in force for
    it."""

    warp: Warp
    lines: tuple[str, ...]
    swing: Swing = Swing()


@dataclass(frozen=True)
class Phenotype:
    """A parsed phenotype (module doc): the optional MORPH fractions, the KD lines, and the
    cycles of curve lines (none for a spring-damper-only phenotype)."""

    morph: tuple[float, ...] | None
    kd_lines: tuple[str, ...]
    cycles: tuple[Cycle, ...]

    @property
    def has_motion(self) -> bool:
        return any(c.lines for c in self.cycles)

    def curve_texts(self, symmetry: str = "SYM") -> list[list[str]]:
        """Per cycle, the curve texts with every extension applied (plain expressions)."""
        names = curve_names(symmetry)
        out = []
        for k, cycle in enumerate(self.cycles):
            if len(cycle.lines) != len(names):
                raise PhenotypeError(
                    f"cycle {k + 1}: {len(cycle.lines)} curve lines, a {symmetry} motion needs "
                    f"{len(names)} ({', '.join(names)})")
            texts = []
            for name, text in zip(names, cycle.lines, strict=True):
                limb = CURVE_INFO[name].limb
                if limb is None:
                    texts.append(text)
                    continue
                warped = warp_curve_text(text, cycle.warp.expression(limb))
                texts.append(cycle.swing.apply(warped, limb))
            out.append(texts)
        return out

    def motion(self, symmetry: str = "SYM") -> list[GaitMotion]:
        """The phenotype as gait motion blocks (one per cycle)."""
        names = curve_names(symmetry)
        blocks = []
        for k, texts in enumerate(self.curve_texts(symmetry)):
            curves = {}
            for name, text in zip(names, texts, strict=True):
                try:
                    curves[name] = ExprCurve(parse_expression(text, variables=("t",)))
                except ExpressionError as exc:
                    raise PhenotypeError(f"cycle {k + 1}, curve {name}: {exc.message}") \
                        from None
            blocks.append(GaitMotion("GAIT", "SIN", symmetry, curves))
        return blocks


def parse_phenotype(text: str) -> Phenotype:
    """The one parser of phenotype text (module doc)."""
    if not isinstance(text, str):
        raise PhenotypeError("a phenotype is text")
    raw = [line.strip() for line in text.splitlines()]
    lines = [line for line in raw if line]
    if len(lines) > MAX_LINES:
        raise PhenotypeError(f"a phenotype of {len(lines)} lines is not a motion")
    morph: tuple[float, ...] | None = None
    if lines and lines[0].split()[0] == MORPH_KEYWORD:
        words = lines[0].split()
        if len(words) < 2:
            raise PhenotypeError("a MORPH line needs its fractions")
        morph = tuple(ascii_number(w, "MORPH fraction") for w in words[1:])
        lines = lines[1:]
    kd: list[str] = []
    cycles: list[Cycle] = []
    warp, swing, current = Warp(), Swing(), []
    for line in lines:
        head = line.split()[0]
        if head == MORPH_KEYWORD:
            raise PhenotypeError("MORPH must be the first line")
        if head == KD_KEYWORD:
            kd.append(line)
        elif line == CYCLE_SEPARATOR:
            cycles.append(Cycle(warp, tuple(current), swing))
            current = []
        elif head in (WARP_KEYWORD, SWING_KEYWORD):
            if current:
                raise PhenotypeError(f"a {head} line must come before its cycle's curves")
            if head == WARP_KEYWORD:
                warp = _parse_warp(line)
            else:
                swing = _parse_swing(line)
        else:
            current.append(line)
    cycles.append(Cycle(warp, tuple(current), swing))
    return Phenotype(morph, tuple(kd), tuple(cycles))


def _parse_warp(line: str) -> Warp:
    parts = line.split()
    if len(parts) != 3:
        raise PhenotypeError(f"a WARP line needs two numbers (fore, hind), got {line!r}")
    fore, hind = (ascii_number(w, "WARP") for w in parts[1:])
    for v in (fore, hind):
        if abs(v) > MAX_WARP:
            raise PhenotypeError(f"WARP values must lie within +-{MAX_WARP}, got {line!r}")
    return Warp(fore, hind)


def _parse_swing(line: str) -> Swing:
    parts = line.split()
    if len(parts) != 5:
        raise PhenotypeError("a SWING line needs four numbers (fore gain, fore phase, hind "
                             f"gain, hind phase), got {line!r}")
    kf, pf, kh, ph = (ascii_number(w, "SWING") for w in parts[1:])
    for k in (kf, kh):
        if not 0 < k <= MAX_SWING_GAIN:
            raise PhenotypeError(f"SWING gains must lie in (0, {MAX_SWING_GAIN}], got {line!r}")
    for p in (pf, ph):
        if not 0 <= p <= 1:
            raise PhenotypeError(f"SWING phases must lie in [0, 1], got {line!r}")
    return Swing(kf, pf, kh, ph)


def phenotype_motion(phenotype: str, symmetry: str = "SYM") -> list[GaitMotion]:
    """The phenotype's motion blocks (one per cycle)."""
    return parse_phenotype(phenotype).motion(symmetry)


def phenotype_gait_text(phenotype: str, symmetry: str = "SYM",
                        comments: Sequence[str] = ()) -> str:
    """A gait file (App. C.1.1) holding the phenotype's motion, one GAIT block per cycle."""
    return format_gait(phenotype_motion(phenotype, symmetry), comments=comments)


def phenotype_warp(phenotype: str) -> list[Warp]:
    """The warp in force in each cycle (zero before the first WARP line)."""
    return [c.warp for c in parse_phenotype(phenotype).cycles]
