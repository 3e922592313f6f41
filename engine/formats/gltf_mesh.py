"""The skinned meshes of a glTF 2.0 file (``.glb``, ``.gltf``): what the renderer needs to draw
the user's character over the motion :mod:`engine.formats.gltf_import` reads from the same file.

What is read (see ``docs/rendering.md``, "The character's mesh"):

- Every node with both ``mesh`` and ``skin``; of its mesh every triangle primitive
  (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN; points and lines are left out with a note).
- ``POSITION``, ``NORMAL`` (computed, area-weighted per vertex, when absent), the
  ``TEXCOORD_n`` the base colour texture uses, ``JOINTS_0``/``WEIGHTS_0`` and further sets
  (``JOINTS_1``/``WEIGHTS_1``, ...): more than four influences keep the four largest per
  vertex, renormalised, with a note. Weights that do not sum to 1 (within
  :data:`WEIGHT_SUM_TOLERANCE`) are renormalised with a note; a vertex with no weight at
  all follows the skin's first joint (a note). A joint index the skin does not list is
  one :class:`~engine.errors.MotionFileError`.
- The material's ``baseColorFactor`` and ``baseColorTexture`` as the image's bytes
  (from a bufferView, a ``data:`` URI, or a file inside the glTF file's folder: the
  path is resolved with ``..``, percent-escapes and symbolic links first and read only
  when it stays inside; anything else is a note and the base colour). Decoding the
  image is the caller's (this module is numpy only).
- The skin's joints as node indices and as the object names the motion reader gives
  those nodes (:func:`node_names`, the rule of :mod:`engine.formats.gltf_import`), its
  inverse bind matrices, each joint's world scale at rest (the engine's skeleton has
  none: the renderer multiplies it back in), and the mesh node's world transform
  (which glTF says skinned vertices ignore; kept for callers that draw it unskinned).

Every problem that stops the file from being read is one ``MotionFileError`` naming the
file, the JSON path and the problem; the rest are notes in :attr:`MeshFile.notes`.
"""

from __future__ import annotations

import base64
import binascii
import os
import urllib.parse
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from engine.errors import MotionFileError, quoted
from engine.formats.files import check_input, escaped, read_input_bytes
from engine.formats.gltf_import import (
    GltfFile,
    GltfPlaceError,
    checked_numbers,
    quaternion_matrices,
    read_gltf,
)
from engine.types import FloatArray, IntArray

#: Largest external buffer or image file read (bytes).
MAX_MESH_FILE_BYTES = 256 * 2**20
#: Influences per vertex kept (what the shader blends).
MAX_INFLUENCES = 4
#: Vertex weights whose sum is farther than this from 1 are renormalised with a note
#: (within it they are renormalised silently: 8-bit weights are good to about 1/255).
WEIGHT_SUM_TOLERANCE = 5e-3

_COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_COMPONENT_TYPES: dict[int, tuple[str, float]] = {
    5120: ("<i1", 127.0), 5121: ("<u1", 255.0), 5122: ("<i2", 32767.0), 5123: ("<u2", 65535.0),
    5125: ("<u4", 4294967295.0), 5126: ("<f4", 1.0),
}
_FLOAT, _UBYTE, _USHORT, _UINT = 5126, 5121, 5123, 5125
_TRIANGLES, _STRIP, _FAN = 4, 5, 6


@dataclass(frozen=True, eq=False)
class MeshTexture:
    """A base colour image as the file holds it: encoded bytes, not decoded here."""

    data: bytes = field(repr=False)
    mime_type: str | None
    #: The JSON path of the image (for the caller's note when it cannot be decoded).
    place: str


@dataclass(frozen=True)
class MeshMaterial:
    """What the renderer draws a primitive with: base colour (linear RGBA), texture, sidedness."""

    name: str
    base_color: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    texture: MeshTexture | None = None
    double_sided: bool = False


@dataclass(frozen=True, eq=False)
class MeshPrimitive:
    """One drawable part of a mesh, in the mesh's bind space.

    ``positions``, ``normals`` ``(V, 3)``; ``uvs`` ``(V, 2)`` (the texture's coordinates, or
    None); ``joints`` ``(V, 4)`` indices into the skin's joints and ``weights`` ``(V, 4)``
    (each row sums to 1, unused slots weight 0); ``triangles`` ``(T, 3)`` vertex indices.
    """

    positions: FloatArray
    normals: FloatArray
    uvs: FloatArray | None
    joints: IntArray
    weights: FloatArray
    triangles: IntArray
    material: MeshMaterial


