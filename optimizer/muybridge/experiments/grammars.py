"""Motion grammars for an optimisation: template + seed curves + values (+ extensions) -> BNF.

The seed gait's curves become the template's seed curves: sums of sinusoids as
(offset, [(k, amplitude, phase)]) so that the numerical grammar can vary each term; other
expressions (e.g. an optimised gait with appended functions, the terrain grammar's seed) as
text. Extensions (`grammars/stance_warp.bnf`) are template fragments whose first rule wraps
the motion grammar's `<prog>`; they are written in front of the template, so their first rule
becomes the start symbol.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import GRAMMAR_DIR
from ..errors import ConfigError
from ..ge import Grammar, parse_grammar
from ..ge.writer import SeedCurve, Sinusoids, write_grammar
from ..motion.bones import SYM_CURVES
from ..motion.expr import parse_expression
from ..motion.gaitfile import ExprCurve, load_gait, read_gait_blocks

if TYPE_CHECKING:  # config reads EXTENSIONS from here
    from .config import OptimiseConfig


def seed_curves(path: str | Path) -> list[SeedCurve]:
    """The curves of a gait file's first block, as the Grammar Writer takes them."""
    blocks = read_gait_blocks(path) if Path(path).suffix != ".json" else [load_gait(path)]
    out: list[SeedCurve] = []
    for curve in blocks[0].curves.values():
        if not isinstance(curve, ExprCurve):
            raise ConfigError("seed curves must be SIN expressions", file=path)
        s = curve.sinusoids
        text = curve.to_text()
        if s is not None and s.to_text() == text:
            out.append((s.offset, [(t.harmonic, t.amplitude, t.phase) for t in s.terms]))
        else:
            out.append(text)
    return out


#: Extensions: grammar fragments in grammars/NAME.bnf, put before the motion grammar (their
#: first rule wraps <prog> and becomes the start symbol) or after it (rules the motion
#: grammar's seed curves refer to).
EXTENSIONS = {"swing_gain": "before", "stance_warp": "before", "seed_gain": "after"}


def free_mask(free: Sequence[str] | None) -> list[bool] | None:
    """Per SYM curve, whether it may evolve (None: all)."""
    if free is None:
        return None
    return [name in free for name in SYM_CURVES]


def extension_path(name: str) -> Path:
    p = GRAMMAR_DIR / f"{name}.bnf"
    if name not in EXTENSIONS or not p.is_file():
        raise ConfigError(f"no grammar extension {name!r}",
                          hint=f"extensions: {', '.join(EXTENSIONS)}")
    return p


def _terms_text(terms: list[tuple[float, float, float]]) -> str:

    return Sinusoids(0, tuple(terms)).text()[1:]  # drop the leading "0"


def gained_curves(curves: list[SeedCurve]) -> list[SeedCurve]:
    """The `seed_gain` extension: each seed curve with a scaled-and-shifted alternative
    (`grammars/seed_gain.bnf`). Sums of sinusoids scale about their offset (their mean);
    other expressions about their mean over a cycle."""

    out: list[SeedCurve] = []
    for c in curves:
        if isinstance(c, str):
            mean = float(np.mean(parse_expression(c).evaluate(t=np.arange(512) / 512)))
            m = f"{mean:.4f}".rstrip("0").rstrip(".")
            out.append(f"{c} | {m} + <seed_shift> + <seed_gain> * ( {c} - {m} )")
        else:
            offset, terms = c
            seed = Sinusoids(offset, tuple(tuple(t) for t in terms)).text()
            off = Sinusoids(offset, ()).text()
            body = _terms_text(list(terms)).lstrip("+") or "0"
            out.append(f"{seed} | {off} + <seed_shift> + <seed_gain> * ( {body} )")
    return out


def grammar_text(config: OptimiseConfig, free: Sequence[str] | None = None) -> str:
    """The BNF of the config's grammar (with `free` overriding the config's own list)."""
    template_path = config.grammar_path()
    if "swing_gain" in config.extensions and "stance_warp" not in config.extensions:
        raise ConfigError("the swing_gain extension wraps the stance warp's rule: list "
                          "both, extensions = [\"swing_gain\", \"stance_warp\", ...]",
                          file=config.source)
    # in EXTENSIONS' order: swing_gain's rule wraps stance_warp's, which wraps <prog>
    before = [extension_path(e) for e in EXTENSIONS
              if e in config.extensions and EXTENSIONS[e] == "before"]
    after = [extension_path(e) for e in config.extensions if EXTENSIONS.get(e) == "after"]
    for e in config.extensions:
        extension_path(e)
    parts = before + [template_path] + after
    template = "\n".join(p.read_text(encoding="utf-8").rstrip("\n") + "\n" for p in parts)
    source = " + ".join(str(p.relative_to(GRAMMAR_DIR.parent)) if p.is_relative_to(
        GRAMMAR_DIR.parent) else str(p) for p in parts)
    seed = config.seed_path()
    curves = seed_curves(seed) if seed is not None else []
    if "seed_gain" in config.extensions:
        if "curve_varied" in template_path.read_text(encoding="utf-8"):
            raise ConfigError("the seed_gain extension needs a template that writes seed "
                              "curves with {{curve i}}, not {{curve_varied}}",
                              file=config.source, hint="use it with concatenating grammars")
        curves = gained_curves(list(curves))
    mask = free_mask(free if free is not None else config.free)
    return write_grammar(template, source=source, curves=curves,
                         values=config.grammar_values, free=mask)


def build_grammar(config: OptimiseConfig, free: Sequence[str] | None = None) -> Grammar:
    text = grammar_text(config, free)
    return parse_grammar(text, source=f"{config.name}.bnf")


def seed_phenotype(config: OptimiseConfig) -> str | None:
    """The phenotype of the unmodified seed motion in the config's grammar (no appended
    functions, no gain, a zero stance warp), or None without seed data. Whether the grammar
    can write it is `ge.derive_genome`'s answer."""

    seed = config.seed_path()
    if seed is None:
        return None
    texts = [c if isinstance(c, str) else Sinusoids(c[0], tuple(tuple(t) for t in c[1])).text()
             for c in seed_curves(seed)]
    body = "\n".join(texts)
    if "stance_warp" in config.extensions:
        body = f"WARP 0 0\n{body}"
    if "swing_gain" in config.extensions:
        body = f"SWING 1 0.85 1 0.85\n{body}"
    return body
