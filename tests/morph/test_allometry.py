"""The Variable Morphologies System (thesis §9.2.2) against Table 9.1, typed in again here."""

from __future__ import annotations

import json
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from muybridge.cli import main
from muybridge.model import DEFAULT_MODEL, build_skeleton, load_skeleton, parse_model_file
from muybridge.model.allometry import (
    AllometryError,
    body_measures,
    load_growth_table,
    morph_model,
)

# Table 9.1 (thesis §9.2.1), (a, b) of y = a x^b
TABLE_9_1 = {
    "colt": {"body_weight": (0.1454, 0.5132), "hip_height": (0.6882, 0.1012),
             "wither_height": (0.6767, 0.1044), "knee_to_pastern": (0.8717, 0.0394),
             "hock_to_pastern": (0.9194, 0.0249), "body_length": (0.5121, 0.1806)},
    "filly": {"body_weight": (0.1555, 0.4992), "hip_height": (0.6907, 0.1009),
              "wither_height": (0.6785, 0.104), "knee_to_pastern": (0.8667, 0.0407),
              "hock_to_pastern": (0.9288, 0.0224), "body_length": (0.5252, 0.1758)},
}
BASE_HIP_HEIGHT = 1.24524  # thesis Fig. 4.11 caption (the base model's hip height)
# App. B.1.3 masses: trunk, neck + head, two fore limbs, two hind limbs
BASE_MASS = 270.77 + 81.23 + 13.4 + 13.4 + 23.1 + 2 * (11.5 + 8.6 + 6.7 + 1.59 + 0.73 + 1.04) \
    + 2 * (18.6 + 8.3 + 2.84 + 0.89 + 1.04)


def law(sex: str, measure: str, age: float) -> float:
    a, b = TABLE_9_1[sex][measure]
    return a * age ** b


@pytest.fixture(scope="module")
def base():
    return parse_model_file(DEFAULT_MODEL)


@pytest.mark.parametrize("sex", ["colt", "filly"])
@pytest.mark.parametrize("age", [2, 8, 13, 26, 39, 52, 70, 84])
def test_measured_hip_height_within_2_percent_of_table_9_1(base, sex, age):
    sk = morph_model(base, age, sex).skeleton
    predicted = law(sex, "hip_height", age) * BASE_HIP_HEIGHT
    assert sk.hip_height == pytest.approx(predicted, rel=0.02)
    # the construction aims at the prediction exactly (rounding to 6 digits aside)
    assert sk.hip_height == pytest.approx(predicted, rel=1e-4)


@pytest.mark.parametrize("sex", ["colt", "filly"])
def test_masses_follow_body_weight(base, sex):
    sk = morph_model(base, 26, sex).skeleton
    assert sk.total_mass == pytest.approx(law(sex, "body_weight", 26) * BASE_MASS, rel=1e-5)
    # every segment by the same fraction: the head keeps its share of the body
    head = next(b for b in sk.bones if b.role == "head")
    assert head.mass / sk.total_mass == pytest.approx(23.1 / BASE_MASS, rel=1e-5)


def test_lower_limbs_follow_the_cannon_measures(base):
    sk = morph_model(base, 13, "filly").skeleton
    f_knee, f_hock = law("filly", "knee_to_pastern", 13), law("filly", "hock_to_pastern", 13)
    # the metacarpus / metatarsus run from the carpus / hock joint to the fetlock (B.1.3 lengths)
    assert sk.bone("FL_metacarpus").length == pytest.approx(0.287 * f_knee, rel=1e-5)
    assert sk.bone("HR_metatarsus").length == pytest.approx(0.353 * f_hock, rel=1e-5)
    assert sk.bone("FL_pastern").length == pytest.approx(0.135 * f_knee, rel=1e-5)
    assert sk.bone("HL_hoof").length == pytest.approx(0.075 * f_hock, rel=1e-5)  # hoof height
    trunk = sk.bone("trunk_thoracic")
    assert trunk.length == pytest.approx(1.2 * law("filly", "body_length", 13), rel=1e-5)


def test_a_foal_has_long_legs_and_a_short_body(base):
    """Growth is not a uniform scale: cannons are nearly adult at birth, the trunk is not."""
    sk = morph_model(base, 2, "colt").skeleton
    adult = load_skeleton(DEFAULT_MODEL)
    leg = sk.bone("FL_metacarpus").length / adult.bone("FL_metacarpus").length
    body = sk.bone("trunk_thoracic").length / adult.bone("trunk_thoracic").length
    assert leg > 0.88 and body < 0.62


