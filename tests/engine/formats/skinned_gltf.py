"""A small skinned glTF character the tests write: a tube standing on the origin, 2 units tall,
skinned to a chain of three joints (``hip`` at y = 0, ``knee`` at 1, ``tip`` at 2; the hip
moves the lower half, the knee the upper, blended near the knee), with a one-second
animation that bends ``knee`` about z. Options make it carry the problems the mesh reader must handle."""

from __future__ import annotations

import io
import json
import math
import struct
from pathlib import Path
from typing import Any

import numpy as np

RINGS = 21
SIDES = 12
RADIUS = 0.15
JOINT_HEIGHTS = (0.0, 1.0, 2.0)
JOINT_NAMES = ("hip", "knee", "tip")
#: Heights either side of the knee over which the hip's and the knee's weights blend.
BLEND = 0.2


def tube() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Positions (V, 3), triangles (T, 3), joints (V, 4) and weights (V, 4) of the tube."""
    heights = np.linspace(0.0, 2.0, RINGS)
    angles = np.linspace(0.0, 2 * math.pi, SIDES, endpoint=False)
    pos = np.array([[RADIUS * math.cos(a), h, -RADIUS * math.sin(a)] for h in heights for a in angles])
    tris = []
    for r in range(RINGS - 1):
        for s in range(SIDES):
            a, b = r * SIDES + s, r * SIDES + (s + 1) % SIDES
            c, d = a + SIDES, b + SIDES
            tris += [[a, b, d], [a, d, c]]
    joints = np.zeros((pos.shape[0], 4))
    weights = np.zeros((pos.shape[0], 4))
    for v, y in enumerate(pos[:, 1]):
        # Rigid segments, blended over BLEND either side of the knee.
        knee = float(np.clip((y - 1.0 + BLEND) / (2 * BLEND), 0.0, 1.0))
        joints[v, :2], weights[v, :2] = (0, 1), (1.0 - knee, knee)
    return pos, np.asarray(tris), joints, weights


def png_bytes(color: tuple[int, int, int] = (200, 40, 40)) -> bytes:
    from PIL import Image

    out = io.BytesIO()
    Image.new("RGB", (4, 4), color).save(out, format="PNG")
    return out.getvalue()


def _quat_z(degrees: float) -> list[float]:
    h = math.radians(degrees) / 2
    return [0.0, 0.0, math.sin(h), math.cos(h)]


def write_skinned_gltf(path: Path, *, normals: bool = True, color: tuple[float, ...] = (0.9, 0.1, 0.1, 1.0),
                       texture: bytes | None = None, image_uri: str | None = None,
                       influences: int = 4, weight_scale: float = 1.0, bad_joint: bool = False,
                       hip_scale: float = 1.0, bend: float = 60.0, buffer_uri: str | None = None) -> Path:
    """Write the tube as ``path`` (.glb, or .gltf with an embedded data URI buffer).

    ``influences`` 8: JOINTS_1/WEIGHTS_1 carry four more (small) weights; ``weight_scale``:
    every weight times this; ``bad_joint``: one vertex names joint 7 (the skin has 3);
    ``texture``: image bytes in a bufferView, or ``image_uri`` an image file's URI;
    ``hip_scale``: a uniform scale on the hip node (the mesh must still follow);
    ``buffer_uri``: the buffer as that external file's URI instead (a .gltf).
    """
    pos, tris, joints, weights = tube()
    weights = weights * weight_scale
    if bad_joint:
        joints[5, 0] = 7
    blob = bytearray()
    views: list[dict[str, Any]] = []
    accessors: list[dict[str, Any]] = []

    def add(array: np.ndarray, kind: str, component: int, dtype: str, target: int | None = None,
            minmax: bool = False) -> int:
        data = np.ascontiguousarray(array, dtype=dtype).tobytes()
        while len(blob) % 4:
            blob.append(0)
        view: dict[str, Any] = {"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        views.append(view)
        blob.extend(data)
        acc: dict[str, Any] = {"bufferView": len(views) - 1, "componentType": component,
                               "count": int(array.shape[0]), "type": kind}
        if minmax:
            acc["min"] = [float(x) for x in array.min(axis=0)]
            acc["max"] = [float(x) for x in array.max(axis=0)]
        accessors.append(acc)
        return len(accessors) - 1

    attributes = {"POSITION": add(pos, "VEC3", 5126, "<f4", 34962, minmax=True)}
    if normals:
        n = pos.copy()
        n[:, 1] = 0.0
        attributes["NORMAL"] = add(n / np.linalg.norm(n, axis=1, keepdims=True), "VEC3", 5126, "<f4", 34962)
    uv = np.stack([np.tile(np.linspace(0, 1, SIDES, endpoint=False), RINGS),
                   np.repeat(np.linspace(0, 1, RINGS), SIDES)], axis=1)
    attributes["TEXCOORD_0"] = add(uv, "VEC2", 5126, "<f4", 34962)
    attributes["JOINTS_0"] = add(joints, "VEC4", 5121, "<u1", 34962)
    attributes["WEIGHTS_0"] = add(weights, "VEC4", 5126, "<f4", 34962)
    if influences > 4:
        more_j = np.tile([0, 1, 2, 0], (pos.shape[0], 1))
        more_w = np.full((pos.shape[0], 4), 0.01)
        attributes["JOINTS_1"] = add(more_j, "VEC4", 5121, "<u1", 34962)
        attributes["WEIGHTS_1"] = add(more_w, "VEC4", 5126, "<f4", 34962)
    indices = add(tris.reshape(-1, 1), "SCALAR", 5125, "<u4", 34963)
    ibm = np.stack([np.eye(4) for _ in JOINT_HEIGHTS])
    for k, y in enumerate(JOINT_HEIGHTS):
        # The joint's world transform is translate(0, y, 0) @ scale(hip_scale).
        ibm[k, :3, :3] /= hip_scale
        ibm[k, 1, 3] = -y / hip_scale
    ibm_acc = add(ibm.transpose(0, 2, 1).reshape(len(JOINT_HEIGHTS), 16), "MAT4", 5126, "<f4")
    times = add(np.array([[0.0], [0.5], [1.0]]), "SCALAR", 5126, "<f4", minmax=True)
    bends = add(np.array([_quat_z(0.0), _quat_z(bend), _quat_z(0.0)]), "VEC4", 5126, "<f4")
    material: dict[str, Any] = {"name": "tube", "pbrMetallicRoughness": {"baseColorFactor": list(color)}}
    doc: dict[str, Any] = {"asset": {"version": "2.0", "generator": "emphasis tests"}}
    if texture is not None or image_uri is not None:
        image: dict[str, Any] = {"mimeType": "image/png"}
        if image_uri is not None:
            image["uri"] = image_uri
        else:
            assert texture is not None
            while len(blob) % 4:
                blob.append(0)
            views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(texture)})
            blob.extend(texture)
            image["bufferView"] = len(views) - 1
        doc["images"] = [image]
        doc["textures"] = [{"source": 0}]
        material["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
    step = 1.0 / hip_scale
    doc.update({
        "scene": 0,
        "scenes": [{"nodes": [0, 3]}],
        "nodes": [
            {"name": "hip", "children": [1], "scale": [hip_scale] * 3},
            {"name": "knee", "children": [2], "translation": [0.0, step, 0.0]},
            {"name": "tip", "translation": [0.0, step, 0.0]},
            {"name": "tube", "mesh": 0, "skin": 0},
        ],
        "meshes": [{"name": "tube",
                    "primitives": [{"attributes": attributes, "indices": indices, "material": 0}]}],
        "materials": [material],
        "skins": [{"joints": [0, 1, 2], "inverseBindMatrices": ibm_acc, "skeleton": 0}],
        "animations": [{"name": "bend", "samplers": [{"input": times, "output": bends}],
                        "channels": [{"sampler": 0, "target": {"node": 1, "path": "rotation"}}]}],
        "accessors": accessors,
        "bufferViews": views,
    })
    while len(blob) % 4:
        blob.append(0)
    if path.suffix == ".gltf":
        if buffer_uri is not None:
            (path.parent / buffer_uri).write_bytes(bytes(blob))
            doc["buffers"] = [{"byteLength": len(blob), "uri": buffer_uri}]
        else:
            import base64

            payload = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
            doc["buffers"] = [{"byteLength": len(blob), "uri": payload}]
        path.write_text(json.dumps(doc), encoding="utf-8")
        return path
    doc["buffers"] = [{"byteLength": len(blob)}]
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    total = 12 + 8 + len(text) + 8 + len(blob)
    path.write_bytes(struct.pack("<III", 0x46546C67, 2, total) + struct.pack("<II", len(text), 0x4E4F534A)
                     + text + struct.pack("<II", len(blob), 0x004E4942) + bytes(blob))
    return path