@dataclass(frozen=True, eq=False)
class SkinnedMesh:
    """A mesh node with its skin.

    ``joint_nodes`` / ``joint_names`` ``(J,)``: the skin's joints as node indices and as
    the object names :mod:`engine.formats.gltf_import` gives them; ``inverse_bind``
    ``(J, 4, 4)``; ``joint_scales`` ``(J, 3)`` the scale of each joint node's world
    transform at rest (column lengths); ``mesh_world`` ``(4, 4)`` the mesh node's world
    transform at rest.
    """

    name: str
    node: int
    skin: int
    joint_nodes: tuple[int, ...]
    joint_names: tuple[str, ...]
    inverse_bind: FloatArray
    joint_scales: FloatArray
    mesh_world: FloatArray
    primitives: tuple[MeshPrimitive, ...]

    @property
    def triangle_count(self) -> int:
        return sum(int(p.triangles.shape[0]) for p in self.primitives)


@dataclass(frozen=True)
class MeshFile:
    """The skinned meshes of one file and what the reader noted about them."""

    path: Path
    meshes: tuple[SkinnedMesh, ...]
    notes: tuple[str, ...]


# ---------------------------------------------------------------------------
# Names and transforms of nodes


def node_names(document: Mapping[str, Any]) -> list[str]:
    """The object name of every node, as :mod:`engine.formats.gltf_import` names them.

    The node's ``name`` stripped of surrounding blanks, or ``node<i>`` when it has none;
    a name already taken gets ``.2``, ``.3``, ... in node order.

    Parameters
    ----------
    document
        A glTF document (``GltfFile.document``); nodes that are not objects are named
        ``node<i>``.
    """
    raw = document.get("nodes", [])
    out: list[str] = []
    taken: set[str] = set()
    for i, node in enumerate(raw if isinstance(raw, list) else []):
        name = node.get("name") if isinstance(node, dict) else None
        base = name.strip() if isinstance(name, str) and name.strip() else f"node{i}"
        unique, k = base, 2
        while unique in taken:
            unique, k = f"{base}.{k}", k + 1
        taken.add(unique)
        out.append(unique)
    return out


def _numbers(value: object, place: str, size: int, default: list[float]) -> FloatArray:
    """The reader's checked ``size`` numbers at ``place``, or ``default`` when absent."""
    return np.asarray(default, dtype=np.float64) if value is None else checked_numbers(value, place, size)


def _local_matrix(node: Mapping[str, Any], place: str) -> FloatArray:
    if "matrix" in node:
        return _numbers(node["matrix"], f"{place}.matrix", 16, []).reshape(4, 4).T.copy()
    t = _numbers(node.get("translation"), f"{place}.translation", 3, [0.0, 0.0, 0.0])
    q = _numbers(node.get("rotation"), f"{place}.rotation", 4, [0.0, 0.0, 0.0, 1.0])
    s = _numbers(node.get("scale"), f"{place}.scale", 3, [1.0, 1.0, 1.0])
    norm = float(np.linalg.norm(q))
    if norm < 1e-9:
        raise GltfPlaceError(f"{place}.rotation", "the quaternion is zero")
    m = np.eye(4)
    m[:3, :3] = quaternion_matrices(q / norm) * s[None, :]
    m[:3, 3] = t
    return m


def _world_matrices(nodes: list[Any]) -> list[FloatArray]:
    """Every node's world transform at rest (a node in no tree, or in a cycle, at its local)."""
    parent: dict[int, int] = {}
    for i, node in enumerate(nodes):
        if not isinstance(node, dict):
            raise GltfPlaceError(f"nodes[{i}]", f"expected an object, got {quoted(node)}")
        children = node.get("children", [])
        if not isinstance(children, list):
            raise GltfPlaceError(f"nodes[{i}].children", f"expected an array, got {quoted(children)}")
        for k, c in enumerate(children):
            if not isinstance(c, int) or isinstance(c, bool) or not 0 <= c < len(nodes) or c in parent:
                raise GltfPlaceError(f"nodes[{i}].children[{k}]", f"not a node of its own: {quoted(c)}")
            parent[c] = i
    local = [_local_matrix(n, f"nodes[{i}]") for i, n in enumerate(nodes)]
    world: dict[int, FloatArray] = {}

    def resolve(i: int) -> FloatArray:
        chain = [i]
        while chain[-1] in parent and parent[chain[-1]] not in world and len(chain) <= len(nodes):
            chain.append(parent[chain[-1]])
        if len(chain) > len(nodes):
            raise GltfPlaceError(f"nodes[{i}]", "cycle in the node graph")
        for j in reversed(chain):
            p = parent.get(j)
            world[j] = local[j] if p is None else world[p] @ local[j]
        return world[i]

    return [world[i] if i in world else resolve(i) for i in range(len(nodes))]


