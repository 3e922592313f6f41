"""Test helpers: glTF files written with pygltflib, and an independent evaluator of their
node world transforms (scipy's Slerp, not the importer's code)."""

from __future__ import annotations

import base64
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pygltflib
from scipy.spatial.transform import Rotation, Slerp


@dataclass
class Track:
    """One animation channel: node index, path, times (s), values, interpolation."""

    node: int
    path: str
    times: np.ndarray
    values: np.ndarray  # (K, n), or (3K, n) for CUBICSPLINE (in-tangent, value, out-tangent)
    interpolation: str = "LINEAR"


@dataclass
class Scene:
    """Nodes as pygltflib keyword dicts, animations as name -> tracks, optional skin joints."""

    nodes: list[dict[str, Any]]
    animations: dict[str, list[Track]] = field(default_factory=dict)
    skin: list[int] | None = None
    roots: list[int] | None = None
    mesh_nodes: Sequence[int] = ()
    extras: dict[str, Any] | None = None


def build(scene: Scene) -> tuple[pygltflib.GLTF2, bytes]:
    """The glTF document (buffer 0 without uri) and its binary blob."""
    blob = bytearray()
    views: list[pygltflib.BufferView] = []
    accessors: list[pygltflib.Accessor] = []

    def accessor(array: np.ndarray, kind: str, bounds: bool = False) -> int:
        a = np.ascontiguousarray(array, dtype="<f4")
        while len(blob) % 4:
            blob.append(0)
        views.append(pygltflib.BufferView(buffer=0, byteOffset=len(blob), byteLength=a.nbytes))
        blob.extend(a.tobytes())
        flat = a.reshape(a.shape[0], -1)
        acc = pygltflib.Accessor(bufferView=len(views) - 1, componentType=pygltflib.FLOAT,
                                 count=int(a.shape[0]), type=kind)
        if bounds:
            acc.min = [float(x) for x in flat.min(axis=0)]
            acc.max = [float(x) for x in flat.max(axis=0)]
        accessors.append(acc)
        return len(accessors) - 1

    nodes = [pygltflib.Node(**kw) for kw in scene.nodes]
    meshes = []
    if scene.mesh_nodes:
        tri = np.array([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0]], dtype=np.float32)
        pos = accessor(tri, "VEC3", bounds=True)
        meshes.append(pygltflib.Mesh(primitives=[pygltflib.Primitive(attributes=pygltflib.Attributes(
            POSITION=pos))]))
        for n in scene.mesh_nodes:
            nodes[n].mesh = 0
    animations = []
    for name, tracks in scene.animations.items():
        samplers, channels = [], []
        for tr in tracks:
            kind = "VEC4" if tr.path == "rotation" else "VEC3"
            samplers.append(pygltflib.AnimationSampler(input=accessor(tr.times, "SCALAR", bounds=True),
                                                       output=accessor(tr.values, kind),
                                                       interpolation=tr.interpolation))
            channels.append(pygltflib.AnimationChannel(
                sampler=len(samplers) - 1,
                target=pygltflib.AnimationChannelTarget(node=tr.node, path=tr.path)))
        animations.append(pygltflib.Animation(name=name, samplers=samplers, channels=channels))
    skins = []
    if scene.skin is not None:
        n = len(scene.skin)
        ibm = np.tile(np.eye(4, dtype=np.float32).reshape(1, 16), (n, 1))
        skins.append(pygltflib.Skin(joints=list(scene.skin), inverseBindMatrices=accessor(ibm, "MAT4")))
    parent = {c: i for i, kw in enumerate(scene.nodes) for c in kw.get("children", [])}
    roots = scene.roots if scene.roots is not None else [i for i in range(len(nodes)) if i not in parent]
    gltf = pygltflib.GLTF2(
        asset=pygltflib.Asset(version="2.0", generator="tests"), scene=0,
        scenes=[pygltflib.Scene(nodes=roots)], nodes=nodes, meshes=meshes, animations=animations,
        skins=skins, accessors=accessors, bufferViews=views, buffers=[pygltflib.Buffer(byteLength=len(blob))])
    if scene.extras is not None:
        gltf.extras = scene.extras
    return gltf, bytes(blob)


