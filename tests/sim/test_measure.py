"""Measurements on synthetic sensor traces with known answers."""

import math

import numpy as np
import pytest

from muybridge.sim.control import GaitPlan
from muybridge.sim.kd import load_kd
from muybridge.sim.measure import debounce, measure_batch
from muybridge.sim.mjcf import build_mjcf

DUTY = (0.6, 0.5, 0.4, 0.3)
V, STRIDE = 1.5, 1.2  # m/s of the trunk, m per stride of every hoof


@pytest.fixture(scope="module")
def setup(skeleton):
    horse = build_mjcf(skeleton, load_kd(skeleton.kd_file).coefficients(skeleton))
    plan = GaitPlan.for_froude(skeleton, "trot", 1.0, cycles=4, warmup_cycles=2,
                               ramp_cycles=1.0, lock_time=0.2)
    return horse, plan


def synthetic(horse, plan, skeleton, n_runs=1):
    L = horse.sensors
    t = plan.times()
    S = np.zeros((n_runs, len(t), L.size))
    S[..., L["clock"]] = t[:, None]
    S[..., L["trunk_pos"]] = np.stack([V * t, 0 * t, 0 * t + skeleton.rest_root_position[2]], -1)
    S[..., L["trunk_quat"]] = [1, 0, 0, 0]
    ph = plan.limb_phases(t)  # (T, 4)
    contact = np.mod(ph, 1.0) < np.asarray(DUTY)
    touch = np.where(contact, 1500.0, 0.0)
    # a one-step bounce inside every FL stance and a 3-step scuff in every HR swing
    bounce = np.abs(np.mod(ph[:, 0], 1.0) - 0.3) < 0.5 * plan.timestep * plan.stride_frequency
    touch[bounce, 0] = 0.0
    scuff = np.abs(np.mod(ph[:, 3], 1.0) - 0.7) < 1.5 * plan.timestep * plan.stride_frequency
    touch[scuff, 3] = 900.0
    S[..., L["touch"]] = touch
    hoof = np.zeros((len(t), 4, 3))
    hoof[..., 0] = STRIDE * np.floor(ph) + np.array([0.9, 0.9, -1.0, -1.0])
    S[..., L["hoof_pos"]] = hoof.reshape(len(t), 12)
    q = np.zeros((len(t), horse.n_free))
    q[:, 0] = 0.001 * np.arange(len(t))  # neck_base turns 1 mrad per step
    S[..., L["q"]] = q
    tau = np.zeros_like(q)
    tau[:, 0] = -10.0
    S[..., L["tau"]] = tau
    S[..., L["balance_tau"]] = 5.0
    controls = np.zeros((n_runs, len(t), horse.n_actuators + horse.n_free))
    fl = [i for i, n in enumerate(horse.free_dofs) if n.startswith("FL_")]
    controls[:, :, fl] = np.radians(2.0)  # FL targets 2 degrees off the (zero) angles
    return S, controls


def test_duty_stride_distance_energy_deviation(setup, skeleton):
    horse, plan = setup
    S, controls = synthetic(horse, plan, skeleton)
    m = measure_batch(horse, plan, S, controls)[0]
    assert not m.exploded
    steps_per_cycle = plan.period / plan.timestep
    for limb, duty in zip(("FL", "FR", "HL", "HR"), DUTY):
        # the FL bounce is closed and the HR scuff dropped by the debounce
        assert m.duty_factor[limb] == pytest.approx(duty, abs=2 / steps_per_cycle), limb
        assert all(d == pytest.approx(duty, abs=2 / steps_per_cycle)
                   for d in m.duty_factor_cycles[limb])
        assert m.stride_length[limb] == pytest.approx(STRIDE, abs=1e-9), limb
        assert len(m.footfalls[limb]) in (3, 4)
    window = plan.cycles * plan.period
    assert m.measured_seconds == pytest.approx(window, abs=2 * plan.timestep)
    assert m.distance == pytest.approx(V * m.measured_seconds, abs=1e-9)
    assert m.velocity == pytest.approx(V)
    n_window = round(m.measured_seconds / plan.timestep)
    assert m.energy == pytest.approx(10 * 0.001 * n_window, rel=2 / n_window)
    assert m.energy_by_part["neck"] == pytest.approx(m.energy)
    assert m.energy_per_cycle == pytest.approx(m.energy / plan.cycles)
    assert m.deviation_deg["FL"] == pytest.approx(2.0)
    assert m.deviation_deg["HL"] == pytest.approx(0.0)
    assert m.balance_torque_share == pytest.approx(5.0 * 3 / 10.0)
    assert m.max_pitch_deg == 0 and m.min_height == pytest.approx(0, abs=1e-12)