# ---------------------------------------------------------------------------
# Buffers, accessors and images


class _Reader:
    """Checked buffers and accessors of one document, reading only inside the file's folder."""

    def __init__(self, gltf: GltfFile, notes: list[str]) -> None:
        self.gltf = gltf
        self.doc = gltf.document
        self.notes = notes
        self.buffers = self._list("buffers")
        self.views = self._list("bufferViews")
        self.accessors = self._list("accessors")
        self._loaded: dict[int, bytes] = {}
        self.folder = gltf.path.resolve().parent

    def _list(self, key: str) -> list[Any]:
        value = self.doc.get(key, [])
        if not isinstance(value, list):
            raise GltfPlaceError(key, f"expected an array, got {quoted(value)}")
        return value

    def inside_file(self, uri: str, place: str) -> Path:
        """The file a relative ``uri`` names, refused unless it resolves inside the glTF's folder."""
        parsed = urllib.parse.urlsplit(uri)
        if parsed.scheme or parsed.netloc:
            raise GltfPlaceError(place, f"{quoted(uri)} is not a relative file path; only files inside the "
                                     "glTF file's folder and data URIs are read")
        rel = urllib.parse.unquote(parsed.path)
        if not rel or "\x00" in rel or Path(rel).is_absolute():
            raise GltfPlaceError(place, f"{quoted(uri)} is not a relative file path")
        target = (self.folder / rel).resolve()  # '..' and symbolic links resolved
        if not target.is_relative_to(self.folder):
            raise GltfPlaceError(place, f"{quoted(uri)} leads outside the glTF file's folder; not read")
        return target

    def _file_bytes(self, uri: str, place: str) -> bytes:
        target = self.inside_file(uri, place)
        try:
            return read_input_bytes(target, check_input(target, MAX_MESH_FILE_BYTES).st_size + 1)
        except MotionFileError as exc:
            raise GltfPlaceError(place, f"file {quoted(uri)}: {exc.problem}") from None

    @staticmethod
    def data_uri(uri: str, place: str) -> tuple[bytes, str | None]:
        head, sep, payload = uri.partition(",")
        if not sep or not head.endswith(";base64"):
            raise GltfPlaceError(place, "a data URI must be base64 encoded (data:...;base64,...)")
        try:
            data = base64.b64decode(payload, validate=True)
        except (binascii.Error, ValueError):
            raise GltfPlaceError(place, "the data URI is not valid base64") from None
        mime = head[5:].removesuffix(";base64") or None
        return data, mime

    def buffer(self, index: int) -> bytes:
        if index in self._loaded:
            return self._loaded[index]
        place = f"buffers[{index}]"
        b = self.buffers[index]
        if not isinstance(b, dict):
            raise GltfPlaceError(place, f"expected an object, got {quoted(b)}")
        length = b.get("byteLength")
        if not isinstance(length, int) or isinstance(length, bool) or length < 1:
            raise GltfPlaceError(f"{place}.byteLength", f"expected an integer >= 1, got {quoted(length)}")
        uri = b.get("uri")
        if uri is None:
            if self.gltf.binary is None or index != 0:
                raise GltfPlaceError(place, "the buffer has no uri and is not the GLB BIN chunk")
            data = self.gltf.binary
        elif not isinstance(uri, str):
            raise GltfPlaceError(f"{place}.uri", f"expected a string, got {quoted(uri)}")
        elif uri.startswith("data:"):
            data = self.data_uri(uri, f"{place}.uri")[0]
        else:
            data = self._file_bytes(uri, f"{place}.uri")
        if len(data) < length:
            raise GltfPlaceError(f"{place}.byteLength",
                                 f"declares {length:,} bytes but {len(data):,} are there")
        self._loaded[index] = data[:length]
        return self._loaded[index]

    def view_bytes(self, index: object, place: str) -> tuple[bytes, int, int, int | None]:
        """(buffer bytes, offset, length, stride) of bufferView ``index``, checked."""
        v = self._index(index, place, len(self.views), "bufferView")
        vp = f"bufferViews[{v}]"
        view = self.views[v]
        if not isinstance(view, dict):
            raise GltfPlaceError(vp, f"expected an object, got {quoted(view)}")
        b = self._index(view.get("buffer"), f"{vp}.buffer", len(self.buffers), "buffer")
        offset = self._count(view.get("byteOffset", 0), f"{vp}.byteOffset", 0)
        length = self._count(view.get("byteLength"), f"{vp}.byteLength", 1)
        data = self.buffer(b)
        if offset + length > len(data):
            raise GltfPlaceError(f"{vp}.byteLength", f"the view ends at byte {offset + length:,}, past the "
                                                 f"{len(data):,} bytes of buffer {b}")
        stride = view.get("byteStride")
        if stride is not None and (not isinstance(stride, int) or isinstance(stride, bool)
                                   or not 4 <= stride <= 252 or stride % 4):
            raise GltfPlaceError(f"{vp}.byteStride",
                              f"expected a multiple of 4 in [4, 252], got {quoted(stride)}")
        return data, offset, length, stride

    @staticmethod
    def _index(value: object, place: str, count: int, what: str) -> int:
        if not isinstance(value, int) or isinstance(value, bool):
            raise GltfPlaceError(place, f"expected the index of a {what}, got {quoted(value)}")
        if not 0 <= value < count:
            raise GltfPlaceError(place, f"no {what} {value}: the file has {count}")
        return value

    @staticmethod
    def _count(value: object, place: str, minimum: int) -> int:
        if not isinstance(value, int) or isinstance(value, bool) or value < minimum:
            raise GltfPlaceError(place, f"expected an integer >= {minimum}, got {quoted(value)}")
        return value

    def _raw(self, view: object, place: str, dtype: str, n: int, ncomp: int,
             byte_offset: int) -> npt.NDArray[Any]:
        data, v_offset, v_length, stride = self.view_bytes(view, place)
        size = np.dtype(dtype).itemsize
        element = size * ncomp
        stride = element if stride is None else stride
        if stride < element:
            raise GltfPlaceError(place, f"the bufferView's byteStride {stride} is less than an element "
                                     f"({element} bytes)")
        if (v_offset + byte_offset) % size:
            raise GltfPlaceError(place, f"byteOffset must be a multiple of the component size {size}")
        need = byte_offset + stride * (n - 1) + element
        if need > v_length:
            raise GltfPlaceError(place, f"{n:,} elements need {need:,} bytes of the bufferView, which has "
                                     f"{v_length:,}")
        return np.ndarray((n, ncomp), dtype=dtype, buffer=data, offset=v_offset + byte_offset,
                          strides=(stride, size))

    def read(self, index: object, place: str, types: tuple[str, ...], integer: bool = False) -> FloatArray:
        """Accessor ``index`` as ``(count, n)`` float64: floats as they are, normalized integers
        divided out, plain integers (``integer``: joints, indices) as they are."""
        i = self._index(index, place, len(self.accessors), "accessor")
        ap = f"accessors[{i}]"
        a = self.accessors[i]
        if not isinstance(a, dict):
            raise GltfPlaceError(ap, f"expected an object, got {quoted(a)}")
        kind, comp = a.get("type"), a.get("componentType")
        if kind not in types:
            raise GltfPlaceError(f"{ap}.type", f"{place} needs an accessor of type {' or '.join(types)}, "
                                            f"got {quoted(kind)}")
        if comp not in _COMPONENT_TYPES:
            raise GltfPlaceError(f"{ap}.componentType", f"unknown component type {quoted(comp)}")
        assert isinstance(kind, str) and isinstance(comp, int)
        n = self._count(a.get("count"), f"{ap}.count", 1)
        dtype, divisor = _COMPONENT_TYPES[comp]
        ncomp = _COMPONENTS[kind]
        if a.get("bufferView") is None:
            out = np.zeros((n, ncomp))
        else:
            offset = self._count(a.get("byteOffset", 0), f"{ap}.byteOffset", 0)
            out = self._raw(a["bufferView"], ap, dtype, n, ncomp, offset).astype(np.float64)
        sparse = a.get("sparse")
        if sparse is not None:
            out = self._sparse(sparse, f"{ap}.sparse", out, dtype, ncomp)
        if comp != _FLOAT and a.get("normalized") is True and not integer:
            out = np.maximum(out / divisor, -1.0)
        if not np.all(np.isfinite(out)):
            raise GltfPlaceError(ap, "holds a value that is not a finite number (NaN or infinity)")
        return out

    def _sparse(self, sparse: object, place: str, out: FloatArray, dtype: str, ncomp: int) -> FloatArray:
        if not isinstance(sparse, dict):
            raise GltfPlaceError(place, f"expected an object, got {quoted(sparse)}")
        count = self._count(sparse.get("count"), f"{place}.count", 1)
        idx, val = sparse.get("indices"), sparse.get("values")
        if not isinstance(idx, dict) or not isinstance(val, dict):
            raise GltfPlaceError(place, "needs indices and values objects")
        comp = idx.get("componentType")
        if comp not in (_UBYTE, _USHORT, _UINT):
            raise GltfPlaceError(f"{place}.indices.componentType",
                              f"expected 5121, 5123 or 5125, got {quoted(comp)}")
        assert isinstance(comp, int)
        where = self._raw(idx.get("bufferView"), f"{place}.indices", _COMPONENT_TYPES[comp][0], count, 1,
                          self._count(idx.get("byteOffset", 0), f"{place}.indices.byteOffset", 0))[:, 0]
        values = self._raw(val.get("bufferView"), f"{place}.values", dtype, count, ncomp,
                           self._count(val.get("byteOffset", 0), f"{place}.values.byteOffset", 0))
        if np.any(where >= out.shape[0]):
            raise GltfPlaceError(f"{place}.indices",
                                 f"an index is past the accessor's {out.shape[0]} elements")
        out = out.copy()
        out[where.astype(np.intp)] = values
        return out

    def image(self, index: int) -> MeshTexture:
        place = f"images[{index}]"
        images = self._list("images")
        if not 0 <= index < len(images) or not isinstance(images[index], dict):
            raise GltfPlaceError(place, "no such image")
        img = images[index]
        mime = img.get("mimeType") if isinstance(img.get("mimeType"), str) else None
        uri = img.get("uri")
        if img.get("bufferView") is not None:
            data, offset, length, _ = self.view_bytes(img["bufferView"], f"{place}.bufferView")
            return MeshTexture(bytes(data[offset:offset + length]), mime, place)
        if not isinstance(uri, str):
            raise GltfPlaceError(place, "the image has neither a bufferView nor a uri")
        if uri.startswith("data:"):
            data, from_uri = self.data_uri(uri, f"{place}.uri")
            return MeshTexture(data, mime or from_uri, place)
        return MeshTexture(self._file_bytes(uri, f"{place}.uri"), mime, place)


