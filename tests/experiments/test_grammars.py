"""The run grammars: templates + seed + extensions; every mapped phenotype is a motion."""

from __future__ import annotations

import numpy as np
import pytest

from muybridge import DATA_DIR
from muybridge.errors import ConfigError
from muybridge.experiments.config import load_config, parse_config
from muybridge.experiments.grammars import (
    build_grammar,
    grammar_text,
    seed_curves,
    seed_phenotype,
)
from muybridge.ge import Mapper, ramped_half_and_half
from muybridge.ge.derive import derive_genome
from muybridge.motion.gaitfile import load_gait
from muybridge.motion.phenotype import phenotype_motion

SEED = DATA_DIR / "seed" / "trot.gait"
T = np.linspace(0, 1, 64, endpoint=False)


def config(grammar="concatenating", extensions=(), seed=True, tables=None):
    data = {"optimise": {"name": "g", "grammar": grammar, "extensions": list(extensions),
                         **({"seed_gait": str(SEED)} if seed else {})}, **(tables or {})}
    return parse_config(data)


def phenotypes(grammar, n=20, seed=0):
    """Phenotypes of a ramped half-and-half population (the engine's initialisation)."""
    m = Mapper(grammar, 3)
    rng = np.random.default_rng(seed)
    genomes = ramped_half_and_half(grammar, n, rng, max_depth=10)
    return [r.phenotype for r in map(m.map, genomes) if r.valid]


@pytest.mark.parametrize("grammar, extensions, seed", [
    ("concatenating", (), True), ("concatenating", ("stance_warp", "seed_gain"), True),
    ("numerical", ("stance_warp",), True), ("numerical_concatenating", (), True),
    ("free", ("stance_warp",), False), ("sinusoidal", (), False),
    ("joint_freedom", (), True),
])
def test_every_grammar_maps_to_twelve_curve_motions(grammar, extensions, seed):
    g = build_grammar(config(grammar, extensions, seed))
    texts = phenotypes(g)
    assert len(texts) >= 10
    for text in texts:
        [block] = phenotype_motion(text)
        assert len(block.curves) == 12
        if "stance_warp" in extensions:
            assert text.startswith("WARP ")


def test_the_seed_itself_is_in_the_concatenating_language():
    g = build_grammar(config())
    seed = load_gait(SEED)
    # choosing the first alternative of every <fcurveI> gives the seed curves unchanged
    r = Mapper(g, 0).map([0] * 12)
    assert r.valid
    [block] = phenotype_motion(r.phenotype)
    for name, curve in seed.curves.items():
        np.testing.assert_allclose(block.curves[name].evaluate(T), curve.evaluate(T),
                                   atol=1e-9)


def test_seed_gain_alternative_scales_about_the_offset_and_shifts():
    text = grammar_text(config(extensions=("seed_gain",)))
    line = next(x for x in text.splitlines() if x.startswith("<curve0> ::="))
    seed_text, gained = [p.strip() for p in line.split("::=", 1)[1].split("|")]
    assert gained.startswith("0.694 + <seed_shift> + <seed_gain> * (")
    # substitute gain 2, shift -5 by hand: 0.694 - 5 + 2 * (curve - 0.694)
    from muybridge.motion.expr import parse_expression

    seed_v = parse_expression(seed_text).evaluate(t=T)
    v = parse_expression(gained.replace("<seed_shift>", "-5").replace("<seed_gain>", "2")
                         ).evaluate(t=T)
    np.testing.assert_allclose(v, 0.694 - 5 + 2 * (seed_v - 0.694), atol=1e-9)
    assert "<seed_gain> ::= 0.5 | 0.55 | ... | 2.5" in text


def test_joint_freedom_holds_frozen_joints_static():
    c = config("joint_freedom", tables={"grammar": {"free": ["scapula", "humerus", "femur"]}})
    g = build_grammar(c)
    for text in phenotypes(g, 10):
        lines = text.splitlines()
        assert [x == "0" for x in lines] == [False, False, True, True, True, False, True,
                                             True, True, True, True, True]


def test_seed_curves_keep_sinusoid_terms():
    curves = seed_curves(SEED)
    offset, terms = curves[0]
    assert offset == pytest.approx(0.694) and terms[0][:2] == (1, pytest.approx(7.837))


def test_seed_gain_refuses_term_varying_templates():
    with pytest.raises(ConfigError, match="seed_gain"):
        grammar_text(config("numerical", ("seed_gain",)))


def test_unknown_extension_is_an_error():
    with pytest.raises(ConfigError, match="extensions. names unknown entries: wings"):
        grammar_text(config(extensions=("wings",)))


def test_committed_configs_build(tmp_path):
    from muybridge.experiments.config import EXPERIMENT_DIR, load_toml

    for p in sorted(EXPERIMENT_DIR.glob("*.toml")):
        data, _ = load_toml(p)
        if "optimise" in data and (p.parent.parent.parent / data["optimise"].get(
                "seed_gait", "data/seed/trot.gait")).exists():
            build_grammar(load_config(p))


def test_swing_gain_wraps_the_stance_warp_and_writes_the_seed_unchanged():
    c = config(extensions=("stance_warp", "swing_gain", "seed_gain"))
    g = build_grammar(c)
    for text in phenotypes(g, 10):
        assert text.startswith("SWING ") and text.splitlines()[1].startswith("WARP ")
        [block] = phenotype_motion(text)
        assert len(block.curves) == 12
    seed = seed_phenotype(c)
    assert seed.startswith("SWING 1 0.85 1 0.85\nWARP 0 0\n")
    assert derive_genome(g, seed) is not None
    [block] = phenotype_motion(seed)
    for name, curve in load_gait(SEED).curves.items():
        np.testing.assert_allclose(block.curves[name].evaluate(T), curve.evaluate(T),
                                   atol=1e-9)
    with pytest.raises(ConfigError, match="swing_gain extension wraps the stance warp"):
        grammar_text(config(extensions=("swing_gain",)))
