"""A baked KGTS plan in USD: reopened, every sampled frame's joint rotations equal the
planted KGTS pose (kgts/planting.py) within 1e-4 rad, the root its planted transform, the
trunk travels the KGTS's distance, the gait channel follows the plan (Table 10.2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("muybridge.kgts.runtime")
pytest.importorskip("pxr")

from pxr import Usd, UsdSkel  # noqa: E402

from muybridge.export.usd import check_usd, gait_cycle_clip, kgts_data, plan_clip, write_usd  # noqa: E402
from muybridge.kgts.planting import Planter  # noqa: E402
from muybridge.model import DEFAULT_MODEL, load_skeleton  # noqa: E402
from muybridge.motion.gaitdata import load_gait_motion  # noqa: E402

PLAN = """# two gaits, a transition between them
[[step]]
gait = "walk"
froude = 1.0
cycles = 2

[[step]]
gait = "trot"
froude = 2.0
cycles = 2
"""


@pytest.fixture(scope="module")
def baked(tmp_path_factory):
    from muybridge.kgts.plan import read_plan, run_plan

    sk = load_skeleton(DEFAULT_MODEL)
    tmp = tmp_path_factory.mktemp("plan")
    plan = tmp / "short.toml"
    plan.write_text(PLAN)
    data = kgts_data(sk)
    clip = plan_clip(sk, plan, data=data)
    cycle = gait_cycle_clip(sk, "walk", load_gait_motion("walk"))
    out = tmp / "plan.usda"
    write_usd(out, sk, [cycle, clip], default_clip="plan")
    kgts, _, end = run_plan(data, read_plan(plan))
    return sk, out, kgts, kgts.time_of(end)


def test_plan_stage_checks_and_time_range(baked):
    sk, out, kgts, end_t = baked
    assert check_usd(out).ok, check_usd(out).errors
    stage = Usd.Stage.Open(str(out))
    assert stage.GetEndTimeCode() == pytest.approx(end_t * 24)


def test_plan_frames_equal_the_kgts(baked):
    sk, out, kgts, end_t = baked
    stage = Usd.Stage.Open(str(out))
    cache = UsdSkel.Cache()
    cache.Populate(UsdSkel.Root(stage.GetPrimAtPath("/Horse")), Usd.TraverseInstanceProxies())
    q = cache.GetSkelQuery(UsdSkel.Skeleton(stage.GetPrimAtPath("/Horse/Skeleton")))
    assert q.GetAnimQuery().GetPrim().GetName() == "plan"
    codes = q.GetAnimQuery().GetJointTransformTimeSamples()
    times = np.asarray(codes) / 24.0
    # the planted poses the game shows (kgts/planting.py)
    planted = Planter(kgts, sk, kgts.data.settings.planting).pose(times)
    offsets = planted.q
    names = [j.split("/")[-1] for j in q.GetJointOrder()]
    rest = {b.name: b.rest_angle for b in sk.bones}
    parent = {b.name: b.parent for b in sk.bones}
    dof = {j.child: sk.dof_index(j.name) for j in sk.joints if j.dofs[0].kind == "flex"}
    for k in range(0, len(codes), 3):
        local = q.ComputeJointLocalTransforms(Usd.TimeCode(codes[k]))
        # the root travels forward by the KGTS distance, heaving and pitching as planted
        np.testing.assert_allclose(np.array(local[0].ExtractTranslation()),
                                   planted.root[k, :3, 3], atol=1e-5)
        r0 = np.array([[local[0][i][j] for j in range(3)] for i in range(3)]).T
        np.testing.assert_allclose(r0, planted.root[k, :3, :3], atol=1e-5)
        for name, m in zip(names[1:], local[1:], strict=True):
            r = np.array([[m[i][j] for j in range(3)] for i in range(3)]).T
            angle = math.atan2(r[2, 0], r[0, 0])
            want = rest[name] - rest[parent[name]] + offsets[k, dof[name]]
            assert math.remainder(angle - want, 2 * math.pi) == pytest.approx(0, abs=1e-4), \
                (codes[k], name)


def test_plan_channels_follow_the_plan(baked):
    sk, out, kgts, end_t = baked
    stage = Usd.Stage.Open(str(out))
    anim = stage.GetPrimAtPath("/Horse/Animations/plan")
    gait = anim.GetAttribute("muybridge:gait")
    assert gait.Get(Usd.TimeCode(0)) == "walk"
    assert gait.Get(Usd.TimeCode(stage.GetEndTimeCode())) == "trot"
    transition = anim.GetAttribute("muybridge:transition")
    seen = {transition.Get(Usd.TimeCode(t)) for t in transition.GetTimeSamples()}
    assert "walk->trot" in seen
    assert "walk" in anim.GetCustomDataByKey("steps")


def test_usd_hooves_are_where_the_reference_plants_them(baked):
    """The stage read back as the realism measure reads it: the hoof boxes' sole centres
    within 1 mm of the reference's planted ones, the skinned mesh's lowest hoof vertex within
    1 mm of the reference hoof height in stance (the sole flat on the ground) and never below
    it (the body's hoof is the hoof box with rounded edges: a tilted swinging hoof's lowest
    vertex is above the box's corner), the contact channels the KGTS's flags."""
    from muybridge.export.usd import usd_hoof_track
    from muybridge.model import Kinematics
    from muybridge.model.hoof import hoof_points

    sk, out, kgts, end_t = baked
    d = usd_hoof_track(out)
    planted = Planter(kgts, sk, kgts.data.settings.planting).pose(d["time"])
    world = Kinematics(sk).forward(planted.q, planted.root).matrices()
    centres, heights = hoof_points(sk, world)
    assert np.abs(d["sole"] - centres).max() < 1e-3
    contact = kgts.sample(d["time"]).contact
    assert np.abs(d["height"] - heights)[contact].max() < 1e-3
    assert (d["height"] - heights).min() > -1e-3
    np.testing.assert_array_equal(d["contact"], contact)


def test_a_horse_profile_plan_bakes_in_its_profile(tmp_path):
    """A plan that names the horse profile is run on the horse-profile data (its gallop at
    Fr 10, outside every thesis gait): the clip lasts what that KGTS runs for."""
    from muybridge.kgts.plan import read_plan, run_plan

    sk = load_skeleton(DEFAULT_MODEL)
    plan = tmp_path / "horse.toml"
    plan.write_text('profile = "horse"\n[[step]]\ngait = "canter"\nfroude = 3.0\ncycles = 1\n'
                    '\n[[step]]\ngait = "gallop"\nfroude = 10.0\ncycles = 1\n')
    clip = plan_clip(sk, plan)
    kgts, _, end = run_plan(kgts_data(sk, "horse"), read_plan(plan))
    assert clip.info["duration_s"] == pytest.approx(kgts.time_of(end))
    assert clip.info["distance_m"] > 0.5 * 11.0 * 0.5  # half a second of an 11 m/s gallop


def test_a_steered_session_bakes_as_the_reference_replays_it(tmp_path):
    """`export usd --session`: a short controller session (trot, then a left turn on the
    steer knob) replayed as `kgts run --session` replays it; the stage's `session` clip is the
    one `realism` reads from a stage without a plan, its hooves the reference's planted ones
    within 1 mm, the trunk turned left."""
    import json

    from muybridge.cli import main
    from muybridge.export.usd import usd_hoof_track
    from muybridge.midi.session import session_kgts
    from muybridge.model import Kinematics
    from muybridge.model.hoof import hoof_points

    script = tmp_path / "s.json"
    script.write_text(json.dumps({"events": [
        {"time": 0.0, "control": "froude", "froude": 2.0},
        {"time": 2.0, "control": "steer", "steer": 1.0}], "end": 4.0}))
    session = tmp_path / "s.mid"
    assert main(["midi", "script", str(script), "--out", str(session)]) == 0
    out = tmp_path / "session.usda"
    assert main(["export", "usd", "--out", str(out), "--session", str(session), "--gaits", "",
                 "--fps", "30"]) == 0
    sk = load_skeleton(DEFAULT_MODEL)
    d = usd_hoof_track(out, skeleton=sk)
    kgts, end = session_kgts(kgts_data(sk), session)
    assert d["time"][-1] == pytest.approx(end, abs=1 / 30)
    planted = Planter(kgts, sk, kgts.data.settings.planting).pose(d["time"])
    centres, _ = hoof_points(sk, Kinematics(sk).forward(planted.q, planted.root).matrices())
    assert np.abs(d["sole"] - centres).max() < 1e-3
    heading = np.degrees(np.arctan2(d["root"][:, 1, 0], d["root"][:, 0, 0]))
    assert heading[-1] > 10  # steered left (+)
