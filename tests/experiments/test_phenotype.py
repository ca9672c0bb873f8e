"""Phenotype -> gait motion: curve order, the stance phase warp, multi-cycle phenotypes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from muybridge.motion.bones import SYM_CURVES
from muybridge.motion.gaitfile import parse_gait_blocks
from muybridge.motion.phenotype import (
    MAX_WARP,
    SWING_MEAN_SAMPLES,
    PhenotypeError,
    parse_phenotype,
    phenotype_gait_text,
    phenotype_motion,
    phenotype_warp,
    swing_factor,
    warp_phase,
)

# one distinct, easily checked curve per bone: curve i = i + sin(2 PI t) * (i + 1)
CURVES = [f"{i}+{i + 1}*sin(1*2*PI*t)" for i in range(12)]
T = np.linspace(0, 1, 41)


def expected(i: int, phase: np.ndarray) -> np.ndarray:
    return i + (i + 1) * np.sin(2 * np.pi * phase)


def test_twelve_lines_are_the_sym_curves_in_order():
    [block] = phenotype_motion("\n".join(CURVES))
    assert tuple(block.curves) == SYM_CURVES
    for i, name in enumerate(SYM_CURVES):
        np.testing.assert_allclose(block.curves[name].evaluate(T), expected(i, T), atol=1e-12)


@given(st.floats(-MAX_WARP, MAX_WARP))
def test_warp_keeps_contact_and_cycle_and_moves_half_cycle_by_d(d):
    assert warp_phase(0.0, d) == 0.0
    assert warp_phase(1.0, d) == pytest.approx(1.0, abs=1e-12)
    assert warp_phase(0.5, d) == pytest.approx(0.5 + d, abs=1e-12)
    # monotonic: u'(t) = 1 + PI d sin(2 PI t) > 0 for |d| < 1/PI
    u = np.array([warp_phase(t, d) for t in np.linspace(0, 1, 401)])
    assert np.all(np.diff(u) > 0)


def test_warp_applies_per_limb_pair_and_spares_the_neck():
    text = "WARP -0.2 0.1\n" + "\n".join(CURVES)
    [block] = phenotype_motion(text)
    for i, name in enumerate(SYM_CURVES):
        d = -0.2 if i < 5 else (0.1 if i < 9 else 0.0)
        u = T + d * (1 - np.cos(2 * np.pi * T)) / 2  # written out independently
        np.testing.assert_allclose(block.curves[name].evaluate(T), expected(i, u), atol=1e-12)
    assert phenotype_warp(text)[0].fore == -0.2


def test_warped_gait_file_is_a_plain_gait_file_with_the_same_curves():
    text = "WARP -0.2 0.1\n" + "\n".join(CURVES)
    [reread] = parse_gait_blocks(phenotype_gait_text(text, comments=["test"]))
    [block] = phenotype_motion(text)
    for name in SYM_CURVES:
        np.testing.assert_array_equal(reread.curves[name].evaluate(T),
                                      block.curves[name].evaluate(T))


def test_cycles_separated_by_T_and_a_warp_holds_until_the_next():
    second = [f"{10 * i}" for i in range(12)]
    text = "WARP 0.1 0.1\n" + "\n".join(CURVES) + "\nT\n" + "\n".join(second) + "\nT\n" + \
        "WARP 0 0\n" + "\n".join(CURVES)
    blocks = phenotype_motion(text)
    assert len(blocks) == 3
    assert blocks[1].curves["radius"].evaluate(0.3) == pytest.approx(20.0)
    assert [w.fore for w in phenotype_warp(text)] == [0.1, 0.1, 0.0]
    # the third cycle is unwarped
    np.testing.assert_allclose(blocks[2].curves["scapula"].evaluate(T), expected(0, T))
    texts = parse_phenotype(text).curve_texts()
    assert "cos" in texts[0][0] and "cos" not in texts[2][0]


@pytest.mark.parametrize("text, message", [
    ("\n".join(CURVES[:11]), "11 curve lines"),
    ("WARP 0.1\n" + "\n".join(CURVES), "two numbers"),
    ("WARP 0.5 0\n" + "\n".join(CURVES), "within"),
    ("WARP a b\n" + "\n".join(CURVES), "is not a number"),
    ("\n".join(CURVES[:11] + ["1+*t"]), "curve head"),
    ("\n".join(CURVES[:11] + ["sin(Fr)"]), "curve head"),
])
def test_bad_phenotypes_raise_phenotype_errors(text, message):
    with pytest.raises(PhenotypeError, match=message):
        phenotype_motion(text)


def test_division_by_zero_is_a_motion_with_nonfinite_values_not_an_error():
    [block] = phenotype_motion("\n".join(CURVES[:11] + ["1/(t-t)"]))
    assert not math.isfinite(float(block.curves["head"].evaluate(0.2)))


def test_one_parser_reads_chapter_9_lines_and_refuses_what_is_no_phenotype():
    body = "\n".join(["0"] * 12)
    p = parse_phenotype(f"MORPH 0.5 0.25 1\nKD * 1000 50\nKD *_hock 2000 60\n{body}\n")
    assert p.morph == (0.5, 0.25, 1.0) and len(p.kd_lines) == 2 and p.has_motion
    assert not parse_phenotype("KD * 1000 50\n").has_motion
    for bad, match in ((f"KD * 1 1\nMORPH 1 1 1\n{body}", "first line"),
                       (f"MORPH \u0663 1 1\n{body}", "not a number"),  # Arabic-Indic 3
                       (f"WARP nan 0\n{body}", "not a number"),
                       (f"0\nWARP 0.1 0\n{body}", "before its cycle")):
        with pytest.raises(PhenotypeError, match=match):
            parse_phenotype(bad)


def test_swing_gain_scales_each_pairs_excursion_about_its_mean_at_its_phase():
    text = "SWING 0.5 0.9 0.25 0.7\nWARP -0.2 0\n" + "\n".join(CURVES)
    [block] = phenotype_motion(text)
    grid = np.arange(SWING_MEAN_SAMPLES) / SWING_MEAN_SAMPLES
    for i, name in enumerate(SYM_CURVES):
        d, k, p = (-0.2, 0.5, 0.9) if i < 5 else ((0.0, 0.25, 0.7) if i < 9 else (0, 1, 0))
        warped = expected(i, T + d * (1 - np.cos(2 * np.pi * T)) / 2)
        mean = expected(i, grid + d * (1 - np.cos(2 * np.pi * grid)) / 2).mean()
        want = mean + (warped - mean) * swing_factor(T, k, p)
        np.testing.assert_allclose(block.curves[name].evaluate(T), want, atol=1e-9)
    # the bump: the full gain at p, none half a cycle away
    assert swing_factor(0.9, 0.5, 0.9) == pytest.approx(0.5)
    assert swing_factor(0.4, 0.5, 0.9) == pytest.approx(1.0)


def test_a_swing_gain_of_one_leaves_the_text_and_a_swing_holds_until_the_next():
    plain = parse_phenotype("\n".join(CURVES)).curve_texts()
    assert parse_phenotype("SWING 1 0.8 1 0.6\n" + "\n".join(CURVES)).curve_texts() == plain
    text = "SWING 0.5 0.9 1 0.9\n" + "\n".join(CURVES) + "\nT\n" + "\n".join(CURVES)
    texts = parse_phenotype(text).curve_texts()
    assert texts[0] == texts[1] and texts[0][0] != plain[0][0] and texts[0][5] == plain[0][5]


@pytest.mark.parametrize("line, message", [
    ("SWING 0.5 0.9 1", "four numbers"), ("SWING 0 0.9 1 0.9", "gains"),
    ("SWING 0.5 1.5 1 0.9", "phases"), ("SWING 0.5 x 1 0.9", "is not a number"),
])
def test_bad_swing_lines_raise_phenotype_errors(line, message):
    with pytest.raises(PhenotypeError, match=message):
        phenotype_motion(line + "\n" + "\n".join(CURVES))
    with pytest.raises(PhenotypeError, match="before its cycle"):
        parse_phenotype(CURVES[0] + "\nSWING 0.5 0.9 1 0.9\n" + "\n".join(CURVES[1:]))
