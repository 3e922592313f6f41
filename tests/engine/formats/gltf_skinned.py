"""A small skinned character written by the tests as raw glTF JSON + bytes (no exporter's code):
an armature with a three-joint leg, a skinned mesh, a textured material, a camera, a prop node the
first animation moves, top-level and node extras, and two animations ("walk", dense at 24 fps, and
"wave", three sparse keys)."""

from __future__ import annotations

import base64
import copy
import json
import struct
import zlib
from pathlib import Path
from typing import Any

import numpy as np

from engine.formats.gltf_import import quaternion_matrices

FPS = 24.0
WALK_FRAMES = 25


def png_bytes(width: int = 2, height: int = 2) -> bytes:
    """A valid RGB PNG of a checker pattern."""
    def chunk(kind: bytes, payload: bytes) -> bytes:
        return (struct.pack(">I", len(payload)) + kind + payload
                + struct.pack(">I", zlib.crc32(kind + payload) & 0xFFFFFFFF))
    rows = b"".join(b"\x00" + b"".join(bytes([255 * ((x + y) % 2), 128, 64]) for x in range(width))
                    for y in range(height))
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(rows))
            + chunk(b"IEND", b""))


class _Blob:
    def __init__(self) -> None:
        self.data = bytearray()
        self.views: list[dict[str, Any]] = []
        self.accessors: list[dict[str, Any]] = []

    def view(self, payload: bytes, target: int | None = None) -> int:
        while len(self.data) % 4:
            self.data.append(0)
        entry: dict[str, Any] = {"buffer": 0, "byteOffset": len(self.data), "byteLength": len(payload)}
        if target is not None:
            entry["target"] = target
        self.data.extend(payload)
        self.views.append(entry)
        return len(self.views) - 1

    def accessor(self, array: np.ndarray, kind: str, component: int = 5126, target: int | None = None,
                 bounds: bool = False) -> int:
        dtype = {5126: "<f4", 5121: "u1", 5123: "<u2"}[component]
        a = np.ascontiguousarray(array, dtype=dtype)
        entry: dict[str, Any] = {"bufferView": self.view(a.tobytes(), target), "componentType": component,
                                 "count": int(a.shape[0]), "type": kind}
        if bounds:
            flat = a.reshape(a.shape[0], -1)
            cast = float if component == 5126 else int
            entry["min"] = [cast(x) for x in flat.min(axis=0)]
            entry["max"] = [cast(x) for x in flat.max(axis=0)]
        self.accessors.append(entry)
        return len(self.accessors) - 1


def _quat(axis: str, degrees: np.ndarray) -> np.ndarray:
    """Quaternions (x, y, z, w) of turns by ``degrees`` about one coordinate axis (numpy only:
    this file also builds test files in the Blender venv, which has no scipy)."""
    half = np.radians(np.asarray(degrees, dtype=float)) / 2.0
    q = np.zeros((*half.shape, 4))
    q[..., "xyz".index(axis)] = np.sin(half)
    q[..., 3] = np.cos(half)
    return q


