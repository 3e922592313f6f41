"""glTF 2.0 binary (``.glb``) export of a motion and its emphasis, written with numpy + json + struct.

The file holds (see ``docs/bvh.md``):

- one node per skeleton object, named after it, nested as in the skeleton, its
  rest translation the joint offset; each has a child node ``"<name> box"``
  carrying a box mesh of the object's segment;
- two animations, ``"emphasised"`` (first, the one viewers play) and
  ``"original"``: per object a ``rotation`` channel (unit quaternions converted
  from the object's Euler angles in its own rotation order), a ``translation``
  channel where the object has translation or its parent changes size, and the
  shape emphasis as ``scale`` of the box node. glTF scales children with their
  parent, the engine does not (a child stays attached at the scaled far end but
  keeps its own size), so the scale sits on the box node and the children's
  translations are scaled instead, which is the same picture. An object with
  ``preserve_volume`` (:mod:`engine.method.volume`) scales per axis: its box is built
  along the box node's x axis, which a fixed node rotation turns onto the bone, and
  the scale is ``(s, 1/sqrt(s), 1/sqrt(s))`` (volume constant);
- times in seconds (frame / fps), strictly increasing; LINEAR interpolation. glTF times
  must be at or after 0: frames before 0 are shifted so that the first is at 0 s, and
  ``extras.first_frame`` keeps the first frame's number.

Nothing is written that the reader would refuse (:func:`check_export_values`): every
value finite and within float32 after composition (a translation times its parent's
size), times strictly increasing once stored as float32; one :class:`BakeError` line.

Units are the motion's own (a BVH file's units are written as they are).
"""

from __future__ import annotations

import json
import os
import struct
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from engine.errors import BakeError
from engine.formats.files import escaped
from engine.formats.motion_json import write_atomic
from engine.method.emphasis import EmphasisResult, sample
from engine.method.sampling import axis_scales
from engine.method.volume import cross_section, volume_objects
from engine.model.skeleton import AXES, Skeleton, local_rotations
from engine.types import FloatArray

_FLOAT = 5126
_UNSIGNED_SHORT = 5123
_ARRAY_BUFFER = 34962
_ELEMENT_ARRAY_BUFFER = 34963
_GLB_MAGIC = 0x46546C67  # "glTF"
_CHUNK_JSON = 0x4E4F534A
_CHUNK_BIN = 0x004E4942
#: The largest magnitude a glTF float (float32) holds; larger values would be stored as infinity.
FLOAT32_MAX = float(np.finfo(np.float32).max)


def check_times(frames: npt.ArrayLike, fps: float) -> FloatArray:
    """The animation times ``frames / fps`` in seconds, checked as a glTF reader checks them.

    Parameters
    ----------
    frames
        Frame numbers, strictly increasing (the caller's obligation).
    fps
        The motion's frame rate (positive).

    Returns
    -------
    FloatArray
        The times in seconds (float64; they are stored as float32).

    Raises
    ------
    BakeError
        For a frame before 0 (glTF times are at or after 0 s), or two frames whose
        float32 times coincide (the reader refuses times that do not increase).
    """
    q = np.asarray(frames, dtype=np.float64).reshape(-1)
    if q.size and not np.all(np.isfinite(q)):
        raise BakeError("a frame to export is not a finite number; nothing was written")
    if q.size and q[0] < 0.0:
        raise BakeError(f"frame {q[0]:g} is before frame 0, and glTF key times must be at or after 0 s; "
                        "nothing was written (move the keys to frame 0 or later)")
    seconds = q / float(fps)
    stored = seconds.astype(np.float32)
    if not np.all(np.isfinite(stored)):
        raise BakeError(f"frame {q[-1]:g} at {fps:g} fps is beyond the float32 time range; "
                        "nothing was written")
    same = np.flatnonzero(np.diff(stored) <= 0.0)
    if same.size:
        k = int(same[0])
        raise BakeError(f"frames {q[k]:g} and {q[k + 1]:g} have the same float32 time "
                        f"({float(stored[k]):g} s): "
                        "glTF stores times as float32 and its readers refuse times that do not increase; "
                        "nothing was written (export fewer frames, or frames nearer 0)")
    return seconds


