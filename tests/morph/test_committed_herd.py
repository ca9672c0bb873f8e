"""The herd the Godot project plays (godot_project/data/herd, `muybridge herd --install`) is
current and true: its libraries are what the member files give, its models are Table 9.1's,
and every member's recorded verification (stands, trots validly) holds when re-simulated."""

from __future__ import annotations

import json
import tomllib

import pytest

from muybridge import DATA_DIR, REPO_ROOT
from muybridge.morph.herd import member_library_json
from muybridge.morph.herd_manifest import read_herd

HERD = REPO_ROOT / "godot_project" / "data" / "herd"
BASE_HIP = 1.24524  # thesis App. B.1.4


@pytest.fixture(scope="module")
def herd():
    return read_herd(HERD / "herd.json")  # schema, files, every library validates


def test_at_least_20_horses_of_3_morphologies_and_both_sexes(herd):
    members = herd["members"]
    assert sum(m["count"] for m in members) >= 20
    assert len({round(m["hip_height"], 2) for m in members}) >= 3
    assert {m["sex"] for m in members} == {"colt", "filly"}
    assert len({m["age_weeks"] for m in members}) >= 3


def test_member_models_follow_table_9_1(herd):
    from muybridge.model import load_skeleton

    table = tomllib.loads((DATA_DIR / "horse" / "allometry_thoroughbred.toml").read_text())
    for m in herd["members"]:
        law = table[m["sex"]]["hip_height"]
        predicted = law["a"] * m["age_weeks"] ** law["b"] * BASE_HIP
        sk = load_skeleton(HERD / m["model"])
        assert sk.hip_height == pytest.approx(predicted, rel=2e-4), m["name"]
        assert m["hip_height"] == pytest.approx(sk.hip_height, rel=1e-12)


@pytest.mark.slow
def test_committed_libraries_are_current(herd):
    """Regenerate with `muybridge herd ... --install` (or `morph.herd.write_member_library`)
    when the library format, data/gaits or a member's files change."""
    from tests_helpers_json import assert_json_close  # noqa: I001 (tests/ on sys.path)

    for m in herd["members"]:
        fresh = json.loads(json.dumps(member_library_json(HERD, m["name"], herd["gait"])))
        committed = json.loads((HERD / m["library"]).read_text())
        assert_json_close(committed, fresh, f"{m['name']}: $")


@pytest.mark.slow
def test_recorded_verification_holds_when_resimulated(herd):
    """Each member's motion with its optimised spring-dampers on MuJoCo, as the herd run
    verified it: standing and trotting validity as recorded, duty factors as recorded."""
    from muybridge.model import load_skeleton
    from muybridge.morph.sd import check_model
    from muybridge.morph.study import StudySettings
    from muybridge.motion.gaitfile import load_gait
    from muybridge.sim.kd import load_kd

    settings = herd["provenance"]["settings"]
    study = StudySettings(**{**settings, "scales": tuple(settings["scales"])})
    verify = study.sim().with_(cycles=max(study.cycles, 6))
    valid = 0
    for m in herd["members"]:
        o = m["optimisation"]
        check = check_model(load_skeleton(HERD / m["model"]), load_kd(HERD / m["kd"]),
                            load_gait(HERD / m["motion"]), verify, study.fitness_weights())
        assert (check["stands"], check["trots"], check["in_range"]) == \
            (o["stands"], o["trots"], o["in_range"]), m["name"]
        for limb, d in check["duty_factor"].items():
            assert d == pytest.approx(o["duty_factor"][limb], abs=0.02), (m["name"], limb)
        valid += check["stands"] and check["trots"]
    assert valid == len(herd["members"])  # every morphology stands and trots validly


def test_every_member_has_its_own_skinned_body(herd):
    """The body the Godot herd draws a member with (`morph.herd.export_body`): a glTF of the
    member's own skeleton (the Godot test checks its joints' rest positions and that its
    hooves stand on the ground), about 10k triangles a horse, four normalised influences a
    vertex."""
    import numpy as np

    from muybridge.export.gltf import read_gltf
    from muybridge.model import load_skeleton

    for m in herd["members"]:
        body = read_gltf(HERD / m["body"])
        sk = load_skeleton(HERD / m["model"])
        assert body.names == [b.name for b in sk.bones], m["name"]
        assert len(body.vertices) < 8000, m["name"]
        assert np.allclose(body.weights.sum(axis=1), 1.0, atol=1e-5)
        assert body.joints.max() < len(body.names)
