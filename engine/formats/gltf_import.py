"""glTF 2.0 import (``.gltf`` with external or embedded buffers, and ``.glb``) as a :class:`Motion`.

What becomes what (see ``docs/bvh.md``, "Bring your glTF"):

- **Skeleton.** With skins, every skin's joints and their ancestors (an armature's
  own node is one: its transform is part of every joint's); without one, every node of
  the scene except leaves that only carry a mesh, camera or light and are not animated
  in rotation or translation (the boxes :mod:`engine.formats.gltf` writes, a
  character's mesh). Offsets are the nodes' rest translations, times the uniform
  scales of their ancestors; segments run to the first child. Object names are the
  node names (``node<i>`` when unnamed, ``.2``, ``.3``... appended to repeats).
- **Scales** (:func:`_scales`). Within :data:`SCALE_TOLERANCE` of uniform, or of
  constant over time, a scale is read as such (one note); a static non-uniform scale
  is the object's rest scale (:attr:`SkeletonObject.scale`); an animated scale that
  moves is its uniform part over time, as :attr:`Motion.base_scales` (the product down
  the tree, as glTF composes it), which sampling multiplies into the sizes; where it
  differs between axes, the rest (the scale over that uniform part) is carried through as
  :attr:`Motion.axis_scales`, applied per axis by forward kinematics.
- **Rotations.** A joint's Euler channels are its whole local rotation: the
  animated quaternion where the animation has one, else the node's rest rotation
  as a one-key channel, so that zero emphasis reproduces the file. Quaternions
  (LINEAR, STEP or CUBICSPLINE samplers) become Euler triples in the chosen order
  (``"auto"``: ``ZYX``, Blender's ``XYZ`` Euler, per joint re-expressed in the order
  farthest from gimbal lock when it nears lock), made continuous with
  :func:`engine.capture.euler.continuous_euler_many`.
- **Translations.** Kept on every joint that has a translation channel (value minus
  rest offset, as the engine adds channels to offsets).
- **Sparse or dense.** When every rotation and translation sampler has a key at
  every frame of the animation (what exporters write when they resample; constant
  channels written as two keys aside), the file is capture: its frames go through
  :func:`engine.capture.keying.key_capture` like a BVH file's (key poses by default,
  the dense data kept as the motion's capture). A CUBICSPLINE sampler otherwise makes
  the curves sampled at every whole frame, keyed the same way (the engine keeps no
  tangents). Otherwise the samplers' keys stay the keys (STEP keys hold: per-key
  constant interpolation).
- **Frame rate.** ``extras.fps`` of the document when there (this project's export
  writes it), else the rate that puts every key time within :data:`FRAME_TOLERANCE`
  of a whole frame (:func:`_infer_fps`); on no rate, keys at their own times at 24 fps.
- **Notes.** What is read differently from the file's literal values is said in
  ``source["notes"]`` (:func:`engine.formats.io.reading_notes`), one line each.
- **Confinement.** External buffers only from regular files in the glTF file's own
  folder (:func:`engine.formats.files.confined_file`).

Every problem is one :class:`~engine.errors.MotionFileError` naming the file and the
JSON path (``animations[0].samplers[2].output``). Buffers, accessors and views are
checked against the bytes actually there before anything is read or allocated.
"""

from __future__ import annotations

import base64
import binascii
import json
import math
import os
import struct
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from engine.capture.euler import continuous_euler_many, euler_from_matrices, orders_farthest_from_lock
from engine.capture.key_extraction import DEFAULT_CAPTURE_KEYS, KeySpec, parse_keys_mode
from engine.capture.keying import key_capture
from engine.errors import EmphasisError, MotionFileError, quoted
from engine.formats.files import check_input, confined_file, escaped, read_input_bytes
from engine.formats.gltf import FLOAT32_MAX, quaternions_from_matrices
from engine.model.curves import CONSTANT, LINEAR, Channel
from engine.model.loops import keys_loop
from engine.model.motion import ChannelKey, Motion
from engine.model.skeleton import AXES, ROTATION_ORDERS, Segment, Skeleton, SkeletonObject, find_cycle
from engine.types import FloatArray

#: Largest ``.gltf``/``.glb`` file, and largest external buffer, read (bytes).
MAX_GLTF_BYTES = 256 * 2**20
#: Rotation orders :func:`load_gltf` accepts: one of the engine's, or ``"auto"``.
GLTF_ORDERS: tuple[str, ...] = ("auto", *ROTATION_ORDERS)
#: The order ``"auto"`` starts from: Blender's ``XYZ`` Euler (``R = Rz @ Ry @ Rx``).
AUTO_ORDER = "ZYX"
#: Frame rate when the file gives none and no common rate fits its key times.
DEFAULT_FPS = 24.0
#: Rates tried, smallest first, to put every key time on a whole frame.
CANDIDATE_FPS = (12.0, 15.0, 23.976, 24.0, 25.0, 29.97, 30.0, 37.5, 48.0, 50.0, 59.94, 60.0, 72.0, 90.0,
                 100.0, 120.0, 144.0, 180.0, 240.0)
#: A key time within this many frames of a whole frame is on it: float32 times carry
#: jitter of a few thousandths of a frame (1.4e-3 at 37.5 fps seen in real files).
FRAME_TOLERANCE = 0.01
#: Relative tolerance within which a scale counts as uniform, and an animated scale as
#: constant: exporters write float32 noise up to about 6e-5.
SCALE_TOLERANCE = 1e-4
#: Scales outside this range are refused (products down a tree would overflow).
SCALE_RANGE = (1e-6, 1e6)
#: A quaternion whose norm is farther than this from 1 is refused (float components).
UNIT_TOLERANCE = 1e-3
#: The same for normalized integer components (an 8-bit component is good to 1/127).
UNIT_TOLERANCE_INTEGER = 2e-2
#: Largest count of frames a dense file is sampled at.
MAX_FRAMES = 1_000_000

#: Limits on the document's counts, checked when the file is read (:func:`read_gltf`),
#: before any per-node or per-channel work: a file beyond one is refused in one line.
#: Real characters have tens to a few thousand nodes; these leave a wide margin and bound
#: the work and memory of a hostile file (docs/cli.md, "Inputs, outputs and limits").
MAX_NODES = 16_384
#: Animations in one file (each is listed by name; one is read).
MAX_ANIMATIONS = 1_024
#: Channels, and samplers, in one animation: a rotation, translation and scale per node.
MAX_CHANNELS = 4 * MAX_NODES
#: Accessors and buffer views in one file (two accessors per sampler, with margin).
MAX_ACCESSORS = 4 * MAX_CHANNELS
#: Buffers (each may be an external file or a data URI), skins, scenes, meshes in one file.
MAX_BUFFERS = 1_024
#: JSON objects (``{...}``) in the whole document, counted while it parses: an empty
#: object costs 72 bytes of memory for 3 bytes of text, so past this the parse stops.
MAX_JSON_OBJECTS = 1_048_576
#: The count limits, by the document's array (top level, then per animation and skin).
COUNT_LIMITS: Mapping[str, int] = {
    "nodes": MAX_NODES, "animations": MAX_ANIMATIONS, "accessors": MAX_ACCESSORS,
    "bufferViews": MAX_ACCESSORS, "buffers": MAX_BUFFERS, "skins": MAX_BUFFERS, "scenes": MAX_BUFFERS,
    "meshes": MAX_NODES, "images": MAX_BUFFERS, "textures": MAX_BUFFERS, "materials": MAX_NODES,
}

_GLB_MAGIC = 0x46546C67
_CHUNK_JSON = 0x4E4F534A
_CHUNK_BIN = 0x004E4942
_COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
# componentType -> (numpy dtype, divisor for normalized values)
_COMPONENT_TYPES: dict[int, tuple[str, float]] = {
    5120: ("<i1", 127.0), 5121: ("<u1", 255.0), 5122: ("<i2", 32767.0), 5123: ("<u2", 65535.0),
    5125: ("<u4", 4294967295.0), 5126: ("<f4", 1.0),
}
_FLOAT = 5126
_INTERPOLATIONS = ("LINEAR", "STEP", "CUBICSPLINE")


class GltfPlaceError(Exception):
    """A problem at a JSON path; turned into a MotionFileError naming the file."""

    def __init__(self, place: str, problem: str) -> None:
        super().__init__(problem)
        self.place = place
        self.problem = problem


@dataclass(frozen=True)
class GltfFile:
    """A parsed glTF document and the bytes it may read.

    ``document`` is the JSON; ``path`` the file (relative buffer URIs resolve beside
    it); ``binary`` the GLB's BIN chunk (``None`` for ``.gltf`` or a GLB without one).
    """

    path: Path
    document: Mapping[str, Any]
    binary: bytes | None


# ---------------------------------------------------------------------------
# Small checkers