# ---------------------------------------------------------------------------
# Meshes


def _material(reader: _Reader, index: object, place: str) -> tuple[MeshMaterial, int]:
    """The primitive's material and the TEXCOORD set its base colour texture uses."""
    materials = reader._list("materials")
    if index is None:
        return MeshMaterial("default"), 0
    m = reader._index(index, place, len(materials), "material")
    mat = materials[m]
    mp = f"materials[{m}]"
    if not isinstance(mat, dict):
        raise GltfPlaceError(mp, f"expected an object, got {quoted(mat)}")
    name = mat.get("name") if isinstance(mat.get("name"), str) else f"material {m}"
    pbr = mat.get("pbrMetallicRoughness") or {}
    if not isinstance(pbr, dict):
        raise GltfPlaceError(f"{mp}.pbrMetallicRoughness", f"expected an object, got {quoted(pbr)}")
    color = _numbers(pbr.get("baseColorFactor"), f"{mp}.pbrMetallicRoughness.baseColorFactor", 4,
                     [1.0, 1.0, 1.0, 1.0])
    base = tuple(float(c) for c in np.clip(color, 0.0, 1.0))
    texture, texcoord = None, 0
    info = pbr.get("baseColorTexture")
    if isinstance(info, dict):
        tp = f"{mp}.pbrMetallicRoughness.baseColorTexture"
        texcoord = info.get("texCoord", 0) if isinstance(info.get("texCoord", 0), int) else 0
        try:
            textures = reader._list("textures")
            t = reader._index(info.get("index"), f"{tp}.index", len(textures), "texture")
            tex = textures[t]
            source = tex.get("source") if isinstance(tex, dict) else None
            if source is None:
                raise GltfPlaceError(f"textures[{t}].source", "the texture has no image this reader can use")
            texture = reader.image(reader._index(source, f"textures[{t}].source",
                                                 len(reader._list("images")), "image"))
        except GltfPlaceError as fail:
            reader.notes.append(f"{fail.place}: {fail.problem}; the base colour is drawn instead")
            texture = None
    return MeshMaterial(str(name), base, texture, mat.get("doubleSided") is True), int(texcoord)  # type: ignore[arg-type]


