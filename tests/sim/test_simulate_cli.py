import json
import subprocess
import sys

import numpy as np
import pytest

from muybridge import DATA_DIR
from muybridge.cli import main
from muybridge.model import Kinematics
from muybridge.sim.record import matrix_to_quaternion, read_record

SEED = str(DATA_DIR / "seed" / "trot.gait")
KEYS = {"valid", "fitness", "components", "duty_factor", "stride_length", "distance", "energy",
        "sim_seconds", "wall_seconds", "invalid_reason", "balance", "predicted"}


def run_cli(args, capsys):
    code = main(args)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_simulate_json_plot_and_record(tmp_path, capsys, skeleton):
    rec = tmp_path / "run.npz"
    code, out, _ = run_cli(["simulate", SEED, "--froude", "1.2", "--cycles", "1", "--warmup",
                            "1", "--json", "--plot", str(tmp_path / "plots"), "--record",
                            str(rec), "--fps", "50"], capsys)
    assert code == 0
    data = json.loads(out)
    assert set(data) >= KEYS
    assert set(data["duty_factor"]) == {"FL", "FR", "HL", "HR"}
    assert data["fitness"] > 0 and isinstance(data["valid"], bool)
    for p in data["plots"]:
        with open(p, "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    r = read_record(rec)
    assert r["metadata"]["froude"] == 1.2 and r["metadata"]["fps"] == pytest.approx(50)
    T, B = r["bone_position"].shape[:2]
    assert len(skeleton.bones) == B and r["bone_rotation"].shape == (T, B, 4)
    assert list(r["bone_names"]) == [b.name for b in skeleton.bones]
    assert np.allclose(np.diff(r["time"]), 0.02)
    # frame 0 is the locked stance: the rest pose of the skeleton
    rest = Kinematics(skeleton).rest_pose()
    np.testing.assert_allclose(r["bone_position"][0], rest.origins, atol=1e-6)
    np.testing.assert_allclose(r["bone_rotation"][0], matrix_to_quaternion(rest.rotations),
                               atol=1e-6)
    # the stored joint angles reproduce the stored transforms (the layout is self-consistent)
    k = T // 2
    root = np.eye(4)
    root[:3, 3] = r["bone_position"][k, 0]
    from muybridge.sim.simulator import _quat_to_matrix

    root[:3, :3] = _quat_to_matrix(r["bone_rotation"][k, 0])
    pose = Kinematics(skeleton).forward(r["q"][k], root)
    np.testing.assert_allclose(pose.origins, r["bone_position"][k], atol=1e-6)


def test_human_output_and_errors(tmp_path, capsys):
    code, out, _ = run_cli(["simulate", SEED, "--cycles", "1", "--warmup", "1"], capsys)
    assert code == 0 and "fitness" in out and "duty factor" in out
    bad = tmp_path / "bad.gait"
    bad.write_text("GAIT\nSIN\nSYM\n1+\n")
    code, _, err = run_cli(["simulate", str(bad)], capsys)
    assert code == 2 and err.startswith(f"{bad}:4:")
    code, _, err = run_cli(["simulate", SEED, "--weights", "speed=3"], capsys)
    assert code == 2 and "weights" in err
    code, _, err = run_cli(["simulate", SEED, "--terrain", "moon"], capsys)
    assert code == 2 and "moon" in err
    code, _, err = run_cli(["simulate", SEED, "--cadence", "0"], capsys)
    assert code == 2 and "--cadence" in err


def test_a_quicker_cadence_plays_the_gait_faster_against_the_same_predictions(capsys):
    args = ["simulate", SEED, "--cycles", "1", "--warmup", "1", "--json"]
    _, out, _ = run_cli(args, capsys)
    _, quick, _ = run_cli(args + ["--cadence", "1.2"], capsys)
    a, b = json.loads(out), json.loads(quick)
    assert a["cadence"] == 1.0 and b["cadence"] == 1.2
    assert b["stride_frequency"] == pytest.approx(1.2 * a["stride_frequency"], rel=1e-12)
    assert b["predicted"] == a["predicted"]
    assert b["sim_seconds"] < a["sim_seconds"]  # the same cycles, each shorter


def test_quaternions():
    s = np.sqrt(0.5)
    rz = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])  # 90 degrees about z
    np.testing.assert_allclose(matrix_to_quaternion(rz), [s, 0, 0, s], atol=1e-12)
    rx = np.array([[1, 0, 0], [0, -1, 0], [0, 0, -1.0]])  # 180 degrees about x
    np.testing.assert_allclose(matrix_to_quaternion(rx), [0, 1, 0, 0], atol=1e-12)
    from scipy.spatial.transform import Rotation

    rots = Rotation.random(200, random_state=3)
    q = matrix_to_quaternion(rots.as_matrix())
    ref = rots.as_quat()[:, [3, 0, 1, 2]]
    ref *= np.sign(ref[:, :1])
    np.testing.assert_allclose(q, ref, atol=1e-10)


def test_help_stays_light():
    code = "import sys, muybridge.cli as c; c.build_parser(); print('mujoco' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout
    assert out.strip() == "False"


def test_newton_json_stdout_is_one_object():
    # warp logs module loads on stdout at INFO; a fresh process loads (or compiles) them
    out = subprocess.run(
        [sys.executable, "-m", "muybridge.cli", "simulate", SEED,
         "--backend", "newton", "--cycles", "1", "--warmup", "1", "--json"],
        capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert out.stdout.count("\n") == 1
    assert json.loads(out.stdout)["backend"] == "newton"