def check_export_values(names: list[str], frames: npt.ArrayLike, tracks: dict[str, FloatArray]) -> None:
    """Refuse what a glTF reader would refuse in animated values, before anything is written.

    Parameters
    ----------
    names
        The object of each column (``N`` names).
    frames
        The ``F`` frames sampled.
    tracks
        ``path -> (F, N, k)`` values as they will be stored (after any composition,
        such as a translation times its parent's size).

    Raises
    ------
    BakeError
        For the first value that is not finite or is beyond :data:`FLOAT32_MAX` (it would
        be stored as infinity), naming the frame, the object and the channel.
    """
    q = np.asarray(frames, dtype=np.float64).reshape(-1)
    for path, values in tracks.items():
        v = np.asarray(values, dtype=np.float64)
        bad = np.argwhere(~(np.abs(v) <= FLOAT32_MAX))
        if bad.size:
            f, n = int(bad[0][0]), int(bad[0][1])
            value = float(v[(f, n, *bad[0][2:])])
            raise BakeError(f"frame {q[f]:g}, {escaped(names[n])} {path}: {value:g} is "
                            f"{'not a finite number' if not np.isfinite(value) else 'beyond float32'} "
                            f"(glTF floats are float32, at most {FLOAT32_MAX:g}), which a glTF reader "
                            "refuses; "
                            "nothing was written (lower the rates, or move the motion nearer the origin)")


def quaternions_from_matrices(matrices: npt.ArrayLike) -> FloatArray:
    """Unit quaternions ``(..., 4)`` as (x, y, z, w) from rotation matrices ``(..., 3, 3)``.

    Shepperd's method: the largest of the four candidate components is computed
    from the trace, the others from off-diagonal sums, which keeps it stable for
    any rotation. The sign is chosen so that w >= 0.
    """
    m = np.asarray(matrices, dtype=np.float64)
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    trace = m00 + m11 + m22
    candidates = np.stack([trace, m00, m11, m22], axis=-1)
    pick = np.argmax(candidates, axis=-1)
    q = np.empty((*m.shape[:-2], 4))
    # Case w largest.
    s = np.sqrt(np.maximum(1.0 + trace, 1e-300)) * 2.0
    qw = np.stack([(m[..., 2, 1] - m[..., 1, 2]) / s, (m[..., 0, 2] - m[..., 2, 0]) / s,
                   (m[..., 1, 0] - m[..., 0, 1]) / s, 0.25 * s], axis=-1)
    sx = np.sqrt(np.maximum(1.0 + m00 - m11 - m22, 1e-300)) * 2.0
    qx = np.stack([0.25 * sx, (m[..., 0, 1] + m[..., 1, 0]) / sx, (m[..., 0, 2] + m[..., 2, 0]) / sx,
                   (m[..., 2, 1] - m[..., 1, 2]) / sx], axis=-1)
    sy = np.sqrt(np.maximum(1.0 - m00 + m11 - m22, 1e-300)) * 2.0
    qy = np.stack([(m[..., 0, 1] + m[..., 1, 0]) / sy, 0.25 * sy, (m[..., 1, 2] + m[..., 2, 1]) / sy,
                   (m[..., 0, 2] - m[..., 2, 0]) / sy], axis=-1)
    sz = np.sqrt(np.maximum(1.0 - m00 - m11 + m22, 1e-300)) * 2.0
    qz = np.stack([(m[..., 0, 2] + m[..., 2, 0]) / sz, (m[..., 1, 2] + m[..., 2, 1]) / sz, 0.25 * sz,
                   (m[..., 1, 0] - m[..., 0, 1]) / sz], axis=-1)
    for case, value in enumerate((qw, qx, qy, qz)):
        sel = pick == case
        q[sel] = value[sel]
    q *= np.where(q[..., 3:4] < 0.0, -1.0, 1.0)
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    return q


def continuous_quaternions(q: FloatArray) -> FloatArray:
    """Flip signs along axis 0 so consecutive quaternions lie in one hemisphere (short-way LINEAR)."""
    out = np.array(q, dtype=np.float64)
    if out.shape[0] < 2:
        return out
    dots = np.einsum("f...i,f...i->f...", out[1:], out[:-1])
    flips = np.where(dots < 0.0, -1.0, 1.0)
    signs = np.concatenate([np.ones((1, *flips.shape[1:])), np.cumprod(flips, axis=0)])
    return np.asarray(out * signs[..., None])


