"""USD export: structure (validators + what they miss), animation round trip against values
worked out here from the gait files' text and the model's stance angles, skinning, physics
recordings, the CLI, and the committed sample usd/horse_kgts.usda."""

from __future__ import annotations

import json
import math
import tomllib

import numpy as np
import pytest

from muybridge import DATA_DIR, REPO_ROOT
from muybridge.cli import main
from muybridge.export.usd import (
    RECORDING_OFFSET,
    UsdExportError,
    check_usd,
    cycle_time_codes,
    gait_cycle_clip,
    read_recording,
    write_usd,
)
from muybridge.model import DEFAULT_MODEL, Kinematics, load_skeleton
from muybridge.motion.expr import parse_expression
from muybridge.motion.gaitdata import load_gait_motion

pxr = pytest.importorskip("pxr")
from pxr import Gf, Usd, UsdGeom, UsdSkel  # noqa: E402

SAMPLE = REPO_ROOT / "usd" / "horse_kgts.usda"
GAITS = ("walk", "trot", "canter", "gallop")
# gait-file curve -> (limbs, bone role driven, sign from the published convention), written out
# from DESIGN.md / Back et al. 1995: flexing elbow and hock swing the distal bone forward (+),
# shoulder, carpus, stifle, fetlocks and a retracting scapula fold it back (-); neck raises (+)
CURVES = {
    "scapula": ("fore", "scapula", -1), "humerus": ("fore", "humerus", -1),
    "radius": ("fore", "radius", +1), "metacarpus": ("fore", "metacarpus", -1),
    "fore_pastern": ("fore", "pastern", -1), "femur": ("hind", "femur", +1),
    "tibia": ("hind", "tibia", -1), "metatarsus": ("hind", "metatarsus", +1),
    "hind_pastern": ("hind", "pastern", -1), "proximal_neck": ("neck", "proximal_neck", +1),
    "distal_neck": ("neck", "distal_neck", +1), "head": ("neck", "head", +1),
}
LIMBS = {"fore": ("FL", "FR"), "hind": ("HL", "HR")}


@pytest.fixture(scope="module")
def sk():
    return load_skeleton(DEFAULT_MODEL)


TABLE_10_2_FROUDE = {"walk": 1.0, "trot": 2.0, "canter": 3.0, "gallop": 4.0}


def curve_texts(path, kind="GAIT"):
    """The 12 SYM curve expressions of a one-block gait file, by line, in App. C.1.1 order."""
    lines = [ln.split("#")[0].strip() for ln in path.read_text().splitlines()]
    lines = [ln for ln in lines if ln]
    assert lines[:3] == [kind, "SIN", "SYM"], path
    return dict(zip(CURVES, (parse_expression(t) for t in lines[3:15]), strict=True))


def motion_curves(gait, adjusted):
    """phase -> degrees per curve name: the gait file's curve plus, when `adjusted`, the
    committed adjuster's at the gait's Table 10.2 Froude number."""
    base = curve_texts(DATA_DIR / "gaits" / "motion" / f"{gait}.gait")
    adj_path = DATA_DIR / "gaits" / "adjusters" / f"{gait}.gait"
    adj = curve_texts(adj_path, "ADJUSTER") if adjusted else {}
    fr = TABLE_10_2_FROUDE[gait]

    def curve(name):
        if name in adj:
            return lambda p: float(base[name].evaluate(t=p) + adj[name].evaluate(t=p, Fr=fr))
        return lambda p: float(base[name].evaluate(t=p))

    return {name: curve(name) for name in CURVES}


def offsets(gait):
    with (DATA_DIR / "gaits" / "phase_offsets.toml").open("rb") as f:
        fl, fr, hl, hr = tomllib.load(f)["percent"][gait]
    return {"FL": fl / 100, "FR": fr / 100, "HL": hl / 100, "HR": hr / 100}


def expected_local_angles(sk, gait, phase, adjusted=False):
    """bone name -> sagittal angle of its frame relative to its parent's, at cycle phase."""
    curves = motion_curves(gait, adjusted)
    off = offsets(gait)
    rest = {b.name: b.rest_angle for b in sk.bones}
    out = {}
    for b in sk.bones[1:]:
        out[b.name] = rest[b.name] - rest[b.parent]
    for name, (part, role, sign) in CURVES.items():
        for owner in LIMBS.get(part, ("neck",)):
            p = phase if owner == "neck" else (phase - off[owner]) % 1.0
            deg = curves[name](p)
            out[f"{owner}_{role}"] += sign * math.radians(deg)
    return out


