"""The experiment suite: Table 8.2 statistics, traversal times, a tiny two-variant experiment."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from helpers import tiny_config

from muybridge.errors import ConfigError
from muybridge.experiments.config import load_config
from muybridge.experiments.suite import (
    load_experiment,
    resized,
    run_experiment,
    stats_of,
    traversal_time,
)


def test_table_8_2_statistics_by_hand():
    s = stats_of([1.0, 2.0, 3.0, 4.0])
    # mean 2.5; sample std dev sqrt(((1.5^2 + 0.5^2) * 2) / 3) = sqrt(5/3); std err / sqrt(4)
    assert s["mean"] == 2.5
    assert s["std_dev"] == pytest.approx(math.sqrt(5 / 3))
    assert s["std_err"] == pytest.approx(math.sqrt(5 / 3) / 2)
    assert stats_of([7.0]) == {"mean": 7.0, "std_dev": 0.0, "std_err": 0.0, "n": 1}
    assert stats_of([])["mean"] is None


def test_traversal_time_interpolates_the_crossing():
    t = np.linspace(0, 4, 401)
    x = 1.5 * t  # 1.5 m/s: x = 5 at t = 10/3
    assert traversal_time(t, x, 5.0) == pytest.approx(10 / 3, abs=1e-9)
    assert traversal_time(t, x, 100.0) is None


def _experiment(tmp_path, body):
    base = tiny_config(tmp_path / "base.toml", population=6, generations=1)
    p = tmp_path / "exp.toml"
    p.write_text(f'[experiment]\nname = "tinyexp"\nbase = "{base}"\nruns = 2\n' + body)
    return p


def test_experiment_errors_name_file_and_line(tmp_path):
    p = _experiment(tmp_path, '[[variant]]\nname = "a"\n[[variant]]\nname = "a"\n')
    with pytest.raises(ConfigError, match="unique") as info:
        load_experiment(p)
    assert str(info.value).startswith(f"{p}:")
    p = _experiment(tmp_path, '[[variant]]\nname = "a"\n[[figure]]\nvariants = ["b"]\n')
    with pytest.raises(ConfigError, match="unknown variants: b"):
        load_experiment(p)
    p = _experiment(tmp_path, '[[variant]]\nname = "a"\n[variant.set.sim]\ncycels = 2\n')
    with pytest.raises(ConfigError, match="variant 'a': unknown key 'cycels'"):
        load_experiment(p)


TABLE_8_3 = "".join(f"""
[[schedule]]
first = {a}
last = {b}
weights = {{ distance = {w}, duty = 1, stride = 1, energy = 1 }}
""" for a, b, w in [(0, 10, 1), (11, 20, 2), (21, 30, 1), (31, 40, 1), (41, 50, 1)])


def test_resized_schedule_keeps_each_epochs_share(tmp_path):
    cfg = load_config(tiny_config(tmp_path / "c.toml", population=75, generations=50,
                                  extra=TABLE_8_3))
    small = resized(cfg, population=16, generations=10)
    assert small.ge.population_size == 16 and small.ge.generations == 10
    # generations 0..50 onto 0..10: boundaries 11, 21, 31, 41, 51 -> round(x * 11 / 51)
    # = 2, 5, 7, 9, 11 (by hand), so the epochs are 0-1, 2-4, 5-6, 7-8, 9-10
    assert [(e.first, e.last) for e in small.schedule] == [(0, 1), (2, 4), (5, 6), (7, 8),
                                                           (9, 10)]
    assert small.schedule[1].weights["distance"] == 2.0
    # three generations: boundaries round(x * 4 / 51) = 1, 2, 2, 3, 4 -> one epoch vanishes
    tiny = resized(cfg, generations=3)
    assert [(e.first, e.last) for e in tiny.schedule] == [(0, 0), (1, 1), (2, 2), (3, 3)]
    assert tiny.ge.population_size == 75


def test_finished_only_with_nothing_finished_is_an_error(tmp_path):
    p = _experiment(tmp_path, '[[variant]]\nname = "a"\n')
    with pytest.raises(ConfigError, match="no finished runs"):
        run_experiment(load_experiment(p), out=tmp_path / "out", finished_only=True,
                       progress=False)


@pytest.mark.slow
def test_tiny_experiment_summary_report_and_reuse(tmp_path):
    p = _experiment(tmp_path, """
[[variant]]
name = "warp"
label = "with warp"
[[variant]]
name = "plain"
label = "no extensions"
runs = 1
[variant.set.optimise]
extensions = []
""")
    exp = load_experiment(p)
    out = tmp_path / "out"
    s = run_experiment(exp, out=out, progress=False)
    rows = {r["variant"]: r for r in s["variants"]}
    assert rows["warp"]["runs"] == 2 and rows["plain"]["runs"] == 1
    bests = [r["best"] for r in rows["warp"]["per_run"]]
    assert rows["warp"]["best"]["mean"] == pytest.approx(np.mean(bests))
    assert rows["warp"]["best"]["std_dev"] == pytest.approx(np.std(bests, ddof=1))
    assert [r["seed"] for r in rows["warp"]["per_run"]] == [1, 2]
    report = (out / "report.md").read_text()
    assert "Avg. Best" in report and "with warp" in report and "no extensions" in report
    assert (out / "fitness.png").is_file() and (out / "summary.json").is_file()
    # finished runs are reused, not recomputed
    mtimes = {d.name: (d / "summary.json").stat().st_mtime for d in (out / "runs").iterdir()
              if d.is_dir()}
    again = run_experiment(exp, out=out, progress=False)
    assert json.dumps(again["variants"], sort_keys=True) == json.dumps(s["variants"],
                                                                       sort_keys=True)
    assert mtimes == {d.name: (d / "summary.json").stat().st_mtime
                      for d in (out / "runs").iterdir() if d.is_dir()}
    # a partial report: a third seed has not run, so it is pending and nothing is computed
    part = run_experiment(exp, out=out, runs=3, finished_only=True, progress=False)
    rows = {r["variant"]: r for r in part["variants"]}
    assert rows["warp"]["runs"] == 2 and rows["warp"]["pending_runs"] == 1
    assert rows["plain"]["runs"] == 1 and rows["plain"]["pending_runs"] == 2
    assert "Partial report" in (out / "report.md").read_text()
    assert not list((out / "runs").glob("*-s3"))


def test_summaries_name_repository_paths_relative_to_its_root():
    from muybridge import REPO_ROOT
    from muybridge.experiments.suite import _repo_relative

    got = _repo_relative({"source": f"{REPO_ROOT}/data/x.toml", "runs": [f"{REPO_ROOT}/r/1"],
                          "other": "/tmp/elsewhere", "n": 3, "prefix": f"{REPO_ROOT}x/y"})
    assert got == {"source": "data/x.toml", "runs": ["r/1"], "other": "/tmp/elsewhere", "n": 3,
                   "prefix": f"{REPO_ROOT}x/y"}
