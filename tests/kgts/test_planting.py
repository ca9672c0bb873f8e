"""Runtime planting (kgts/planting.py): the Table 10.2 plan played with planting meets the
grounded-motion bar under the realism measure; poses do not depend on how a run is sampled;
the limb solver, the reach guard, the swing floor and the flight do what they say."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from muybridge.kgts.build import build_kgts_data
from muybridge.kgts.plan import THESIS_PLAN, read_plan, run_plan
from muybridge.kgts.planting import (
    Planter,
    PlantSettings,
    chain_points,
    limb_chains,
    planted_records,
    solve_limb,
)
from muybridge.model import DEFAULT_MODEL, load_skeleton
from muybridge.model.skeleton import LIMBS
from muybridge.motion.slots import slot_values_to_q
from muybridge.realism import measure, read_track

FPS = 60.0


@pytest.fixture(scope="module")
def skeleton():
    return load_skeleton(DEFAULT_MODEL)


@pytest.fixture(scope="module")
def played(skeleton):
    """The committed gaits and adjusters on the Table 10.2 plan, planted, at 60 fps."""
    data = build_kgts_data(skeleton=skeleton)
    kgts, _, end = run_plan(data, read_plan(THESIS_PLAN))
    times = np.arange(0.0, kgts.time_of(end), 1.0 / FPS)
    planter = Planter(kgts, skeleton, data.settings.planting)
    return kgts, planter, times, planter.pose(times)


@pytest.fixture(scope="module")
def stats(played, skeleton, tmp_path_factory):
    import json

    kgts, _, times, planted = played
    path = tmp_path_factory.mktemp("trace") / "plan.jsonl"
    recs = planted_records(kgts.sample(times), planted, skeleton)
    path.write_text("\n".join(json.dumps(r) for r in recs) + "\n")
    return measure(read_track(path))


def test_every_gait_and_transition_is_grounded(stats):
    assert {"walk", "trot", "canter", "gallop", "walk->trot", "gallop->canter"} <= set(stats)
    for name, s in stats.items():
        assert s.slide_p95 <= 0.01 and s.slide_max <= 0.02, (name, s.slide_max)
        assert s.stance_height_p5 >= -0.005 and s.stance_height_p95 <= 0.005, name
        assert s.penetration_stance >= -0.005 and s.penetration_swing >= -0.005, name
        assert s.contact_agreement >= 0.98, (name, s.contact_agreement)
        assert s.swing_agreement >= 0.95, (name, s.swing_agreement)


def test_the_back_moves_and_the_fast_gaits_fly(stats):
    for gait in ("walk", "trot", "canter", "gallop"):
        s = stats[gait]
        assert 0.01 < s.heave < 0.10, (gait, s.heave)  # m, half the range
        assert 1.0 < s.pitch < 10.0, (gait, s.pitch)  # degrees
    assert stats["walk"].suspensions == 0 and stats["trot"].suspensions == 0
    assert stats["canter"].suspensions > 0 and stats["gallop"].suspensions > 0


def test_the_trunk_does_not_jolt(played):
    """The trunk's height changes smoothly from frame to frame: its second difference at
    60 fps stays under 5 cm (the reach guard letting go of a lifted limb within a few frames
    made it 5.5-8 cm, the trunk rising up to 7 cm within 2-3 frames; docs/kgts-runtime.md
    §9.3), and the pitch's under 5 degrees (it was 5.5-9.4)."""
    kgts, _, times, planted = played
    z, pitch = planted.root[:, 2, 3], planted.pitch
    d2 = lambda a: np.abs(a[2:] - 2.0 * a[1:-1] + a[:-2])  # noqa: E731
    assert d2(z).max() < 0.05, d2(z).max()
    assert d2(pitch).max() < 5.0, d2(pitch).max()


def test_the_legs_share_of_the_trunk_is_smooth(played):
    """Part 1 (each limb's offset: touchdown value, settling on the stance's mean, the swing
    blend) is smooth through touchdown and lift-off: sampled every quarter stage, the fore
    and hind offsets' second difference stays under 0.5 cm per stage squared (it was 5-8.6
    cm where each stance limb followed its motion data's hoof, which rises up to 20 cm
    before the flagged lift-off, and the trot's trunk fell 4 cm in a frame at 60 fps)."""
    kgts, planter, times, _ = played
    step = 0.25
    end = float(kgts.sample([times[-1]]).sigma[0])
    frames = planter.frames_at_sigma(np.arange(0.0, end, step))
    fore, hind, _ = planter.offsets(frames)
    for name, a in (("fore", fore), ("hind", hind)):
        d2 = np.abs(a[2:] - 2.0 * a[1:-1] + a[:-2]) / step**2
        assert d2.max() < 0.005, (name, d2.max())