def _is_int(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _obj(value: object, place: str) -> Mapping[str, Any]:
    if not isinstance(value, dict):
        raise GltfPlaceError(place, f"expected an object, got {quoted(value)}")
    return value


def _list(doc: Mapping[str, Any], key: str, place: str) -> list[Any]:
    value = doc.get(key, [])
    if not isinstance(value, list):
        raise GltfPlaceError(f"{place}{key}" if place else key, f"expected an array, got {quoted(value)}")
    return value


def _index(value: object, place: str, count: int, what: str) -> int:
    if not _is_int(value):
        raise GltfPlaceError(place, f"expected the index of a {what}, got {quoted(value)}")
    assert isinstance(value, int)
    if not 0 <= value < count:
        raise GltfPlaceError(place, f"no {what} {value}: the file has {count}")
    return value


def _count(value: object, place: str, minimum: int = 0) -> int:
    if not _is_int(value) or value < minimum:  # type: ignore[operator]
        raise GltfPlaceError(place, f"expected an integer >= {minimum}, got {quoted(value)}")
    assert isinstance(value, int)
    return value


def checked_numbers(value: object, place: str, size: int) -> FloatArray:
    """``value`` as a float array if it is a list of ``size`` finite numbers; raises
    :class:`GltfPlaceError` at ``place`` otherwise."""
    if (not isinstance(value, list) or len(value) != size
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in value)):
        raise GltfPlaceError(place, f"expected {size} numbers, got {quoted(value)}")
    out = np.asarray(value, dtype=np.float64)
    if not np.all(np.isfinite(out)):
        raise GltfPlaceError(place, "values must be finite numbers")
    return out


# ---------------------------------------------------------------------------
# Reading the container


def _reject_constant(name: str) -> None:
    raise ValueError(f"{name} is not a JSON number")


class _TooManyObjectsError(Exception):
    """Raised from the JSON parser past :data:`MAX_JSON_OBJECTS` objects."""


