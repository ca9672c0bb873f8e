"""The Lab's CMA mode: piecewise features of a motion, its kinematic pose, its score."""

from __future__ import annotations

import numpy as np
import pytest

from muybridge.lab.cma import CmaMode
from muybridge.lab.live import LabError, LivePhysics
from muybridge.model.kinematics import Kinematics
from muybridge.motion.gaitfile import load_gait
from muybridge.motion.piecewise import PiecewiseCurve, piecewise_features
from muybridge.sim.record import matrix_to_quaternion


def test_piecewise_features_follow_the_seed_trot() -> None:
    seed = load_gait("data/seed/trot.gait")
    grid, fine = np.arange(100) / 100, np.linspace(0, 1, 1001, endpoint=False)
    for name, curve in seed.curves.items():
        p = piecewise_features(curve.evaluate(grid))
        again = PiecewiseCurve.parse(p.to_text())  # a valid string a person can edit
        assert again.to_text() == p.to_text()
        assert len(p.segments) <= 16
        assert p.segments[-1].kind == "WAVE" and p.segments[-1].value == p.start  # cyclic
        assert np.abs(p.evaluate(fine) - curve.evaluate(fine)).max() < 4.5, name


def test_a_sine_gets_its_extrema() -> None:
    y = 10 * np.sin(2 * np.pi * np.arange(100) / 100)
    p = piecewise_features(y)
    knots = [(s.kind, s.value, s.position) for s in p.segments]
    assert ("MAX", 10.0, 0.25) in knots and ("MIN", -10.0, 0.75) in knots
    # eased segments rise slowest at their ends, a sine fastest: knots between keep 1 degree
    fine = np.linspace(0, 1, 1001)
    assert np.abs(p.evaluate(fine) - 10 * np.sin(2 * np.pi * fine)).max() < 1.2


@pytest.fixture(scope="module")
def lab() -> LivePhysics:
    return LivePhysics()


def test_rest_pose_is_the_physics_horse(lab: LivePhysics) -> None:
    """The kinematic frames use the physics frames' bone transforms (same skeleton frames)."""
    lab.reset()
    m = Kinematics(lab.skeleton).forward().matrices()
    bones = np.concatenate([m[..., :3, 3], matrix_to_quaternion(m[..., :3, :3])], axis=-1)
    assert np.abs(bones - np.array(lab.frame()["bones"])).max() < 1e-6


def test_edits_rescore_and_bad_strings_name_the_column(lab: LivePhysics) -> None:
    cma = CmaMode(lab, "HL")
    frame = cma.frame()
    assert frame["horse"] == "cma" and len(frame["bones"]) == len(lab.skeleton.bones)
    trunk = frame["bones"][0]
    cma.advance(0.3)
    assert cma.frame()["bones"][0] == trunk  # the trunk does not move
    before = cma.score()
    assert before["valid"] and len(before["per_froude"]) == len(before["froude"])
    cma.set_curve("femur", "START 0 MAX 30 0.3 MIN -20 0.8 WAVE 0 1 END")
    assert cma.score()["score"] != before["score"]
    with pytest.raises(LabError, match="column 21: MIN value 20 is above"):
        cma.set_curve("femur", "START 0 MAX 10 0.25 MIN 20 0.8 END")
    with pytest.raises(LabError, match="unknown curve"):
        cma.set_curve("tail", "START 0 END")
    # the piecewise motion can drive the physics horse
    lab.set_motion(cma.motion())
    assert lab.gait_motion().representation == "PIECE"
    lab.set_point("femur", 0, lab.curves["femur"][0])