def sagittal_angle(m):
    """Angle of a USD (row-vector) local matrix that is a rotation about -y, and how far the
    matrix is from being one."""
    r = np.array([[m[i][j] for j in range(3)] for i in range(3)]).T  # column-vector form
    angle = math.atan2(r[2, 0], r[0, 0])
    c, s = math.cos(angle), math.sin(angle)
    ideal = np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]])
    return angle, float(np.abs(r - ideal).max())


def skel_query(stage, clip):
    root = stage.GetPrimAtPath("/Horse")
    root.GetVariantSets().GetVariantSet("animation").SetVariantSelection(clip)
    cache = UsdSkel.Cache()
    cache.Populate(UsdSkel.Root(root), Usd.TraverseInstanceProxies())
    return cache, cache.GetSkelQuery(UsdSkel.Skeleton(stage.GetPrimAtPath("/Horse/Skeleton")))


@pytest.fixture(scope="module")
def exported(tmp_path_factory, sk):
    path = tmp_path_factory.mktemp("usd") / "horse.usda"
    clips = [gait_cycle_clip(sk, g, load_gait_motion(g)) for g in GAITS]
    write_usd(path, sk, clips, default_clip="trot")
    return path


# ------------------------------------------------------------------------------ structure


def test_cycle_time_codes_are_whole_frames_plus_the_exact_end():
    codes = cycle_time_codes(0.5, 24)  # exactly 12 frames
    assert codes.tolist() == list(range(13))
    codes = cycle_time_codes(1 / 1.3, 24)  # 18.4615... frames
    assert codes[:-1].tolist() == list(range(19)) and codes[-1] == pytest.approx(24 / 1.3)


def test_export_passes_the_checks_and_has_the_metadata(exported):
    check = check_usd(exported)
    assert check.ok, check.errors
    stage = Usd.Stage.Open(str(exported))
    assert UsdGeom.GetStageUpAxis(stage) == "Z"
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert stage.GetTimeCodesPerSecond() == 24
    assert stage.GetDefaultPrim().GetPath() == "/Horse"
    assert stage.GetStartTimeCode() == 0
    trot = UsdSkel.Animation(stage.GetPrimAtPath("/Horse/Animations/trot"))
    assert stage.GetEndTimeCode() == pytest.approx(trot.GetTranslationsAttr().GetTimeSamples()[-1])
    for gait in GAITS:
        anim = UsdSkel.Animation(stage.GetPrimAtPath(f"/Horse/Animations/{gait}"))
        samples = [a.GetTimeSamples() for a in (anim.GetTranslationsAttr(),
                                                anim.GetRotationsAttr(), anim.GetScalesAttr())]
        assert samples[0] == samples[1] == samples[2] and len(samples[0]) > 10


def test_skeleton_joints_bind_and_rest(exported, sk):
    stage = Usd.Stage.Open(str(exported))
    skel = UsdSkel.Skeleton(stage.GetPrimAtPath("/Horse/Skeleton"))
    joints = list(skel.GetJointsAttr().Get())
    assert len(joints) == 27
    leaves = [j.split("/")[-1] for j in joints]
    assert len(set(leaves)) == 27 and "FL_scapula" in leaves and "HR_hoof" in leaves
    assert joints[leaves.index("HL_tibia")] == "trunk_thoracic/trunk_sacral/HL_femur/HL_tibia"
    bind = skel.GetBindTransformsAttr().Get()
    # bind = skeleton-space rest pose: the hind hooves' frames sit on the hoof box top, the hip
    # joint at the thesis hip height, no mirrored matrix
    hip = bind[leaves.index("HL_femur")].ExtractTranslation()
    assert hip[2] == pytest.approx(1.24524, abs=1e-5)
    assert all(m.ExtractRotationMatrix().GetDeterminant() == pytest.approx(1.0) for m in bind)
    rest = skel.GetRestTransformsAttr().Get()
    # rest = bind relative to the parent's bind
    for k in (leaves.index("FL_radius"), leaves.index("neck_head")):
        parent = leaves.index(joints[k].split("/")[-2])
        assert Gf.IsClose(rest[k] * bind[parent], bind[k], 1e-9)


