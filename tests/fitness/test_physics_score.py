"""The fitness formulas (eq 8.2-8.9) on synthetic measurements, against hand calculations."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from muybridge.fitness.physics import (
    DEVIATION_REFERENCE_DEG,
    ENERGY_CONSTANT,
    WORST_SCORE,
    FitnessWeights,
    Predictions,
    ValidityLimits,
    component_score,
    invalid_reason,
    normalised_error,
    score,
)
from muybridge.sim.measure import Measurements

H = 1.24524
MASS = 500.0
PRED = Predictions(gait="trot", froude=1.0, hip_height=H, velocity=3.5, stride_frequency=1.2,
                   stride_length=3.0, duty_fore=0.5, duty_hind=0.4)


def measured(duty=(0.45, 0.55, 0.36, 0.44), stride=(2.7, 2.7, 3.3, 3.3), distance=10.0,
             seconds=4.0, energy_per_cycle=30.0 * MASS, **kw):
    base = dict(sim_seconds=6.0, measured_seconds=seconds, cycles=4, exploded=False,
                explosion_time=None, nonfinite_targets=False, max_pitch_deg=3.0,
                max_roll_deg=1.0, max_yaw_deg=0.5, min_up_z=0.99, min_height=-0.05,
                max_height=0.05)
    base.update(kw)
    m = Measurements(**base)
    m.duty_factor = dict(zip(("FL", "FR", "HL", "HR"), duty))
    m.stride_length = dict(zip(("FL", "FR", "HL", "HR"), stride))
    m.distance = distance
    m.energy_per_cycle = energy_per_cycle
    m.energy = energy_per_cycle * 4
    m.deviation_deg = {"FL": 2.0, "FR": 3.0, "HL": 4.0, "HR": 1.0, "neck": 9.0}
    return m


def test_eq_8_2_and_8_3():
    assert normalised_error(0.4, 0.5) == pytest.approx(2.0)
    assert normalised_error(0.6, 0.5) == pytest.approx(2.0)
    assert normalised_error(float("nan"), 0.5) == math.inf
    assert component_score(2.0, 3.0) == 13.0


def test_full_score_by_hand():
    m = measured()
    w = FitnessWeights(stride=1, duty=2, energy=1, distance=3, deviation=0.5)
    s = score(m, PRED, MASS, w)
    # fore pair duty mean 0.5 -> 0; hind 0.4 -> 0; stride fore 2.7 vs 3 -> 1, hind 3.3 -> 1
    assert s.errors["duty_fore"] == pytest.approx(0.0)
    assert s.components["duty"] == pytest.approx(0.0)
    assert s.components["stride"] == pytest.approx(1.0 ** 2 + 1.0 ** 2)
    # energy: 30 J/kg/cycle over the constant
    assert s.components["energy"] == pytest.approx(30.0 / ENERGY_CONSTANT)
    # distance 10 m vs 3.5 m/s * 4 s = 14 m -> |10-14|/14*10 = 2.857; squared, x3
    assert s.components["distance"] == pytest.approx(3 * (4 / 14 * 10) ** 2)
    # deviation: (2+3+4+1) / reference, x0.5 (the neck does not count)
    assert s.components["deviation"] == pytest.approx(0.5 * 10 / DEVIATION_REFERENCE_DEG)
    assert s.valid and s.fitness == pytest.approx(sum(s.components.values()))


def test_band_costs_only_the_error_beyond_its_width():
    # stride fore 2.7 vs 3.0 (-10 %), hind 3.3 (+10 %); duty fore exact, hind 0.40 exact
    m = measured()
    inside = score(m, PRED, MASS, FitnessWeights(band=100, band_width=0.12))
    assert inside.components["band"] == 0.0
    assert inside.fitness == pytest.approx(score(m, PRED, MASS).fitness)
    narrow = score(m, PRED, MASS, FitnessWeights(band=100, band_width=0.08))
    # each stride 1 point (10 %) against a 0.8-point band: 100 x 2 x 0.2^2
    assert narrow.components["band"] == pytest.approx(100 * 2 * 0.2 ** 2)
    assert narrow.fitness == pytest.approx(inside.fitness + 8.0)
    with pytest.raises(ValueError, match="band_width"):
        FitnessWeights(band_width=0)


def test_flight_costs_only_the_height_beyond_its_limits():
    m = measured()
    m.hoof_flight = {"FL": 0.30, "FR": 0.36, "HL": 0.15, "HR": 0.17}  # fore 0.33, hind 0.16
    plain = score(m, PRED, MASS, FitnessWeights())
    assert plain.components["flight"] == 0.0  # weight 0: the thesis's score
    s = score(m, PRED, MASS, FitnessWeights(flight=0.5, flight_fore=0.3, flight_hind=0.2))
    assert s.errors["flight_fore"] == pytest.approx(0.33)
    # fore: 10 (0.33 - 0.3) / 0.3 = 1 -> 1^2; hind 0.16 < 0.2 -> 0
    assert s.components["flight"] == pytest.approx(0.5 * 1.0)
    assert s.fitness == pytest.approx(plain.fitness + 0.5)
    with pytest.raises(ValueError, match="flight_fore"):
        FitnessWeights(flight=1, flight_hind=0)


def test_double_the_prediction_is_the_worst_score():
    # hind duty 0.8 = double 0.4: at the edge of eq 8.2's 0-10 range -> worst
    s = score(measured(duty=(0.5, 0.5, 0.8, 0.8)), PRED, MASS)
    assert s.valid and s.fitness == WORST_SCORE and s.out_of_range == ["duty_hind"]
    # just below double: a (large) ordinary score
    s = score(measured(duty=(0.5, 0.5, 0.79, 0.79)), PRED, MASS)
    assert s.fitness < WORST_SCORE and s.components["duty"] == pytest.approx(9.75 ** 2)
    # no forward progress (stride 0 or backwards) is off by 100 % too
    assert score(measured(stride=(0, 0, 3, 3)), PRED, MASS).fitness == WORST_SCORE
    # a component without weight is not checked
    s = score(measured(stride=(-1, -1, 3, 3)), PRED, MASS, FitnessWeights(stride=0))
    assert s.fitness < WORST_SCORE
    # the distance rule applies only when distance carries weight
    assert score(measured(distance=-1), PRED, MASS).fitness < WORST_SCORE
    assert score(measured(distance=-1), PRED, MASS,
                 FitnessWeights(distance=1)).fitness == WORST_SCORE


@pytest.mark.parametrize("kw, reason", [
    (dict(min_height=-0.21), "fall"),
    (dict(max_pitch_deg=10.5), "fall"),
    (dict(max_roll_deg=12.0), "fall"),
    (dict(max_height=0.3), "vertical_excursion"),
    (dict(min_up_z=-0.2), "flip"),
    (dict(exploded=True), "unstable"),
    (dict(nonfinite_targets=True), "nonfinite_targets"),
    (dict(min_height=float("nan")), "fall"),
])
def test_invalid_motion_scores_worst(kw, reason):
    m = measured(**kw)
    assert invalid_reason(m, ValidityLimits()) == reason
    s = score(m, PRED, MASS)
    assert not s.valid and s.fitness == WORST_SCORE and s.invalid_reason == reason


def test_limits_at_their_edges_are_valid():
    m = measured(min_height=-0.19, max_pitch_deg=9.9, max_roll_deg=9.9, max_height=0.24)
    assert invalid_reason(m, ValidityLimits()) is None


def test_predictions_from_the_thesis_tables():
    p = Predictions.for_gait("trot", 1.0, H)
    assert p.duty_fore == pytest.approx(0.52) and p.duty_hind == pytest.approx(0.51)
    assert p.stride_length == pytest.approx(2.4 * H)
    assert p.velocity == pytest.approx(math.sqrt(9.81 * H))
    c = Predictions.for_gait("canter", 3.0, H)  # asymmetrical column of Table 4.2
    assert c.duty_fore == pytest.approx(0.52 * 3.0 ** -0.28)
    assert c.duty_hind == pytest.approx(0.53 * 3.0 ** -0.28)
    assert c.stride_length == pytest.approx(1.9 * 3.0 ** 0.40 * H)


@given(st.floats(0.0, 0.999), st.floats(0.0, 0.999))
def test_score_grows_with_the_error(e1, e2):
    lo, hi = sorted((e1, e2))
    a = score(measured(duty=(0.5 * (1 + lo),) * 2 + (0.4,) * 2), PRED, MASS)
    b = score(measured(duty=(0.5 * (1 + hi),) * 2 + (0.4,) * 2), PRED, MASS)
    assert 0 <= a.fitness <= b.fitness < WORST_SCORE


def test_weights_must_be_non_negative():
    with pytest.raises(ValueError):
        FitnessWeights(duty=-1)
