"""Chapter 9 studies end to end with tiny settings (the real runs are in the report), and
their pieces: averaged coefficients, seed curves from optimised motion, herd manifests."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from muybridge import REPO_ROOT
from muybridge.cli import main
from muybridge.morph.herd_manifest import HerdError, read_herd, validate_herd
from muybridge.morph.study import mean_kd, seed_curves
from muybridge.motion.expr import parse_expression
from muybridge.motion.gaitfile import ExprCurve, read_gait
from muybridge.sim.kd import load_kd

TINY = ["--population", "4", "--sd-generations", "1", "--motion-generations", "1",
        "--cycles", "1", "--warmup", "1", "--scales", "0.5,1.0", "--quiet"]


def test_mean_kd_is_rule_by_rule(tmp_path):
    a, b = tmp_path / "a.kd", tmp_path / "b.kd"
    a.write_text("KD 1\n* 100 10\n*_hock 300 30\n")
    b.write_text("KD 1\n* 200 20\n*_hock 100 50\n")
    m = mean_kd([a, b])
    assert [(r.selector, r.k, r.b) for r in m.rules] == [("*", 150, 15), ("*_hock", 200, 40)]
    c = tmp_path / "c.kd"
    c.write_text("KD 1\n*_hock 1 1\n* 1 1\n")
    with pytest.raises(Exception, match="same rules"):
        mean_kd([a, c])


def test_optimised_curves_seed_the_next_grammar_as_equal_sinusoids(tmp_path):
    text = ("GAIT\nSIN\nSYM\n" + "\n".join(
        ["1+2*sin(1*2*PI*t+0.5) + 0.4 * cos( 3 * 2 * PI * t ) - 0.2 * sin( 2 * 2 * PI * t )"]
        + ["0+1*sin(1*2*PI*t+0)"] * 11) + "\nENDGAIT\nEND_OF_FILE\n")
    path = tmp_path / "g.gait"
    path.write_text(text)
    [first, *_] = seed_curves(path)
    offset, terms = first
    t = np.linspace(0, 1, 37)
    rebuilt = offset + sum(a * np.sin(k * 2 * np.pi * t + p) for k, a, p in terms)
    original = ExprCurve(parse_expression(text.splitlines()[3], variables=("t",))).evaluate(t)
    assert np.allclose(rebuilt, original, atol=1e-9)
    assert sorted(k for k, _, _ in terms) == [1, 2, 3]


def test_herd_manifest_errors_name_the_path(tmp_path):
    doc = {"format": "muybridge-herd", "format_version": 1,
           "provenance": {"generator": "x", "thesis": "y"}, "gait": "trot", "froude": 1.8,
           "members": [{"name": "Bad Name", "label": "", "age_weeks": 26, "sex": "filly",
                        "library": "a.json", "model": "a.horse", "kd": "a.kd",
                        "hip_height": 1.2, "mass": 400, "count": 4, "colour": [1, 0, 0]}]}
    with pytest.raises(HerdError, match=r"\$\.members\[0\]\.name"):
        validate_herd(doc, file=tmp_path / "h.json", check_files=False)
    doc["members"][0]["name"] = "good"
    validate_herd(doc, check_files=False)
    (tmp_path / "h.json").write_text(json.dumps(doc))
    with pytest.raises(HerdError, match="library: a.json does not exist"):
        read_herd(tmp_path / "h.json")
    doc["format_version"] = 2
    with pytest.raises(HerdError, match="format_version"):
        validate_herd(doc, check_files=False)


@pytest.mark.slow
def test_sd_study_cli(tmp_path, capsys):
    out = tmp_path / "sd"
    args = ["sd", "--out", str(out), "--runs", "2", "--ages", "52,26", *TINY, "--json"]
    assert main(args) == 0
    data = json.loads(capsys.readouterr().out)
    for n in (6, 7, 8, 9):
        assert (out / f"fig_9_{n}.png").read_bytes()[:4] == b"\x89PNG"
    study = json.loads((out / "study.json").read_text())
    # Table 9.1 (filly hip height 0.6907 x^0.1009) x the base hip height (thesis 1.24524 m)
    for label, age in (("model_I", 52), ("model_II", 26)):
        m = study["models"][label]
        assert m["hip_height"] == pytest.approx(0.6907 * age ** 0.1009 * 1.24524, rel=1e-4)
        # the averaged coefficients are the mean of the runs' s-d optima
        runs = [load_kd(out / label / f"run_{r}" / "seq" / "sd" / "best.kd") for r in (0, 1)]
        avg = load_kd(out / label / "averaged.kd")
        for i, rule in enumerate(avg.rules):
            assert rule.k == pytest.approx((runs[0].rules[i].k + runs[1].rules[i].k) / 2,
                                           rel=1e-5)
        # the scan's pick is the best-ranked point
        scan = json.loads((out / label / "scan" / "scan.json").read_text())
        valid = [p for p in scan["points"] if p["valid"]]
        if valid:
            assert scan["best_scale"] == min(valid, key=lambda p: p["score"])["scale"]
        hist = json.loads((out / label / "run_0" / "par" / "parallel" / "stats.json")
                          .read_text())["generations"]
        assert [h["generation"] for h in hist] == [0, 1]
    assert set(data["summary"]) == {"model_I", "model_II"}
    # a second call finds every stage finished: same summary, nothing re-run
    before = (out / "model_I" / "run_0" / "seq" / "sd" / "summary.json").stat().st_mtime_ns
    assert main(args) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["summary"]["model_I"]["sd_best"] == data["summary"]["model_I"]["sd_best"]
    assert (out / "model_I" / "run_0" / "seq" / "sd" / "summary.json").stat().st_mtime_ns \
        == before


@pytest.mark.slow
def test_herd_cli_writes_a_valid_herd(tmp_path, capsys):
    out = tmp_path / "herd"
    assert main(["herd", "--ages", "26", "--sex", "filly", "--out", str(out), "--count", "3",
                 "--no-usd", *TINY, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    doc = read_herd(out / "herd.json")  # schema, files, and every library validates
    [m] = doc["members"]
    assert m["name"] == "filly_26w" and m["count"] == 3 and data["horses"] == 3
    assert m["hip_height"] == pytest.approx(0.6907 * 26 ** 0.1009 * 1.24524, rel=1e-4)
    lib = json.loads((out / m["library"]).read_text())
    assert lib["hip_height"] == pytest.approx(m["hip_height"])
    assert lib["format"] == "muybridge-gait-library" and lib["format_version"] == 2
    assert isinstance(m["optimisation"]["stands"], bool)
    assert m["body"] == "filly_26w.glb" and (out / m["body"]).stat().st_size > 100_000
    report = (out / "report.md").read_text()
    assert "| 26-week filly | 1.195 | 1.195 |" in report  # 0.6907 * 26^0.1009 * 1.24524
    assert not (out / "herd.usda").exists()  # --no-usd


@pytest.mark.slow
def test_retarget_cli_reports_every_model(tmp_path, capsys):
    out = tmp_path / "rt"
    assert main(["retarget", "--hybrids", "1", "--out", str(out), *TINY, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    rows = data["discrete"]["rows"]
    assert [r["t"] for r in rows] == [0.0, 0.5, 1.0]  # horse, one hybrid, the dog
    dist = [r["morph_distance"] for r in rows]
    assert dist[-1] == 0.0 and dist[0] > dist[1] > 0
    assert rows[-1]["mass"] == pytest.approx(39.8, rel=1e-5)
    for r in rows:
        assert isinstance(r["valid"], bool) and math.isfinite(r["fitness"])
    cont = data["continuous"]
    if cont["best_fractions"] is not None:
        assert all(0.0 <= f <= 1.0 for f in cont["best_fractions"])
    assert "| dog_german_shepherd | 1.00 |" in (out / "report.md").read_text()


def test_seed_trot_gives_sinusoid_seed_curves():
    curves = seed_curves(REPO_ROOT / "data" / "seed" / "trot.gait")
    g = read_gait(REPO_ROOT / "data" / "seed" / "trot.gait")
    assert len(curves) == len(g.curves) == 12
    assert all(isinstance(c, tuple) for c in curves)
