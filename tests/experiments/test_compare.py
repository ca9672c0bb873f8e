"""Pairwise statistics of a study against hand-computed answers, and the thesis verdicts."""

from __future__ import annotations

import math

import pytest

from muybridge.errors import ConfigError
from muybridge.experiments.compare import (
    cliffs_delta,
    comparison,
    holm,
    magnitude,
    mann_whitney,
    report_lines,
    speed,
)
from muybridge.experiments.suite import load_experiment


def test_cliffs_delta_by_hand():
    assert cliffs_delta([1, 2, 3], [4, 5, 6]) == -1.0  # every a lower (better)
    assert cliffs_delta([4, 5, 6], [1, 2, 3]) == 1.0
    assert cliffs_delta([1, 5], [3]) == 0.0  # one above, one below
    assert cliffs_delta([1, 2], [2, 3]) == pytest.approx(-3 / 4)  # a tie counts neither way
    assert math.isnan(cliffs_delta([], [1]))
    assert [magnitude(d) for d in (0.1, -0.2, 0.4, -0.9)] == ["negligible", "small", "medium",
                                                             "large"]


def test_mann_whitney_exact_and_too_small():
    u, p = mann_whitney([1, 2, 3], [4, 5, 6])
    assert u == 0.0
    assert p == pytest.approx(2 / 20)  # exact: 2 of the C(6,3) = 20 orderings are as extreme
    u, p = mann_whitney([1], [2, 3])
    assert math.isnan(u) and p == 1.0


def test_holm_step_down():
    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert holm([0.5, 0.001]) == pytest.approx([0.5, 0.002])
    assert holm([0.9, 0.8]) == pytest.approx([1.0, 1.0])


def test_speed_is_the_mean_best_over_generations():
    assert speed([{"best": 30.0}, {"best": 20.0}, {"best": 10.0}]) == 20.0


def _variant(name, bests):
    n = len(bests)
    mean = sum(bests) / n
    return {"variant": name, "label": name.upper(), "runs": n,
            "best": {"mean": mean, "std_err": 0.0}, "average": {"mean": mean, "std_err": 0.0},
            "per_run": [{"best": b} for b in bests]}


def _histories(*variants):
    return {v["variant"]: [[{"best": p["best"]}] for p in v["per_run"]] for v in variants}


def test_verdicts_reproduced_contradicted_and_unresolved():
    a, b = _variant("a", [1, 2, 3, 4, 5, 6, 7, 8]), _variant("b", [11, 12, 13, 14, 15, 16, 17, 18])
    c = comparison([a, b], _histories(a, b), {"a": {"avg_best": 90.0}, "b": {"avg_best": 99.0}},
                   None)
    final = [r for r in c["pairs"] if r["metric"] == "final best"]
    assert len(final) == 1 and final[0]["significant"] and final[0]["delta"] == -1.0
    assert final[0]["verdict"] == "reproduced"
    assert c["order"] == ["a", "b"] and c["order_reproduced"]
    c = comparison([a, b], _histories(a, b), {"a": {"avg_best": 99.0}, "b": {"avg_best": 90.0}},
                   None)
    assert [r["verdict"] for r in c["pairs"] if r["metric"] == "final best"] == ["contradicted"]
    assert not c["order_reproduced"]
    small_a, small_b = _variant("a", [1, 2]), _variant("b", [3, 4])
    c = comparison([small_a, small_b], _histories(small_a, small_b),
                   {"a": {"avg_best": 90.0}, "b": {"avg_best": 99.0}}, None)
    assert [r["verdict"] for r in c["pairs"] if r["metric"] == "final best"] == ["not resolved"]
    text = "\n".join(report_lines(c, [small_a, small_b], {"a": {"avg_best": 90.0, "runs": 30}},
                                  "the finding"))
    assert "The thesis: the finding" in text and "not resolved" in text
    assert "| 90.00 (-, 30) |" in text


def test_a_control_is_compared_with_every_other_variant_only():
    vs = [_variant(n, [k + i for i in range(4)]) for k, n in enumerate("xyz")]
    c = comparison(vs, _histories(*vs), {}, "y")
    assert {(r["a"], r["b"]) for r in c["pairs"]} == {("y", "x"), ("y", "z")}


def _experiment(tmp_path, body, variant=""):
    from muybridge import DATA_DIR
    base = DATA_DIR / "experiments" / "trot-concatenating.toml"
    p = tmp_path / "e.toml"
    p.write_text(f'[experiment]\nname = "t"\nbase = "{base}"\n{body}\n[[variant]]\n'
                 f'name = "a"\n{variant}\n')
    return p


def test_thesis_numbers_and_control_are_checked(tmp_path):
    exp = load_experiment(_experiment(tmp_path, 'control = "a"',
                                      "thesis = { avg_best = 95.3, runs = 30 }"))
    assert exp.control == "a" and exp.variants[0].thesis == {"avg_best": 95.3, "runs": 30.0}
    with pytest.raises(ConfigError, match="thesis") as e:
        load_experiment(_experiment(tmp_path, "", 'thesis = { avg_bets = 95.3 }'))
    assert e.value.line == 7
    with pytest.raises(ConfigError, match="thesis"):
        load_experiment(_experiment(tmp_path, "", 'thesis = { avg_best = "95" }'))
    with pytest.raises(ConfigError, match="control") as e:
        load_experiment(_experiment(tmp_path, 'control = "b"'))
    assert e.value.line == 4
