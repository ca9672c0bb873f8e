"""Table 10.1 transition stages and the §10.3.1 transitional curves, against hand values."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from muybridge.kgts.stages import stage_table, transition_stages
from muybridge.kgts.transition import sequential_mean, transition_curve, transition_curves


def test_table_10_1_canter_to_gallop():
    # thesis Table 10.1: current (canter) and target (gallop) phases, transition stages
    canter = {"FL": 0, "FR": 80, "HL": 80, "HR": 50}
    gallop = {"FL": 0, "FR": 10, "HL": 50, "HR": 60}
    assert stage_table(canter, gallop) == {"FL": 100, "FR": 130, "HL": 70, "HR": 110}


@pytest.mark.parametrize(("current", "target", "stages"), [
    (0, 50, 50), (50, 0, 150),  # |TP| = 50 uses the second rule: x = 50, 100 -/+ x
    (10, 80, 70), (80, 10, 130), (49, 80, 131), (6, 50, 144), (80, 6, 26 + 100),
    (12.5, 70.25, 157.75 - 100),
])
def test_rule_by_hand(current, target, stages):
    assert transition_stages(current, target) == pytest.approx(stages)


@given(st.floats(0, 99.99), st.floats(0, 99.99))
def test_stages_land_on_the_new_offset(p, q):
    s = transition_stages(p, q)
    assert 50 <= s <= 150
    # a limb that starts its transition cycle at p + 100 k lands on q (mod 100)
    end = (p + s) % 100
    assert min(abs(end - q), 100 - abs(end - q)) < 1e-9


def test_sequential_mean_sums_in_order():
    assert sequential_mean(np.array([1e16, 1.0, -1e16, 1.0])) == 0.25  # (1e16+1-1e16)+1 = 1
    assert sequential_mean(np.array([1.0, 2.0, 3.0])) == 2.0


def sampled(fn, n=100):
    t = np.arange(n) / n
    return fn(t), float(fn(np.array(1.0))), float(fn(np.array(0.0)))


def test_same_curve_keeps_its_extrema_and_joins():
    a = lambda t: 5 + 10 * np.sin(2 * np.pi * t)  # noqa: E731
    samples, end_a, start_a = sampled(a)
    c = transition_curve(samples, samples, end_a, start_a)
    kinds = [(s.kind, round(s.value, 9), s.position) for s in c.segments]
    assert kinds == [("MAX", 15.0, 0.25), ("MIN", -5.0, 0.75), ("MAX", 5.0, 1.0)]
    # joined to the stored values (the eq 6.1 segment ends on its value to rounding)
    assert c.start == end_a and c.evaluate(1.0) == pytest.approx(start_a, abs=1e-12)
    # halfway up the first ease segment (eq 6.1): 5 + 10 * s(0.5) = 10
    assert c.evaluate(0.125) == pytest.approx(10.0)


def test_opposite_waveforms_average_to_a_plain_ease_between_the_joins():
    a = lambda t: 10 * np.sin(2 * np.pi * t)  # noqa: E731
    b = lambda t: 20 + 10 * np.sin(2 * np.pi * t + np.pi)  # noqa: E731
    c = transition_curve(sampled(a)[0], sampled(b)[0], float(a(np.array(1.0))), 20.0)
    assert len(c.segments) == 1 and c.segments[0].position == 1.0
    assert c.evaluate(0.5) == pytest.approx(10.0, abs=1e-9)
    assert c.evaluate(0.25) == pytest.approx(20 * (math.sin(0.25 * math.pi - math.pi / 2) + 1)
                                             / 2, abs=1e-9)


def test_offset_ramp_moves_features_and_relabels():
    a = lambda t: 2 * np.sin(2 * np.pi * t)  # noqa: E731
    b = lambda t: 10 + 2 * np.sin(2 * np.pi * t)  # noqa: E731
    c = transition_curve(sampled(a)[0], sampled(b)[0], 0.0, 10.0)
    # w = 2 sin(2 pi u); ramp r(u) = 0 + 10 u: the "maximum" 2 + 2.5 at 0.25, the "minimum"
    # -2 + 7.5 at 0.75 is above it, so it is written MAX (§6.2.2 constraints hold)
    segs = [(s.kind, s.value, s.position) for s in c.segments]
    assert segs[0] == ("MAX", pytest.approx(4.5), 0.25)
    assert segs[1] == ("MAX", pytest.approx(5.5), 0.75)
    assert segs[2] == ("MAX", 10.0, 1.0)


def test_transition_curves_per_slot():
    def curve_a(t):
        return np.stack([3 + 0 * t, np.sin(2 * np.pi * t)], axis=-1)

    def curve_b(t):
        return np.stack([7 + 0 * t, np.cos(2 * np.pi * t)], axis=-1)

    flat, wave = transition_curves(curve_a, curve_b, samples=40)
    assert flat.start == 3 and flat.evaluate(1.0) == 7 and len(flat.segments) == 1
    assert wave.start == pytest.approx(0.0, abs=1e-12)
    assert wave.evaluate(1.0) == pytest.approx(1.0, abs=1e-12)