def _parse_json(text: bytes, place: str) -> Mapping[str, Any]:
    objects = 0

    def counted(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        # Counted as the parser makes them, so a file of millions of empty objects stops
        # early instead of reaching memory 24 times its size.
        nonlocal objects
        objects += 1
        if objects > MAX_JSON_OBJECTS:
            raise _TooManyObjectsError
        return dict(pairs)

    try:
        doc = json.loads(text.decode("utf-8"), parse_constant=_reject_constant, object_pairs_hook=counted)
    except _TooManyObjectsError:
        raise GltfPlaceError(place or "(document)", f"more than {MAX_JSON_OBJECTS:,} JSON objects; "
                          "not read (a glTF file's limits are in docs/cli.md)") from None
    except UnicodeDecodeError as exc:
        raise GltfPlaceError(place, f"the JSON is not UTF-8 (byte {exc.start})") from None
    except RecursionError:
        raise GltfPlaceError(place, "the JSON nests too deeply") from None
    except ValueError as exc:
        raise GltfPlaceError(place, f"not valid JSON: {exc}") from None
    return _obj(doc, place or "(document)")


def _split_glb(data: bytes) -> tuple[Mapping[str, Any], bytes | None]:
    if len(data) < 20:
        raise GltfPlaceError("(GLB header)", f"a GLB file has a 12-byte header and a JSON chunk; this one is "
                    f"{len(data)} bytes")
    _, version, length = struct.unpack_from("<III", data, 0)
    if version != 2:
        raise GltfPlaceError("(GLB header)", f"GLB version {version}; this reader reads version 2")
    if length != len(data):
        raise GltfPlaceError("(GLB header)",
            f"the header declares {length:,} bytes but the file holds {len(data):,}")
    chunk_len, chunk_type = struct.unpack_from("<II", data, 12)
    if chunk_type != _CHUNK_JSON:
        raise GltfPlaceError("(GLB JSON chunk)", "the first chunk is not JSON")
    if 20 + chunk_len > len(data):
        raise GltfPlaceError("(GLB JSON chunk)", f"the chunk declares {chunk_len:,} bytes but only "
                    f"{len(data) - 20:,} follow")
    if chunk_len % 4:
        raise GltfPlaceError("(GLB JSON chunk)", f"the chunk's length {chunk_len:,} is not a multiple of 4 "
                          "(GLB chunks are 4-byte aligned)")
    doc = _parse_json(data[20:20 + chunk_len], "(GLB JSON chunk)")
    at = 20 + chunk_len
    binary: bytes | None = None
    first = True
    # After the JSON: at most one BIN chunk, right after it; chunks of other types are skipped
    # (glTF 2.0, GLB format); nothing may follow the last chunk.
    while at < len(data):
        if at + 8 > len(data):
            raise GltfPlaceError("(GLB)", f"{len(data) - at} trailing bytes after the last chunk")
        next_len, next_type = struct.unpack_from("<II", data, at)
        if at + 8 + next_len > len(data):
            raise GltfPlaceError("(GLB BIN chunk)" if next_type == _CHUNK_BIN else "(GLB chunk)",
                              f"the chunk declares {next_len:,} bytes but only {len(data) - at - 8:,} follow")
        if next_len % 4:
            raise GltfPlaceError("(GLB BIN chunk)" if next_type == _CHUNK_BIN else "(GLB chunk)",
                              f"the chunk's length {next_len:,} is not a multiple of 4 "
                              "(GLB chunks are 4-byte aligned)")
        if next_type == _CHUNK_JSON:
            raise GltfPlaceError("(GLB chunk)", "a second JSON chunk")
        if next_type == _CHUNK_BIN:
            if binary is not None:
                raise GltfPlaceError("(GLB BIN chunk)", "a second BIN chunk (a GLB file holds at most one)")
            if not first:
                raise GltfPlaceError("(GLB BIN chunk)", "the BIN chunk must come right after the JSON chunk")
            binary = data[at + 8:at + 8 + next_len]
        first = False
        at += 8 + next_len
    return doc, binary


def _over(items: object, limit: int, place: str, what: str) -> None:
    if isinstance(items, list) and len(items) > limit:
        raise GltfPlaceError(place, f"{len(items):,} {what}; at most {limit:,} are read "
                          "(a glTF file's limits are in docs/cli.md)")


def _check_counts(doc: Mapping[str, Any]) -> None:
    """Refuse a document beyond :data:`COUNT_LIMITS` before any per-node work: only list
    lengths are looked at (and each node's children count, once the nodes are within limit)."""
    for key, limit in COUNT_LIMITS.items():
        _over(doc.get(key), limit, key, key)
    animations = doc.get("animations")
    for i, a in enumerate(animations if isinstance(animations, list) else []):
        if isinstance(a, dict):
            for key in ("channels", "samplers"):
                _over(a.get(key), MAX_CHANNELS, f"animations[{i}].{key}", key)
    skins = doc.get("skins")
    for i, skin in enumerate(skins if isinstance(skins, list) else []):
        if isinstance(skin, dict):
            _over(skin.get("joints"), MAX_NODES, f"skins[{i}].joints", "joints")
    nodes = doc.get("nodes")
    if isinstance(nodes, list):
        # Each node has at most one parent: more children in all than nodes is a broken tree,
        # refused before the children are checked one by one.
        named = sum(len(n["children"]) for n in nodes
                    if isinstance(n, dict) and isinstance(n.get("children"), list))
        if named > len(nodes):
            raise GltfPlaceError("nodes",
                                 f"the nodes' children lists name {named:,} children but the file has "
                              f"{len(nodes):,} nodes; each node has at most one parent")


def read_gltf(path: str | os.PathLike[str]) -> GltfFile:
    """Read a ``.gltf`` or ``.glb`` file's document (buffers are read when used).

    Parameters
    ----------
    path
        The file; at most :data:`MAX_GLTF_BYTES` bytes.

    Returns
    -------
    GltfFile
        The document, and the GLB's BIN chunk.

    Raises
    ------
    MotionFileError
        For a file that cannot be read, a malformed GLB container, JSON that does not
        parse or a glTF version other than 2.
    """
    p = Path(path)
    # Read up to the size found (a reader given the whole limit would reserve all of it).
    data = read_input_bytes(p, check_input(p, MAX_GLTF_BYTES).st_size + 1)
    try:
        if data[:4] == struct.pack("<I", _GLB_MAGIC):
            doc, binary = _split_glb(data)
        else:
            doc, binary = _parse_json(data, ""), None
        asset = _obj(doc.get("asset"), "asset")
        version = asset.get("version")
        if not isinstance(version, str) or not version.startswith("2."):
            raise GltfPlaceError("asset.version", f"glTF version {quoted(version)}; this reader reads 2.x")
        _check_counts(doc)
    except GltfPlaceError as fail:
        raise MotionFileError(escaped(str(p)), fail.place, fail.problem) from None
    return GltfFile(p, doc, binary)


# ---------------------------------------------------------------------------
# Buffers and accessors


class GltfData:
    """Lazily loaded buffers and checked accessors of one document."""

    def __init__(self, gltf: GltfFile) -> None:
        self.gltf = gltf
        self.doc = gltf.document
        self.buffers = _list(self.doc, "buffers", "")
        self.views = _list(self.doc, "bufferViews", "")
        self.accessors = _list(self.doc, "accessors", "")
        self._loaded: dict[int, bytes] = {}

    def buffer(self, index: int) -> bytes:
        if index in self._loaded:
            return self._loaded[index]
        place = f"buffers[{index}]"
        b = _obj(self.buffers[index], place)
        length = _count(b.get("byteLength"), f"{place}.byteLength", 1)
        uri = b.get("uri")
        if uri is None:
            if self.gltf.binary is None:
                raise GltfPlaceError(place, "the buffer has no uri and the file has no GLB BIN chunk")
            if index != 0:
                raise GltfPlaceError(place, "only buffers[0] may be the GLB BIN chunk (no uri)")
            data = self.gltf.binary
            where = "the GLB BIN chunk holds"
        elif not isinstance(uri, str):
            raise GltfPlaceError(f"{place}.uri", f"expected a string, got {quoted(uri)}")
        elif uri.startswith("data:"):
            head, sep, payload = uri.partition(",")
            if not sep or not head.endswith(";base64"):
                raise GltfPlaceError(f"{place}.uri",
                                     "a data URI must be base64 encoded (data:...;base64,...)")
            if len(payload) // 4 * 3 < length - 2:
                raise GltfPlaceError(f"{place}.byteLength",
                                     f"declares {length:,} bytes but the data URI holds "
                            f"about {len(payload) // 4 * 3:,}")
            try:
                data = base64.b64decode(payload, validate=True)
            except (binascii.Error, ValueError):
                raise GltfPlaceError(f"{place}.uri", "the data URI is not valid base64") from None
            where = "the data URI holds"
        else:
            data = self._external(uri, f"{place}.uri", length)
            where = "its file holds"
        if len(data) < length:
            raise GltfPlaceError(f"{place}.byteLength",
                                 f"declares {length:,} bytes but {where} {len(data):,}")
        out = data[:length] if len(data) > length else data
        self._loaded[index] = out
        return out

    def _external(self, uri: str, place: str, length: int) -> bytes:
        # Confined to the glTF file's own folder (engine.formats.files.confined_file): a refused
        # file is never opened, so no error can quote its bytes.
        try:
            target = confined_file(self.gltf.path, uri)
        except EmphasisError as exc:
            raise GltfPlaceError(place, f"buffer file {exc}") from None
        shown = quoted(escaped(uri))
        try:
            st = check_input(target, MAX_GLTF_BYTES)
        except MotionFileError as exc:
            raise GltfPlaceError(place, f"buffer file {shown}: {exc.problem}") from None
        if st.st_size < length:
            raise GltfPlaceError(place.removesuffix(".uri") + ".byteLength",
                        f"declares {length:,} bytes but buffer file {shown} holds {st.st_size:,}")
        try:
            return read_input_bytes(target, st.st_size + 1)
        except MotionFileError as exc:
            raise GltfPlaceError(place, f"buffer file {shown}: {exc.problem}") from None

    def read(self, index: object, place: str, types: Sequence[str], components: Sequence[int],
             count: int | None = None) -> FloatArray:
        """Accessor ``index`` as ``(count, n)`` float64, normalized integers divided out."""
        i = _index(index, place, len(self.accessors), "accessor")
        ap = f"accessors[{i}]"
        a = _obj(self.accessors[i], ap)
        kind = a.get("type")
        if kind not in types:
            raise GltfPlaceError(f"{ap}.type", f"{place} needs an accessor of type {' or '.join(types)}, "
                        f"got {quoted(kind)}")
        comp = a.get("componentType")
        if comp not in components:
            names = {5120: "BYTE", 5121: "UNSIGNED_BYTE", 5122: "SHORT", 5123: "UNSIGNED_SHORT",
                     5125: "UNSIGNED_INT", 5126: "FLOAT"}
            raise GltfPlaceError(f"{ap}.componentType",
                f"{place} needs {' or '.join(names[c] for c in components)} "
                        f"components, got {quoted(comp)}")
        assert isinstance(comp, int) and isinstance(kind, str)
        normalized = a.get("normalized", False)
        if comp != _FLOAT and normalized is not True:
            raise GltfPlaceError(f"{ap}.normalized", "integer components must be normalized here")
        n = _count(a.get("count"), f"{ap}.count", 1)
        if count is not None and n != count:
            raise GltfPlaceError(f"{ap}.count", f"{place} needs {count} elements, the accessor has {n}")
        dtype, divisor = _COMPONENT_TYPES[comp]
        ncomp = _COMPONENTS[kind]
        if a.get("bufferView") is None:
            # glTF 2.0 3.6.2: no bufferView means zeros (with a sparse part, its base).
            if "sparse" not in a:
                raise GltfPlaceError(f"{ap}.bufferView",
                    "the accessor has no bufferView and no sparse values (all zeros); not supported here")
            if n > MAX_FRAMES:
                raise GltfPlaceError(f"{ap}.count", f"{n:,} elements without a bufferView; at most "
                            f"{MAX_FRAMES:,} are read")
            out = np.zeros((n, ncomp))
        else:
            out = self._view_elements(a.get("bufferView"), ap, dtype, ncomp, n, a.get("byteOffset", 0))
        if "sparse" in a:
            self._apply_sparse(_obj(a["sparse"], f"{ap}.sparse"), f"{ap}.sparse", out, dtype)
        if comp != _FLOAT:
            out = np.maximum(out / divisor, -1.0)
        if not np.all(np.isfinite(out)):
            bad = int(np.flatnonzero(~np.all(np.isfinite(out), axis=1))[0])
            raise GltfPlaceError(ap, f"element {bad} is not a finite number (NaN or infinity)")
        return out

    def _view_elements(self, view_index: object, ap: str, dtype: str, ncomp: int, n: int,
                       byte_offset: object, packed: bool = False) -> FloatArray:
        """``n`` elements of ``ncomp`` components from a bufferView, checked against its bytes, as float64.

        ``packed``: tightly packed whatever the view's stride (a sparse part's indices and values).
        """
        v = _index(view_index, f"{ap}.bufferView", len(self.views), "bufferView")
        vp = f"bufferViews[{v}]"
        view = _obj(self.views[v], vp)
        b = _index(view.get("buffer"), f"{vp}.buffer", len(self.buffers), "buffer")
        v_offset = _count(view.get("byteOffset", 0), f"{vp}.byteOffset")
        v_length = _count(view.get("byteLength"), f"{vp}.byteLength", 1)
        size = np.dtype(dtype).itemsize
        element = size * ncomp
        stride = None if packed else view.get("byteStride")
        if stride is None:
            stride = element
        elif not _is_int(stride) or not 4 <= stride <= 252 or stride % 4 or stride < element:
            raise GltfPlaceError(f"{vp}.byteStride", f"expected a multiple of 4 in [{max(4, element)}, 252], "
                        f"got {quoted(stride)}")
        a_offset = _count(byte_offset, f"{ap}.byteOffset")
        if a_offset % size or (v_offset + a_offset) % size:
            raise GltfPlaceError(f"{ap}.byteOffset", f"must be a multiple of the component size {size}")
        need = a_offset + stride * (n - 1) + element
        if need > v_length:
            raise GltfPlaceError(f"{ap}.count", f"{n:,} elements need {need:,} bytes of bufferView {v}, "
                        f"which has {v_length:,}")
        declared = _count(_obj(self.buffers[b], f"buffers[{b}]").get("byteLength"),
                          f"buffers[{b}].byteLength", 1)
        if v_offset + v_length > declared:
            raise GltfPlaceError(f"{vp}.byteLength",
                                 f"the view ends at byte {v_offset + v_length:,}, past the "
                        f"{declared:,} bytes of buffer {b}")
        data = self.buffer(b)
        raw = np.ndarray((n, ncomp), dtype=dtype, buffer=data, offset=v_offset + a_offset,
                         strides=(stride, size))
        with np.errstate(invalid="ignore"):
            # A signalling NaN warns as it is widened; every value is checked for finiteness next.
            return raw.astype(np.float64)

    def _apply_sparse(self, sparse: Mapping[str, Any], sp: str, out: FloatArray, dtype: str) -> None:
        """Write a sparse accessor's substituted elements into ``out`` (glTF 2.0 3.6.2.3)."""
        k = _count(sparse.get("count"), f"{sp}.count", 1)
        if k > out.shape[0]:
            raise GltfPlaceError(f"{sp}.count",
                                 f"{k:,} sparse elements but the accessor has {out.shape[0]:,}")
        ind = _obj(sparse.get("indices"), f"{sp}.indices")
        index_types = {5121: "<u1", 5123: "<u2", 5125: "<u4"}
        ctype = ind.get("componentType")
        if ctype not in index_types:
            raise GltfPlaceError(f"{sp}.indices.componentType",
                f"expected UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT, got {quoted(ctype)}")
        indices = self._view_elements(ind.get("bufferView"), f"{sp}.indices", index_types[ctype], 1, k,
                                      ind.get("byteOffset", 0), packed=True)[:, 0].astype(np.int64)
        if np.any(np.diff(indices) <= 0):
            raise GltfPlaceError(f"{sp}.indices", "sparse indices must increase strictly")
        if indices[-1] >= out.shape[0]:
            raise GltfPlaceError(f"{sp}.indices", f"index {int(indices[-1]):,} is past the accessor's "
                        f"{out.shape[0]:,} elements")
        vals = _obj(sparse.get("values"), f"{sp}.values")
        out[indices] = self._view_elements(vals.get("bufferView"), f"{sp}.values", dtype, out.shape[1], k,
                                           vals.get("byteOffset", 0), packed=True)



# ---------------------------------------------------------------------------
# Nodes


@dataclass(frozen=True)
class GltfNode:
    """One checked glTF node: its unique name, rest transform, children and whether it carries
    a mesh, camera or light."""

    name: str
    translation: FloatArray
    rotation: FloatArray  # (x, y, z, w)
    scale: FloatArray
    children: tuple[int, ...]
    attachment: bool  # carries a mesh, camera or light


def quaternion_matrices(q: npt.ArrayLike) -> FloatArray:
    """Rotation matrices ``(..., 3, 3)`` of unit quaternions ``(..., 4)`` as (x, y, z, w)."""
    a = np.asarray(q, dtype=np.float64)
    x, y, z, w = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=-1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=-1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=-1),
    ], axis=-2)