def _triangles(indices: IntArray, mode: int) -> IntArray:
    if mode == _TRIANGLES:
        n = indices.size // 3 * 3
        return indices[:n].reshape(-1, 3)
    if indices.size < 3:
        return np.zeros((0, 3), dtype=np.intp)
    k = np.arange(indices.size - 2)
    if mode == _STRIP:
        # Every other triangle of a strip flips its order, so all face the same way.
        a, b = np.where(k % 2 == 0, k, k + 1), np.where(k % 2 == 0, k + 1, k)
        tris = np.stack([indices[a], indices[b], indices[k + 2]], axis=1)
    else:
        tris = np.stack([np.full(k.size, indices[0]), indices[k + 1], indices[k + 2]], axis=1)
    return np.asarray(tris, dtype=np.intp)


def vertex_normals(positions: FloatArray, triangles: IntArray) -> FloatArray:
    """Area-weighted vertex normals ``(V, 3)`` of a triangle mesh (unit; +y where a vertex has none).

    Parameters
    ----------
    positions
        ``(V, 3)`` vertex positions.
    triangles
        ``(T, 3)`` vertex indices, counter-clockwise seen from outside.
    """
    p = positions
    face = np.cross(p[triangles[:, 1]] - p[triangles[:, 0]], p[triangles[:, 2]] - p[triangles[:, 0]])
    out = np.zeros_like(p)
    for c in range(3):
        np.add.at(out, triangles[:, c], face)
    norm = np.linalg.norm(out, axis=1, keepdims=True)
    return np.where(norm > 1e-20, out / np.maximum(norm, 1e-300), np.array([0.0, 1.0, 0.0]))