def test_every_sampled_frame_matches_the_gait_files(exported, sk):
    stage = Usd.Stage.Open(str(exported))
    for gait in GAITS:
        _, q = skel_query(stage, gait)
        names = [j.split("/")[-1] for j in q.GetJointOrder()]
        codes = q.GetAnimQuery().GetJointTransformTimeSamples()
        end = codes[-1]
        for code in codes:
            local = q.ComputeJointLocalTransforms(Usd.TimeCode(code))
            want = expected_local_angles(sk, gait, code / end)
            for name, m in zip(names[1:], local[1:], strict=True):
                angle, off_axis = sagittal_angle(m)
                assert off_axis < 1e-5, (gait, code, name)
                assert math.remainder(angle - want[name], 2 * math.pi) == pytest.approx(
                    0, abs=1e-4), (gait, code, name)


def test_world_transforms_and_skinned_hooves_follow_fk(exported, sk):
    stage = Usd.Stage.Open(str(exported))
    cache, q = skel_query(stage, "canter")
    kin = Kinematics(sk)
    clip = gait_cycle_clip(sk, "canter", load_gait_motion("canter"))
    body = stage.GetPrimAtPath("/Horse/Body")
    skinning = cache.GetSkinningQuery(body)
    rest_points = UsdGeom.Mesh(body).GetPointsAttr().Get()
    joint_idx = np.asarray(UsdSkel.BindingAPI(body).GetJointIndicesPrimvar().Get()).reshape(-1, 4)
    hoof = sk.bone_index("HR_hoof")
    rigid = joint_idx[:, 0] == hoof
    bind = kin.rest_pose().matrices()[hoof]
    for k in (0, 5, 11):
        world = q.ComputeJointWorldTransforms(UsdGeom.XformCache(Usd.TimeCode(k)))
        want = clip.world[k]
        got = np.array([np.array(m).T for m in world])
        assert np.abs(got - want).max() < 2e-6
        # skinned points of the HR hoof: carried rigidly by the hoof joint as FK puts it,
        # never below its sole (the hoof box's bottom, rounded at the edges)
        pts = pxr.Vt.Vec3fArray(rest_points)
        skinning.ComputeSkinnedPoints(q.ComputeSkinningTransforms(Usd.TimeCode(k)), pts,
                                      Usd.TimeCode(k))
        pts = np.asarray(pts)[rigid]
        rel = want[hoof] @ np.linalg.inv(bind)
        rest = np.asarray(rest_points)[rigid]
        assert np.abs(pts - (rest @ rel[:3, :3].T + rel[:3, 3])).max() < 1e-5
        pose = kin.forward(np.zeros(sk.n_dof), None)
        pose.rotations[hoof] = want[hoof, :3, :3]
        pose.origins[hoof] = want[hoof, :3, 3]
        sole = kin.hoof_sole(pose)[3]
        assert pts[:, 2].min() >= sole[:, 2].min() - 1e-5


def test_weights_are_normalised_rigid_and_in_range(exported):
    stage = Usd.Stage.Open(str(exported))
    b = UsdSkel.BindingAPI(stage.GetPrimAtPath("/Horse/Body"))
    w = np.asarray(b.GetJointWeightsPrimvar().Get())
    idx = np.asarray(b.GetJointIndicesPrimvar().Get())
    assert b.GetJointIndicesPrimvar().GetElementSize() == 4
    assert np.allclose(w.reshape(-1, 4).sum(axis=1), 1.0, atol=1e-6)
    assert idx.min() == 0 and idx.max() == 26
    assert len(idx) == 4 * len(
        UsdGeom.Mesh(stage.GetPrimAtPath("/Horse/Body")).GetPointsAttr().Get())


# ----------------------------------------------------------------- checks that can fail


def _broken(src, dst, edit):
    stage = Usd.Stage.Open(str(src))
    edit(stage)
    stage.GetRootLayer().Export(str(dst))
    return check_usd(dst)


def test_check_catches_a_missing_scales_attribute(exported, tmp_path):
    def edit(stage):
        stage.GetPrimAtPath("/Horse/Animations/walk").RemoveProperty("scales")

    check = _broken(exported, tmp_path / "a.usda", edit)
    assert any("walk: scales not authored" in e for e in check.errors)