def _unit(q: FloatArray, place: str, tolerance: float) -> FloatArray:
    norm = np.linalg.norm(q, axis=-1)
    bad = np.flatnonzero(np.abs(norm - 1.0) > tolerance)
    if bad.size:
        k = int(bad[0])
        raise GltfPlaceError(place,
                             f"quaternion {k} has norm {norm.reshape(-1)[k]:.6g}; rotations must be unit "
                    "quaternions")
    return np.asarray(q / norm[..., None])


def _matrix_trs(m: FloatArray, place: str) -> tuple[FloatArray, FloatArray, FloatArray]:
    mat = m.reshape(4, 4).T  # column-major in the file
    if not np.allclose(mat[3], [0.0, 0.0, 0.0, 1.0], atol=1e-9):
        raise GltfPlaceError(place, "the matrix is not affine (its last row is not 0 0 0 1)")
    linear = mat[:3, :3]
    scale = np.linalg.norm(linear, axis=0)
    if np.any(scale < 1e-12):
        raise GltfPlaceError(place, "the matrix has a zero scale")
    rot = linear / scale
    if np.linalg.det(rot) < 0.0:
        raise GltfPlaceError(place, "the matrix mirrors (negative determinant); not supported")
    if not np.allclose(rot.T @ rot, np.eye(3), atol=1e-5):
        raise GltfPlaceError(place, "the matrix shears; only translation, rotation and scale are supported")
    return mat[:3, 3].copy(), quaternions_from_matrices(rot), scale


def _constant(values: list[float]) -> FloatArray:
    out = np.array(values, dtype=np.float64)
    out.flags.writeable = False
    return out


_ZERO_TRANSLATION = _constant([0.0, 0.0, 0.0])
_IDENTITY_ROTATION = _constant([0.0, 0.0, 0.0, 1.0])
_UNIT_SCALE = _constant([1.0, 1.0, 1.0])


class UniqueNames:
    """Names made unique as they come: a repeat of ``base`` becomes ``base.2``, ``base.3``...
    (skipping names already taken), in work linear in the names: each base keeps the next
    suffix to try, so a thousand repeats of one name do not re-walk the suffixes already
    given (which was quadratic: 16,000 nodes of one name took 25 s).

    ``checks`` counts the membership tests made (what the bounded-work test counts).
    """

    def __init__(self) -> None:
        self.taken: set[str] = set()
        self.next_suffix: dict[str, int] = {}
        self.checks = 0

    def take(self, base: str) -> str:
        """``base``, or ``base.K`` with the smallest ``K >= 2`` not yet taken by this base."""
        unique = base
        k = self.next_suffix.get(base, 2)
        self.checks += 1
        while unique in self.taken:
            # A suffix is skipped at most once per base (the counter only grows), and a
            # taken name ``X.K`` is only ever tried by the base ``X``: linear overall.
            unique, k = f"{base}.{k}", k + 1
            self.checks += 1
        if unique != base:
            self.next_suffix[base] = k
        self.taken.add(unique)
        return unique


def gltf_nodes(doc: Mapping[str, Any]) -> list[GltfNode]:
    """The checked nodes of ``doc`` (names made unique, the children forming trees); raises
    :class:`GltfPlaceError` at the first bad node."""
    raw = _list(doc, "nodes", "")
    out: list[GltfNode] = []
    names = UniqueNames()
    for i, item in enumerate(raw):
        place = f"nodes[{i}]"
        nd = _obj(item, place)
        children = _list(nd, "children", f"{place}.")
        kids = tuple(_index(c, f"{place}.children[{k}]", len(raw), "node") for k, c in enumerate(children))
        if "matrix" in nd:
            t, r, s = _matrix_trs(checked_numbers(nd["matrix"], f"{place}.matrix", 16), f"{place}.matrix")
        else:
            # Absent fields share one read-only default array each (no arrays made per node).
            t = (checked_numbers(nd["translation"], f"{place}.translation", 3) if "translation" in nd
                 else _ZERO_TRANSLATION)
            r = (_unit(checked_numbers(nd["rotation"], f"{place}.rotation", 4), f"{place}.rotation",
                       UNIT_TOLERANCE)
                 if "rotation" in nd else _IDENTITY_ROTATION)
            s = checked_numbers(nd["scale"], f"{place}.scale", 3) if "scale" in nd else _UNIT_SCALE
        name = nd.get("name")
        unique = names.take(name.strip() if isinstance(name, str) and name.strip() else f"node{i}")
        attachment = any(key in nd for key in ("mesh", "camera")) or "KHR_lights_punctual" in (
            nd.get("extensions") or {})
        out.append(GltfNode(unique, t, r, s, kids, attachment))
    parent: dict[int, int] = {}
    for i, made in enumerate(out):
        for k, c in enumerate(made.children):
            if c in parent and parent[c] == i:
                raise GltfPlaceError(f"nodes[{i}].children[{k}]",
                                     f"node {c} is listed twice among node {i}'s "
                                  "children")
            if c == i or c in parent:
                raise GltfPlaceError(f"nodes[{i}].children[{k}]", f"node {c} already has parent node "
                            f"{parent.get(c, i)}; the nodes must form trees")
            parent[c] = i
    cycle = find_cycle([str(i) for i in range(len(out))],
                       lambda n: str(parent[int(n)]) if int(n) in parent else None)
    if cycle is not None:
        raise GltfPlaceError(f"nodes[{cycle[0]}].children", "cycle in the node graph: " + " -> ".join(
            f"node {c}" for c in reversed(cycle)))
    return out


# ---------------------------------------------------------------------------
# Samplers


@dataclass(frozen=True)
class GltfTrack:
    """One checked animation sampler: key times, values and CUBICSPLINE tangents."""

    times: FloatArray  # (K,) seconds
    values: FloatArray  # (K, n) key values (CUBICSPLINE: the middle of each triplet)
    tangents: FloatArray | None  # (K, 2, n) in and out tangents for CUBICSPLINE
    interpolation: str


def read_track(data: GltfData, sampler: Mapping[str, Any], place: str, path: str) -> GltfTrack:
    """The checked :class:`GltfTrack` of ``sampler`` at ``place`` animating ``path`` (rotations
    normalised); raises :class:`GltfPlaceError` on a bad sampler or accessor."""
    interp = sampler.get("interpolation", "LINEAR")
    if interp not in _INTERPOLATIONS:
        raise GltfPlaceError(f"{place}.interpolation",
            f"expected LINEAR, STEP or CUBICSPLINE, got {quoted(interp)}")
    times = data.read(sampler.get("input"), f"{place}.input", ["SCALAR"], [_FLOAT])[:, 0]
    if times.size and times[0] < 0.0:
        # glTF 2.0 (3.11): times are at or after 0; the export shifts a motion keyed before
        # frame 0 so that it starts at 0 s (extras.first_frame), and refuses nothing it reads.
        raise GltfPlaceError(f"{place}.input", f"key time {times[0]:g} s is before 0 s; glTF key times "
                          "must be at or after 0")
    if times.size > 1 and np.any(np.diff(times) <= 0.0):
        k = int(np.flatnonzero(np.diff(times) <= 0.0)[0]) + 1
        raise GltfPlaceError(f"{place}.input",
            f"key times must increase strictly: time {k} is {times[k]:g} s after "
                    f"{times[k - 1]:g} s")
    if path == "rotation":
        kinds, comps = ["VEC4"], [_FLOAT, 5120, 5121, 5122, 5123]
    else:
        kinds, comps = ["VEC3"], [_FLOAT]
    per = 3 if interp == "CUBICSPLINE" else 1
    out = data.read(sampler.get("output"), f"{place}.output", kinds, comps, per * times.size)
    tangents = None
    if per == 3:
        triple = out.reshape(times.size, 3, -1)
        values, tangents = triple[:, 1], triple[:, [0, 2]]
    else:
        values = out
    if path == "rotation":
        a = _obj(data.accessors[int(sampler["output"])], "")
        tol = UNIT_TOLERANCE if a.get("componentType") == _FLOAT else UNIT_TOLERANCE_INTEGER
        values = _unit(values, f"{place}.output", tol)
    return GltfTrack(times, values, tangents, str(interp))