def _influences(sets: list[tuple[FloatArray, FloatArray]], place: str, joint_count: int,
                notes: list[str]) -> tuple[IntArray, FloatArray]:
    joints = np.concatenate([j for j, _ in sets], axis=1)
    weights = np.concatenate([w for _, w in sets], axis=1)
    bad = (joints < 0) | (joints >= joint_count) | (joints != np.round(joints))
    if np.any(bad):
        v, slot = (int(x[0]) for x in np.nonzero(bad))
        raise GltfPlaceError(f"{place}.attributes.JOINTS_{slot // 4}",
                          f"vertex {v} names joint {joints[v, slot]:g}, which the skin does not list "
                          f"(it has {joint_count} joints: 0 to {joint_count - 1})")
    if np.any(weights < 0.0):
        notes.append(f"{place}: negative vertex weights are read as 0")
        weights = np.maximum(weights, 0.0)
    if joints.shape[1] > MAX_INFLUENCES:
        many = int(np.count_nonzero(np.count_nonzero(weights > 0.0, axis=1) > MAX_INFLUENCES))
        order = np.argsort(-weights, axis=1, kind="stable")[:, :MAX_INFLUENCES]
        joints = np.take_along_axis(joints, order, axis=1)
        weights = np.take_along_axis(weights, order, axis=1)
        if many:
            notes.append(f"{place}: {many:,} vertices have more than {MAX_INFLUENCES} influences; the "
                         f"{MAX_INFLUENCES} largest are kept and renormalised")
    total = weights.sum(axis=1)
    empty = total <= 0.0
    off = ~empty & (np.abs(total - 1.0) > WEIGHT_SUM_TOLERANCE)
    if np.any(off):
        notes.append(f"{place}: the weights of {int(off.sum()):,} vertices do not sum to 1 (e.g. "
                     f"{float(total[off][0]):.4g}); renormalised")
    if np.any(empty):
        notes.append(f"{place}: {int(empty.sum()):,} vertices have no weight; they follow the skin's "
                     "first joint")
        weights = weights.copy()
        weights[empty] = 0.0
        weights[empty, 0] = 1.0
        joints = joints.copy()
        joints[empty, 0] = 0.0
        total = weights.sum(axis=1)
    return joints.astype(np.intp), weights / total[:, None]