def write(scene: Scene, path: Path, how: str = "glb") -> Path:
    """Write ``scene`` as ``.glb`` (``how="glb"``), ``.gltf`` with a ``.bin`` beside it
    (``"external"``) or ``.gltf`` with a base64 data URI (``"embedded"``)."""
    gltf, blob = build(scene)
    if how == "glb":
        gltf.set_binary_blob(blob)
        out = path.with_suffix(".glb")
        gltf.save_binary(str(out))
        return out
    out = path.with_suffix(".gltf")
    if how == "external":
        (path.parent / (path.stem + ".bin")).write_bytes(blob)
        gltf.buffers[0].uri = path.stem + ".bin"
    else:
        gltf.buffers[0].uri = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    gltf.save_json(str(out))
    return out


# ---------------------------------------------------------------------------
# The independent evaluator


def _load(path: Path) -> tuple[pygltflib.GLTF2, bytes]:
    gltf = pygltflib.GLTF2().load(str(path))
    assert gltf is not None
    if path.suffix == ".gltf":
        gltf.convert_buffers(pygltflib.BufferFormat.BINARYBLOB)
    blob = gltf.binary_blob()
    assert blob is not None
    return gltf, blob


_DTYPES = {5120: ("<i1", 127.0), 5121: ("<u1", 255.0), 5122: ("<i2", 32767.0), 5123: ("<u2", 65535.0),
           5125: ("<u4", 1.0), 5126: ("<f4", 1.0)}


def _elements(blob: bytes, view: pygltflib.BufferView, offset: int, dtype: str, count: int, width: int,
              stride: int | None = None) -> np.ndarray:
    size = np.dtype(dtype).itemsize
    start = (view.byteOffset or 0) + offset
    step = stride or size * width
    return np.ndarray((count, width), dtype=dtype, buffer=blob, offset=start, strides=(step, size)).copy()


def _data(gltf: pygltflib.GLTF2, blob: bytes, index: int) -> np.ndarray:
    """Accessor ``index`` as float64: strided views, normalized integers and sparse parts (glTF 2.0 3.6)."""
    acc = gltf.accessors[index]
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}[acc.type]
    dtype, divisor = _DTYPES[acc.componentType]
    if acc.bufferView is None:
        data = np.zeros((acc.count, width))
    else:
        view = gltf.bufferViews[acc.bufferView]
        data = _elements(blob, view, acc.byteOffset or 0, dtype, acc.count, width, view.byteStride)
        data = data.astype(np.float64)
    if acc.sparse is not None:
        sp = acc.sparse
        idx_type = _DTYPES[sp.indices.componentType][0]
        idx = _elements(blob, gltf.bufferViews[sp.indices.bufferView], sp.indices.byteOffset or 0, idx_type,
                        sp.count, 1)[:, 0].astype(np.int64)
        data[idx] = _elements(blob, gltf.bufferViews[sp.values.bufferView], sp.values.byteOffset or 0, dtype,
                              sp.count, width).astype(np.float64)
    if acc.componentType != 5126:
        data = np.maximum(data / divisor, -1.0)
    return data


def _sample(times: np.ndarray, values: np.ndarray, interp: str, t: np.ndarray, rotation: bool) -> np.ndarray:
    if interp == "CUBICSPLINE":
        trip = values.reshape(times.size, 3, -1)
        out = np.empty((t.size, trip.shape[2]))
        for n, x in enumerate(t):
            x = min(max(x, times[0]), times[-1])
            k = min(max(int(np.searchsorted(times, x, side="right")) - 1, 0), times.size - 2)
            d = times[k + 1] - times[k]
            s = (x - times[k]) / d
            out[n] = ((2 * s**3 - 3 * s**2 + 1) * trip[k, 1] + d * (s**3 - 2 * s**2 + s) * trip[k, 2]
                      + (-2 * s**3 + 3 * s**2) * trip[k + 1, 1] + d * (s**3 - s**2) * trip[k + 1, 0])
        return out / np.linalg.norm(out, axis=1, keepdims=True) if rotation else out
    if times.size == 1:
        return np.repeat(values[:1], t.size, axis=0)
    tc = np.clip(t, times[0], times[-1])
    if interp == "STEP":
        return values[np.clip(np.searchsorted(times, tc, side="right") - 1, 0, times.size - 1)]
    if rotation:
        return Slerp(times, Rotation.from_quat(values))(tc).as_quat()
    return np.stack([np.interp(tc, times, values[:, k]) for k in range(values.shape[1])], axis=1)


