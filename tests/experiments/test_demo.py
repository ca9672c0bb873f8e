"""`muybridge demo` (the README's main job, `make demo`): a tiny version end to end."""

from __future__ import annotations

import json

import pytest

from muybridge.cli import main
from muybridge.motion.gaitfile import read_gait_blocks


@pytest.mark.slow
def test_demo_ends_by_saying_where_results_and_plots_are(capsys, tmp_path):
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--population", "4", "--generations", "1"]) == 0
    text = capsys.readouterr().out
    assert f"demo results: {out}" in text
    for name in ("best.gait", "fitness.png", "stats.csv", "verify.json"):
        assert (out / name).is_file(), name
        assert str(out / name) in text, name
    assert (out / "run.json").is_file()
    assert read_gait_blocks(out / "best.gait")  # a gait file others can read
    verify = json.loads((out / "verify.json").read_text())
    assert verify["cycles"] == 10  # the demo's best is re-simulated for 10 cycles
    # a newcomer's first result passes: the demo starts from the evolved Fr 0.75 trot
    assert verify["checks"]["best"]["passes"], verify["checks"]["best"]["errors"]
    run = json.loads((out / "run.json").read_text())
    assert run["config"]["optimise"]["grammar"] == "concatenating"
    assert run["config"]["ge"]["population_size"] == 4


def test_demo_rejects_a_bad_size(capsys, tmp_path):
    assert main(["demo", "--out", str(tmp_path / "d"), "--population", "0"]) == 2
    assert "population" in capsys.readouterr().err