def segment_box(length: float, width: float, depth: float,
                bone_axis: FloatArray) -> tuple[FloatArray, FloatArray]:
    """24 vertices (positions, normals) of a box from the joint along ``bone_axis``."""
    u = bone_axis / max(float(np.linalg.norm(bone_axis)), 1e-12)
    helper = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    v = np.cross(u, helper)
    v /= np.linalg.norm(v)
    w = np.cross(u, v)
    # Local box coordinates in [0, 1] x [-1/2, 1/2]^2, one quad per face (normal, 4 corners).
    faces = [
        (u, [(1, -1, -1), (1, 1, -1), (1, 1, 1), (1, -1, 1)]),
        (-u, [(0, -1, -1), (0, -1, 1), (0, 1, 1), (0, 1, -1)]),
        (v, [(0, 1, -1), (0, 1, 1), (1, 1, 1), (1, 1, -1)]),
        (-v, [(0, -1, -1), (1, -1, -1), (1, -1, 1), (0, -1, 1)]),
        (w, [(0, -1, 1), (1, -1, 1), (1, 1, 1), (0, 1, 1)]),
        (-w, [(0, -1, -1), (0, 1, -1), (1, 1, -1), (1, -1, -1)]),
    ]
    pos, nor = [], []
    for normal, corners in faces:
        for a, b, c in corners:
            pos.append(u * length * a + v * width * 0.5 * b + w * depth * 0.5 * c)
            nor.append(normal)
    return np.array(pos), np.array(nor)


def _aligned_rotation(bone_axis: FloatArray) -> list[float]:
    """The box node's fixed rotation (x, y, z, w) taking its local x axis onto ``bone_axis``
    and y, z onto the cross-section's axes :func:`segment_box` uses for that bone (up to sign)."""
    u = bone_axis / max(float(np.linalg.norm(bone_axis)), 1e-12)
    helper = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    v = np.cross(u, helper)
    v /= np.linalg.norm(v)
    w = np.cross(u, v)
    # segment_box along x puts width on -y and depth on -z: the columns (u, -v, -w), a rotation.
    matrix = np.stack([u, -v, -w], axis=1)
    return [float(x) for x in quaternions_from_matrices(matrix[None])[0]]


_BOX_INDICES = np.array([[4 * f, 4 * f + 1, 4 * f + 2, 4 * f, 4 * f + 2, 4 * f + 3] for f in range(6)],
                        dtype=np.uint16).reshape(-1)


class _Buffer:
    """The BIN chunk under construction: buffer views and accessors appended in order."""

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

    def accessor(self, array: npt.ArrayLike, kind: str, target: int | None = None,
                 bounds: bool = False, what: str = "a value") -> int:
        a = np.asarray(array)
        if a.dtype == np.uint16:
            component, payload = _UNSIGNED_SHORT, a.astype("<u2").tobytes()
        else:
            if not np.all(np.abs(a) <= FLOAT32_MAX):
                raise BakeError(f"{what}: a value beyond float32 (at most {FLOAT32_MAX:g}), which a glTF "
                                "reader refuses; nothing was written")
            a = a.astype("<f4")
            component, payload = _FLOAT, a.tobytes()
        count = a.shape[0]
        entry: dict[str, Any] = {"bufferView": self.view(payload, target), "componentType": component,
                                 "count": int(count), "type": kind}
        if bounds:
            flat = a.reshape(count, -1)
            if component == _FLOAT:
                # min/max of the float32 values actually stored, as the validator checks.
                entry["min"] = [float(x) for x in flat.min(axis=0)]
                entry["max"] = [float(x) for x in flat.max(axis=0)]
            else:
                entry["min"] = [int(x) for x in flat.min(axis=0)]
                entry["max"] = [int(x) for x in flat.max(axis=0)]
        self.accessors.append(entry)
        return len(self.accessors) - 1