def _slerp(a: FloatArray, b: FloatArray, u: FloatArray) -> FloatArray:
    dot = np.einsum("ki,ki->k", a, b)
    b = np.where(dot[:, None] < 0.0, -b, b)
    dot = np.abs(dot)
    theta = np.arccos(np.clip(dot, -1.0, 1.0))
    small = theta < 1e-8
    sin = np.where(small, 1.0, np.sin(theta))
    wa = np.where(small, 1.0 - u, np.sin((1.0 - u) * theta) / sin)
    wb = np.where(small, u, np.sin(u * theta) / sin)
    out = wa[:, None] * a + wb[:, None] * b
    return np.asarray(out / np.linalg.norm(out, axis=1, keepdims=True))


def evaluate_track(track: GltfTrack, query: npt.ArrayLike, rotation: bool) -> FloatArray:
    """The sampler's values at ``query`` seconds, clamped outside its keys (glTF 2.0 section 3.11)."""
    q = np.asarray(query, dtype=np.float64).reshape(-1)
    t, v = track.times, track.values
    if t.size == 1:
        return np.repeat(v[:1], q.size, axis=0)
    if track.interpolation == "STEP":
        return v[np.clip(np.searchsorted(t, q, side="right") - 1, 0, t.size - 1)]
    i = np.clip(np.searchsorted(t, q, side="right") - 1, 0, t.size - 2)
    width = t[i + 1] - t[i]
    u = np.clip((q - t[i]) / width, 0.0, 1.0)
    if track.interpolation == "CUBICSPLINE":
        assert track.tangents is not None
        s2, s3 = u * u, u * u * u
        h = [2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + u, -2 * s3 + 3 * s2, s3 - s2]
        out = (h[0][:, None] * v[i] + (h[1] * width)[:, None] * track.tangents[i, 1]
               + h[2][:, None] * v[i + 1] + (h[3] * width)[:, None] * track.tangents[i + 1, 0])
        if rotation:
            out = out / np.linalg.norm(out, axis=1, keepdims=True)
        return np.asarray(out)
    if rotation:
        return _slerp(v[i], v[i + 1], u)
    return np.asarray(v[i] + u[:, None] * (v[i + 1] - v[i]))


# ---------------------------------------------------------------------------
# Animation choice


def animation_names(path: str | os.PathLike[str]) -> list[str]:
    """The names of a glTF file's animations, in order (``"animation N"`` when unnamed).

    Raises
    ------
    MotionFileError
        As :func:`read_gltf`, or for an ``animations`` entry that is not an object.
    """
    gltf = read_gltf(path)
    try:
        return _animation_names(gltf.document)
    except GltfPlaceError as fail:
        raise MotionFileError(escaped(str(gltf.path)), fail.place, fail.problem) from None


def _animation_names(doc: Mapping[str, Any]) -> list[str]:
    out = []
    for i, a in enumerate(_list(doc, "animations", "")):
        name = _obj(a, f"animations[{i}]").get("name")
        out.append(name if isinstance(name, str) and name else f"animation {i}")
    return out


def _choose(doc: Mapping[str, Any], animation: str | int | None) -> int | None:
    names = _animation_names(doc)
    if not names:
        if animation is not None:
            raise GltfPlaceError("animations",
                                 f"the file has no animations, so none called {quoted(animation)}")
        return None
    if animation is None:
        return 0
    if isinstance(animation, str) and animation in names:
        return names.index(animation)
    text = str(animation).strip()
    if text.lstrip("-").isdigit():
        k = int(text)
        if 0 <= k < len(names):
            return k
        raise GltfPlaceError("animations",
            f"no animation {k}: the file has {len(names)} (0 to {len(names) - 1})")
    raise GltfPlaceError("animations", f"no animation called {quoted(animation)}; the file has: "
                + ", ".join(repr(n) for n in names))


# ---------------------------------------------------------------------------
# The motion


def _joints(doc: Mapping[str, Any], nodes: list[GltfNode], animated: set[int]) -> list[int]:
    """Node indices that become skeleton objects (see the module docstring), parents first."""
    parent = {c: i for i, n in enumerate(nodes) for c in n.children}
    skins = _list(doc, "skins", "")
    chosen: set[int] = set()
    if skins:
        # Every skin's joints: a character in several skinned meshes (body, clothes) shares one
        # armature, and each of its meshes needs its own joints.
        for s, skin in enumerate(skins):
            joints = _list(_obj(skin, f"skins[{s}]"), "joints", f"skins[{s}].")
            chosen |= {_index(j, f"skins[{s}].joints[{k}]", len(nodes), "node") for k, j in enumerate(joints)}
        if not chosen:
            raise GltfPlaceError("skins", "no skin has joints")
        for j in list(chosen):
            k = parent.get(j)
            while k is not None and k not in chosen:
                chosen.add(k)
                k = parent.get(k)
    else:
        scenes = _list(doc, "scenes", "")
        if scenes:
            s = doc.get("scene", 0)
            s = _index(s, "scene", len(scenes), "scene")
            roots = [_index(r, f"scenes[{s}].nodes[{k}]", len(nodes), "node")
                     for k, r in enumerate(_list(_obj(scenes[s], f"scenes[{s}]"), "nodes", f"scenes[{s}]."))]
        else:
            roots = [i for i in range(len(nodes)) if i not in parent]
        stack = list(reversed(roots))
        while stack:
            i = stack.pop()
            here = nodes[i]
            kept = [c for c in here.children if nodes[c].children or not nodes[c].attachment or c in animated]
            if here.children or not here.attachment or i in animated:
                chosen.add(i)
            stack.extend(reversed(kept))
    if not chosen:
        raise GltfPlaceError("nodes", "the file has no nodes to make a skeleton of")
    order: list[int] = []
    roots = sorted(j for j in chosen if parent.get(j) not in chosen)
    stack = list(reversed(roots))
    while stack:
        i = stack.pop()
        order.append(i)
        stack.extend(reversed([c for c in nodes[i].children if c in chosen]))
    return order


def _residual(every: FloatArray, fps: float) -> float:
    """Largest distance of a key time from the nearest frame at ``fps``, in frames."""
    f = every * fps
    return float(np.abs(f - np.round(f)).max()) if f.size else 0.0


#: Key times whose median step is at least this many frames at :data:`DEFAULT_FPS` are
#: keyframes, not a sampled take: read at :data:`DEFAULT_FPS` when they lie on its frames.
SPARSE_STEP_FRAMES = 2.0


def _infer_fps(doc: Mapping[str, Any], times: list[FloatArray]) -> tuple[float, bool]:
    """The frame rate, and whether every key time lies on its frames (within :data:`FRAME_TOLERANCE`).

    ``extras.fps`` when the file gives it. Else the rates that hold every key time: the
    :data:`CANDIDATE_FPS`, the rate of the median step between key times (rounded to
    1e-3; when it is at least the smallest candidate) and that rate fitted to every key
    time (least squares). Keyframes (a median step of :data:`SPARSE_STEP_FRAMES` or more at
    :data:`DEFAULT_FPS`) on :data:`DEFAULT_FPS`'s frames are read at it. Of these the one with
    the smallest distance in seconds wins, and a smaller rate within twice that distance
    (plus the float32 resolution of the times) before it: 48 fps holds 24-fps keys as well
    as 24 does, 23.976 holds a few 24-fps keys within the tolerance but farther. None:
    :data:`DEFAULT_FPS` and False.
    """
    every = np.unique(np.concatenate(times)) if times else np.zeros(0)
    extras = doc.get("extras")
    if isinstance(extras, dict):
        fps = extras.get("fps")
        if isinstance(fps, (int, float)) and not isinstance(fps, bool):
            if math.isfinite(fps) and 0 < fps <= 1000:
                return float(fps), _residual(every, float(fps)) <= FRAME_TOLERANCE
    if every.size < 2:
        return DEFAULT_FPS, True
    rates = list(CANDIDATE_FPS)
    step = float(np.median(np.diff(every)))
    median_rate = round(1.0 / step, 3) if step > 0.0 else 0.0
    if min(CANDIDATE_FPS) <= median_rate <= 1000.0:
        # The median step's rate, and that rate fitted to every key time (least squares on the
        # frames it gives them): a long take at an uncommon rate drifts off its rounded value.
        frames = np.round(every * median_rate)
        fitted = float(frames @ every / (every @ every)) if float(every @ every) > 0.0 else 0.0
        for rate in (median_rate, round(fitted, 9)):
            # A common rate the times' float32 rounding moves by a few 1e-9 stays that rate.
            if 0.0 < rate <= 1000.0 and all(abs(rate - r) > 1e-5 * r for r in rates):
                rates.append(rate)
    fits = [(fps, _residual(every, fps) / fps) for fps in sorted(rates)
            if _residual(every, fps) <= FRAME_TOLERANCE]
    if not fits:
        return DEFAULT_FPS, False
    if step * DEFAULT_FPS >= SPARSE_STEP_FRAMES and any(fps == DEFAULT_FPS for fps, _ in fits):
        # Keyframes a few frames apart (an animator's keys, not a sampled take): they lie on
        # many rates (2 fps for keys half a second apart); the playback rate is the default.
        return DEFAULT_FPS, True
    best = min(r for _, r in fits)
    resolution = 4.0 * float(np.abs(every).max()) * float(np.finfo(np.float32).eps)
    return next(fps for fps, r in fits if r <= 2.0 * best + resolution), True


