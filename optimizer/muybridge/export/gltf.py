"""The horse as glTF 2.0 (binary .glb): the skinned body (`muybridge.body`), its skeleton as a
node hierarchy and one animation per clip (the same clips `export usd` writes), for game
engines and DCC tools that read glTF (Godot imports it as a Skeleton3D, a skinned
MeshInstance3D and an AnimationPlayer).

Frame: glTF is y-up; the horse's world (x forward, y left, z up) maps as Godot's does
(`godot_project/native/core/src/pose.rs` `to_godot`: (x, y, z) -> (-y, z, -x)), so the file
and the game agree and the horse faces -Z. Metres, seconds. The coat is the vertex colour
(COLOR_0, linear) under a white, rough, non-metallic material.
"""

from __future__ import annotations

import json
import struct
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..body.mesh import BodyMesh, bind_transforms
from ..errors import MuybridgeError
from ..fileio import write_bytes_atomic
from ..model.skeleton import Skeleton
from .usd import SkelClip, local_transforms

#: world -> glTF/Godot frame
C = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]])

_FLOAT, _USHORT, _UINT = 5126, 5123, 5125
_ARRAY, _ELEMENTS = 34962, 34963


class GltfExportError(MuybridgeError):
    pass


def to_gltf(m: np.ndarray) -> np.ndarray:
    """4x4 transforms (..., 4, 4) from the horse's world frame to glTF's."""
    c4 = np.eye(4)
    c4[:3, :3] = C
    return c4 @ m @ c4.T


def _quat(r: np.ndarray) -> np.ndarray:
    """Unit quaternions (x, y, z, w) of rotation matrices (..., 3, 3), w >= 0."""
    from scipy.spatial.transform import Rotation

    q = Rotation.from_matrix(r.reshape(-1, 3, 3)).as_quat()
    q[q[:, 3] < 0] *= -1
    return q.reshape(r.shape[:-2] + (4,))


class _Buffer:
    def __init__(self) -> None:
        self.data = bytearray()
        self.views: list[dict] = []
        self.accessors: list[dict] = []

    def add(self, array: np.ndarray, kind: str, component: int, target: int | None = None,
            minmax: bool = False) -> int:
        dtype = {_FLOAT: "<f4", _USHORT: "<u2", _UINT: "<u4"}[component]
        a = np.ascontiguousarray(array, dtype=dtype)
        while len(self.data) % 4:
            self.data.append(0)
        view = {"buffer": 0, "byteOffset": len(self.data), "byteLength": a.nbytes}
        if target is not None:
            view["target"] = target
        self.data.extend(a.tobytes())
        self.views.append(view)
        acc: dict[str, Any] = {"bufferView": len(self.views) - 1, "componentType": component,
                               "count": int(a.shape[0]), "type": kind}
        if minmax:
            flat = a.reshape(a.shape[0], -1)
            acc["min"] = [float(v) for v in flat.min(axis=0)]
            acc["max"] = [float(v) for v in flat.max(axis=0)]
        self.accessors.append(acc)
        return len(self.accessors) - 1


def write_gltf(path: str | Path, skeleton: Skeleton, body: BodyMesh,
               clips: Sequence[SkelClip], *, fps: float) -> dict[str, Any]:
    """Write `path` (.glb) atomically; returns a summary."""
    path = Path(path)
    if path.suffix != ".glb":
        raise GltfExportError(f"unknown glTF file type {path.suffix!r}", hint="use .glb")
    n = len(skeleton.bones)
    buf = _Buffer()
    bind = bind_transforms(skeleton)
    local_rest = to_gltf(local_transforms(skeleton, bind))
    nodes: list[dict[str, Any]] = []
    index = {b.name: i for i, b in enumerate(skeleton.bones)}
    for i, b in enumerate(skeleton.bones):
        node: dict[str, Any] = {
            "name": b.name,
            "translation": [float(v) for v in local_rest[i, :3, 3]],
            "rotation": [float(v) for v in _quat(local_rest[i, :3, :3])],
        }
        children = [index[c.name] for c in skeleton.bones if c.parent == b.name]
        if children:
            node["children"] = children
        nodes.append(node)
    mesh_node = len(nodes)
    nodes.append({"name": "horse_body", "mesh": 0, "skin": 0})
    nodes.append({"name": "Horse", "children": [0, mesh_node]})

    verts = body.vertices @ C.T
    normals = body.normals @ C.T
    attributes = {
        "POSITION": buf.add(verts, "VEC3", _FLOAT, _ARRAY, minmax=True),
        "NORMAL": buf.add(normals, "VEC3", _FLOAT, _ARRAY),
        "TEXCOORD_0": buf.add(body.uvs, "VEC2", _FLOAT, _ARRAY),
        "COLOR_0": buf.add(body.colours, "VEC3", _FLOAT, _ARRAY),
        "JOINTS_0": buf.add(body.joints, "VEC4", _USHORT, _ARRAY),
        "WEIGHTS_0": buf.add(body.weights, "VEC4", _FLOAT, _ARRAY),
    }
    indices = buf.add(body.faces.reshape(-1), "SCALAR",
                      _USHORT if len(verts) < 65536 else _UINT, _ELEMENTS)
    ibm = np.linalg.inv(to_gltf(bind))
    # glTF matrices are column-major
    ibm_acc = buf.add(np.transpose(ibm, (0, 2, 1)).reshape(n, 16), "MAT4", _FLOAT)

    animations = []
    for clip in clips:
        times = np.asarray(clip.time_codes, dtype=float) / fps
        times = times - times[0]
        local = to_gltf(local_transforms(skeleton, clip.world))
        t_acc = buf.add(times, "SCALAR", _FLOAT, minmax=True)
        samplers, channels = [], []
        quats = _quat(local[..., :3, :3])
        for i in range(n):
            samplers.append({"input": t_acc, "output": buf.add(quats[:, i], "VEC4", _FLOAT),
                             "interpolation": "LINEAR"})
            channels.append({"sampler": len(samplers) - 1,
                             "target": {"node": i, "path": "rotation"}})
        # the root travels (plans) and heaves: its translation too
        samplers.append({"input": t_acc, "output": buf.add(local[:, 0, :3, 3], "VEC3", _FLOAT),
                         "interpolation": "LINEAR"})
        channels.append({"sampler": len(samplers) - 1,
                         "target": {"node": 0, "path": "translation"}})
        animations.append({"name": clip.name, "samplers": samplers, "channels": channels})

    doc = {
        "asset": {"version": "2.0", "generator": "muybridge export gltf"},
        "scene": 0,
        "scenes": [{"name": "Horse", "nodes": [mesh_node + 1]}],
        "nodes": nodes,
        "meshes": [{"name": "horse_body", "primitives": [{
            "attributes": attributes, "indices": indices, "material": 0, "mode": 4}]}],
        "materials": [{"name": f"coat_{body.coat}", "pbrMetallicRoughness": {
            "baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0,
            "roughnessFactor": 0.8}}],
        "skins": [{"name": "horse_skin", "joints": list(range(n)), "skeleton": 0,
                   "inverseBindMatrices": ibm_acc}],
        "animations": animations,
        "accessors": buf.accessors,
        "bufferViews": buf.views,
        "buffers": [{"byteLength": len(buf.data)}],
    }
    while len(buf.data) % 4:
        buf.data.append(0)
    doc["buffers"][0]["byteLength"] = len(buf.data)
    text = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    text += b" " * (-len(text) % 4)
    out = b"".join([
        struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(text) + 8 + len(buf.data)),
        struct.pack("<II", len(text), 0x4E4F534A), text,
        struct.pack("<II", len(buf.data), 0x004E4942), bytes(buf.data)])
    write_bytes_atomic(path, out)
    return {"out": str(path), "bytes": len(out), "joints": n,
            "mesh": {"vertices": len(verts), "triangles": len(body.faces), "coat": body.coat},
            "clips": [{"name": c.name, "samples": len(c.time_codes),
                       "duration_s": float((c.time_codes[-1] - c.time_codes[0]) / fps)}
                      for c in clips]}


