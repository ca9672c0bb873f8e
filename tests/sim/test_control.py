import math

import numpy as np
import pytest

from conftest import zero_gait
from muybridge.sim.control import GaitPlan, control_arrays, gait_blocks, motion_curves, targets
from muybridge.sim.kd import load_kd
from muybridge.sim.mjcf import build_mjcf

H = 1.2452447129066007  # the default model's hip height (muybridge.model, B.1.4 placement)


@pytest.fixture(scope="module")
def horse(skeleton):
    return build_mjcf(skeleton, load_kd(skeleton.kd_file).coefficients(skeleton))


def test_stride_frequency_from_the_froude_number(skeleton):
    plan = GaitPlan.for_froude(skeleton, "trot", 1.0)
    v = math.sqrt(1.0 * 9.81 * H)  # eq 4.2
    stride = 2.4 * 1.0 ** 0.34 * H  # Table 4.2 (symmetrical), eq 4.3
    assert math.isclose(plan.stride_frequency, v / stride, rel_tol=1e-12)  # eq 4.4
    canter = GaitPlan.for_froude(skeleton, "canter", 3.0)
    v3 = math.sqrt(3.0 * 9.81 * H)
    assert math.isclose(canter.stride_frequency, v3 / (1.9 * 3.0 ** 0.40 * H), rel_tol=1e-12)
    assert canter.limb_offsets == (0.0, 0.80, 0.80, 0.50)  # Table B.3
    # a quicker cadence plays the same gait faster; nothing else changes
    quick = GaitPlan.for_froude(skeleton, "trot", 1.0, cadence=1.1)
    assert math.isclose(quick.stride_frequency, 1.1 * plan.stride_frequency, rel_tol=1e-12)
    assert quick.limb_offsets == plan.limb_offsets
    with pytest.raises(ValueError, match="cadence"):
        GaitPlan.for_froude(skeleton, "trot", 1.0, cadence=0.0)


def test_timeline(skeleton):
    plan = GaitPlan.for_froude(skeleton, "trot", 2.0, cycles=3, warmup_cycles=2,
                               ramp_cycles=1.0, lock_time=0.3)
    T = plan.period
    assert math.isclose(plan.measure_start, 0.3 + 2 * T)
    assert math.isclose(plan.end_time, 0.3 + 5 * T)
    t = np.array([0.0, 0.29, 0.3, 0.3 + T / 2, 0.3 + T, 0.3 + 3 * T])
    np.testing.assert_allclose(plan.ramp(t), [0, 0, 0, 0.5, 1, 1], atol=1e-12)
    assert list(plan.locked(t)) == [True, True, False, False, False, False]
    # Table B.3: a limb starts its cycle (phase 0 = ground contact) at its offset
    p = plan.limb_phases(np.array([0.3 + 0.55 * T]))[0]
    np.testing.assert_allclose(p, [0.55, 0.55 - 0.49, 0.0, 0.55 - 0.06], atol=1e-12)
    m = plan.measured(plan.times())
    assert math.isclose(m.sum() * plan.timestep, 3 * T, abs_tol=plan.timestep)


def test_targets_follow_the_curves_with_sign_and_rate(skeleton, horse):
    plan = GaitPlan.for_froude(skeleton, "trot", 1.0, ramp_cycles=1.0, warmup_cycles=1)
    gait = zero_gait()
    gait[("hind", "femur")] = lambda ph: 10.0 * np.sin(2 * np.pi * ph)  # hip, sign +1
    gait[("fore", "radius")] = lambda ph: np.full(np.shape(ph), 20.0)  # elbow, sign +1
    gait[("fore", "humerus")] = lambda ph: np.full(np.shape(ph), 20.0)  # shoulder, sign -1
    t = plan.times()
    q, rate = targets(horse, plan, gait, t)
    col = {n: i for i, n in enumerate(horse.free_dofs)}
    after = t > plan.lock_time + plan.period * 1.05
    np.testing.assert_allclose(q[after, col["FL_elbow.flex"]], math.radians(20), atol=1e-12)
    np.testing.assert_allclose(q[after, col["FR_shoulder.flex"]], -math.radians(20), atol=1e-12)
    # HL: phase = gait phase - 0.55; analytic value and derivative of the sinusoid
    ph = plan.gait_phase(t[after]) - 0.55
    f = plan.stride_frequency
    # curves are tabulated at CURVE_SAMPLES per cycle: linear interpolation error
    # <= A (2 pi / N)^2 / 8 = 3e-6 rad for this one
    np.testing.assert_allclose(q[after, col["HL_hip.flex"]],
                               np.radians(10 * np.sin(2 * np.pi * ph)), atol=4e-6)
    np.testing.assert_allclose(rate[after, col["HL_hip.flex"]][1:-1],
                               np.radians(10 * 2 * np.pi * f * np.cos(2 * np.pi * ph))[1:-1],
                               atol=2e-3)
    assert np.all(q[t < plan.lock_time] == 0)


def test_control_arrays_layout_and_bad_curves(skeleton, horse):
    plan = GaitPlan.for_froude(skeleton, "trot", 1.0, cycles=1, warmup_cycles=1)
    nan_gait = zero_gait()
    nan_gait[("hind", "tibia")] = lambda ph: np.where(ph > 0.5, np.nan, 0.0)
    div_gait = zero_gait()
    div_gait[("fore", "scapula")] = lambda ph: 1.0 / (ph - ph)  # inf everywhere

    def raising(ph):
        raise ValueError("cannot evaluate")

    err_gait = zero_gait()
    err_gait[("neck", "head")] = raising
    c, bad = control_arrays(horse, plan, [zero_gait(), nan_gait, div_gait, err_gait])
    assert c.shape == (4, plan.n_steps, horse.n_actuators + horse.n_free)
    assert list(bad) == [False, True, True, True]
    assert np.isfinite(c).all()
    locks = c[0, :, horse.n_actuators:]
    t = plan.times()
    assert np.all(locks[t < plan.lock_time] == 1) and np.all(locks[t >= plan.lock_time] == 0)


def test_gait_file_curves_map_onto_the_drive_keys(seed_gait):
    curves = motion_curves(seed_gait)
    assert set(curves) == {("fore", r) for r in ("scapula", "humerus", "radius", "metacarpus",
                                                 "pastern")} | \
        {("hind", r) for r in ("femur", "tibia", "metatarsus", "pastern")} | \
        {("neck", r) for r in ("proximal_neck", "distal_neck", "head")}
    assert curves[("fore", "pastern")] is seed_gait.curves["fore_pastern"]


def test_successive_blocks_drive_successive_cycles(skeleton, horse):
    plan = GaitPlan.for_froude(skeleton, "trot", 1.0, cycles=3, warmup_cycles=1,
                               ramp_cycles=0.0)
    blocks = []
    def constant(value):
        return lambda ph: np.full(np.shape(ph), value)

    for v in (5.0, 10.0):
        g = zero_gait()
        g[("fore", "radius")] = constant(v)
        blocks.append(g)
    assert len(gait_blocks(blocks)) == 2
    t = plan.times()
    q, _ = targets(horse, plan, blocks, t)
    elbow = np.degrees(q[:, horse.free_dofs.index("FL_elbow.flex")])
    cyc = np.floor(plan.gait_phase(t)).astype(int)
    assert np.allclose(elbow[(cyc == 0) & (t >= plan.lock_time)], 5.0)  # warm-up: first block
    assert np.allclose(elbow[cyc == 1], 5.0)  # first measured cycle
    assert np.allclose(elbow[cyc >= 2], 10.0)  # then the last block