def _node_tracks(skeleton: Skeleton, angles: FloatArray, translation: FloatArray,
                 size: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Per frame and object: quaternions ``(F, N, 4)`` and node translations ``(F, N, 3)``."""
    quats = continuous_quaternions(quaternions_from_matrices(local_rotations(skeleton, angles)))
    offsets = skeleton.offsets()
    trans = offsets[None] + translation
    parent_size = np.ones_like(size)
    for i, p in enumerate(skeleton.parent_index):
        if p >= 0:
            parent_size[:, i] = size[:, p]
    return quats, trans * parent_size[..., None]


def gltf_document(result: EmphasisResult, frames: npt.ArrayLike) -> tuple[dict[str, Any], bytes]:
    """The glTF JSON document and its binary buffer for ``result`` sampled at ``frames``.

    Parameters
    ----------
    result
        From :func:`engine.method.emphasis.emphasize`.
    frames
        Strictly increasing frame numbers to sample (the caller's obligation); the
        animation times are ``frames / fps`` seconds.

    Returns
    -------
    tuple of dict and bytes
        The JSON document and the BIN chunk's content.

    Raises
    ------
    BakeError
        For no frames (a glTF animation needs at least one keyframe).
    ValueError
        For frames that do not increase strictly.
    """
    motion = result.motion
    sk = motion.skeleton
    q = np.asarray(frames, dtype=np.float64).reshape(-1)
    if q.size == 0:
        raise BakeError("no frames to export: a glTF animation needs at least one")
    if q.size > 1 and np.any(np.diff(q) <= 0.0):
        raise ValueError("frames must be strictly increasing")
    for o in sk.objects:
        if not np.all(np.abs(np.asarray(o.offset)) <= FLOAT32_MAX):
            raise BakeError(f"{escaped(o.name)} offset: beyond float32 (at most {FLOAT32_MAX:g}), which a "
                            "glTF reader refuses; nothing was written")
    # glTF times are at or after 0: a motion keyed before frame 0 is shifted (extras.first_frame).
    seconds = check_times(q - min(float(q[0]), 0.0), motion.fps)
    s = sample(result, q)
    buf = _Buffer()
    index_accessor = buf.accessor(_BOX_INDICES, "SCALAR", _ELEMENT_ARRAY_BUFFER, bounds=True)
    n = len(sk)
    nodes: list[dict[str, Any]] = []
    meshes: list[dict[str, Any]] = []
    box_node: dict[int, int] = {}
    # Volume-preserving objects (engine.method.volume) scale per axis: their box is built
    # along the box node's x axis, turned onto the bone by a fixed node rotation, so that the
    # node scale (s, c, c) stretches the bone by s and its cross-section by c = 1 / sqrt(s).
    keeps_volume = volume_objects(motion)
    for o in sk.objects:
        nodes.append({"name": o.name, "translation": [float(x) for x in o.offset], "children": []})
        if o.scale != (1.0, 1.0, 1.0):
            nodes[-1]["scale"] = [float(x) for x in o.scale]  # a rest scale (an imported rig's)
    for i, o in enumerate(sk.objects):
        seg = o.segment
        node: dict[str, Any] = {"name": f"{o.name} box"}
        if seg.length > 0.0 or seg.width > 0.0:
            bone_axis = np.asarray(seg.bone_axis, float)
            if keeps_volume[i]:
                node["rotation"] = _aligned_rotation(bone_axis)
                bone_axis = np.array([1.0, 0.0, 0.0])
            positions, normals = segment_box(seg.length, seg.width, seg.depth, bone_axis)
            prim = {
                "attributes": {
                    "POSITION": buf.accessor(positions, "VEC3", _ARRAY_BUFFER, bounds=True,
                                             what=f"the box of {escaped(o.name)}"),
                    "NORMAL": buf.accessor(normals, "VEC3", _ARRAY_BUFFER),
                },
                "indices": index_accessor,
                "material": 0,
            }
            meshes.append({"name": o.name, "primitives": [prim]})
            node["mesh"] = len(meshes) - 1
        nodes.append(node)
        box_node[i] = n + i
        nodes[i]["children"].append(n + i)
    for i, p in enumerate(sk.parent_index):
        if p >= 0:
            nodes[p]["children"].append(i)
    for nd in nodes[:n]:
        nd["children"].sort()
    time_accessor = buf.accessor(seconds, "SCALAR", bounds=True)
    moved = {sk.index(o) for o, _ in motion.translations}
    if motion.capture is not None:
        moved |= {sk.index(o) for o, _ in motion.capture.translations}
    animations = []
    base = motion.base_scale_at(q)  # an imported file's animated scale: the original figure's sizes
    # Where that scale differs between axes, the rest of it (Motion.axis_scales) is the joint node's
    # scale channel on top of its rest scale, in both animations (carried through unchanged).
    axes = axis_scales(result, q)
    axis_nodes = sorted({sk.index(o) for o, _ in motion.axis_scales})
    for label, angles, size in (("emphasised", s.emphasised, s.size),
                                ("original", s.original, np.ones_like(s.size) if base is None else base)):
        quats, trans = _node_tracks(sk, angles, s.translation, size)
        check_export_values(list(sk.names), q, {"rotation": quats, "translation": trans,
                                                "scale": np.repeat(size[..., None], 3, axis=2)})
        samplers: list[dict[str, Any]] = []
        channels: list[dict[str, Any]] = []

        def track(node: int, path: str, values: FloatArray, kind: str,
                  samplers: list[dict[str, Any]] = samplers,
                  channels: list[dict[str, Any]] = channels) -> None:
            samplers.append({"input": time_accessor, "output": buf.accessor(values, kind),
                             "interpolation": "LINEAR"})
            channels.append({"sampler": len(samplers) - 1, "target": {"node": node, "path": path}})

        changes_size = ~np.all(size == 1.0, axis=0)
        section = cross_section(motion, size)
        for i in range(n):
            track(i, "rotation", quats[:, i], "VEC4")
            if axes is not None and i in axis_nodes:
                track(i, "scale", axes[:, i] * np.asarray(sk.objects[i].scale)[None], "VEC3")
            parent = sk.parent_index[i]
            if i in moved or (parent >= 0 and changes_size[parent]):
                track(i, "translation", trans[:, i], "VEC3")
            if changes_size[i]:
                across = size[:, i] if section is None else section[:, i]
                track(box_node[i], "scale", np.stack([size[:, i], across, across], axis=1)
                      if keeps_volume[i] else np.repeat(size[:, i, None], 3, axis=1), "VEC3")
        animations.append({"name": label, "samplers": samplers, "channels": channels})
    doc: dict[str, Any] = {
        "asset": {"version": "2.0", "generator": "Emphasis Studio (engine.formats.gltf)"},
        "scene": 0,
        "scenes": [{"name": str(motion.source.get("name") or "motion"),
                    "nodes": [i for i, p in enumerate(sk.parent_index) if p < 0]}],
        "nodes": nodes,
        "materials": [{"name": "figure", "pbrMetallicRoughness": {
            "baseColorFactor": [0.8, 0.7, 0.55, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.8}}],
        "animations": animations,
        "accessors": buf.accessors,
        "bufferViews": buf.views,
        "buffers": [{"byteLength": len(buf.data)}],
        "extras": {"fps": motion.fps, "first_frame": float(q[0]),
                   "rotation_axes": list(AXES)},
    }
    if meshes:
        doc["meshes"] = meshes
    for nd in nodes:
        if not nd.get("children"):
            nd.pop("children", None)
    return doc, bytes(buf.data)


def glb_bytes(doc: dict[str, Any], binary: bytes | None) -> bytes:
    """A GLB container: 12-byte header, JSON chunk (space padded), BIN chunk (zero padded;
    none when ``binary`` is None).

    Raises
    ------
    BakeError
        For a number JSON cannot hold (infinity or NaN) in ``doc``.
    """
    try:
        text = json.dumps(doc, separators=(",", ":"), allow_nan=False).encode("utf-8")
    except ValueError:
        raise BakeError("a value JSON cannot hold (infinity or NaN); nothing was written") from None
    text += b" " * (-len(text) % 4)
    chunks = [struct.pack("<II", len(text), _CHUNK_JSON), text]
    if binary is not None:
        data = binary + b"\x00" * (-len(binary) % 4)
        chunks += [struct.pack("<II", len(data), _CHUNK_BIN), data]
    total = 12 + sum(len(c) for c in chunks)
    return b"".join([struct.pack("<III", _GLB_MAGIC, 2, total), *chunks])


def write_glb(result: EmphasisResult, frames: npt.ArrayLike, path: str | os.PathLike[str]) -> None:
    """Write ``result`` sampled at ``frames`` as a ``.glb`` file, atomically.

    Parameters
    ----------
    result
        From :func:`engine.method.emphasis.emphasize` (not modified).
    frames
        Strictly increasing frame times; they become the animations' times in seconds
        (``frame / fps``).
    path
        The ``.glb`` file (written through :func:`engine.formats.motion_json.write_atomic`).

    Raises
    ------
    BakeError
        For no frames (see :func:`gltf_document`).
    """
    payload = glb_bytes(*gltf_document(result, frames))

    def write(tmp: Path) -> None:
        tmp.write_bytes(payload)

    write_atomic(path, write)


def export_frames(result: EmphasisResult) -> FloatArray:
    """The frames an export samples: the capture's frames, else every whole frame of the keys.

    Parameters
    ----------
    result
        From :func:`engine.method.emphasis.emphasize`.

    Returns
    -------
    FloatArray
        At least one frame, strictly increasing; for a motion read from a glTF file, also
        its key times that lie off whole frames.

    Raises
    ------
    BakeError
        When the keys' range holds no whole frame, or more than
        :data:`engine.model.motion.MAX_BAKED_FRAMES` (:meth:`engine.model.motion.Motion.baked_frames`).
    """
    motion = result.motion
    if motion.capture is not None:
        return np.asarray(motion.capture.frames, dtype=np.float64)
    frames = motion.baked_frames()
    if motion.source.get("format") == "gltf":
        # A glTF file's keys off whole frames (times on no rate) are sampled at their own times
        # too, so that the export reproduces the file at every key.
        times = [c.times for c in (*motion.rotations.values(), *motion.translations.values())]
        if times:
            keys = np.concatenate(times)
            off = keys[keys != np.round(keys)]
            if off.size:
                frames = np.union1d(frames, off)
    return frames