def test_a_hoof_that_never_lifts_strides_as_far_as_it_slides(setup, skeleton):
    horse, plan = setup
    S, controls = synthetic(horse, plan, skeleton)
    L = horse.sensors
    S[..., L["touch"]] = 2000.0  # every hoof always down
    t = plan.times()
    hoof = S[..., L["hoof_pos"]].reshape(1, len(t), 4, 3)
    hoof[..., 0] = 0.25 * t[None, :, None]  # sliding 0.25 m/s
    S[..., L["hoof_pos"]] = hoof.reshape(1, len(t), 12)
    m = measure_batch(horse, plan, S, controls)[0]
    assert m.duty_factor == {k: 1.0 for k in ("FL", "FR", "HL", "HR")}
    for v in m.stride_length.values():
        assert v == pytest.approx(0.25 * m.measured_seconds / plan.cycles, rel=0.01)


def test_hoof_flight_is_the_swing_peak_above_the_stance_height(setup, skeleton):
    # sole centres 0.04 m up in stance (the hoof box's half height), a half-sine arc in swing
    # peaking at a different height per limb: hoof flight is that peak above 0.04
    horse, plan = setup
    S, controls = synthetic(horse, plan, skeleton)
    L = horse.sensors
    t = plan.times()
    u = np.mod(plan.limb_phases(t), 1.0)
    duty = np.asarray(DUTY)
    peak = np.array([0.30, 0.20, 0.12, 0.45])
    swing = np.clip((u - duty) / (1 - duty), 0, 1)
    hoof = S[0, :, L["hoof_pos"]].reshape(len(t), 4, 3)
    hoof[..., 2] = 0.04 + np.where(u >= duty, peak * np.sin(np.pi * swing), 0.0)
    S[0, :, L["hoof_pos"]] = hoof.reshape(len(t), 12)
    m = measure_batch(horse, plan, S, controls)[0]
    arc_step = np.pi * plan.timestep * plan.stride_frequency / (1 - duty.min())
    for limb, h in zip(("FL", "FR", "HL", "HR"), peak):
        # the sampled arc's top is within a step of its peak
        assert m.hoof_flight[limb] == pytest.approx(h, abs=h * arc_step ** 2), limb


@pytest.mark.parametrize("kind", ["nan", "reset", "speed"])
def test_divergence_is_detected_not_raised(setup, skeleton, kind):
    horse, plan = setup
    S, controls = synthetic(horse, plan, skeleton, n_runs=2)
    L = horse.sensors
    k = 1000
    if kind == "nan":
        S[1, k:, L["q"]] = np.nan
    elif kind == "reset":  # MuJoCo's reset after a bad step: the clock starts again
        S[1, k:, L["clock"].start] = np.arange(S.shape[1] - k) * plan.timestep
    else:
        S[1, k:, L["trunk_vel"].start] = 80.0
    good, bad = measure_batch(horse, plan, S, controls)
    assert not good.exploded
    assert bad.exploded and bad.explosion_time == pytest.approx(k * plan.timestep)
    d = bad.to_dict()  # JSON-safe: no NaN anywhere
    assert all(v is None or math.isfinite(v) for v in _floats(d))


def _floats(d):
    if isinstance(d, dict):
        for v in d.values():
            yield from _floats(v)
    elif isinstance(d, list):
        for v in d:
            yield from _floats(v)
    elif isinstance(d, float) or d is None:
        yield d


def test_debounce():
    c = np.array([0, 1, 1, 0, 1, 1, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1, 0], dtype=bool)
    out = debounce(c, 2)
    # the 1-step gap at 3 closes; the 1-step blip at 11 is dropped
    assert out.astype(int).tolist() == [0, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1,
                                        0]
    assert debounce(c, 1).tolist() == c.tolist()
