"""The Motion Lab's live physics horse: the same controls as `simulate`, edits that act."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from muybridge.lab.live import LabError, LivePhysics
from muybridge.motion.gaitfile import GaitFileError, gait_blocks_from_json, gait_to_json, parse_gait
from muybridge.sim.control import GaitPlan, control_arrays

TROT = Path(__file__).parents[2] / "data/optimised/trot-fr075.gait"


@pytest.fixture(scope="module")
def lab() -> LivePhysics:
    """The evolved Fr 0.75 trot, which stays up (the seed trot falls:
    test_frames_say_when_the_run_turned_invalid)."""
    return LivePhysics(TROT, froude=0.75)


def run_cycles(lab: LivePhysics, cycles: float) -> list[dict]:
    frames = []
    for _ in range(int(round(cycles / lab.stride_frequency * 60))):
        lab.advance(1 / 60)
        frames.append(lab.frame())
    return frames


def curve_actual(frames: list[dict], lab: LivePhysics, curve: str, window: float = 0.05
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Phase and actual value (sign x q, degrees) of `curve` on its first limb over frames."""
    slot = lab.model_info()["curves"][curve][0]
    limb = ["FL", "FR", "HL", "HR"].index(slot["limb"])
    phase = np.array([f["phase"][limb] for f in frames])
    q = np.array([slot["sign"] * f["q"][slot["index"]] for f in frames])
    qt = np.array([slot["sign"] * f["q_target"][slot["index"]] for f in frames])
    return phase, q, qt  # type: ignore[return-value]


def test_disc_gait_file_round_trip_and_errors() -> None:
    text = "GAIT\nDISC\nSYM\n" + "\n".join(
        " ".join(str(v) for v in np.round(np.sin(np.arange(20) / 20 * 2 * np.pi + k), 3))
        for k in range(12)) + "\nENDGAIT\nEND_OF_FILE\n"
    g = parse_gait(text)
    assert g.representation == "DISC"
    assert np.allclose(g.curves["humerus"].evaluate(np.arange(20) / 20),
                       g.curves["humerus"].values)  # the spline interpolates its points
    back = gait_blocks_from_json(json.loads(json.dumps(gait_to_json(g))))[0]
    assert all(np.array_equal(back.curves[k].values, g.curves[k].values) for k in g.curves)
    bad = text.replace("\n0.841", "\n0.841 x", 1)
    with pytest.raises(GaitFileError) as err:
        parse_gait(bad, file="bad.gait")
    assert "bad.gait:5" in str(err.value) and "not a number" in str(err.value)
    with pytest.raises(GaitFileError, match="at least 4"):
        parse_gait(text.replace(text.splitlines()[4], "1 2 3"), file="short.gait")


def test_live_targets_are_the_batch_controls() -> None:
    """Step for step, the live horse's position targets are the ones `simulate` feeds."""
    lab = LivePhysics()
    plan = GaitPlan.for_froude(lab.skeleton, "trot", 1.0, cycles=1, warmup_cycles=1,
                               ramp_cycles=1, lock_time=0.25)
    batch, bad = control_arrays(lab.horse, plan, [lab.gait_motion()])
    assert not bad[0]
    n = lab.n_free
    rows = []
    for _ in range(plan.n_steps - 1):
        lab.step()
        rows.append(lab.data.ctrl[:n].copy())
    assert np.abs(np.array(rows) - batch[0, :len(rows), :n]).max() < 1e-9


@pytest.mark.slow
def test_dragged_point_moves_the_actual_curve(lab: LivePhysics) -> None:
    lab.reset()
    run_cycles(lab, 3)
    before = run_cycles(lab, 1)
    index = 5
    lab.set_point("humerus", index, lab.curves["humerus"][index] + 10)
    run_cycles(lab, 1)
    after = run_cycles(lab, 1)  # within two cycles of the edit

    def near(frames: list[dict]) -> float:
        phase, q, _ = curve_actual(frames, lab, "humerus")
        sel = np.abs(((phase - index / 20) + 0.5) % 1 - 0.5) < 0.05
        return float(q[sel].mean())

    rise = near(after) - near(before)
    assert 4 < rise < 16, rise
    lab.set_point("humerus", index, lab.curves["humerus"][index] - 10)