def test_walk_and_trot_trunk_jolt_less_than_before(played):
    """At 60 fps the walk's and trot's trunk height changes by under 3.5 cm per frame squared
    (4.8 cm in the trot and 2.4 in the walk before part 1 took the stance's mean)."""
    kgts, _, times, planted = played
    fr = kgts.sample(times)
    z = planted.root[:, 2, 3]
    d2 = np.abs(z[2:] - 2.0 * z[1:-1] + z[:-2])
    for g in ("walk", "trot"):
        m = np.array([a == g and tr is None for a, tr in zip(fr.gait, fr.transition,
                                                               strict=True)])[1:-1]
        assert d2[m].max() < 0.035, (g, d2[m].max())


def test_tucking_in_canter_and_gallop_only(played):
    kgts, _, times, planted = played
    fr = kgts.sample(times)
    gait = np.array([g if tr is None else "-" for g, tr in zip(fr.gait, fr.transition,
                                                                strict=True)])
    for g, lo in (("walk", 0.0), ("trot", 0.0), ("canter", 2.0), ("gallop", 3.0)):
        tuck = planted.tuck[gait == g]
        assert np.ptp(tuck) >= lo and (lo > 0 or np.ptp(tuck) < 0.5), (g, np.ptp(tuck))


def test_a_pose_does_not_depend_on_how_the_run_is_sampled(played):
    kgts, planter, times, planted = played
    some = np.array([times[17], times[400], times[401], times[-3]])
    again = Planter(kgts, planter.skeleton, planter.settings).pose(some)
    idx = [17, 400, 401, len(times) - 3]
    np.testing.assert_allclose(again.root, planted.root[idx], atol=1e-12)
    np.testing.assert_allclose(again.q, planted.q[idx], atol=1e-12)
    np.testing.assert_allclose(again.plants, planted.plants[idx], atol=1e-12)


def test_planting_off_leaves_the_kinematic_legs(played, skeleton):
    kgts, planter, times, _ = played
    off = Planter(kgts, skeleton, replace(planter.settings, enabled=False))
    some = times[::50]
    p = off.pose(some)
    q = slot_values_to_q(kgts.sample(some).angles, skeleton)
    tuck = skeleton.dof_index("trunk_lumbosacral")
    keep = [i for i in range(q.shape[1]) if i != tuck]
    np.testing.assert_array_equal(p.q[:, keep], q[:, keep])
    assert not p.plants.any()


def test_the_limb_solver_reaches_a_reachable_target(skeleton):
    settings = PlantSettings()
    for chain in limb_chains(skeleton):
        n = len(chain.bones)
        base = (np.zeros(1), np.zeros(1), np.zeros(1))
        q0 = np.zeros((1, n))
        # a target made by bending the free joints: reachable, the hoof angle known
        bent = q0.copy()
        for k, d in enumerate(chain.dofs):
            if d is not None:
                bent[0, k] = 0.08 * (-1) ** k
        _, angle, (tx, tz) = chain_points(chain, base, bent)
        q = solve_limb(chain, base, q0, (tx, tz), angle, settings)
        _, a, (x, z) = chain_points(chain, base, q)
        assert math.hypot(float(x[0] - tx[0]), float(z[0] - tz[0])) < 1e-3, chain.limb
        assert abs(float(a[0] - angle[0])) < math.radians(1.0), chain.limb
        locked = [k for k, d in enumerate(chain.dofs) if d is None]
        assert (q[0, locked] == 0).all()