def world_transforms(path: Path, animation: int, seconds: np.ndarray) -> dict[str, np.ndarray]:
    """Every named node's world matrix ``(T, 4, 4)`` at ``seconds`` in ``animation``."""
    gltf, blob = _load(path)
    t = np.asarray(seconds, dtype=np.float64)
    local: list[np.ndarray] = []
    anim = gltf.animations[animation] if gltf.animations else None
    tracks: dict[tuple[int, str], np.ndarray] = {}
    if anim is not None:
        for ch in anim.channels:
            s = anim.samplers[ch.sampler]
            tracks[(ch.target.node, ch.target.path)] = _sample(
                _data(gltf, blob, s.input)[:, 0], _data(gltf, blob, s.output), s.interpolation or "LINEAR", t,
                ch.target.path == "rotation")
    for i, node in enumerate(gltf.nodes):
        if node.matrix is not None:
            local.append(np.tile(np.asarray(node.matrix, dtype=np.float64).reshape(4, 4).T, (t.size, 1, 1)))
            continue
        tr = tracks.get((i, "translation"), np.tile(node.translation or [0.0, 0.0, 0.0], (t.size, 1)))
        q = tracks.get((i, "rotation"), np.tile(node.rotation or [0.0, 0.0, 0.0, 1.0], (t.size, 1)))
        sc = tracks.get((i, "scale"), np.tile(node.scale or [1.0, 1.0, 1.0], (t.size, 1)))
        m = np.zeros((t.size, 4, 4))
        m[:, :3, :3] = Rotation.from_quat(q).as_matrix() * sc[:, None, :]
        m[:, :3, 3] = tr
        m[:, 3, 3] = 1.0
        local.append(m)
    parent = {c: i for i, n in enumerate(gltf.nodes) for c in (n.children or [])}
    world: dict[int, np.ndarray] = {}

    def get(i: int) -> np.ndarray:
        if i not in world:
            world[i] = local[i] if i not in parent else get(parent[i]) @ local[i]
        return world[i]

    return {gltf.nodes[i].name or f"node{i}": get(i) for i in range(len(gltf.nodes))}


def unscaled(m: np.ndarray) -> np.ndarray:
    """World matrices with the scale divided out of the rotation columns (position kept)."""
    out = m.copy()
    out[..., :3, :3] /= np.linalg.norm(m[..., :3, :3], axis=-2, keepdims=True)
    return out


def animation_index(path: Path, name: str) -> int:
    gltf, _ = _load(path)
    return [a.name for a in gltf.animations].index(name)


def quat_about(axis: Sequence[float], degrees: np.ndarray) -> np.ndarray:
    """(K, 4) quaternions (x, y, z, w) about ``axis`` by ``degrees``."""
    return Rotation.from_rotvec(np.outer(np.radians(degrees), np.asarray(axis, float))).as_quat()


def chain(rest_rotation: Mapping[int, Sequence[float]] | None = None) -> list[dict[str, Any]]:
    """Four nodes: hips -> spine -> arm -> hand, offsets along y and x."""
    rot = dict(rest_rotation or {})
    nodes = [
        {"name": "hips", "translation": [0.0, 1.0, 0.0], "children": [1]},
        {"name": "spine", "translation": [0.0, 0.3, 0.0], "children": [2]},
        {"name": "arm", "translation": [0.2, 0.25, 0.0], "children": [3]},
        {"name": "hand", "translation": [0.3, 0.0, 0.0]},
    ]
    for i, q in rot.items():
        nodes[i]["rotation"] = list(q)
    return nodes