def _euler(matrices: FloatArray, order: str, auto: bool) -> tuple[FloatArray, str]:
    """``(K, 3)`` continuous Euler degrees of ``(K, 3, 3)`` matrices, and the order used."""
    angles = euler_from_matrices(matrices, order)
    if auto:
        better = orders_farthest_from_lock(angles[:, None], [order])[0]
        if better != order:
            order, angles = better, euler_from_matrices(matrices, better)
    return continuous_euler_many(angles[:, None], [order])[:, 0], order


def motion_from_gltf(gltf: GltfFile, keys: str | KeySpec = DEFAULT_CAPTURE_KEYS,
                     animation: str | int | None = None, rotation_order: str = "auto",
                     loop: bool | None = None) -> Motion:
    """A :class:`Motion` from a read glTF file (see the module docstring).

    Parameters
    ----------
    gltf
        From :func:`read_gltf` (not modified).
    keys
        The key extraction mode for a dense file (as for BVH).
    animation
        The animation's name or index (``None``: the first).
    rotation_order
        One of :data:`GLTF_ORDERS`.
    loop
        Whether the clip loops (``Motion.loop``); None: found (a dense file by
        :func:`engine.capture.keying.key_capture`, a sparse one by
        :func:`engine.model.loops.keys_loop`).

    Raises
    ------
    MotionFileError
        For any problem in the file, naming it and the JSON path.
    """
    label = escaped(str(gltf.path))
    try:
        spec = keys if isinstance(keys, KeySpec) else parse_keys_mode(keys)
        if rotation_order not in GLTF_ORDERS:
            raise EmphasisError(f"rotation order {rotation_order!r} is not one of {', '.join(GLTF_ORDERS)}")
        return _motion(gltf, spec, animation, rotation_order, loop)
    except GltfPlaceError as fail:
        raise MotionFileError(label, fail.place, fail.problem) from None
    except MotionFileError:
        raise
    except EmphasisError as exc:
        raise MotionFileError(label, "", str(exc)) from None


def _motion(gltf: GltfFile, spec: KeySpec, animation: str | int | None, rotation_order: str,
            loop: bool | None = None) -> Motion:
    doc = gltf.document
    data = GltfData(gltf)
    nodes = gltf_nodes(doc)
    if not nodes:
        raise GltfPlaceError("nodes", "the file has no nodes")
    chosen = _choose(doc, animation)
    tracks: dict[tuple[int, str], GltfTrack] = {}
    anim_name = None
    if chosen is not None:
        ap = f"animations[{chosen}]"
        anim = _obj(_list(doc, "animations", "")[chosen], ap)
        anim_name = _animation_names(doc)[chosen]
        samplers = _list(anim, "samplers", f"{ap}.")
        for c, ch in enumerate(_list(anim, "channels", f"{ap}.")):
            cp = f"{ap}.channels[{c}]"
            target = _obj(_obj(ch, cp).get("target"), f"{cp}.target")
            path = target.get("path")
            if path not in ("translation", "rotation", "scale", "weights"):
                raise GltfPlaceError(f"{cp}.target.path",
                                     f"expected translation, rotation, scale or weights, "
                            f"got {quoted(path)}")
            if path == "weights" or target.get("node") is None:
                continue  # morph weights, or a target of an extension: not motion
            node = _index(target.get("node"), f"{cp}.target.node", len(nodes), "node")
            s = _index(ch.get("sampler"), f"{cp}.sampler", len(samplers), "sampler")
            if (node, path) in tracks:
                raise GltfPlaceError(cp, f"a second {path} channel for node {node}")
            if "matrix" in _obj(_list(doc, "nodes", "")[node], ""):
                raise GltfPlaceError(f"nodes[{node}].matrix",
                                     "an animated node must use translation, rotation "
                            "and scale, not a matrix")
            tracks[(node, str(path))] = read_track(data, _obj(samplers[s], f"{ap}.samplers[{s}]"),
                                               f"{ap}.samplers[{s}]", str(path))
    animated = {n for (n, p) in tracks if p != "scale"}
    order_nodes = _joints(doc, nodes, animated)
    in_skeleton = set(order_nodes)
    parent = {c: i for i, n in enumerate(nodes) for c in n.children}
    scales = _scales(nodes, order_nodes, tracks)
    notes = list(scales.notes)
    # Uniform static scales are folded into the descendants' offsets and translations.
    factor: dict[int, float] = {}
    for j in order_nodes:
        p = parent.get(j)
        factor[j] = factor[p] * scales.uniform.get(p, 1.0) if p is not None and p in in_skeleton else 1.0
    all_times = [tr.times for (n, p), tr in tracks.items() if n in in_skeleton and p != "scale"]
    all_times += [tr.times for tr in scales.moving.values()]
    fps, on_rate = _infer_fps(doc, all_times)
    every = np.unique(np.concatenate(all_times)) if all_times else np.zeros(0)
    if not on_rate:
        notes.append(f"the key times fit no frame rate (tried {CANDIDATE_FPS[0]:g} to "
                     f"{CANDIDATE_FPS[-1]:g} fps and the median step): read as keys at their own times, "
                     f"at {fps:g} fps")
    elif _residual(every, fps) > 1e-4:
        notes.append(f"key times lie up to {_residual(every, fps):.2g} frames off {fps:g} fps (float32 "
                     "time jitter): read on those frames")
    names = {j: nodes[j].name for j in order_nodes}
    objects = _objects(nodes, order_nodes, parent, in_skeleton, factor, names, scales.rest)
    auto = rotation_order == "auto"
    base_order = AUTO_ORDER if auto else rotation_order
    grid = _dense_grid(all_times, fps) if on_rate else None
    cubic = [tr for (n, p), tr in tracks.items()
             if n in in_skeleton and p != "scale" and tr.interpolation == "CUBICSPLINE" and tr.times.size > 1]
    if grid is None and cubic:
        # An animator's keyframes (Blender writes Bezier keys as CUBICSPLINE): the keys are kept
        # as keys, the emphasis works on them; the engine's curves interpolate between them.
        notes.append("CUBICSPLINE keys read as keys: between them the engine's curves interpolate "
                     "(their tangents are not kept; the glTF export writes them back where the emphasis "
                     "leaves a channel alone)")
    # "factor": the uniform scale folded into each object's offset and translations (the node's
    # translation times it), so that a writer can put values back on the node (gltf_keep).
    origin = {"animation": anim_name, "animation_index": chosen, "nodes": {names[j]: j for j in order_nodes},
              "factor": {names[j]: factor[j] for j in order_nodes}}
    source: dict[str, object] = {"format": "gltf", "name": gltf.path.stem, "gltf": origin}
    reading = _Reading(objects, order_nodes, nodes, tracks, factor, names, fps, on_rate, base_order, auto,
                       source, parent, scales)
    if grid is not None:
        motion = _dense_motion(reading, grid, spec, loop)
    else:
        sparse = _sparse_motion(reading)
        motion = sparse.with_loop(keys_loop(sparse) if loop is None else loop)
    if notes:
        motion = replace(motion, source={**motion.source, "notes": tuple(notes)})
    return motion


@dataclass(frozen=True)
class _Scales:
    """What becomes of the skeleton nodes' scales (see :func:`_scales`)."""

    uniform: Mapping[int, float]  # static uniform: folded into the descendants' offsets
    rest: Mapping[int, tuple[float, float, float]]  # static non-uniform: the object's rest scale
    moving: Mapping[int, GltfTrack]  # animated: its uniform part, values (K, 1)
    notes: Sequence[str]
    #: Animated scales that differ between axes: the file's own track (values (K, 3)), whose
    #: ratio to the uniform part in ``moving`` the motion carries as its axis scales.
    axes: Mapping[int, GltfTrack] = field(default_factory=dict)


