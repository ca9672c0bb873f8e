"""The herd's USD assembly (morph/herd.py `write_herd_usd`): every member's stage as a payload,
`count` times, one row per morphology; reopened, composed and checked with pxr."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from muybridge import DATA_DIR
from muybridge.model import DEFAULT_MODEL, build_skeleton, parse_model_file
from muybridge.model.allometry import load_growth_table, morph_model
from muybridge.morph.herd import HORSE_SPACING, ROW_SPACING, export_member, write_herd_usd
from muybridge.sim.kd import load_kd

pytest.importorskip("pxr")


@pytest.fixture(scope="module")
def herd(tmp_path_factory):
    out = tmp_path_factory.mktemp("herd")
    base = parse_model_file(DEFAULT_MODEL)
    kd = load_kd(build_skeleton(base).kd_file)
    members = []
    for age, count in ((26, 2), (84, 3)):
        m = morph_model(base, age, "colt", load_growth_table(), name=f"C{age}")
        members.append(export_member(out, f"colt_{age}w", f"{age}-week colt", age, "colt",
                                     m.model, kd, DATA_DIR / "morph" / "base_trot.gait",
                                     count=count))
    return out, members, write_herd_usd(out / "herd.usda", members)


def test_every_horse_is_a_composed_skel_root_at_its_place(herd):
    from pxr import Usd, UsdGeom, UsdSkel

    out, members, path = herd
    assert path == out / "herd.usda"
    stage = Usd.Stage.Open(str(path))
    roots = [p for p in stage.Traverse() if p.IsA(UsdSkel.Root)]
    assert len(roots) == 5  # 2 + 3
    cache = UsdGeom.XformCache(Usd.TimeCode.Default())
    for p in roots:
        row = 0 if "colt_26w" in str(p.GetPath()) else 1
        k = int(p.GetName().split("_")[1])
        t = cache.GetLocalToWorldTransform(p).ExtractTranslation()
        assert (t[0], t[1], t[2]) == pytest.approx((-k * HORSE_SPACING,
                                                    (row - 0.5) * ROW_SPACING, 0.0))
        [skel] = [c for c in Usd.PrimRange(p) if c.IsA(UsdSkel.Skeleton)]
        assert len(UsdSkel.Skeleton(skel).GetJointsAttr().Get()) == 27


def test_the_payloads_carry_each_morphology_at_its_own_size(herd):
    from pxr import Usd, UsdSkel

    out, members, path = herd
    stage = Usd.Stage.Open(str(path))
    # a bone's bind transform is its world rest pose (row-major, translation in row 3):
    # the top of the skeleton rises with age
    tops = {}
    for m in members:
        skel = UsdSkel.Skeleton(stage.GetPrimAtPath(f"/Herd/{m.name}/horse_0/Skeleton"))
        binds = np.array([np.array(x) for x in skel.GetBindTransformsAttr().Get()])
        tops[m.name] = binds[:, 3, 2].max()
    assert tops["colt_26w"] < tops["colt_84w"]
    hh = {m.name: m.hip_height for m in members}
    # Table 9.1, colt hip height 0.6882 x^0.1012
    assert hh["colt_26w"] / hh["colt_84w"] == pytest.approx((26 / 84) ** 0.1012, rel=1e-4)


def test_a_member_without_usd_gives_no_herd_stage(herd, tmp_path):
    out, members, _ = herd
    from dataclasses import replace

    assert write_herd_usd(tmp_path / "h.usda", [replace(members[0], usd=None)]) is None
    assert not Path(tmp_path / "h.usda").exists()