def test_check_catches_unequal_samples_mirrored_binds_and_weights(exported, tmp_path):
    def edit(stage):
        anim = UsdSkel.Animation(stage.GetPrimAtPath("/Horse/Animations/gallop"))
        anim.GetRotationsAttr().ClearAtTime(3)
        skel = UsdSkel.Skeleton(stage.GetPrimAtPath("/Horse/Skeleton"))
        bind = list(skel.GetBindTransformsAttr().Get())
        bind[4] = Gf.Matrix4d().SetScale(Gf.Vec3d(-1, 1, 1)) * bind[4]
        skel.GetBindTransformsAttr().Set(bind)
        b = UsdSkel.BindingAPI(stage.GetPrimAtPath("/Horse/Body"))
        w = list(b.GetJointWeightsPrimvar().Get())
        w[0] = 0.5
        b.GetJointWeightsPrimvar().Set(w)

    errors = " | ".join(_broken(exported, tmp_path / "b.usda", edit).errors)
    assert "gallop: translations, rotations and scales have different time samples" in errors
    assert "mirrored" in errors
    assert "not normalised" in errors


def test_check_catches_missing_stage_metadata(tmp_path):
    stage = Usd.Stage.CreateNew(str(tmp_path / "c.usda"))
    UsdGeom.Xform.Define(stage, "/X")
    stage.Save()
    check = check_usd(tmp_path / "c.usda")
    text = " ".join(check.errors)
    assert "upAxis" in text and "metersPerUnit" in text and "defaultPrim" in text


# -------------------------------------------------------------------------- recordings


def _synthetic_run(sk, dt, duration=1.0):
    """Joint angles linear in time about one axis (so slerp of every body's rotation is
    exact) and a root moving forward at 2 m/s (so is its linear interpolation)."""
    t = np.arange(0.0, duration + 1e-9, dt)
    rng = np.random.default_rng(3)
    rate = rng.uniform(-0.5, 0.5, sk.n_dof)
    flex = np.array([n.endswith(".flex") for n in sk.dof_names()])
    q = t[:, None] * (rate * flex)[None, :]
    root = np.tile(np.eye(4), (len(t), 1, 1))
    root[:, :3, 3] = sk.rest_root_position
    root[:, 0, 3] += 2.0 * t
    return t, q, root


@pytest.mark.parametrize("layout", ["body_transforms", "q_root"])
def test_recording_becomes_rigid_xforms_at_24_fps(tmp_path, sk, layout):
    t, q, root = _synthetic_run(sk, dt=1 / 30)  # not aligned with the 24 fps frames
    tf = Kinematics(sk).forward(q, root).matrices()
    npz = tmp_path / "run.npz"
    if layout == "body_transforms":
        np.savez(npz, t=t, body_names=np.array([b.name for b in sk.bones]), body_transforms=tf)
    else:
        np.savez(npz, t=t, q=q, root=root)
    rec = read_recording(npz, sk)
    clips = [gait_cycle_clip(sk, "trot", load_gait_motion("trot"))]
    out = tmp_path / "rec.usda"
    write_usd(out, sk, clips, recording=rec, geometry=False)
    assert check_usd(out).ok
    stage = Usd.Stage.Open(str(out))
    assert stage.GetEndTimeCode() == 24  # 1 s of recording, longer than the trot cycle
    for k in (0, 7, 24):
        want = Kinematics(sk).forward(q[0] + (q[1] - q[0]) * (k / 24) / t[1],
                                      _root_at(sk, k / 24)).matrices()
        for name in ("trunk_thoracic", "FL_hoof", "HR_tibia"):
            prim = stage.GetPrimAtPath(f"/PhysicsRecording/{name}")
            m = UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode(k))
            got = np.array(m).T
            expect = want[sk.bone_index(name)].copy()
            expect[:3, 3] += RECORDING_OFFSET
            assert np.abs(got[:3, :3] - expect[:3, :3]).max() < 1e-9, (k, name)
            # a hoof's path is curved: between recorded samples (1/30 s) its linearly
            # interpolated position is off by about r w^2 dt^2 / 8, well under 0.1 mm here
            exact = k in (0, 24) or name == "trunk_thoracic"
            tol = 1e-9 if exact else 1e-4
            assert np.abs(got[:3, 3] - expect[:3, 3]).max() < tol, (k, name)
        geom = stage.GetPrimAtPath("/PhysicsRecording/FL_hoof/geom")
        assert len(UsdGeom.Mesh(geom).GetPointsAttr().Get()) == 8


def _root_at(sk, time):
    m = np.eye(4)
    m[:3, 3] = sk.rest_root_position
    m[0, 3] += 2.0 * time
    return m