def _scales(nodes: list[GltfNode],
            order_nodes: list[int], tracks: Mapping[tuple[int, str], GltfTrack]) -> _Scales:
    """Sort every skeleton node's scale into uniform, rest (non-uniform) and animated.

    Within :data:`SCALE_TOLERANCE` (relative: every value within that fraction of the
    midpoint of the values) a scale is uniform and an animated scale constant, the midpoint
    standing for them: one note lists such nodes. An animated
    scale that moves is kept as its uniform part over time (the axes' midpoint, or the
    cube root of their product when they differ beyond the tolerance, with a note, the
    track then also kept whole for the motion's axis scales).
    """
    uniform: dict[int, float] = {}
    rest: dict[int, tuple[float, float, float]] = {}
    moving: dict[int, GltfTrack] = {}
    axes: dict[int, GltfTrack] = {}
    notes: list[str] = []
    noisy: dict[str, None] = {}  # in order, once each
    worst = 0.0
    for j in order_nodes:
        name = nodes[j].name
        static = nodes[j].scale
        tr = tracks.get((j, "scale"))
        if tr is None and static is _UNIT_SCALE:
            uniform[j] = 1.0  # no scale in the file: what the checks below find, without their cost
            continue
        if tr is not None:
            v = tr.values
            if np.any(v <= 0.0):
                raise GltfPlaceError(f"nodes[{j}]", f"node {name!r} has an animated scale of zero or below; "
                            "only positive scales can be imported (zero collapses, negative mirrors)")
            if np.any(v < SCALE_RANGE[0]) or np.any(v > SCALE_RANGE[1]):
                raise GltfPlaceError(f"nodes[{j}]", f"node {name!r} has an animated scale outside "
                            f"{SCALE_RANGE[0]:g} to {SCALE_RANGE[1]:g}; not imported")
            drift = float((np.ptp(v, axis=0) / (v.max(axis=0) + v.min(axis=0))).max())
            if tr.tangents is not None and tr.times.size > 1:
                moved = float(np.abs(tr.tangents).max() * np.diff(tr.times).max())
                drift = max(drift, moved / float(v.max()))
            if drift <= SCALE_TOLERANCE:
                static = (v.max(axis=0) + v.min(axis=0)) / 2.0
                if drift > 0.0:
                    noisy[name] = None
                    worst = max(worst, drift)
            else:
                across = float((np.ptp(v, axis=1) / (v.max(axis=1) + v.min(axis=1))).max())
                if across <= SCALE_TOLERANCE:
                    part = (v.max(axis=1, keepdims=True) + v.min(axis=1, keepdims=True)) / 2.0
                    if across > 0.0:
                        noisy[name] = None
                        worst = max(worst, across)
                else:
                    part = np.exp(np.log(v).mean(axis=1, keepdims=True))
                    axes[j] = tr
                    notes.append(f"node {name!r}: its animated scale differs between axes (by up to "
                                 f"{across:.2g}); its uniform part (the cube root of the volume's scale) "
                                 "is the sizes' base, the shape emphasis on top, and the rest is carried "
                                 "through per axis as the file has it")
                tangents = None if tr.tangents is None else tr.tangents.mean(axis=2, keepdims=True)
                moving[j] = GltfTrack(tr.times, part, tangents, tr.interpolation)
                continue
        if np.any(static <= 0.0):
            raise GltfPlaceError(f"nodes[{j}].scale", f"scale {quoted([float(x) for x in static])}: only "
                        "positive scales can be imported (zero collapses, negative mirrors)")
        if np.any(static < SCALE_RANGE[0]) or np.any(static > SCALE_RANGE[1]):
            raise GltfPlaceError(f"nodes[{j}].scale",
                                 f"scale {quoted([float(x) for x in static])} is outside "
                        f"{SCALE_RANGE[0]:g} to {SCALE_RANGE[1]:g}; not imported")
        spread = float(np.ptp(static)) / float(static.max() + static.min())
        if spread <= SCALE_TOLERANCE:
            uniform[j] = float(static.max() + static.min()) / 2.0
            if spread > 0.0:
                noisy[name] = None
                worst = max(worst, spread)
        else:
            rest[j] = (float(static[0]), float(static[1]), float(static[2]))
    if noisy:
        listed = ", ".join(repr(n) for n in list(noisy)[:3])
        if len(noisy) > 3:
            listed += f" and {len(noisy) - 3} more"
        notes.insert(0, f"{len(noisy)} node scale{'s' if len(noisy) > 1 else ''} within {SCALE_TOLERANCE:g} "
                        f"(relative) of uniform or constant read as such (largest departure {worst:.2g}): "
                        f"{listed}")
    return _Scales(uniform, rest, moving, notes, axes)


@dataclass(frozen=True)
class _Reading:
    """What the dense and sparse readers share."""

    objects: list[SkeletonObject]
    order_nodes: list[int]
    nodes: list[GltfNode]
    tracks: Mapping[tuple[int, str], GltfTrack]
    factor: Mapping[int, float]
    names: Mapping[int, str]
    fps: float
    on_rate: bool
    base_order: str
    auto: bool
    source: dict[str, object]
    parent: Mapping[int, int]
    scales: _Scales

    def scaled_by(self, j: int) -> list[int]:
        """The nodes with an animated scale among ``j`` and its ancestors in the skeleton."""
        out = []
        k: int | None = j
        while k is not None and k in self.names:
            if k in self.scales.moving:
                out.append(k)
            k = self.parent.get(k)
        return out


def _objects(nodes: list[GltfNode], order_nodes: list[int], parent: Mapping[int, int], in_skeleton: set[int],
             factor: Mapping[int, float], names: Mapping[int, str],
             rest_scale: Mapping[int, tuple[float, float, float]]) -> list[SkeletonObject]:
    rest: dict[int, FloatArray] = {}
    with np.errstate(over="ignore", invalid="ignore"):  # refused below, in one line
        offsets = {j: nodes[j].translation * factor[j] for j in order_nodes}
        for j in order_nodes:
            p = parent.get(j)
            rest[j] = offsets[j] + (rest[p] if p in in_skeleton else 0.0)
            if not float(np.abs(rest[j]).max()) <= FLOAT32_MAX:
                # A viewer composes the rest pose in float32: infinity there (and the writers
                # refuse it); the engine's own sums overflowed with warnings on stderr.
                raise GltfPlaceError(f"nodes[{j}].translation", f"node {nodes[j].name!r}: its rest position "
                                  f"{quoted([float(x) for x in rest[j]])} (the translations down the tree, "
                                  f"times the scales) is beyond float32 (at most {FLOAT32_MAX:g}); "
                                  "not imported")
    extent = float(np.ptp(np.array(list(rest.values())), axis=0).max()) if len(rest) > 1 else 0.0
    min_width = max(extent * 0.01, 1e-6)
    objects = []
    for j in order_nodes:
        length, axis = 0.0, (0.0, 1.0, 0.0)
        for c in nodes[j].children:
            if c in in_skeleton:
                norm = float(np.linalg.norm(offsets[c]))
                if norm > 1e-9:
                    length, axis = norm, tuple(float(x) / norm for x in offsets[c])  # type: ignore[assignment]
                    break
        width = max(0.15 * length, min_width)
        p = parent.get(j)
        objects.append(SkeletonObject(names[j], names[p] if p in in_skeleton and p is not None else None,
                                      tuple(float(x) for x in offsets[j]),  # type: ignore[arg-type]
                                      Segment(length, width, width, axis), AUTO_ORDER,
                                      scale=rest_scale.get(j, (1.0, 1.0, 1.0))))
    return objects


def _dense_grid(times: list[FloatArray], fps: float) -> FloatArray | None:
    """The frames of a dense animation, else None.

    Dense: every sampler with more than two keys has one at every frame of the
    animation (exporters that resample write constant channels as two keys, which
    are sampled at every frame too), and there is at least one such sampler.
    """
    full = [t for t in times if t.size > 2]
    if not full:
        return None
    first = np.round(full[0] * fps)
    if first.size > MAX_FRAMES:
        return None
    start = min(float(t[0]) for t in times) * fps
    end = max(float(t[-1]) for t in times) * fps
    if abs(first[0] - start) > FRAME_TOLERANCE or abs(first[-1] - end) > FRAME_TOLERANCE:
        return None
    for t in full:
        f = t * fps
        if (t.size != first.size or np.any(np.abs(f - first) > FRAME_TOLERANCE)
                or np.any(np.diff(np.round(f)) != 1.0)):
            return None
    return first


def _whole_frames(times: list[FloatArray], fps: float) -> FloatArray | None:
    """Every whole frame from the first key time to the last (None past :data:`MAX_FRAMES`)."""
    start = round(min(float(t[0]) for t in times) * fps)
    end = round(max(float(t[-1]) for t in times) * fps)
    if end - start + 1 > MAX_FRAMES:
        return None
    return np.arange(start, end + 1, dtype=np.float64)


def _queries(track: GltfTrack, frames: FloatArray, fps: float) -> FloatArray:
    """The seconds to evaluate ``track`` at for ``frames``: a key's own time where it lies on
    the frame (within :data:`FRAME_TOLERANCE`), so that the key's value is read as it is
    rather than interpolated over its time jitter; else ``frame / fps``."""
    snapped = np.round(track.times * fps)
    pos = np.clip(np.searchsorted(snapped, frames), 0, snapped.size - 1)
    return np.asarray(np.where(snapped[pos] == frames, track.times[pos], frames / fps))