def _primitive(reader: _Reader, prim: object, place: str, joint_count: int) -> MeshPrimitive | None:
    if not isinstance(prim, dict):
        raise GltfPlaceError(place, f"expected an object, got {quoted(prim)}")
    mode = prim.get("mode", _TRIANGLES)
    if mode not in (_TRIANGLES, _STRIP, _FAN):
        reader.notes.append(f"{place}: mode {quoted(mode)} (points or lines) is not drawn")
        return None
    attrs = prim.get("attributes")
    if not isinstance(attrs, dict) or "POSITION" not in attrs:
        raise GltfPlaceError(f"{place}.attributes", "the primitive has no POSITION")
    positions = reader.read(attrs["POSITION"], f"{place}.attributes.POSITION", ("VEC3",))
    count = positions.shape[0]

    def attribute(name: str, types: tuple[str, ...], integer: bool = False) -> FloatArray:
        out = reader.read(attrs[name], f"{place}.attributes.{name}", types, integer)
        if out.shape[0] != count:
            raise GltfPlaceError(f"{place}.attributes.{name}", f"has {out.shape[0]:,} elements; POSITION has "
                                                            f"{count:,}")
        return out

    if "indices" in prim and prim["indices"] is not None:
        raw = reader.read(prim["indices"], f"{place}.indices", ("SCALAR",), integer=True)[:, 0]
        if np.any(raw >= count):
            k = int(np.flatnonzero(raw >= count)[0])
            raise GltfPlaceError(f"{place}.indices", f"index {k} is {raw[k]:g}, past the {count:,} vertices")
        indices = raw.astype(np.intp)
    else:
        indices = np.arange(count, dtype=np.intp)
    triangles = _triangles(indices, int(mode))
    sets = []
    k = 0
    while f"JOINTS_{k}" in attrs:
        if f"WEIGHTS_{k}" not in attrs:
            raise GltfPlaceError(f"{place}.attributes", f"JOINTS_{k} without WEIGHTS_{k}")
        sets.append((attribute(f"JOINTS_{k}", ("VEC4",), integer=True), attribute(f"WEIGHTS_{k}", ("VEC4",))))
        k += 1
    if not sets:
        raise GltfPlaceError(f"{place}.attributes",
                             "a skinned mesh's primitive has no JOINTS_0 and WEIGHTS_0")
    joints, weights = _influences(sets, place, joint_count, reader.notes)
    material, texcoord = _material(reader, prim.get("material"), f"{place}.material")
    uvs = None
    if f"TEXCOORD_{texcoord}" in attrs:
        uvs = attribute(f"TEXCOORD_{texcoord}", ("VEC2",))
    elif material.texture is not None:
        reader.notes.append(f"{place}: the texture uses TEXCOORD_{texcoord}, which the primitive lacks; the "
                            "base colour is drawn instead")
        material = MeshMaterial(material.name, material.base_color, None, material.double_sided)
    if "NORMAL" in attrs:
        normals = attribute("NORMAL", ("VEC3",))
        length = np.linalg.norm(normals, axis=1, keepdims=True)
        normals = np.where(length > 1e-12, normals / np.maximum(length, 1e-300), np.array([0.0, 1.0, 0.0]))
    else:
        normals = vertex_normals(positions, triangles)
        reader.notes.append(f"{place}: no NORMAL; vertex normals computed from the triangles")
    return MeshPrimitive(positions, normals, uvs, joints, weights, triangles, material)


