"""`muybridge export gltf`: a .glb that an independent reader (pygltflib) poses like the
reference, hooves included, and clear errors for bad options."""

from __future__ import annotations

import json

import numpy as np
import pytest

from muybridge.body.mesh import bind_transforms
from muybridge.cli import main
from muybridge.export.gltf import read_gltf, to_gltf
from muybridge.model import DEFAULT_MODEL, load_skeleton


@pytest.fixture(scope="module")
def glb(tmp_path_factory):
    out = tmp_path_factory.mktemp("gltf") / "horse.glb"
    assert main(["export", "gltf", "--out", str(out), "--gaits", "walk,trot", "--voxel", "0.04",
                 "--fps", "30"]) == 0
    return out


def test_every_clip_is_an_animation_of_the_skinned_body(glb):
    back = read_gltf(glb)
    assert set(back.animations) == {"walk", "trot"}
    assert len(back.names) == len(load_skeleton(DEFAULT_MODEL).bones)
    assert np.allclose(back.weights.sum(axis=1), 1.0, atol=1e-6)
    t = back.animations["trot"]["times"]
    assert t[0] == 0 and np.all(np.diff(t) > 0) and abs(np.diff(t)[0] - 1 / 30) < 1e-6


def test_hooves_of_the_file_are_where_the_reference_puts_them(glb):
    import argparse

    from muybridge.commands.export_usd import add_clip_arguments, clips_from_arguments

    parser = argparse.ArgumentParser()
    add_clip_arguments(parser)  # the export commands' own options, so none is missing
    sk, clips = clips_from_arguments(parser.parse_args(["--gaits", "trot", "--fps", "30"]))
    clip = clips[0]
    back = read_gltf(glb)
    bind = to_gltf(bind_transforms(sk))
    hooves = [sk.bone_index(sk.role_bone(limb, "hoof").name) for limb in ("FL", "FR", "HL", "HR")]
    for k in range(len(clip.time_codes)):
        ref = to_gltf(clip.world[k])
        # the joints: within float precision of the clip
        assert np.abs(back.world("trot", k)[:, :3, 3] - ref[:, :3, 3]).max() < 1e-5
        skin = back.skinned("trot", k)
        for i in hooves:
            # every hoof vertex where the reference hoof bone carries it, within 1 mm
            rigid = back.joints[:, 0] == i
            assert rigid.sum() > 10 and (back.weights[rigid][:, 0] == 1.0).all()
            rel = ref[i] @ np.linalg.inv(bind[i])
            want = back.vertices[rigid] @ rel[:3, :3].T + rel[:3, 3]
            assert np.abs(skin[rigid] - want).max() < 1e-3


def test_bad_options_exit_2_with_a_message(tmp_path, capsys):
    assert main(["export", "gltf", "--out", str(tmp_path / "h.obj"), "--gaits", "trot",
                 "--voxel", "0.05"]) == 2
    assert "glb" in capsys.readouterr().err
    assert main(["export", "gltf", "--out", str(tmp_path / "h.glb"), "--voxel", "5"]) == 2
    assert "--voxel" in capsys.readouterr().err
    assert main(["export", "gltf", "--out", str(tmp_path / "h.glb"), "--coat", "zebra",
                 "--gaits", "trot"]) == 2
    assert "coat" in capsys.readouterr().err


def test_json_summary(tmp_path, capsys):
    out = tmp_path / "h.glb"
    assert main(["export", "gltf", "--out", str(out), "--gaits", "trot", "--voxel", "0.06",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["mesh"]["triangles"] <= 30000 and doc["check"]["joint_position_error_m"] < 1e-4