def _is_identity(rotation: FloatArray) -> bool:
    """Whether a rest rotation is the identity, as ``np.allclose(rotation, (0, 0, 0, 1),
    atol=1e-12)`` tells (no rotation keys needed), without numpy's per-call cost."""
    if rotation is _IDENTITY_ROTATION:
        return True
    x, y, z, w = (float(c) for c in rotation)
    return abs(x) <= 1e-12 and abs(y) <= 1e-12 and abs(z) <= 1e-12 and abs(w - 1.0) <= 1e-12 + 1e-5


def _rest_track(node: GltfNode) -> FloatArray:
    return node.rotation[None]


def _dense_motion(r: _Reading, frames: FloatArray, spec: KeySpec, loop: bool | None = None) -> Motion:
    rotations: dict[ChannelKey, FloatArray] = {}
    translations: dict[ChannelKey, FloatArray] = {}
    final = []
    base: dict[str, Channel] = {}
    axis_scales: dict[ChannelKey, Channel] = {}
    for o, j in zip(r.objects, r.order_nodes, strict=True):
        name = r.names[j]
        tr = r.tracks.get((j, "rotation"))
        q = (evaluate_track(tr, _queries(tr, frames, r.fps), True) if tr is not None
             else np.repeat(_rest_track(r.nodes[j]), frames.size, axis=0))
        angles, order = _euler(quaternion_matrices(q), r.base_order, r.auto)
        final.append(replace(o, rotation_order=order))
        if tr is not None or not _is_identity(r.nodes[j].rotation):
            for k, axis in enumerate(AXES):
                rotations[(name, axis)] = np.ascontiguousarray(angles[:, k])
        tt = r.tracks.get((j, "translation"))
        if tt is not None:
            values = (evaluate_track(tt, _queries(tt, frames, r.fps), False) * r.factor[j]
                      - np.asarray(o.offset))
            for k, axis in enumerate(AXES):
                translations[(name, axis)] = np.ascontiguousarray(values[:, k])
        by = r.scaled_by(j)
        if by:
            product = np.ones(frames.size)
            for a in by:
                moving = r.scales.moving[a]
                product = product * evaluate_track(moving, _queries(moving, frames, r.fps), False)[:, 0]
            base[name] = Channel.make(frames, product, np.full(frames.size, LINEAR, dtype=np.int8))
        whole = r.scales.axes.get(j)
        if whole is not None:
            seconds = _queries(whole, frames, r.fps)
            for k, axis in enumerate(AXES):
                axis_scales[(name, axis)] = Channel.make(frames, _axis_part(r, j, seconds)[:, k],
                                                         np.full(frames.size, LINEAR, dtype=np.int8))
    skeleton = Skeleton.build(final)
    keyed = key_capture(skeleton, frames, rotations, translations, r.fps, spec, loop)
    return Motion(skeleton, keyed.rotations, r.fps, translations=keyed.translations, capture=keyed.capture,
                  source=r.source, base_scales=base, loop=keyed.loop, axis_scales=axis_scales)


def _axis_part(r: _Reading, j: int, seconds: FloatArray) -> FloatArray:
    """``(K, 3)`` node ``j``'s animated scale over its uniform part at ``seconds``: what forward
    kinematics applies per axis (:attr:`Motion.axis_scales`) on top of the sizes' base."""
    whole = evaluate_track(r.scales.axes[j], seconds, False)
    part = evaluate_track(r.scales.moving[j], seconds, False)[:, :1]
    out: FloatArray = whole / part
    return out


def _sparse_motion(r: _Reading) -> Motion:
    fps = r.fps
    every = [tr.times for (n, p), tr in r.tracks.items() if n in r.names and p != "scale"]
    start = float(min(t[0] for t in every)) * fps if every else 0.0
    if every and r.on_rate:
        start = float(np.round(start))
    rotations: dict[ChannelKey, Channel] = {}
    translations: dict[ChannelKey, Channel] = {}
    base: dict[str, Channel] = {}
    axis_scales: dict[ChannelKey, Channel] = {}
    final = []
    for o, j in zip(r.objects, r.order_nodes, strict=True):
        name = r.names[j]
        tr = r.tracks.get((j, "rotation"))
        order = r.base_order
        modes = None
        if tr is not None:
            key_frames = _frames(tr.times, fps, r.on_rate)
            angles, order = _euler(quaternion_matrices(tr.values), r.base_order, r.auto)
            modes = _modes(tr)
        elif not _is_identity(r.nodes[j].rotation):
            key_frames = np.array([start])
            angles, order = _euler(quaternion_matrices(_rest_track(r.nodes[j])), r.base_order, r.auto)
        else:
            key_frames = np.zeros(0)
            angles = np.zeros((0, 3))
        final.append(replace(o, rotation_order=order))
        if key_frames.size:
            for k, axis in enumerate(AXES):
                rotations[(name, axis)] = Channel.make(key_frames, angles[:, k], modes)
        tt = r.tracks.get((j, "translation"))
        if tt is not None:
            values = tt.values * r.factor[j] - np.asarray(o.offset)
            for k, axis in enumerate(AXES):
                translations[(name, axis)] = Channel.make(_frames(tt.times, fps, r.on_rate), values[:, k],
                                                          _modes(tt))
        by = r.scaled_by(j)
        if by:
            seconds = np.unique(np.concatenate([r.scales.moving[a].times for a in by]))
            product = np.ones(seconds.size)
            for a in by:
                product = product * evaluate_track(r.scales.moving[a], seconds, False)[:, 0]
            step = all(r.scales.moving[a].interpolation == "STEP" for a in by)
            base[name] = Channel.make(_frames(seconds, fps, r.on_rate), product,
                                      np.full(seconds.size, CONSTANT if step else LINEAR, dtype=np.int8))
        whole = r.scales.axes.get(j)
        if whole is not None:
            values = _axis_part(r, j, whole.times)
            modes = np.full(whole.times.size, CONSTANT if whole.interpolation == "STEP" else LINEAR,
                            dtype=np.int8)
            for k, axis in enumerate(AXES):
                axis_scales[(name, axis)] = Channel.make(_frames(whole.times, fps, r.on_rate), values[:, k],
                                                         modes)
    if not rotations and not translations:
        # A still file: one key of the rest pose on the first object, so there is a frame.
        first = final[0]
        for axis in AXES:
            rotations[(first.name, axis)] = Channel.make([start], [0.0])
    return Motion(Skeleton.build(final), rotations, fps, translations=translations, source=r.source,
                  base_scales=base, axis_scales=axis_scales)


def _modes(track: GltfTrack) -> npt.NDArray[np.int8] | None:
    """A STEP sampler's keys hold (constant until the next key); others follow the motion's curves."""
    return np.full(track.times.size, CONSTANT, dtype=np.int8) if track.interpolation == "STEP" else None


def _frames(seconds: FloatArray, fps: float, on_rate: bool = True) -> FloatArray:
    """Key frames of key times: on the nearest whole frame when the times lie on the rate
    (and that keeps them strictly increasing), else as they are."""
    f = seconds * fps
    near = np.round(f)
    tolerance = FRAME_TOLERANCE if on_rate else 1e-6
    out = np.where(np.abs(f - near) <= tolerance, near, f)
    if out.size > 1 and np.any(np.diff(out) <= 0.0):
        return np.asarray(f)
    return np.asarray(out)


def load_gltf(path: str | os.PathLike[str], keys: str | KeySpec = DEFAULT_CAPTURE_KEYS,
              animation: str | int | None = None, rotation_order: str = "auto",
              loop: bool | None = None) -> Motion:
    """Read a ``.gltf`` or ``.glb`` file as a :class:`Motion` (see the module docstring).

    Parameters
    ----------
    path
        The file.
    keys
        The key extraction mode for a dense file: ``"poses"`` (the default),
        ``"poses:D"``, ``"auto"``, ``"all"``, ``"every:N"`` or a parsed
        :class:`~engine.capture.key_extraction.KeySpec`; a sparse file keeps its keys.
    animation
        The animation's name or index (an index may be given as text, ``"1"``);
        ``None`` for the first.
    rotation_order
        ``"auto"`` (the default) or one of :data:`engine.model.skeleton.ROTATION_ORDERS`
        for every joint.
    loop
        Whether the clip loops; None (the default): found (see :func:`motion_from_gltf`).

    Returns
    -------
    Motion
        The keys; for a dense file also the capture. ``source["gltf"]`` names the
        animation and the node each object came from.

    Raises
    ------
    MotionFileError
        For any problem in the file, naming it and the JSON path.
    """
    return motion_from_gltf(read_gltf(path), keys, animation, rotation_order, loop)


__all__ = ["GLTF_ORDERS", "MAX_GLTF_BYTES", "GltfFile", "animation_names", "evaluate_track", "load_gltf",
           "motion_from_gltf", "quaternion_matrices", "read_gltf"]
