"""glTF export that gives the user's file back: the input ``.gltf``/``.glb`` with everything kept,
and the emphasised animation added beside the original (or replacing it).

What is written (see ``docs/bvh.md``, "Give the file back"):

- The input document unchanged (meshes, skins, materials, textures, images, cameras,
  nodes, scenes, extensions, extras, every animation) and its buffer bytes unchanged;
  one animation is added at the end, named ``"<name> (emphasised)"`` after the animation
  the motion was read from, or (``replace=True``) put in that animation's place with its
  name and extras.
- The new animation targets the nodes the motion's skeleton objects came from
  (``Motion.source["gltf"]["nodes"]``, written by :mod:`engine.formats.gltf_import`):
  ``rotation`` (unit quaternions of the emphasised local rotations), ``translation`` (the
  engine's offset plus translation, divided by the uniform scale the reader folded in,
  ``source["gltf"]["factor"]``), ``scale`` (the node's own scale, or its scale channel in
  the original animation with every axis, times ``emphasis / emphasis of the parent object``,
  an object's emphasis its size over its base scale (``Motion.base_scales``, the file's
  animated scale the sizes already carry): glTF scales a node's
  children with it, the engine keeps a child's own size and attaches it at the scaled far
  end, so the child's scale divides the parent's size out; a skinned mesh then stretches
  and squashes with the bone as the viewport draws the boxes). A channel is written where
  the original animation had one, or where the values differ from the node's rest value.
  Channels of the original animation that target anything else (morph weights, nodes
  outside the skeleton) are copied, sharing the original accessors. Volume-preserving
  objects are written with their uniform size (glTF cannot keep a non-uniform scale from
  reaching the children).
- Buffers: a ``.glb`` output's BIN chunk is buffer 0 (the input's BIN chunk, or the bytes
  of its buffer 0 wherever they were) with the new data appended, 4-byte aligned; a
  ``.gltf`` output of a ``.glb`` carries that as buffer 0's base64 data URI; a ``.gltf``
  output of a ``.gltf`` gets the new data as a new buffer with a base64 data URI. Buffers
  and images the input names by a relative URI stay as they are when the output is in the
  input's folder, and are embedded as data URIs otherwise (so the output never points at
  files that are not beside it). Chunks of unknown types in a ``.glb`` are not copied.
- LINEAR samplers at the exported frames' times (``frame / fps`` seconds); a channel the
  emphasis leaves alone (its rotation's emphasised angles equal to the unemphasised ones at
  every exported frame within :data:`UNCHANGED_DEGREES`, its scale's emphasis and its parent's
  1 within :data:`UNCHANGED_SCALE`, the translations when nothing changes) is the original
  animation's own sampler, sharing its accessors: CUBICSPLINE tangents and STEP holds kept.

Before anything is written, every value is checked as the reader would check it
(:func:`check_export_values`): finite, within float32, times at or after 0 and strictly
increasing once stored as float32, and the output within :data:`MAX_GLTF_BYTES`.
"""

from __future__ import annotations

import base64
import copy
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from engine.errors import BakeError, MotionFileError
from engine.formats.files import escaped, write_atomic
from engine.formats.gltf import (
    check_export_values,
    check_times,
    continuous_quaternions,
    export_frames,
    glb_bytes,
    quaternions_from_matrices,
)
from engine.formats.gltf_import import (
    MAX_GLTF_BYTES,
    GltfData,
    GltfFile,
    GltfNode,
    GltfPlaceError,
    GltfTrack,
    evaluate_track,
    gltf_nodes,
    read_gltf,
    read_track,
)
from engine.method.emphasis import EmphasisResult, sample
from engine.model.skeleton import local_rotations
from engine.types import FloatArray

#: Output suffixes the kept export writes.
KEPT_SUFFIXES = (".glb", ".gltf")
_FLOAT = 5126
#: A rotation whose emphasised angles are within this of the unemphasised ones at every
#: exported frame (degrees) is unchanged: the file's own sampler is written for it.
UNCHANGED_DEGREES = 1e-9
#: The same for a scale whose shape emphasis (and its parent's) is within this of 1.
UNCHANGED_SCALE = 1e-12
_IMAGE_TYPES = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".webp": "image/webp",
                ".ktx2": "image/ktx2"}


@dataclass(frozen=True)
class KeptExport:
    """What :func:`kept_gltf` made: the file's bytes, the new animation's name and index,
    whether it replaced the original, its frame and channel counts."""

    payload: bytes
    animation: str
    index: int
    replaced: bool
    frames: int
    channels: int


