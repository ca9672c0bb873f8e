"""The skinned body (muybridge.body): a closed, outward, skinned mesh of a horse's volume for
any morphology, whose hooves stand on the ground, and the game's copy is the current one."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from muybridge import DATA_DIR, REPO_ROOT
from muybridge.body.mesh import MAX_TRIANGLES, build_body
from muybridge.body.shape import REGIONS, body_distance, body_primitives
from muybridge.export.gltf import C, read_gltf
from muybridge.model import DEFAULT_MODEL, load_skeleton

GAME_BODY = REPO_ROOT / "godot_project" / "data" / "horse_body.glb"


@pytest.fixture(scope="module", params=["horse", "dog"])
def body(request):
    path = DEFAULT_MODEL if request.param == "horse" else DATA_DIR / "dog/german_shepherd.horse"
    sk = load_skeleton(path)
    return sk, build_body(sk, voxel=0.03)


def test_the_mesh_is_closed_and_faces_outward(body):
    _, m = body
    edges = Counter()
    for a, b, c in m.faces:
        for e in ((a, b), (b, c), (c, a)):
            edges[tuple(sorted(e))] += 1
    assert set(edges.values()) == {2}, "every edge between exactly two triangles"
    assert m.volume() > 0, "counter-clockwise seen from outside"
    # vertex normals point away from the surface's inside
    step = m.vertices + 0.01 * m.normals
    d_out, _ = body_distance(body_primitives(body[0]), step)
    assert (d_out > 0).mean() > 0.99


def test_the_volume_is_a_body_of_the_models_mass(body):
    sk, m = body
    # soft tissue ~1000-1100 kg/m^3: the model's segment masses within a third
    assert 0.67 < 1050 * m.volume() / sk.total_mass < 1.5


def test_skin_weights_are_at_most_four_normalised_bones(body):
    sk, m = body
    assert m.joints.shape == m.weights.shape == (len(m.vertices), 4)
    assert np.allclose(m.weights.sum(axis=1), 1.0)
    assert (m.weights >= 0).all() and (m.joints < len(sk.bones)).all()
    # the hooves follow their hoof bones only, and every bone moves some skin
    hoof = m.regions == REGIONS.index("hoof")
    hoof_bones = {i for i, b in enumerate(sk.bones) if b.role == "hoof"}
    assert set(m.joints[hoof][:, 0]) <= hoof_bones
    assert np.allclose(m.weights[hoof][:, 0][m.vertices[hoof][:, 2] < 0.02], 1.0)
    assert set(np.unique(m.joints[m.weights > 0.5])) == set(range(len(sk.bones)))


def test_the_hooves_stand_on_the_ground(body):
    _, m = body
    hoof = m.regions == REGIONS.index("hoof")
    assert abs(m.vertices[:, 2].min()) < 1e-6
    assert abs(m.vertices[hoof][:, 2].min()) < 1e-6


def test_the_pose_moves_the_skin_with_the_bones(body):
    sk, m = body
    from muybridge.body.mesh import bind_transforms
    from muybridge.model.kinematics import Kinematics

    q = np.zeros(sk.n_dof)
    q[sk.dof_index(sk.joint_of(sk.role_bone("FL", "radius").name).name)] = np.radians(-60)
    pose = Kinematics(sk).forward(q).matrices()
    moved = m.skinned(bind_transforms(sk), pose)
    # rigid parts: the hoof turns with the forearm (its bone's motion), the trunk stays put
    bind = bind_transforms(sk)
    i = sk.bone_index(sk.role_bone("FL", "hoof").name)
    mine = (m.joints[:, 0] == i) & (m.weights[:, 0] == 1.0)
    rel = pose[i] @ np.linalg.inv(bind[i])
    want = m.vertices[mine] @ rel[:3, :3].T + rel[:3, 3]
    assert mine.sum() > 50 and np.abs(moved[mine] - want).max() < 1e-9
    trunk = (m.joints[:, 0] == 0) & (m.weights[:, 0] == 1.0)
    assert np.abs(moved[trunk] - m.vertices[trunk]).max() < 1e-12
    # a joint at -60 degrees keeps most of its volume (no candy-wrapper collapse)
    assert abs(m.volume(moved) / m.volume() - 1) < 0.05


def test_the_game_body_is_the_current_one():
    """godot_project/data/horse_body.glb is `muybridge export gltf --gaits trot` of today's
    body code (regenerate it after changing muybridge/body)."""
    back = read_gltf(GAME_BODY)
    assert len(back.names) == 27
    assert len(back.vertices) > 5000
    fresh = build_body(load_skeleton(DEFAULT_MODEL))
    assert len(fresh.faces) <= MAX_TRIANGLES
    assert len(fresh.vertices) == len(back.vertices), \
        "stale: muybridge export gltf --out godot_project/data/horse_body.glb --gaits trot"
    assert np.abs(fresh.vertices @ C.T - back.vertices).max() < 1e-5


def segment_volumes(m, vertices: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """Per bone, the volume of the cone from the bone's centre to the triangles all of whose
    vertices that bone moves most: unchanged when the bone moves rigidly, shrinking where the
    skin collapses at a joint."""
    dominant = m.joints[np.arange(len(m.joints)), np.argmax(m.weights, axis=1)]
    out = np.zeros(len(centres))
    tri = m.faces
    owner = dominant[tri]
    mine = (owner[:, 0] == owner[:, 1]) & (owner[:, 1] == owner[:, 2])
    for b in range(len(centres)):
        t = tri[mine & (owner[:, 0] == b)]
        a, bb, c = (vertices[t[:, k]] - centres[b] for k in range(3))
        out[b] = np.einsum("ij,ij->i", a, np.cross(bb, c)).sum() / 6.0
    return out


def test_no_segment_loses_more_than_15_percent_at_the_ranges_the_gaits_use():
    """Every DOF the runtime drives, at the least and the most it reaches in the Table 10.2
    plan (planted), one at a time: the body's volume, and each free segment's (the neck, the
    head, the legs from the forearm and gaskin down: not the trunk and the bones buried in its
    muscles, whose skin is the trunk's too), within 15 % of standing."""
    from muybridge.body.mesh import bind_transforms
    from muybridge.export.usd import kgts_data
    from muybridge.kgts.plan import read_plan, run_plan
    from muybridge.kgts.planting import Planter
    from muybridge.model.kinematics import Kinematics

    sk = load_skeleton(DEFAULT_MODEL)
    m = build_body(sk, voxel=0.02)
    data = kgts_data(sk)
    kgts, _, end_sigma = run_plan(data, read_plan(DATA_DIR / "plans/table_10_2.toml"))
    times = np.linspace(0, kgts.time_of(end_sigma), 600)
    q = Planter(kgts, sk, data.settings.planting).pose(times).q
    bind = bind_transforms(sk)
    kin = Kinematics(sk)

    def centres(pose: np.ndarray) -> np.ndarray:
        mid = np.array([np.r_[np.asarray(b.axis) * b.length / 2, 1.0] for b in sk.bones])
        return np.einsum("bij,bj->bi", pose, mid)[:, :3]

    rest = segment_volumes(m, m.vertices, centres(bind))
    buried = {"thoracic", "sacral", "scapula", "humerus", "femur"}
    big = np.array([b.role not in buried for b in sk.bones]) & (np.abs(rest) > 1e-5)
    whole = m.volume()
    worst = (0.0, "")
    for d in np.flatnonzero(np.ptp(q, axis=0) > 1e-6):
        for value in (q[:, d].min(), q[:, d].max()):
            qq = np.zeros(sk.n_dof)
            qq[d] = value
            pose = kin.forward(qq).matrices()
            moved = m.skinned(bind, pose)
            assert abs(m.volume(moved) / whole - 1) < 0.15, sk.dof_names()[d]
            vol = segment_volumes(m, moved, centres(pose))
            loss = 1 - vol[big] / rest[big]
            k = int(np.argmax(loss))
            if loss[k] > worst[0]:
                worst = (float(loss[k]), f"{sk.dof_names()[d]} at {np.degrees(value):.0f} deg: "
                         f"{sk.bones[np.flatnonzero(big)[k]].name}")
    assert worst[0] <= 0.15, f"{worst[0]:.1%} lost: {worst[1]}"
    print(f"largest segment volume loss {worst[0]:.1%} ({worst[1]})")