def character(node_scale: float = 1.0) -> tuple[dict[str, Any], bytes]:
    """The document (buffer 0 without uri) and its binary blob."""
    blob = _Blob()
    # Skinned mesh: a strip of 4 rings along the leg (y from 1 down to 0), weights between joints.
    ys = np.array([1.0, 0.75, 0.5, 0.25, 0.0])
    positions, joints, weights = [], [], []
    for y in ys:
        for x, z in ((-0.05, -0.05), (0.05, -0.05), (0.05, 0.05), (-0.05, 0.05)):
            positions.append((x, y, z))
            w_knee = float(np.clip((0.75 - y) / 0.5, 0.0, 1.0)) if y > 0.25 else 0.0
            w_foot = float(np.clip((0.25 - y) / 0.25, 0.0, 1.0))
            w_hip = 1.0 - w_knee - w_foot
            w = (w_hip, w_knee, w_foot, 0.0)
            joints.append(tuple(k if w[k] > 0.0 else 0 for k in (0, 1, 2, 0)))
            weights.append(w)
    normals = [(x / 0.0707, 0.0, z / 0.0707) for x, _, z in positions]
    normals = [tuple(np.array(n) / np.linalg.norm(n)) for n in normals]
    uv = [((k % 4) / 3.0, r / 4.0) for r in range(5) for k in range(4)]
    tris = []
    for r in range(4):
        for k in range(4):
            a, b = 4 * r + k, 4 * r + (k + 1) % 4
            c, d = a + 4, b + 4
            tris += [a, c, b, b, c, d]
    pos = blob.accessor(np.array(positions), "VEC3", target=34962, bounds=True)
    nor = blob.accessor(np.array(normals), "VEC3", target=34962)
    tex = blob.accessor(np.array(uv), "VEC2", target=34962)
    jnt = blob.accessor(np.array(joints), "VEC4", component=5121, target=34962)
    wgt = blob.accessor(np.array(weights), "VEC4", target=34962)
    idx = blob.accessor(np.array(tris), "SCALAR", component=5123, target=34963, bounds=True)
    prop_pos = blob.accessor(np.array([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0]]), "VEC3", target=34962,
                             bounds=True)
    image_view = blob.view(png_bytes())
    # Bind pose: armature (rotated about y, scaled) -> hip (0, 1, 0) -> knee (0, -0.5, 0) -> foot.
    arm_rot = _quat("y", np.array(30.0))
    local = {1: np.array([0.0, 1.0, 0.0]), 2: np.array([0.0, -0.5, 0.0]), 3: np.array([0.0, -0.5, 0.0])}
    arm = np.eye(4)
    arm[:3, :3] = quaternion_matrices(arm_rot) * node_scale
    world, ibms = arm, []
    for j in (1, 2, 3):
        m = np.eye(4)
        m[:3, 3] = local[j]
        world = world @ m
        ibms.append(np.linalg.inv(world).T.reshape(16))  # column-major
    ibm = blob.accessor(np.array(ibms), "MAT4")
    # Animations.
    t = np.arange(WALK_FRAMES) / FPS
    phase = np.sin(2 * np.pi * np.arange(WALK_FRAMES) / (WALK_FRAMES - 1))
    walk_time = blob.accessor(t, "SCALAR", bounds=True)
    hip_rot = blob.accessor(_quat("x", 40.0 * phase), "VEC4")
    knee_rot = blob.accessor(_quat("x", 30.0 + 30.0 * phase), "VEC4")
    hip_tr = blob.accessor(np.stack([0.02 * phase, 1.0 + 0.01 * phase, 0.0 * phase], axis=1), "VEC3")
    prop_tr = blob.accessor(np.stack([0.5 + 0.1 * phase, 0.0 * phase, 0.0 * phase], axis=1), "VEC3")
    wave_time = blob.accessor(np.array([0.0, 0.5, 1.0]), "SCALAR", bounds=True)
    foot_rot = blob.accessor(_quat("z", np.array([0.0, 45.0, 0.0])), "VEC4")
    doc: dict[str, Any] = {
        "asset": {"version": "2.0", "generator": "tests (gltf_skinned)"},
        "extras": {"author": "tests", "take": 3},
        "scene": 0,
        "scenes": [{"name": "stage", "nodes": [0, 4, 5, 6]}],
        "nodes": [
            {"name": "Armature", "rotation": [float(x) for x in arm_rot], "children": [1],
             "scale": [node_scale] * 3, "extras": {"rig": "leg"}},
            {"name": "hip", "translation": [0.0, 1.0, 0.0], "children": [2]},
            {"name": "knee", "translation": [0.0, -0.5, 0.0], "children": [3]},
            {"name": "foot", "translation": [0.0, -0.5, 0.0]},
            {"name": "Body", "mesh": 0, "skin": 0},
            {"name": "Camera", "camera": 0, "translation": [0.0, 1.0, 5.0]},
            {"name": "Prop", "mesh": 1, "translation": [0.5, 0.0, 0.0]},
        ],
        "meshes": [
            {"name": "leg", "primitives": [{"attributes": {"POSITION": pos, "NORMAL": nor, "TEXCOORD_0": tex,
                                                           "JOINTS_0": jnt, "WEIGHTS_0": wgt},
                                            "indices": idx, "material": 0}]},
            {"name": "prop", "primitives": [{"attributes": {"POSITION": prop_pos}}]},
        ],
        "skins": [{"name": "legskin", "joints": [1, 2, 3], "inverseBindMatrices": ibm, "skeleton": 0}],
        "materials": [{"name": "skin", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
                                                                "metallicFactor": 0.0}}],
        "textures": [{"sampler": 0, "source": 0}],
        "samplers": [{"magFilter": 9729, "minFilter": 9729}],
        "images": [{"bufferView": image_view, "mimeType": "image/png", "name": "checker"}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 100.0}}],
        "animations": [
            {"name": "walk", "samplers": [
                {"input": walk_time, "output": hip_rot}, {"input": walk_time, "output": knee_rot},
                {"input": walk_time, "output": hip_tr}, {"input": walk_time, "output": prop_tr}],
             "channels": [
                {"sampler": 0, "target": {"node": 1, "path": "rotation"}},
                {"sampler": 1, "target": {"node": 2, "path": "rotation"}},
                {"sampler": 2, "target": {"node": 1, "path": "translation"}},
                {"sampler": 3, "target": {"node": 6, "path": "translation"}}]},
            {"name": "wave", "samplers": [{"input": wave_time, "output": foot_rot}],
             "channels": [{"sampler": 0, "target": {"node": 3, "path": "rotation"}}]},
        ],
        "accessors": blob.accessors,
        "bufferViews": blob.views,
        "buffers": [{"byteLength": len(blob.data)}],
    }
    return doc, bytes(blob.data)


def glb(doc: dict[str, Any], binary: bytes) -> bytes:
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    data = binary + b"\x00" * (-len(binary) % 4)
    return b"".join([struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(text) + 8 + len(data)),
                     struct.pack("<II", len(text), 0x4E4F534A), text,
                     struct.pack("<II", len(data), 0x004E4942), data])


def write_character(path: Path, how: str = "glb", node_scale: float = 1.0) -> Path:
    """Write the character as ``.glb`` (``how="glb"``), ``.gltf`` with ``NAME.bin`` and the image as
    ``NAME.png`` beside it (``"external"``), or ``.gltf`` with data URIs (``"embedded"``)."""
    doc, binary = character(node_scale)
    if how == "glb":
        out = path.with_suffix(".glb")
        out.write_bytes(glb(doc, binary))
        return out
    doc = copy.deepcopy(doc)
    out = path.with_suffix(".gltf")
    if how == "external":
        (path.parent / (path.stem + ".bin")).write_bytes(binary)
        doc["buffers"][0]["uri"] = path.stem + ".bin"
        (path.parent / (path.stem + ".png")).write_bytes(png_bytes())
        doc["images"][0] = {"uri": path.stem + ".png", "name": "checker"}
    else:
        doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(binary).decode()
    out.write_text(json.dumps(doc))
    return out