def test_radii_keep_each_bone_density(base):
    sk = morph_model(base, 8, "colt").skeleton
    adult = load_skeleton(DEFAULT_MODEL)
    for name in ("FL_radius", "HL_femur", "neck_distal_neck"):
        b, a = sk.bone(name), adult.bone(name)
        rho = b.mass / (b.geom.radius ** 2 * b.length)
        rho_adult = a.mass / (a.geom.radius ** 2 * a.length)
        assert rho == pytest.approx(rho_adult, rel=1e-4)


def test_wither_height_lands_near_its_prediction(base):
    """The withers are a result (hind limbs + girth), not an input: within 4 % at every age."""
    adult_withers = load_skeleton(DEFAULT_MODEL).wither_height
    for sex in ("colt", "filly"):
        for age in (1, 4, 13, 26, 52, 84):
            sk = morph_model(base, age, sex).skeleton
            predicted = law(sex, "wither_height", age) * adult_withers
            assert sk.wither_height == pytest.approx(predicted, rel=0.04)


@settings(max_examples=25, deadline=None)
@given(st.floats(min_value=0.5, max_value=83.0), st.sampled_from(["colt", "filly"]))
def test_older_is_taller_and_heavier(age, sex):
    base = parse_model_file(DEFAULT_MODEL)
    young = morph_model(base, age, sex).skeleton
    old = morph_model(base, age + 1.0, sex).skeleton
    assert old.hip_height > young.hip_height
    assert old.total_mass > young.total_mass


def test_the_written_file_is_the_measured_model(base, tmp_path):
    from muybridge.model import format_model_file
    from muybridge.model.modelfile import parse_model_text

    m = morph_model(base, 52, "filly")
    back = build_skeleton(parse_model_text(format_model_file(m.model)))
    assert back.hip_height == m.skeleton.hip_height
    assert body_measures(back) == body_measures(m.skeleton)


@pytest.mark.parametrize("age", [0, -3, 85, math.nan, math.inf])
def test_ages_outside_the_growth_data_are_refused(base, age):
    with pytest.raises(AllometryError, match="outside the growth data"):
        morph_model(base, age, "filly")


def test_unknown_sex_is_refused(base):
    with pytest.raises(AllometryError, match="colt, filly"):
        morph_model(base, 26, "mare")


def test_malformed_growth_table_names_file_and_line(tmp_path):
    bad = tmp_path / "g.toml"
    bad.write_text('valid_age_range = [0, 84]\n[colt]\nbody_weight = { a = 0.1 }\n[filly]\n')
    with pytest.raises(AllometryError) as exc:
        load_growth_table(bad)
    assert str(exc.value).startswith(f"{bad}:")
    broken = tmp_path / "h.toml"
    broken.write_text("valid_age_range = [0, 84\n")
    with pytest.raises(AllometryError) as exc:
        load_growth_table(broken)
    assert exc.value.file == str(broken) and exc.value.line is not None
    typo = tmp_path / "t.toml"
    from muybridge.model.allometry import DEFAULT_GROWTH_TABLE

    good = DEFAULT_GROWTH_TABLE.read_text()
    typo.write_text(good.replace("hip_height          = { a = 0.6907", "hip_height = { a = -1"))
    with pytest.raises(AllometryError) as exc:
        load_growth_table(typo)
    assert exc.value.line is not None and "hip_height" in typo.read_text().splitlines()[
        exc.value.line - 1]


def test_morph_cli_writes_a_model_and_its_kd(tmp_path, capsys):
    out = tmp_path / "f26.horse"
    assert main(["morph", "--age", "26", "--sex", "filly", "--out", str(out), "--json",
                 "--plot", str(tmp_path / "side.png")]) == 0
    data = json.loads(capsys.readouterr().out)
    sk = load_skeleton(out)  # its KDFile resolves beside it
    assert sk.kd_file is not None and sk.kd_file.exists()
    assert data["hip_height"] == pytest.approx(law("filly", "hip_height", 26) * BASE_HIP_HEIGHT,
                                               rel=1e-4)
    assert data["measures"]["hip_height"]["measured"] == pytest.approx(sk.hip_height)
    assert (tmp_path / "side.png").read_bytes()[:4] == b"\x89PNG"
    from muybridge.sim.kd import load_kd

    kd = load_kd(sk.kd_file)
    kd.coefficients(sk)  # covers every free axis of the new model


def test_morph_cli_bad_age_is_one_line_exit_2(tmp_path, capsys):
    assert main(["morph", "--age", "100", "--sex", "colt", "--out",
                 str(tmp_path / "x.horse")]) == 2
    err = capsys.readouterr().err.strip()
    assert "outside the growth data" in err and len(err.splitlines()) == 1