@pytest.mark.slow
def test_a_weaker_spring_lags_more(lab: LivePhysics) -> None:
    lab.reset()
    dof = "FL_shoulder.flex"  # (the elbow's own spring is soft already; it rides its limit)
    k, b = lab.kd[dof]

    def lag() -> float:
        frames = run_cycles(lab, 1)
        i = lab.horse.free_dofs.index(dof)
        return float(np.mean([abs(f["q"][i] - f["q_target"][i]) for f in frames]))

    run_cycles(lab, 3)
    stiff = lag()
    lab.set_kd(dof, k=k / 10)
    run_cycles(lab, 1)
    weak = lag()
    lab.set_kd(dof, k=k)
    assert weak > 2 * stiff, (stiff, weak)


@pytest.mark.slow
def test_turn_by_thirty_degrees(lab: LivePhysics) -> None:
    lab.reset()
    run_cycles(lab, 3)
    start = lab.frame()["heading"]
    lab.turn(30)
    frames = run_cycles(lab, 6)
    assert not any(f["fallen"] for f in frames)
    assert abs(frames[-1]["heading"] - start - 30) < 10
    lab.turn(-30)


def test_placement_turns_by_abducting_the_stance_limbs(lab: LivePhysics) -> None:
    """Balance `placement` (§7.2.2): no yaw torque, so the heading follows the request only
    through the limbs: the right fore and left hind abduct in their stance for a left turn."""
    lab.set_balance("placement")
    try:
        lab.reset()
        run_cycles(lab, 3)
        start = lab.frame()["heading"]
        assert abs(start) < 5
        lab.turn(30)
        pushed = np.zeros(4)
        frames = []
        for _ in range(6):
            for f in run_cycles(lab, 1):
                frames.append(f)
                pushed = np.maximum(pushed, [lab.data.qpos[a] for a in lab._abd_qpos])
        assert not any(f["fallen"] or f["invalid"] for f in frames)
        assert abs(frames[-1]["heading"] - start - 30) < 10
        fl, fr, hl, hr = np.degrees(pushed)
        assert fr > 5 and hl > 5 and fr > fl and hl > hr  # the left turn's pushing limbs
    finally:
        lab.set_balance("torques")


def test_placement_steps_under_a_trunk_that_tips(lab: LivePhysics) -> None:
    """A trunk rolled to the right (left side up) puts the swinging right limbs out and the
    left limbs in: the foot-placement rule, its gains `PLACE_GAINS` (by hand: 0.3 rad per rad
    of roll)."""
    lab.set_balance("placement")
    try:
        lab.reset()
        run_cycles(lab, 2)
        d = lab.data
        roll = lab._tilt_qpos[1]
        d.qpos[roll], d.qvel[:] = math.radians(4.0), 0.0
        lab.clock.heading = lab.clock.heading_target = float(d.qpos[lab._yaw_qpos])
        duty, lab._duty = lab._duty, (0.0, 0.0)  # every limb in its swing
        out = np.degrees(lab._abduction_targets(True))
        lab._duty = duty
        assert out == pytest.approx([-1.2, 1.2, -1.2, 1.2], abs=1e-9)
    finally:
        lab.set_balance("torques")


def test_abduction_is_welded_but_for_placement(lab: LivePhysics) -> None:
    """The Lab's model has an abduction hinge per limb; under `torques` its lock holds it at 0
    (as `simulate`'s welded model has it), and the batch controls of such a model keep it
    locked and at target 0."""
    lab.reset()
    run_cycles(lab, 2)
    assert max(abs(math.degrees(lab.data.qpos[a])) for a in lab._abd_qpos) < 1.0
    assert lab.data.eq_active[lab.n_free:].all()
    h = lab.horse
    assert h.abduction_joints == ("FL_shoulder_abd", "FR_shoulder_abd", "HL_hip_abd",
                                  "HR_hip_abd")
    plan = GaitPlan.for_froude(lab.skeleton, "trot", 0.75, cycles=1)
    controls, _ = control_arrays(h, plan, [lab.gait_motion()])
    assert controls.shape[-1] == lab.model.nu + lab.model.neq
    assert (controls[0, :, lab.model.nu + h.n_free:] == 1).all()
    assert (controls[0, :, 2 * h.n_free + h.n_balance:h.n_actuators] == 0).all()