def test_the_limb_solver_never_moves_a_hoof_away_from_its_target(skeleton):
    # targets beyond the limb's reach, from a flexed swing pose (what a crouched, high-stepping
    # trot asks in its last descent stages): every step lowers the residual, so the hoof ends
    # nearer the target than it started (before the step halving, full steps near the straight
    # limb's singularity sent joints round and one hind hoof 1.5 m up for a frame)
    from muybridge.kgts.planting import HALVINGS

    settings = PlantSettings()
    assert HALVINGS >= 1
    for chain in limb_chains(skeleton):
        n = len(chain.bones)
        base = (np.zeros(12), np.zeros(12), np.zeros(12))
        q0 = np.zeros((12, n))
        for k, d in enumerate(chain.dofs):
            if d is not None:
                q0[:, k] = 0.6 * (-1) ** k  # a flexed swing limb
        _, a0, (x0, z0) = chain_points(chain, base, q0)
        length = math.hypot(float(x0[0]), float(z0[0]))
        reach = sum(math.hypot(*a) for a in chain.anchors) + math.hypot(*chain.sole)
        heading = np.linspace(-2.2, -0.9, 12)  # down and forward to down and back
        tx, tz = 1.3 * reach * np.cos(heading), 1.3 * reach * np.sin(heading)
        angle = np.zeros(12)
        q = solve_limb(chain, base, q0, (tx, tz), angle, settings)
        _, a, (x, z) = chain_points(chain, base, q)
        L = settings.angle_scale
        before = (tx - x0) ** 2 + (tz - z0) ** 2 + (L * (angle - a0)) ** 2
        after = (tx - x) ** 2 + (tz - z) ** 2 + (L * (angle - a)) ** 2
        assert np.all(after <= before), chain.limb
        assert np.all(after < before - 1e-3), chain.limb  # and it does move towards it
        assert length < reach


def test_the_reach_guard_bounds_every_planted_limb(played, skeleton):
    from muybridge.model import Kinematics

    kgts, planter, times, planted = played
    some = times[::3]
    share = 0.85
    guarded = Planter(kgts, skeleton, replace(planter.settings, reach=share)).pose(some)
    world = Kinematics(skeleton).forward(guarded.q, guarded.root).matrices()
    contact = kgts.sample(some).contact
    for k, chain in enumerate(planter.chains):
        first, hoof = chain.bones[0], chain.bones[-1]
        dist = np.linalg.norm(world[:, hoof, :3, 3] - world[:, first, :3, 3], axis=1)
        length = sum(math.hypot(ax, az) for ax, az in chain.anchors)
        # the guard places the hoof joint over a flat sole; the solver holds it flat to
        # within about a degree
        assert dist[contact[:, k]].max() <= share * length + 0.005, LIMBS[k]
    # and a tighter guard lowers the trunk, never raises it
    free = planted.root[::3, 2, 3]
    assert (guarded.root[:, 2, 3] <= free + 1e-9).all()
    assert (guarded.root[:, 2, 3] < free - 0.01).any()


def test_a_swinging_hoof_clears_the_arc(played, skeleton):
    """Part 4's floor: in swing the lowest sole point stays above arc * sin(pi u) (u: the
    swing's progress from lift-off to touchdown), so the trot seed's hind hooves, which barely
    lift, swing in an arc rather than along the flat 3 cm floor (results/realism/README.md)."""
    kgts, planter, times, planted = played
    arc = planter.settings.arc
    assert arc == pytest.approx(0.08)
    frames = kgts.sample(times)
    heights = [r["hoof_heights"] for r in planted_records(frames, planted, skeleton)]
    cycles = kgts.limb_cycles(frames.sigma)
    for limb in LIMBS:
        c = cycles[limb]
        u = (frames.sigma - c["lift"]) / (c["end"] - c["lift"])
        swing = (u > 0) & (u < 1)
        h = np.array([x[limb] for x in heights])
        floor = arc * np.sin(np.pi * np.clip(u, 0, 1))
        assert swing.sum() > 100
        assert (h[swing] >= floor[swing] - 2e-3).all(), limb  # the solve's tolerance
        mid = swing & (np.abs(u - 0.5) < 0.1)
        assert (h[mid] >= 0.9 * arc - 2e-3).all(), limb


def test_flight_is_ballistic_between_the_last_lift_off_and_the_next_touchdown(played):
    kgts, planter, times, _ = played
    g = kgts.data.gravity
    sigma = kgts.sample(times).sigma
    up = planter.flight(sigma, kgts.limb_cycles(sigma))
    flying = up > 0
    assert flying.any() and (up >= 0).all()
    # within one flight, z'' = -g (finite differences on a fine time grid)
    i = int(np.flatnonzero(flying)[0])
    t0 = times[i]
    fine = t0 + np.linspace(-0.004, 0.004, 9)
    s = kgts.sample(fine).sigma
    z = planter.flight(s, kgts.limb_cycles(s))
    ok = z > 0
    dz2 = np.diff(z[ok], 2) / (fine[1] - fine[0]) ** 2
    np.testing.assert_allclose(dz2, -g, rtol=1e-4)