def gltf_origin(result: EmphasisResult) -> Mapping[str, Any] | None:
    """``Motion.source["gltf"]`` when the motion was read from a glTF file, else None."""
    source = result.motion.source
    origin = source.get("gltf") if source.get("format") == "gltf" else None
    if isinstance(origin, Mapping) and isinstance(origin.get("nodes"), Mapping):
        return origin
    return None


def kept_frames(result: EmphasisResult) -> FloatArray:
    """The frames a kept export samples: :func:`engine.formats.gltf.export_frames`, and for a
    keyframed (sparse) motion also every key time, so each key of the file is written exactly.

    Raises
    ------
    BakeError
        As :func:`~engine.formats.gltf.export_frames` when the keys hold no whole frame and
        no key either.
    """
    motion = result.motion
    if motion.capture is not None:
        return export_frames(result)
    times = [np.asarray(c.times, dtype=np.float64) for c in (*motion.rotations.values(),
                                                             *dict(motion.translations).values())]
    keys = np.unique(np.concatenate(times)) if times else np.zeros(0)
    try:
        whole = export_frames(result)
    except BakeError:
        if keys.size == 0:
            raise
        whole = np.zeros(0)
    return np.unique(np.concatenate([whole, keys]))


class _Appender:
    """Accessors and views appended to one buffer whose first ``len(data)`` bytes are kept."""

    def __init__(self, doc: dict[str, Any], buffer: int, data: bytearray) -> None:
        self.doc = doc
        self.buffer = buffer
        self.data = data

    def accessor(self, array: FloatArray, kind: str, bounds: bool = False) -> int:
        a = np.ascontiguousarray(array, dtype="<f4")
        while len(self.data) % 4:
            self.data.append(0)
        views = self.doc.setdefault("bufferViews", [])
        views.append({"buffer": self.buffer, "byteOffset": len(self.data), "byteLength": a.nbytes})
        self.data.extend(a.tobytes())
        entry: dict[str, Any] = {"bufferView": len(views) - 1, "componentType": _FLOAT,
                                 "count": int(a.shape[0]), "type": kind}
        if bounds:
            flat = a.reshape(a.shape[0], -1)
            entry["min"] = [float(x) for x in flat.min(axis=0)]
            entry["max"] = [float(x) for x in flat.max(axis=0)]
        accessors = self.doc.setdefault("accessors", [])
        accessors.append(entry)
        return len(accessors) - 1


def _data_uri(payload: bytes, mime: str = "application/octet-stream") -> str:
    return f"data:{mime};base64," + base64.b64encode(payload).decode("ascii")


def _same_folder(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a.parent if str(a.parent) else ".", b.parent if str(b.parent) else ".")
    except OSError:
        return False


def _embed_external(doc: dict[str, Any], data: GltfData, gltf: GltfFile) -> None:
    """Buffers and images named by a relative URI become data URIs (read with the reader's rules)."""
    for i, b in enumerate(doc.get("buffers", [])):
        uri = b.get("uri") if isinstance(b, dict) else None
        if isinstance(uri, str) and not uri.startswith("data:"):
            b["uri"] = _data_uri(data.buffer(i))
    for i, image in enumerate(doc.get("images", [])):
        uri = image.get("uri") if isinstance(image, dict) else None
        if isinstance(uri, str) and not uri.startswith("data:"):
            payload = data._external(uri, f"images[{i}].uri", 0)
            mime = image.get("mimeType") or _IMAGE_TYPES.get(Path(uri).suffix.lower(),
                                                             "application/octet-stream")
            image["uri"] = _data_uri(payload, str(mime))


def _original_tracks(doc: Mapping[str, Any], data: GltfData, index: int | None, skeleton: set[int]
                     ) -> tuple[dict[tuple[int, str], GltfTrack], list[dict[str, Any]],
                                dict[tuple[int, str], dict[str, Any]]]:
    """The chosen animation's tracks of skeleton nodes, its other channels (copied), and the
    samplers of those tracks (to copy where the emphasis leaves a channel alone)."""
    if index is None:
        return {}, [], {}
    ap = f"animations[{index}]"
    anim = doc["animations"][index]
    samplers = anim.get("samplers", [])
    tracks: dict[tuple[int, str], GltfTrack] = {}
    others: list[dict[str, Any]] = []
    kept: dict[tuple[int, str], dict[str, Any]] = {}
    for ch in anim.get("channels", []):
        target = ch.get("target", {})
        node, path = target.get("node"), target.get("path")
        sampler = samplers[ch["sampler"]]
        if node not in skeleton or path not in ("translation", "rotation", "scale"):
            others.append({"target": copy.deepcopy(target), "sampler": dict(sampler)})
            continue
        tracks[(int(node),
                str(path))] = read_track(data, sampler, f"{ap}.samplers[{ch['sampler']}]", str(path))
        kept[(int(node), str(path))] = dict(sampler)
    return tracks, others, kept


