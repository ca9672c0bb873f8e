"""The s-d scan's pieces (thesis §9.2.3): ranking, scales, the stand/trot check."""

from __future__ import annotations

import math

import pytest

from muybridge.model import DEFAULT_MODEL, load_skeleton
from muybridge.morph.kd import allometric_scale, scale_kd
from muybridge.morph.sd import (
    DEFAULT_SCALES,
    ScanPoint,
    best_point,
    check_model,
    scales_for,
    standing_gait,
)
from muybridge.sim import SimConfig, load_kd


def _p(scale, score, valid=True, survival=1.0):
    return ScanPoint(scale, score, valid, None if valid else "fall", 0.0, survival)


def test_ranking_prefers_valid_then_longest_survival():
    pts = [_p(0.1, 10000, False, 0.2), _p(0.2, 3.0), _p(0.3, 2.5), _p(0.4, 10000, False, 0.9)]
    assert best_point(pts).scale == 0.3
    only_invalid = [_p(0.1, 10000, False, 0.2), _p(0.2, 10000, False, 0.7)]
    assert best_point(only_invalid).scale == 0.2


def test_scales_reach_the_base_range_and_beyond_for_heavier_models(tmp_path):
    assert DEFAULT_SCALES[0] == 0.05 and DEFAULT_SCALES[-1] == 1.0 and len(DEFAULT_SCALES) == 20
    base = load_skeleton(DEFAULT_MODEL)
    assert scales_for(base) == DEFAULT_SCALES
    from muybridge.model import parse_model_file
    from muybridge.model.allometry import morph_model

    old = morph_model(parse_model_file(DEFAULT_MODEL), 84, "colt").skeleton
    est = old.total_mass * old.hip_height / (base.total_mass * base.hip_height)
    ext = scales_for(old)
    assert ext[:20] == DEFAULT_SCALES and ext[-1] >= est > ext[-2]


def test_allometric_scale_is_dimensional():
    k, b = allometric_scale(0.5, 0.8)
    assert k == pytest.approx(0.4) and b == pytest.approx(0.5 * 0.8 ** 1.5)
    assert math.isclose(scale_kd(load_kd(load_skeleton(DEFAULT_MODEL).kd_file), 2.0, 3.0)
                        .rules[0].b, 3.0 * 1200)


@pytest.mark.slow
def test_the_horse_stands_on_its_springs_but_not_on_weak_ones():
    sk = load_skeleton(DEFAULT_MODEL)
    kd = load_kd(sk.kd_file)
    sim = SimConfig(cycles=2, warmup_cycles=1, threads=1)
    strong = check_model(sk, kd, standing_gait(), sim)
    weak = check_model(sk, scale_kd(kd, 0.01), standing_gait(), sim)
    assert strong["stands"] and abs(strong["stand_drift_m"]) < 0.05
    assert not weak["stands"] and weak["stand_reason"] == "fall"