def test_bad_recordings_are_rejected_naming_the_file(tmp_path, sk):
    bad = tmp_path / "bad.npz"
    np.savez(bad, times=np.arange(3.0))
    with pytest.raises(UsdExportError, match="bad.npz.*no 't' array"):
        read_recording(bad, sk)
    t, q, root = _synthetic_run(sk, dt=0.1)
    np.savez(bad, t=t, body_names=np.array(["FL_scapula", "tail"]),
             body_transforms=Kinematics(sk).forward(q, root).matrices()[:, :2])
    with pytest.raises(UsdExportError, match="tail"):
        read_recording(bad, sk)
    root[3, 0, 0] = np.nan
    np.savez(bad, t=t, q=q, root=root)
    with pytest.raises(UsdExportError, match="non-finite"):
        read_recording(bad, sk)
    with pytest.raises(UsdExportError, match="file not found"):
        read_recording(tmp_path / "missing.npz", sk)


# --------------------------------------------------------------------------------- CLI


def test_cli_json_and_errors(tmp_path, capsys):
    out = tmp_path / "h.usda"
    assert main(["export", "usd", "--out", str(out), "--gaits", "walk,gallop", "--json",
                 "--no-geometry"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [c["name"] for c in data["clips"]] == ["walk", "gallop"]
    assert data["default"] == "walk" and data["check"]["errors"] == []
    assert data["mesh"] is None and data["joints"] == 27
    assert main(["export", "usd", "--out", str(out), "--gaits", "amble"]) == 2
    assert "unknown gaits" in capsys.readouterr().err
    assert main(["export", "usd", "--out", str(tmp_path / "h.obj")]) == 2
    assert "unknown USD file type" in capsys.readouterr().err


def test_froude_outside_the_gait_is_refused(sk):
    with pytest.raises(UsdExportError, match="is a trot, not a walk"):
        gait_cycle_clip(sk, "walk", load_gait_motion("walk"), froude=2.0)


# ---------------------------------------------------------------------- committed sample


def test_committed_sample_passes_and_matches_the_data(sk):
    assert SAMPLE.exists(), "run: muybridge export usd --out usd/horse_kgts.usda"
    assert SAMPLE.stat().st_size < 4 * 1024 * 1024
    check = check_usd(SAMPLE)
    assert check.ok, check.errors
    stage = Usd.Stage.Open(str(SAMPLE))
    for gait in GAITS:
        _, q = skel_query(stage, gait)
        adjusted = (DATA_DIR / "gaits" / "adjusters" / f"{gait}.gait").exists()
        assert q.GetAnimQuery().GetPrim().GetCustomDataByKey("adjusted") == adjusted
        names = [j.split("/")[-1] for j in q.GetJointOrder()]
        codes = q.GetAnimQuery().GetJointTransformTimeSamples()
        for code in codes[:: max(1, len(codes) // 4)]:
            local = q.ComputeJointLocalTransforms(Usd.TimeCode(code))
            want = expected_local_angles(sk, gait, code / codes[-1], adjusted)
            for name, m in zip(names[1:], local[1:], strict=True):
                assert math.remainder(sagittal_angle(m)[0] - want[name], 2 * math.pi) == \
                    pytest.approx(0, abs=1e-4), (gait, code, name)


def test_what_simulate_records_exports_to_usd(tmp_path, sk):
    """End to end: `muybridge simulate --record` then `muybridge export usd --record`."""
    from muybridge.cli import main
    from muybridge.sim.record import read_record

    npz, out = tmp_path / "run.npz", tmp_path / "run.usda"
    assert main(["simulate", "data/seed/trot.gait", "--cycles", "1", "--warmup", "1",
                 "--record", str(npz), "--fps", "24"]) == 0
    assert main(["export", "usd", "--out", str(out), "--record", str(npz)]) == 0
    rec = read_record(npz)
    stage = Usd.Stage.Open(str(out))
    names = [str(n) for n in rec["bone_names"]]
    # recorded every 21 physics steps (23.8 fps) and resampled onto the stage's 24 fps with
    # translations interpolated linearly: time code j is the record interpolated at j / 24
    t = rec["time"]
    for j in (0, 10, 30, int(stage.GetEndTimeCode())):
        for name in ("trunk_thoracic", "FL_hoof"):
            prim = stage.GetPrimAtPath(f"/PhysicsRecording/{name}")
            got = np.array(UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(
                Usd.TimeCode(j))).T
            path = rec["bone_position"][:, names.index(name)]
            want = np.array([np.interp(t[0] + j / 24, t, path[:, a]) for a in range(3)])
            assert np.abs(got[:3, 3] - (want + RECORDING_OFFSET)).max() < 1e-6, (j, name)