def _animation_index(doc: Mapping[str, Any], origin: Mapping[str, Any]) -> int | None:
    animations = doc.get("animations", [])
    if not animations:
        return None
    index = origin.get("animation_index")
    if isinstance(index, int) and 0 <= index < len(animations):
        return index
    name = origin.get("animation")
    for i, a in enumerate(animations):
        if a.get("name", f"animation {i}") == name:
            return i
    return 0


def _skeleton_nodes(result: EmphasisResult, origin: Mapping[str, Any], nodes: list[GltfNode],
                    label: str) -> list[int]:
    """The node index of every skeleton object, checked against the file's hierarchy."""
    sk = result.motion.skeleton
    mapping = origin["nodes"]
    parent = {c: i for i, n in enumerate(nodes) for c in n.children}
    out = []
    for o in sk.objects:
        j = mapping.get(o.name)
        if not isinstance(j, int) or not 0 <= j < len(nodes):
            raise BakeError(f"{label}: object {escaped(o.name)!r} has no node in the file; it no longer "
                            "matches the motion (export to .glb from the motion alone with --boxes)")
        out.append(j)
    for i, o in enumerate(sk.objects):
        p = sk.parent_index[i]
        want = out[p] if p >= 0 else None
        got = parent.get(out[i])
        if p >= 0 and got != want:
            raise BakeError(f"{label}: node {out[i]} ({escaped(o.name)!r}) is not a child of node {want} "
                            "in the file; it no longer matches the motion")
    return out


def kept_gltf(result: EmphasisResult, source: str | os.PathLike[str], output: str | os.PathLike[str],
              replace: bool = False, frames: npt.ArrayLike | None = None) -> KeptExport:
    """The glTF file ``source`` with the emphasised animation of ``result`` added (module docstring).

    Parameters
    ----------
    result
        From :func:`engine.method.emphasis.emphasize` of a motion read from ``source``
        (its ``source["gltf"]`` names the nodes); not modified.
    source
        The ``.gltf``/``.glb`` file the motion was read from.
    output
        Where the result will be written: its suffix (``.glb`` or ``.gltf``) picks the
        container, its folder whether relative URIs are kept. Nothing is written here.
    replace
        Put the animation in place of the one the motion was read from.
    frames
        Strictly increasing frames to sample, at or after 0 (default :func:`kept_frames`).

    Raises
    ------
    MotionFileError
        For a source that cannot be read (see :func:`engine.formats.gltf_import.read_gltf`).
    BakeError
        When the motion did not come from a glTF file or no longer matches its nodes, for a
        value the reader would refuse (:func:`~engine.formats.gltf.check_export_values`),
        a document nested too deeply to copy and write back, or an output larger than
        :data:`MAX_GLTF_BYTES`.
    """
    src, out_path = Path(source), Path(output)
    origin = gltf_origin(result)
    if origin is None:
        raise BakeError(f"{escaped(str(src))}: the motion was not read from a glTF file")
    suffix = out_path.suffix.lower()
    if suffix not in KEPT_SUFFIXES:
        raise BakeError(f"{escaped(str(out_path))}: a glTF output ends in .glb or .gltf")
    gltf = read_gltf(src)
    label = escaped(str(src))
    try:
        return _kept(result, gltf, out_path, suffix, origin, replace, frames, label)
    except GltfPlaceError as fail:
        raise MotionFileError(label, fail.place, fail.problem) from None
    except (KeyError, IndexError, TypeError, AttributeError):
        raise BakeError(f"{label}: the file changed since the motion was read from it; "
                        "read it again") from None
    except RecursionError:
        # The reader parses nesting the C parser allows; copying and writing it back recurse
        # in Python, which gives up sooner.
        raise BakeError(f"{label}: the document nests too deeply to be written back; nothing was "
                        "written (export --boxes writes the motion alone)") from None


