"""Open ground (kgts/terrain.py): the surface rule at known points (the Rust tests hold the
same), the file's one-line rejections, the hills generator, and a horse turning at every gait
over the hills with its hooves planted on them and its trunk following the slope."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from muybridge.cli import main
from muybridge.kgts.build import build_kgts_data
from muybridge.kgts.planting import Planter, planted_records
from muybridge.kgts.runtime import Event, Kgts
from muybridge.kgts.terrain import (
    Terrain,
    TerrainError,
    hills,
    load_terrain,
    terrain_from_json,
    write_terrain,
)
from muybridge.model import DEFAULT_MODEL, load_skeleton
from muybridge.realism import measure, read_track

FPS = 60.0


def grid(periodic, heights):
    return terrain_from_json({"format": "muybridge-terrain", "format_version": 1,
                              "origin": [10, 20], "cell": 1.0, "columns": 3, "rows": 3,
                              "periodic": periodic, "heights": heights}, "t.json")


def test_heights_follow_the_drawn_triangles():
    t = grid(False, list(range(9)))
    h = lambda x, y: float(t.height(x, y))  # noqa: E731
    assert (h(10, 20), h(12, 22), h(11, 21)) == (0.0, 8.0, 4.0)
    assert h(10.75, 20.25) == pytest.approx(0.75 + 0.25 * 3.0, abs=1e-12)  # under the diagonal
    assert h(10.25, 20.75) == pytest.approx(0.75 * 3.0 + 0.25, abs=1e-12)  # above it
    assert (h(-5, 20), h(99, 99)) == (0.0, 8.0)  # the edges continue


def test_a_periodic_terrain_repeats():
    t = grid(True, [0, 1, 0, 2, 5, 2, 0, 1, 0])
    x, y = np.array([10.3, 11.5, 10.9]), np.array([20.6, 21.25, 20.1])
    a = t.height(x, y)
    for dx, dy in ((2.0, 0.0), (-4.0, 2.0), (0.0, -6.0)):
        assert np.abs(t.height(x + dx, y + dy) - a).max() < 1e-12


@pytest.mark.parametrize("change, message", [
    ({"heights": [0, 0, 0]}, "must be 2 x 2 = 4 numbers"),
    ({"x": 1}, "unknown field 'x'"),
    ({"columns": 1}, "at least 2"),
    ({"heights": [0, 0, 0, 5000]}, "within"),
    ({"heights": [0, 0, 0, "a"]}, "finite number"),
    ({"periodic": True, "heights": [0, 1, 0, 0]}, "periodic"),
    ({"columns": 2000, "rows": 2000}, "more than"),
    ({"cell": 0}, "cell"),
    ({"format": "muybridge-gait-library"}, "not a terrain file"),
    ({"format_version": 2}, "format_version"),
    ({"origin": [0, "a"]}, "origin"),
])
def test_bad_terrains_are_refused_in_one_line(tmp_path, change, message):
    doc = {"format": "muybridge-terrain", "format_version": 1, "origin": [0, 0], "cell": 1,
           "columns": 2, "rows": 2, "heights": [0, 0, 0, 0], **change}
    path = tmp_path / "bad.terrain.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(TerrainError, match=message) as e:
        load_terrain(path)
    assert str(e.value).startswith(str(path)) and "\n" not in str(e.value)


def test_the_cli_writes_hills_and_refuses_bad_sizes(tmp_path, capsys):
    out = tmp_path / "h.terrain.json"
    args = ["terrain", "--out", str(out), "--size", "32", "--cell", "2"]
    assert main(args + ["--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert (info["columns"], info["rows"], info["periodic"]) == (17, 17, True)
    assert load_terrain(out).heights.shape == (17, 17)
    assert main(args + ["--cell", "3"]) == 2
    assert "whole number of cells" in capsys.readouterr().err


def test_hills_tile_are_gentle_and_start_level(tmp_path):
    t = hills(seed=2)
    h = t.heights
    assert np.array_equal(h[0], h[-1]) and np.array_equal(h[:, 0], h[:, -1])
    gy, gx = np.gradient(h, t.cell)
    assert 0.08 < np.hypot(gx, gy).max() < 0.15  # about the 12 % asked for
    assert h.max() - h.min() > 0.8  # hills a player sees
    assert float(t.height(0.0, 0.0)) == 0.0 and np.abs(t.height(
        np.array([3.0, -3.0]), np.array([2.0, 5.0]))).max() == 0.0  # level at the start
    # the file is the truth: it reads back exactly
    write_terrain(t, tmp_path / "h.json")
    assert np.array_equal(load_terrain(tmp_path / "h.json").heights, h)
    assert hills(seed=2).heights.tolist() == h.tolist() != hills(seed=3).heights.tolist()


@pytest.fixture(scope="module")
def over_hills(tmp_path_factory):
    """Full left then full right at each gait's Table 10.2 Froude number, planted on the
    hills the game ships (godot_project/data/hills.terrain.json), as traces, measured."""
    from muybridge import REPO_ROOT

    terrain = load_terrain(REPO_ROOT / "godot_project" / "data" / "hills.terrain.json")
    sk = load_skeleton(DEFAULT_MODEL)
    data = build_kgts_data(skeleton=sk)
    out = {}
    for gait, fr in (("walk", 0.3), ("trot", 2.0), ("canter", 3.0), ("gallop", 4.0)):
        kg = Kgts(data, fr, gait=gait, events=[Event(1.0, "steer", steer=1.0),
                                               Event(6.0, "steer", steer=-1.0),
                                               Event(11.0, "steer", steer=0.0)])
        times = np.arange(0.0, 14.0, 1.0 / FPS)
        frames = kg.sample(times)
        planted = Planter(kg, sk, data.settings.planting, terrain).pose(times)
        path = tmp_path_factory.mktemp("hills") / f"{gait}.jsonl"
        recs = planted_records(frames, planted, sk, terrain)
        path.write_text("\n".join(json.dumps(r) for r in recs))
        out[gait] = (planted, recs, measure(read_track(path))["all"])
    return terrain, out


@pytest.mark.parametrize("gait", ["walk", "trot", "canter", "gallop"])
def test_hooves_plant_on_the_hills(over_hills, gait):
    _, out = over_hills
    _, _, st = out[gait]
    # issue 15's bar on the hills: slide per stance <= 2 cm (p95 <= 1 cm), nothing below
    # -0.5 cm; and issue 13's stance height within +-0.5 cm
    assert st.slide_max <= 0.02 and st.slide_p95 <= 0.01, (st.slide_max, st.slide_p95)
    assert st.penetration_stance >= -0.005 and st.penetration_swing >= -0.005
    assert st.stance_height_p5 >= -0.005 and st.stance_height_p95 <= 0.005
    assert st.contact_agreement >= 0.98


def test_the_trunk_follows_the_slope(over_hills):
    """Up and down the hills the trunk climbs with the ground under it and pitches with the
    ground's slope along its heading (nose up uphill)."""
    terrain, out = over_hills
    planted, recs, _ = out["trot"]
    root = planted.root[:, :3, 3]
    heading = np.radians(planted.extra["heading"])
    under = terrain.height(root[:, 0], root[:, 1])
    assert np.ptp(under) > 0.3  # it went over hills
    # the trunk's height above the ground under it stays within a few cm of the flat run's
    assert np.ptp(root[:, 2] - under) < np.ptp(root[:, 2]) / 3
    e = 1.0
    slope = np.degrees(np.arctan((terrain.height(root[:, 0] + e * np.cos(heading),
                                                 root[:, 1] + e * np.sin(heading))
                                  - terrain.height(root[:, 0] - e * np.cos(heading),
                                                   root[:, 1] - e * np.sin(heading))) / (2 * e)))
    # a stride's mean pitch against the slope (the gait's own pitching averages out)
    k = int(FPS / 2.36)
    mean = lambda a: np.convolve(a, np.ones(k) / k, mode="valid")  # noqa: E731
    r = np.corrcoef(mean(planted.pitch), mean(slope))[0, 1]
    assert r > 0.8, r


def test_flat_is_the_default_ground(over_hills):
    t = Terrain(origin=(0.0, 0.0), cell=1.0, heights=np.zeros((3, 3)))
    sk = load_skeleton(DEFAULT_MODEL)
    data = build_kgts_data(skeleton=sk)
    kg = Kgts(data, 2.0)
    times = np.arange(0.0, 2.0, 0.1)
    a = Planter(kg, sk, data.settings.planting).pose(times)
    b = Planter(kg, sk, data.settings.planting, t).pose(times)
    assert math.isclose(np.abs(a.q - b.q).max(), 0.0, abs_tol=1e-12)
    assert np.abs(a.root - b.root).max() < 1e-12