def _skinned_mesh(reader: _Reader, node_index: int, node: Mapping[str, Any], names: list[str],
                  world: list[FloatArray]) -> SkinnedMesh | None:
    place = f"nodes[{node_index}]"
    meshes, skins = reader._list("meshes"), reader._list("skins")
    m = reader._index(node.get("mesh"), f"{place}.mesh", len(meshes), "mesh")
    s = reader._index(node.get("skin"), f"{place}.skin", len(skins), "skin")
    skin = skins[s]
    sp = f"skins[{s}]"
    if not isinstance(skin, dict) or not isinstance(skin.get("joints"), list) or not skin["joints"]:
        raise GltfPlaceError(f"{sp}.joints", "the skin lists no joints")
    joint_nodes = tuple(reader._index(j, f"{sp}.joints[{k}]", len(names), "node")
                        for k, j in enumerate(skin["joints"]))
    count = len(joint_nodes)
    if skin.get("inverseBindMatrices") is None:
        inverse_bind = np.repeat(np.eye(4)[None], count, axis=0)
    else:
        ibm = reader.read(skin["inverseBindMatrices"], f"{sp}.inverseBindMatrices", ("MAT4",))
        if ibm.shape[0] != count:
            raise GltfPlaceError(f"{sp}.inverseBindMatrices",
                                 f"has {ibm.shape[0]} matrices for {count} joints")
        inverse_bind = ibm.reshape(count, 4, 4).transpose(0, 2, 1).copy()  # column-major in the file
    mesh = meshes[m]
    mp = f"meshes[{m}]"
    if not isinstance(mesh, dict) or not isinstance(mesh.get("primitives"), list):
        raise GltfPlaceError(f"{mp}.primitives", "the mesh has no primitives array")
    if mesh.get("weights") is not None or any(isinstance(p, dict) and p.get("targets")
                                             for p in mesh["primitives"]):
        reader.notes.append(f"{mp}: morph targets are not drawn (the mesh is drawn at its base shape)")
    prims = []
    for k, prim in enumerate(mesh["primitives"]):
        made = _primitive(reader, prim, f"{mp}.primitives[{k}]", count)
        if made is not None:
            prims.append(made)
    if not prims:
        return None
    joint_scales = np.stack([np.linalg.norm(world[j][:3, :3], axis=0) for j in joint_nodes])
    name = mesh.get("name") if isinstance(mesh.get("name"), str) and mesh.get("name") else names[node_index]
    return SkinnedMesh(str(name), node_index, s, joint_nodes, tuple(names[j] for j in joint_nodes),
                       inverse_bind, joint_scales, world[node_index], tuple(prims))


def skinned_meshes(gltf: GltfFile) -> MeshFile:
    """The skinned meshes of a read glTF file (see the module docstring).

    Parameters
    ----------
    gltf
        From :func:`engine.formats.gltf_import.read_gltf` (not modified).

    Returns
    -------
    MeshFile
        Every node with a mesh and a skin, in node order (none: an empty tuple), and notes.

    Raises
    ------
    MotionFileError
        For a problem that keeps a skinned mesh from being read, naming the file and the
        JSON path.
    """
    notes: list[str] = []
    try:
        reader = _Reader(gltf, notes)
        nodes = reader._list("nodes")
        names = node_names(gltf.document)
        world = _world_matrices(nodes)
        out = []
        for i, node in enumerate(nodes):
            if node.get("mesh") is not None and node.get("skin") is not None:
                made = _skinned_mesh(reader, i, node, names, world)
                if made is not None:
                    out.append(made)
            elif node.get("mesh") is not None:
                notes.append(f"nodes[{i}]: mesh without a skin ({names[i]!r}) is not drawn")
    except GltfPlaceError as fail:
        raise MotionFileError(escaped(str(gltf.path)), fail.place, fail.problem) from None
    return MeshFile(gltf.path, tuple(out), tuple(notes))


def read_skinned_meshes(path: str | os.PathLike[str]) -> MeshFile:
    """Read the skinned meshes of a ``.gltf`` or ``.glb`` file (:func:`skinned_meshes`).

    Raises
    ------
    MotionFileError
        For a file that cannot be read (:func:`engine.formats.gltf_import.read_gltf`) or a
        skinned mesh in it that cannot.
    """
    return skinned_meshes(read_gltf(path))


__all__ = ["MAX_INFLUENCES", "MeshFile", "MeshMaterial", "MeshPrimitive", "MeshTexture", "SkinnedMesh",
           "WEIGHT_SUM_TOLERANCE", "node_names", "read_skinned_meshes", "skinned_meshes", "vertex_normals"]