def _kept(result: EmphasisResult, gltf: GltfFile, out_path: Path, suffix: str, origin: Mapping[str, Any],
          replace: bool, frames: npt.ArrayLike | None, label: str) -> KeptExport:
    doc: dict[str, Any] = copy.deepcopy(dict(gltf.document))
    data = GltfData(gltf)
    nodes = gltf_nodes(doc)
    motion = result.motion
    sk = motion.skeleton
    node_of = _skeleton_nodes(result, origin, nodes, label)
    in_skeleton = set(node_of)
    node_parent = {c: i for i, n in enumerate(nodes) for c in n.children}
    # The reader folds the uniform scales of a joint's skeleton ancestors into its offset and
    # translations and says by how much (source["gltf"]["factor"]); else its rule is applied here.
    factor: dict[int, float] = {}
    given = origin.get("factor")
    for i, j in enumerate(node_of):  # parents first
        p = node_parent.get(j)
        told = given.get(sk.objects[i].name) if isinstance(given, Mapping) else None
        if isinstance(told, (int, float)) and np.isfinite(told) and told > 0.0:
            factor[j] = float(told)
        else:
            factor[j] = factor[p] * float(nodes[p].scale[0]) if p is not None and p in in_skeleton else 1.0
    offsets = sk.offsets()
    for i, j in enumerate(node_of):
        expected = nodes[j].translation * factor[j]
        if not np.allclose(offsets[i], expected, rtol=1e-6, atol=1e-9):
            raise BakeError(f"{label}: node {j} ({escaped(sk.objects[i].name)!r}) is not where the motion "
                            "has it; the file no longer matches the motion")
    chosen = _animation_index(doc, origin)
    originals, others, original_samplers = _original_tracks(doc, data, chosen, in_skeleton)
    q = kept_frames(result) if frames is None else np.asarray(frames, dtype=np.float64).reshape(-1)
    seconds = check_times(q, motion.fps)
    s = sample(result, q)
    quats = continuous_quaternions(quaternions_from_matrices(local_rotations(sk, s.emphasised)))
    node_t = np.stack([(offsets[i] + s.translation[:, i]) / factor[j] for i, j in enumerate(node_of)], axis=1)
    # The shape emphasis alone: the sizes over the file's animated scales (Motion.base_scales,
    # which sampling multiplied in); the node's own scale (its channel, every axis as the file
    # has it) is written times the emphasis, over the parent's (glTF scales the children too).
    base = motion.base_scale_at(q)
    emphasis = np.asarray(s.size, dtype=np.float64) / (1.0 if base is None else base)
    parent_emphasis = np.ones_like(emphasis)
    for i, p in enumerate(sk.parent_index):
        if p >= 0:
            parent_emphasis[:, i] = emphasis[:, p]
    ratio = emphasis / parent_emphasis
    scales = []
    for i, j in enumerate(node_of):
        track = originals.get((j, "scale"))
        own = evaluate_track(track, seconds, False) if track is not None else np.repeat(nodes[j].scale[None],
                                                                                         q.size, axis=0)
        scales.append(own * ratio[:, i][:, None])
    node_s = np.stack(scales, axis=1)
    # Channels the emphasis leaves alone are written as the file's own samplers (tangents,
    # holds and key times kept): a rotation whose emphasised angles equal the unemphasised
    # ones at every exported frame, a scale whose emphasis and its parent's are 1, and the
    # translations when every rotation and size is unchanged (nothing moves a joint then).
    still_rotation = np.all(np.abs(np.asarray(s.emphasised) - np.asarray(s.original)) <= UNCHANGED_DEGREES,
                            axis=(0, 2))
    still_scale = np.all(np.abs(ratio - 1.0) <= UNCHANGED_SCALE, axis=0)
    still_everything = bool(still_rotation.all() and np.all(np.abs(emphasis - 1.0) <= UNCHANGED_SCALE))
    unchanged = {"rotation": still_rotation, "scale": still_scale,
                 "translation": np.full(len(node_of), still_everything)}
    names = list(sk.names)
    # The translations as a reader composes them with the ancestors' scales (the engine's own
    # values): a node translation within float32 can still overflow there.
    composed = np.stack([offsets[i] + s.translation[:, i] for i in range(len(node_of))], axis=1)
    check_export_values(names, q, {"rotation": quats, "translation": node_t, "scale": node_s,
                                   "translation times the parents' scale": composed})

    # Where the new data goes.
    out_glb = suffix == ".glb"
    buffers = doc.setdefault("buffers", [])
    has_bin = gltf.binary is not None and bool(buffers) and "uri" not in buffers[0]
    if not _same_folder(gltf.path, out_path):
        _embed_external(doc, data, gltf)
    if out_glb or has_bin:
        # Buffer 0 is (or becomes) the GLB BIN chunk, or for a .gltf output of a .glb its data
        # URI: its bytes kept, the new data appended.
        if not buffers:
            buffers.append({"byteLength": 0})
        kept = bytearray(data.buffer(0) if int(buffers[0].get("byteLength", 0)) else b"")
        buffers[0].pop("uri", None)
        target = 0
    else:
        kept = bytearray()
        buffers.append({"byteLength": 0})
        target = len(buffers) - 1
    appender = _Appender(doc, target, kept)
    time_accessor = appender.accessor(seconds, "SCALAR", bounds=True)
    samplers: list[dict[str, Any]] = []
    channels: list[dict[str, Any]] = []

    def add(node: int, path: str, values: FloatArray, kind: str) -> None:
        samplers.append({"input": time_accessor, "output": appender.accessor(values, kind),
                         "interpolation": "LINEAR"})
        channels.append({"sampler": len(samplers) - 1, "target": {"node": node, "path": path}})

    def keep(node: int, path: str) -> None:
        samplers.append(dict(original_samplers[(node, path)]))
        channels.append({"sampler": len(samplers) - 1, "target": {"node": node, "path": path}})

    for i, j in enumerate(node_of):
        rest = {"rotation": nodes[j].rotation, "translation": nodes[j].translation, "scale": nodes[j].scale}
        tracks = {"rotation": quats[:, i], "translation": node_t[:, i], "scale": node_s[:, i]}
        for path, values in tracks.items():
            if path == "rotation":
                moves = np.abs(np.abs(values @ rest[path]) - 1.0).max() > 1e-12
            else:
                moves = not np.allclose(values, rest[path][None], rtol=1e-7, atol=1e-12)
            if (j, path) not in originals and not moves:
                continue
            if (j, path) in original_samplers and unchanged[path][i]:
                keep(j, path)
                continue
            if "matrix" in doc["nodes"][j]:
                # An animated node must use TRS: the same transform, decomposed as the reader does.
                del doc["nodes"][j]["matrix"]
                doc["nodes"][j].update({"translation": [float(x) for x in nodes[j].translation],
                                        "rotation": [float(x) for x in nodes[j].rotation],
                                        "scale": [float(x) for x in nodes[j].scale]})
            add(j, path, values, "VEC4" if path == "rotation" else "VEC3")
    if not channels:  # an animation needs a channel: the first object's rotation
        add(node_of[0], "rotation", quats[:, 0], "VEC4")
    for other in others:
        samplers.append(other["sampler"])
        channels.append({"sampler": len(samplers) - 1, "target": other["target"]})
    buffers[target]["byteLength"] = len(kept)
    animations = doc.setdefault("animations", [])
    if chosen is None:
        name, index = "emphasised", len(animations)
        animations.append({"name": name, "samplers": samplers, "channels": channels})
    else:
        old = animations[chosen]
        base_name = old.get("name") if isinstance(old.get("name"), str) and old.get("name") else \
            f"animation {chosen}"
        if replace:
            name, index = base_name, chosen
            new = {k: v for k, v in old.items() if k not in ("samplers", "channels")}
            new.update({"samplers": samplers, "channels": channels})
            animations[chosen] = new
        else:
            name, index = f"{base_name} (emphasised)", len(animations)
            animations.append({"name": name, "samplers": samplers, "channels": channels})
    binary: bytes | None = None
    if out_glb:
        binary = bytes(kept)
    else:
        buffers[target]["uri"] = _data_uri(bytes(kept))
    try:
        if out_glb:
            payload = glb_bytes(doc, binary)
        else:
            payload = json.dumps(doc, separators=(",", ":"), allow_nan=False).encode("utf-8")
    except ValueError:
        raise BakeError(f"{label}: the file holds a number JSON cannot write (beyond float range); "
                        "nothing was written") from None
    if len(payload) > MAX_GLTF_BYTES:
        raise BakeError(f"{escaped(str(out_path))}: the output would be {len(payload):,} bytes, more than "
                        f"the {MAX_GLTF_BYTES:,} a glTF reader here accepts; nothing was written")
    return KeptExport(payload, name, index, replace and chosen is not None, int(q.size), len(channels))


def write_kept_gltf(result: EmphasisResult, source: str | os.PathLike[str], path: str | os.PathLike[str],
                    replace: bool = False, frames: npt.ArrayLike | None = None) -> KeptExport:
    """Write :func:`kept_gltf` to ``path`` atomically (the old file kept on any error).

    Raises
    ------
    MotionFileError, BakeError
        As :func:`kept_gltf`, before anything is written.
    OutputError
        When ``path`` is ``source`` (or not a regular file), see
        :func:`engine.formats.files.write_atomic`.
    OSError
        When the file cannot be written.
    """
    made = kept_gltf(result, source, path, replace, frames)

    def write(tmp: Path) -> None:
        tmp.write_bytes(made.payload)

    write_atomic(path, write, [source])
    return made


__all__ = ["KEPT_SUFFIXES", "KeptExport", "gltf_origin", "kept_frames", "kept_gltf", "write_kept_gltf"]