def test_bad_edits_name_the_problem_and_change_nothing(lab: LivePhysics) -> None:
    state = json.dumps(lab.state(), sort_keys=True)
    for call, text in [
        (lambda: lab.set_point("femurr", 0, 1.0), "unknown curve 'femurr'"),
        (lambda: lab.set_point("femur", 20, 1.0), "outside 0..19"),
        (lambda: lab.set_curve("femur", [1.0] * 19), "needs 20 values"),
        (lambda: lab.set_kd("FL_elbow.abd", k=1.0), "unknown free DOF"),
        (lambda: lab.set_kd("FL_elbow.flex", k=math.nan), "finite"),
        (lambda: lab.set_gait("pace"), "unknown gait"),
        (lambda: lab.set_offsets([0, 0.5, 0.5, 1.0]), "[0, 1)"),
        (lambda: lab.set_froude(7.0), "0.05..6"),
        (lambda: lab.set_physics(timestep=0.1), "0.0005..0.005"),
        (lambda: lab.lock("tail", True), "lock target"),
        (lambda: lab.turn(400), "-180..180"),
    ]:
        with pytest.raises(LabError, match=text.replace("(", r"\(").replace("[", r"\[")
                           .replace(")", r"\)").replace(".", r"\.")):
            call()
    assert json.dumps(lab.state(), sort_keys=True) == state
    lab.set_balance("off")
    with pytest.raises(LabError, match="set balance to torques .* or placement"):
        lab.turn(30)
    lab.set_balance("torques")
    assert json.dumps(lab.state(), sort_keys=True) == state


def test_locks_hold_the_stance(lab: LivePhysics) -> None:
    lab.reset()
    lab.lock("FL", True)
    frames = run_cycles(lab, 1.5)
    fl = [i for i, d in enumerate(lab.horse.free_dofs) if d.startswith("FL_")]
    assert max(abs(frames[-1]["q"][i]) for i in fl) < 1.0  # degrees from stance
    assert set(lab.state()["locks"]) == {lab.horse.free_dofs[i] for i in fl}
    lab.lock("FL", False)
    assert lab.state()["locks"] == []


def test_frames_say_when_the_run_turned_invalid() -> None:
    """The seed trot falls (as `simulate` says): the frames name it, and a reset clears it."""
    seed = LivePhysics()
    frames = run_cycles(seed, 6)
    assert frames[0]["invalid"] is None
    assert frames[-1]["invalid"] in ("fall", "vertical_excursion")
    first = next(f for f in frames if f["invalid"])
    assert all(f["invalid"] == first["invalid"] for f in frames[frames.index(first):])
    seed.reset()
    assert seed.frame()["invalid"] is None


@pytest.mark.slow
def test_the_readme_walkthrough() -> None:
    """README "Tuning the seed trot by hand": three curve shifts take the seed trot from a
    fall to valid (and backwards) motion at Fr 0.75."""
    from muybridge.lab.server import score_motion

    lab = LivePhysics(froude=0.75)

    def score() -> dict:
        return score_motion(lab.gait_motion(), lab.score_config(), dict(lab.kd), lab.skeleton)

    assert score()["invalid_reason"] == "fall"
    lab.set_curve("scapula", lab.curves["scapula"] - 8)
    lab.set_curve("humerus", lab.curves["humerus"] - 8)
    assert score()["invalid_reason"] == "fall"
    lab.set_curve("radius", lab.curves["radius"] + 16)
    result = score()
    assert result["valid"] and set(result["out_of_range"]) >= {"stride_fore"}
    assert result["measured"]["velocity"] < -0.5