@dataclass
class GltfHorse:
    """A .glb read back (pygltflib, an independent reader): enough to pose it."""

    names: list[str]
    parents: list[int]
    rest_t: np.ndarray  # (n, 3) local rest translations (glTF frame)
    animations: dict[str, dict[str, Any]]
    vertices: np.ndarray
    joints: np.ndarray
    weights: np.ndarray
    ibm: np.ndarray  # (n, 4, 4)

    def world(self, clip: str, k: int) -> np.ndarray:
        """Every joint's world transform (glTF frame) at sample k of `clip`."""
        from scipy.spatial.transform import Rotation

        a = self.animations[clip]
        n = len(self.names)
        out = np.zeros((n, 4, 4))
        for i in range(n):
            m = np.eye(4)
            m[:3, :3] = Rotation.from_quat(a["rotation"][i][k]).as_matrix()
            m[:3, 3] = a["translation"][i][k] if i in a["translation"] else self.rest_t[i]
            out[i] = m if self.parents[i] < 0 else out[self.parents[i]] @ m
        return out

    def skinned(self, clip: str, k: int) -> np.ndarray:
        skin = self.world(clip, k) @ self.ibm
        m = np.einsum("vk,vkij->vij", self.weights, skin[self.joints])
        return np.einsum("vij,vj->vi", m[:, :3, :3], self.vertices) + m[:, :3, 3]


def read_gltf(path: str | Path) -> GltfHorse:
    """Read a file `write_gltf` wrote, with pygltflib."""
    import pygltflib

    g = pygltflib.GLTF2().load(str(path))
    blob = g.binary_blob()

    def arr(i: int) -> np.ndarray:
        acc = g.accessors[i]
        view = g.bufferViews[acc.bufferView]
        dtype = {_FLOAT: "<f4", _USHORT: "<u2", _UINT: "<u4"}[acc.componentType]
        width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}[acc.type]
        a = np.frombuffer(blob, dtype=dtype, count=acc.count * width,
                          offset=view.byteOffset + (acc.byteOffset or 0))
        return a.reshape(acc.count, width) if width > 1 else a

    skin = g.skins[0]
    joints = list(skin.joints)
    parents = [-1] * len(joints)
    for i, j in enumerate(joints):
        for c in g.nodes[j].children or []:
            if c in joints:
                parents[joints.index(c)] = i
    prim = g.meshes[0].primitives[0]
    anims = {}
    for a in g.animations:
        rot, tr = {}, {}
        for ch in a.channels:
            s = a.samplers[ch.sampler]
            target = joints.index(ch.target.node)
            (rot if ch.target.path == "rotation" else tr)[target] = arr(s.output).astype(float)
        anims[a.name] = {"times": arr(a.samplers[0].input).astype(float), "rotation": rot,
                         "translation": tr}
    return GltfHorse(
        names=[g.nodes[j].name for j in joints], parents=parents,
        rest_t=np.array([g.nodes[j].translation for j in joints]),
        animations=anims,
        vertices=arr(prim.attributes.POSITION).astype(float),
        joints=arr(prim.attributes.JOINTS_0).astype(int),
        weights=arr(prim.attributes.WEIGHTS_0).astype(float),
        ibm=np.transpose(arr(skin.inverseBindMatrices).reshape(-1, 4, 4), (0, 2, 1)),
    )
