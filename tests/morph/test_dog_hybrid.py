"""The dog model (data/dog) and horse-dog hybrids (thesis §9.1.1)."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest

from muybridge import REPO_ROOT
from muybridge.model import DEFAULT_MODEL, build_skeleton, load_skeleton, parse_model_file
from muybridge.model.modelfile import parse_model_text
from muybridge.morph.dog import DOG_MODEL, DogModelError, load_sources
from muybridge.morph.hybrid import (
    HybridError,
    hybrid_series,
    interpolate_models,
    morphology_distance,
)


@pytest.fixture(scope="module")
def horse():
    return parse_model_file(DEFAULT_MODEL)


@pytest.fixture(scope="module")
def dog():
    return parse_model_file(DOG_MODEL)


def test_committed_dog_files_are_up_to_date():
    out = subprocess.run([sys.executable, str(REPO_ROOT / "tools" / "build_dog_model.py"),
                          "--check"], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_dog_uses_its_published_numbers(dog):
    sk = build_skeleton(dog)
    assert sk.total_mass == pytest.approx(39.8, rel=1e-5)  # Humphries et al. 2020
    assert sk.bone("FL_humerus").length == pytest.approx(0.183, rel=1e-5)  # Marcellin-Little
    fore_leg = sum(sk.bone(f"FL_{r}").length for r in
                   ("scapula", "humerus", "radius", "metacarpus", "pastern"))
    assert sk.bone("FL_humerus").length / fore_leg == pytest.approx(0.27, rel=1e-4)  # Fischer
    manus = sk.bone("FL_pastern").mass + sk.bone("FL_hoof").mass
    assert manus / sk.total_mass == pytest.approx(0.0072, rel=1e-4)  # Jones et al. 2018
    chest = sk.bones[0].geom.size[2]
    assert chest / sk.wither_height == pytest.approx(0.465, rel=1e-3)  # SV standard
    # a dog, not a small horse: withers around 0.6-0.7 m, hips below them
    assert 0.55 < sk.wither_height < 0.75 and sk.hip_height < sk.wither_height


def test_every_dog_number_is_marked(tmp_path):
    text = (DOG_MODEL.parent / "sources.toml").read_text()
    bad = tmp_path / "s.toml"
    bad.write_text(text.replace('kind = "published", source = "marcellin2016"',
                                'kind = "published", source = "nowhere"'))
    with pytest.raises(DogModelError, match="names one of"):
        load_sources(bad)
    bad.write_text(text.replace('kind = "approximated", basis = "photographs" }',
                                'kind = "approximated" }', 1))
    with pytest.raises(DogModelError, match="says its basis"):
        load_sources(bad)


def test_hybrid_ends_are_the_two_models(horse, dog):
    h0 = build_skeleton(interpolate_models(horse, dog, 0.0))
    h1 = build_skeleton(interpolate_models(horse, dog, 1.0))
    assert h0.hip_height == pytest.approx(build_skeleton(horse).hip_height, rel=1e-5)
    assert h1.total_mass == pytest.approx(39.8, rel=1e-5)


def test_hybrid_halfway_is_the_mean_of_every_number(horse, dog):
    mid = interpolate_models(horse, dog, 0.5)
    hb = horse.segment("HINDLIMBLEFT").bone("TIBIA")
    db = dog.segment("HINDLIMBLEFT").bone("TIBIA")
    mb = mid.segment("HINDLIMBLEFT").bone("TIBIA")
    for field in ("mass", "length", "radius", "angle"):
        assert getattr(mb, field) == pytest.approx((getattr(hb, field) + getattr(db, field))
                                                   / 2, rel=1e-5)
    build_skeleton(mid)  # stands: fore limbs meet the trunk


def test_series_and_distance(horse, dog):
    series = hybrid_series(horse, dog, 3)
    assert [t for t, _ in series] == [0.25, 0.5, 0.75, 1.0]
    dist = [morphology_distance(m, dog) for _, m in series]
    assert dist[-1] == 0.0
    assert all(a > b for a, b in zip(dist, dist[1:]))
    assert morphology_distance(horse, dog) > dist[0]
    for _, m in series:  # every hybrid is a buildable, standing model
        sk = build_skeleton(parse_model_text(__import__("muybridge.model", fromlist=["x"])
                                             .format_model_file(m)))
        assert sk.hip_height > 0.4


def test_part_fractions_move_parts_alone(horse, dog):
    fore_only = build_skeleton(interpolate_models(horse, dog, part_fractions={"fore": 0.2}))
    h, d = load_skeleton(DEFAULT_MODEL), build_skeleton(dog)
    assert fore_only.bone("FL_humerus").length == pytest.approx(
        0.8 * h.bone("FL_humerus").length + 0.2 * d.bone("FL_humerus").length, rel=1e-5)
    assert fore_only.bone("HL_femur").length == pytest.approx(h.bone("HL_femur").length)
    # parts far apart cannot be joined: dog fore limbs do not reach a horse's trunk
    from muybridge.model import ModelFileError

    with pytest.raises(ModelFileError, match="meet the side"):
        build_skeleton(interpolate_models(horse, dog, part_fractions={"fore": 1.0}))


def test_structures_must_match(horse):
    text = DEFAULT_MODEL.read_text().replace("RBONE HEAD 23.1 0.5 0.075 -120",
                                             "RBONE SKULL 23.1 0.5 0.075 -120").replace(
        "DISTNECK HEAD", "DISTNECK SKULL")
    other = parse_model_text(text)
    with pytest.raises(HybridError, match="structure"):
        interpolate_models(horse, other, 0.5)
    with pytest.raises(HybridError, match=r"\[0, 1\]"):
        interpolate_models(horse, horse, part_fractions={"fore": math.nan})


def test_a_retarget_row_for_a_model_that_does_not_build_is_invalid(tmp_path):
    """Continuous retargeting can end with part fractions no skeleton fits (the horse's
    fore limb cannot reach a dog's thorax): its report row says so instead of crashing."""
    from muybridge import DATA_DIR
    from muybridge.fitness.physics import WORST_SCORE
    from muybridge.model import DEFAULT_MODEL, parse_model_file
    from muybridge.morph.hybrid import interpolate_models
    from muybridge.morph.retarget import _row, report
    from muybridge.morph.study import StudySettings

    horse = parse_model_file(DEFAULT_MODEL)
    dog = parse_model_file(DATA_DIR / "dog" / "german_shepherd.horse")
    bad = interpolate_models(horse, dog, part_fractions={"body": 1.0, "fore": 0.0, "hind": 0.0})
    row = _row("continuous best", {"body": 1.0, "fore": 0.0, "hind": 0.0}, bad, dog,
               "unused.kd", "unused.gait", StudySettings(), 123.0)
    assert row["valid"] is False and row["fitness"] == WORST_SCORE
    assert "does not build" in row["invalid_reason"] and "FORELIMB" in row["invalid_reason"]
    text = report(None, {"rows": [row], "best_fractions": [1.0, 0.0, 0.0],
                         "reached_target": False, "generations": 1})
    assert "| continuous best | 0.33 | n/a | n/a | False | False | 10000.0 |" in text
