"""The user's character: a glTF file's skinned meshes bound to the skeleton of its motion.

A thin, Qt-free adapter between :mod:`engine.formats.gltf_mesh` (what the file holds) and
the renderer (:class:`app.render.figure_renderer.FigureRenderer` draws it with
``shaders/mesh.glsl``). No emphasis math here: the poses come from the engine
(:func:`app.render.poses.poses_at`), and each joint's skinning matrix is

    world(joint) @ scale(joint) @ rest_scale(joint) @ inverse_bind(joint)

where ``world`` is the object's rotation and joint position from the engine's forward
kinematics, ``scale`` the shape emphasis as the bone's scale about its joint (``size``
along the bone, the cross-section ``cross`` across it when volume is preserved, as
the boxes are scaled), and ``rest_scale`` the joint node's world scale at rest, which
the engine's skeleton folds into its offsets.

:func:`load_character` never raises for a bad mesh: it returns no character and notes
saying why (the figure is then drawn with boxes).
"""

from __future__ import annotations

import io
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from engine.errors import EmphasisError
from engine.model.motion import Motion
from engine.model.skeleton import Pose, Skeleton

if TYPE_CHECKING:  # the reader is imported when a file is read (format readers load slowly)
    from engine.formats.gltf_mesh import MeshTexture, SkinnedMesh

FloatArray = npt.NDArray[np.float64]
#: File suffixes that may carry a character.
CHARACTER_SUFFIXES = (".glb", ".gltf")
#: Largest texture side uploaded (larger images are scaled down: a CPU rasteriser samples them).
MAX_TEXTURE_SIDE = 2048
#: Vertices skinned on the CPU to frame the camera and place the floor (a subset of a large mesh).
FRAMING_VERTICES = 2000
#: The floor shadow is drawn from a coarser copy of the mesh: its vertices merged on a grid of
#: this many cells along the mesh's longest side (a CPU rasteriser pays per triangle, and a
#: flat shadow shows no facets).
SHADOW_GRID_CELLS = 40
#: Coarser copies of the mesh drawn while its triangles are small on screen (a CPU rasteriser pays
#: per triangle, and a triangle under a pixel or two costs as much as a large one): vertices
#: clustered on grids of these many cells along the mesh's longest side, finest first.
DETAIL_GRID_CELLS = (192, 96, 48)
#: A coarser copy is drawn while one of its grid cells, moved by the joints, spans at most this
#: many pixels at the figure's nearest point (its vertices then move by under a pixel).
DETAIL_CELL_PIXELS = 1.0
#: A coarser copy is kept only when it has at most this fraction of the finer one's triangles.
DETAIL_MIN_REDUCTION = 0.8
#: Rounds of renumbering and sorting in :func:`cache_order` (more change little).
CACHE_ORDER_ROUNDS = 3


@dataclass(frozen=True, eq=False)
class CharacterPart:
    """One draw call: the primitives of one material, joints indexed into :attr:`Character.objects`.

    ``vertices`` ``(V, 16)`` float32 rows: position 3, normal 3, uv 2, joints 4, weights 4;
    ``triangles`` ``(T, 3)`` uint32; ``texture`` ``(H, W, 4)`` uint8 RGBA, row 0 at v = 0
    (the image's top, as glTF's texture coordinates have it), or None. ``closed``: the
    triangles close up, wound counter-clockwise seen from outside (:func:`closed_outward`), so
    from outside its back faces always lie behind its front faces and are never seen, even
    where the material is double-sided.
    """

    vertices: npt.NDArray[np.float32]
    triangles: npt.NDArray[np.uint32]
    base_color: tuple[float, float, float, float]
    texture: npt.NDArray[np.uint8] | None
    double_sided: bool
    closed: bool = False

    @property
    def culled(self) -> bool:
        """Whether its back faces are culled: single-sided, or closed (its back faces hidden)."""
        return not self.double_sided or self.closed


@dataclass(frozen=True, eq=False)
class DetailLevel:
    """A coarser copy of a character's parts over the same vertices: ``cell`` the bind-space size
    of its grid cells; ``triangles`` per part ``(T, 3)`` uint32 indices into that part's
    :attr:`CharacterPart.vertices`, wound as the part's triangles are."""

    cell: float
    triangles: tuple[npt.NDArray[np.uint32], ...]

    @property
    def triangle_count(self) -> int:
        return sum(int(t.shape[0]) for t in self.triangles)


@dataclass(frozen=True, eq=False)
class Character:
    """Skinned meshes bound to ``skeleton``'s objects.

    ``objects`` ``(J,)``: the skeleton object each skin joint follows; ``bind`` ``(J, 4, 4)``:
    rest scale times inverse bind matrix; ``bone_axis`` ``(J, 3)``: the object's unit bone
    axis (the emphasis scales along it); ``joint_corners`` ``(J, 8, 4)``: the bind-space box
    around the vertices each joint moves (every skinned vertex lies in the convex hull of
    these boxes moved by their joints, so they bound the drawn mesh); ``influenced`` ``(J,)``
    which joints move any vertex; ``framing`` ``(S, 3)`` positions, ``(S, 4)`` joints and
    weights of the vertices skinned on the CPU for the camera and the floor.
    """

    skeleton: Skeleton
    objects: npt.NDArray[np.intp]
    bind: FloatArray
    bone_axis: FloatArray
    parts: tuple[CharacterPart, ...]
    joint_corners: FloatArray
    influenced: npt.NDArray[np.bool_]
    framing: tuple[FloatArray, npt.NDArray[np.intp], FloatArray]
    triangle_count: int
    source: Path
    #: The coarse copy the floor shadow is drawn from (:func:`shadow_proxy`): vertices
    #: ``(C, 16)`` laid out as :attr:`CharacterPart.vertices`, triangles ``(S, 3)``.
    shadow: CharacterPart | None = None
    #: Coarser copies of :attr:`parts` (:func:`detail_levels`), finest first.
    levels: tuple[DetailLevel, ...] = ()

    @property
    def joint_count(self) -> int:
        return int(self.objects.size)


@dataclass(frozen=True)
class CharacterLoad:
    """What :func:`load_character` found: the character (None: draw boxes) and notes for the user."""

    character: Character | None
    notes: tuple[str, ...]

    def summary(self) -> str:
        """One status-bar line: the character drawn, or why not, and the notes."""
        if self.character is not None:
            c = self.character
            head = f"character: {c.triangle_count:,} triangles, {c.joint_count} joints"
        else:
            head = "no character mesh drawn (boxes)"
        return "; ".join([head, *self.notes]) if self.notes else head


def has_character_file(path: str | os.PathLike[str] | None) -> bool:
    """Whether ``path`` is a file that may carry a skinned mesh (glTF)."""
    return path is not None and Path(path).suffix.lower() in CHARACTER_SUFFIXES


def decode_texture(texture: MeshTexture) -> npt.NDArray[np.uint8]:
    """The image as ``(H, W, 4)`` RGBA uint8 (at most :data:`MAX_TEXTURE_SIDE` on a side).

    Raises
    ------
    ValueError
        When Pillow cannot decode it (the message says so, naming the image's JSON path).
    """
    from PIL import Image

    try:
        with Image.open(io.BytesIO(texture.data)) as image:
            image.load()
            rgba = image.convert("RGBA")
    except (OSError, ValueError, Image.DecompressionBombError, SyntaxError) as exc:
        raise ValueError(f"{texture.place}: the image cannot be decoded ({exc})") from None
    if max(rgba.size) > MAX_TEXTURE_SIDE:
        rgba.thumbnail((MAX_TEXTURE_SIDE, MAX_TEXTURE_SIDE))
    return np.ascontiguousarray(np.asarray(rgba, dtype=np.uint8))


def _object_names(motion: Motion, mesh: SkinnedMesh) -> list[str]:
    """The object name of each skin joint: through the motion's record of which node each
    object came from when it has one, else the reader's naming rule."""
    gltf = motion.source.get("gltf") if isinstance(motion.source, Mapping) else None
    nodes = gltf.get("nodes") if isinstance(gltf, Mapping) else None
    by_node = {int(v): str(k) for k, v in nodes.items()} if isinstance(nodes, Mapping) else {}
    return [by_node.get(n, name) for n, name in zip(mesh.joint_nodes, mesh.joint_names, strict=True)]


def _framing_subset(positions: FloatArray, joints: npt.NDArray[np.intp], weights: FloatArray,
                    count: int) -> npt.NDArray[np.intp]:
    """Indices of at most about ``count`` vertices: every vertex of a small mesh; of a large
    one the extremes along x, y and z of each joint's vertices and an even spread."""
    n = positions.shape[0]
    if n <= count:
        return np.arange(n)
    picks = [np.linspace(0, n - 1, count // 2).round().astype(np.intp)]
    main = joints[np.arange(n), np.argmax(weights, axis=1)]
    for j in np.unique(main):
        idx = np.flatnonzero(main == j)
        p = positions[idx]
        picks.append(idx[np.concatenate([np.argmin(p, axis=0), np.argmax(p, axis=0)])])
    return np.unique(np.concatenate(picks))


def main_joints(vertices: npt.NDArray[np.float32]) -> npt.NDArray[np.int64]:
    """The joint of largest weight of each vertex row (laid out as :attr:`CharacterPart.vertices`)."""
    joints = vertices[:, 8:12]
    weights = vertices[:, 12:16]
    picked = joints[np.arange(vertices.shape[0]), np.argmax(weights, axis=1)]
    out: npt.NDArray[np.int64] = np.rint(picked).astype(np.int64)
    return out


def shadow_proxy(parts: tuple[CharacterPart, ...], cells: int = SHADOW_GRID_CELLS) -> CharacterPart | None:
    """A coarse copy of ``parts`` for the floor shadow: vertices that fall in one cell of a
    grid (``cells`` along the longest side of the bind-space bounds) and follow the same main
    joint (:func:`main_joints`) merge into one, which moves as the first of them does (vertices
    of two bones never merge: posed, they part); triangles left with fewer than three corners
    go. Single-sided (its faces away from the light culled, windings kept) when every part is
    and the mesh is closed (:func:`is_closed`)."""
    if not parts:
        return None
    vertices = np.concatenate([p.vertices for p in parts])
    offsets = np.cumsum([0] + [p.vertices.shape[0] for p in parts[:-1]])
    triangles = np.concatenate([p.triangles.astype(np.int64) + o
                                for p, o in zip(parts, offsets, strict=True)])
    positions = vertices[:, :3].astype(np.float64)
    lo, hi = positions.min(axis=0), positions.max(axis=0)
    size = max(float(np.max(hi - lo)), 1e-12) / cells
    cell = np.floor((positions - lo) / size).astype(np.int64)
    side = cells + 2
    keys = ((main_joints(vertices) * side + cell[:, 0]) * side + cell[:, 1]) * side + cell[:, 2]
    unique, first, cluster = np.unique(keys, return_index=True, return_inverse=True)
    merged = vertices[first].copy()
    merged[:, :3] = np.asarray([np.bincount(cluster, positions[:, k]) for k in range(3)]).T / np.bincount(
        cluster)[:, None]
    tri = cluster.reshape(-1)[triangles]
    keep = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
    tri = _unique_wound(tri[keep])
    if tri.shape[0] == 0 or unique.size == 0:
        return None
    # Culled to the faces towards the light only where that is the whole shadow: a closed mesh
    # (double-sided or not: every line along the light enters it through a face towards the light).
    double_sided = not is_closed(positions, triangles)
    return CharacterPart(merged.astype(np.float32), tri.astype(np.uint32), (1.0, 1.0, 1.0, 1.0), None,
                         double_sided)


def is_closed(positions: FloatArray, triangles: npt.NDArray[np.integer]) -> bool:
    """Whether ``triangles`` over ``positions`` close up: with vertices at one place welded (a
    texture seam splits them), every edge is met the other way round by a neighbouring triangle
    (a watertight surface, wound consistently). Its faces towards a light then cast its whole shadow."""
    if triangles.size == 0:
        return False
    lo = positions.min(axis=0)
    step = max(float(np.max(positions.max(axis=0) - lo)), 1e-12) * 1e-6
    _, weld = np.unique(np.round((positions - lo) / step).astype(np.int64), axis=0, return_inverse=True)
    tri = weld.reshape(-1)[np.asarray(triangles, dtype=np.int64)]
    tri = tri[(tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])]
    edges = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    count = int(weld.max()) + 1
    forward = np.unique(edges[:, 0] * count + edges[:, 1])
    backward = np.unique(edges[:, 1] * count + edges[:, 0])
    return forward.size == backward.size and bool(np.all(forward == backward))


def closed_outward(positions: FloatArray, triangles: npt.NDArray[np.integer]) -> bool:
    """Whether ``triangles`` over ``positions`` close up (:func:`is_closed`) wound counter-clockwise
    seen from outside (a positive signed volume). Seen from outside such a surface, every back
    face lies behind a front face: culling them draws the same picture for less."""
    if not is_closed(positions, triangles):
        return False
    tri = np.asarray(triangles, dtype=np.int64)
    a, b, c = positions[tri[:, 0]], positions[tri[:, 1]], positions[tri[:, 2]]
    return float(np.einsum("ij,ij->", a - a.mean(axis=0), np.cross(b - a, c - a))) > 0.0


def _by_corners(tri: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
    """``tri``'s rows (each kept as it is wound) ordered by their smallest, then largest index."""
    if tri.shape[0] == 0:
        return tri
    out: npt.NDArray[np.int64] = tri[np.lexsort((tri.max(axis=1), tri.min(axis=1)))]
    return out


def cache_order(
    vertex_count: int, triangle_sets: list[npt.NDArray[np.integer]], rounds: int = CACHE_ORDER_ROUNDS,
) -> tuple[npt.NDArray[np.int64], list[npt.NDArray[np.uint32]]]:
    """The same triangles over the same vertices, renumbered and reordered so that consecutive
    triangles share vertices: a CPU rasteriser (Mesa's llvmpipe) runs the vertex stage once per
    vertex fetched into a small cache keyed by index, so a triangle list whose neighbours use
    nearby indices skins each vertex about once instead of up to three times per triangle.

    ``triangle_sets`` ``(T_k, 3)`` index the same ``vertex_count`` vertices (a part's full mesh
    first, which sets the order, then its coarser copies). Returns ``(perm, sets)``: the new
    vertex ``i`` is the old vertex ``perm[i]``, and each set's triangles renumbered, every
    triangle wound as it was (only the order of the triangles changes, and which corner comes
    first). Drawn with a depth test, the picture is the same.
    """
    perm = np.arange(vertex_count, dtype=np.int64)
    tri = np.asarray(triangle_sets[0], dtype=np.int64).reshape(-1, 3)
    for _ in range(rounds):
        tri = _by_corners(tri)
        flat = tri.reshape(-1)
        used = flat[np.sort(np.unique(flat, return_index=True)[1])]  # in order of first use
        unused = np.setdiff1d(np.arange(vertex_count), used)
        order = np.concatenate([used, unused])
        inverse = np.empty(vertex_count, dtype=np.int64)
        inverse[order] = np.arange(vertex_count)
        tri = inverse[tri]
        perm = perm[order]
    inverse = np.empty(vertex_count, dtype=np.int64)
    inverse[perm] = np.arange(vertex_count)
    sets = [_by_corners(tri)] + [_by_corners(inverse[np.asarray(t, dtype=np.int64).reshape(-1, 3)])
                                 for t in triangle_sets[1:]]
    return perm, [t.astype(np.uint32) for t in sets]


def _unique_wound(tri: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
    """``tri`` without repeats, each triangle rotated to start at its smallest index (the same
    winding), in first-seen order."""
    start = np.argmin(tri, axis=1) if tri.size else np.zeros(0, dtype=np.intp)
    rows = np.arange(tri.shape[0])[:, None]
    tri = tri[rows, (start[:, None] + np.arange(3)) % 3]
    _, unique = np.unique(tri, axis=0, return_index=True)
    out: npt.NDArray[np.int64] = tri[np.sort(unique)]
    return out


def cluster_triangles(positions: FloatArray, triangles: npt.NDArray[np.integer], lo: FloatArray,
                      cell: float, groups: npt.NDArray[np.integer] | None = None) -> npt.NDArray[np.uint32]:
    """``triangles`` with every vertex replaced by the vertex of its grid cell (cells ``cell``
    wide from ``lo``) nearest the cell's centroid; triangles left with fewer than three corners
    go, and so do repeats. Each kept triangle keeps its winding (back-face culling stays right).
    ``groups`` ``(V,)``: vertices of different groups (their main joints) never share a cluster."""
    cells = np.floor((positions - lo) / cell).astype(np.int64)
    if groups is not None:
        cells = np.concatenate([cells, np.asarray(groups, dtype=np.int64).reshape(-1, 1)], axis=1)
    _, cluster = np.unique(cells, axis=0, return_inverse=True)
    cluster = cluster.reshape(-1)
    count = int(cluster.max()) + 1 if cluster.size else 0
    sums = np.stack([np.bincount(cluster, positions[:, k], count) for k in range(3)], axis=1)
    centroid = sums.astype(np.float64) / np.bincount(cluster, minlength=count)[:, None]
    distance = np.linalg.norm(positions - centroid[cluster], axis=1)
    order = np.lexsort((distance, cluster))  # per cluster, nearest its centroid first
    first = order[np.r_[True, cluster[order][1:] != cluster[order][:-1]]] if order.size else order
    representative = np.empty(count, dtype=np.int64)
    representative[cluster[first]] = first
    tri = representative[cluster[triangles.astype(np.int64)]]
    keep = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
    kept: npt.NDArray[np.uint32] = _unique_wound(tri[keep]).astype(np.uint32)
    return kept


def detail_levels(parts: tuple[CharacterPart, ...],
                  grid_cells: tuple[int, ...] = DETAIL_GRID_CELLS) -> tuple[DetailLevel, ...]:
    """Coarser copies of ``parts`` (:func:`cluster_triangles` on grids of ``grid_cells`` cells along
    the longest side of their bind-space bounds, vertices of different main joints apart), each
    kept only when it has at most :data:`DETAIL_MIN_REDUCTION` of the triangles of the finer
    copy before it."""
    if not parts:
        return ()
    positions = [p.vertices[:, :3].astype(np.float64) for p in parts]
    lo = np.min([p.min(axis=0) for p in positions], axis=0)
    hi = np.max([p.max(axis=0) for p in positions], axis=0)
    extent = max(float(np.max(hi - lo)), 1e-12)
    levels: list[DetailLevel] = []
    finer = sum(int(p.triangles.shape[0]) for p in parts)
    for cells in grid_cells:
        cell = extent / cells
        level = DetailLevel(cell, tuple(cluster_triangles(pos, p.triangles, lo, cell, main_joints(p.vertices))
                                        for pos, p in zip(positions, parts, strict=True)))
        if level.triangle_count <= DETAIL_MIN_REDUCTION * finer:
            levels.append(level)
            finer = level.triangle_count
    return tuple(levels)


def detail_for(character: Character, matrices: FloatArray, view_projection: FloatArray,
               panel_height: int, max_pixels: float = DETAIL_CELL_PIXELS) -> int:
    """Which copy of ``character`` to draw posed by ``matrices`` ``(F, J, 4, 4)`` in a panel
    ``panel_height`` pixels high seen through ``view_projection`` (a perspective one): 0 the
    full mesh, ``k`` its level ``k - 1``, the coarsest whose cell spans at most ``max_pixels``
    at the mesh's nearest bound point (any scale of the joints counted)."""
    if not character.levels or matrices.size == 0:
        return 0
    clip = mesh_corners(character, matrices) @ view_projection.T
    depth = float(np.min(clip[:, 3]))
    if not math.isfinite(depth) or depth <= 1e-9:
        return 0
    stretch = float(np.max(np.linalg.norm(matrices[:, character.influenced, :3, :3], axis=-2)))
    # Row 1 of projection @ view is the focal length times the camera's unit up axis (and a
    # translation): its length is the focal length, and [-1, 1] in y spans the panel's height.
    focal = float(np.linalg.norm(view_projection[1, :3]))
    pixels = focal * panel_height / 2.0 / depth * stretch
    chosen = 0
    for k, level in enumerate(character.levels, start=1):
        if level.cell * pixels <= max_pixels:
            chosen = k
    return chosen


def build_character(meshes: tuple[SkinnedMesh, ...], motion: Motion, source: Path,
                    notes: list[str]) -> Character | None:
    """Bind ``meshes`` to ``motion``'s skeleton (a mesh whose joints it lacks is left out with a
    note); None when none is left. Textures that cannot be decoded: a note and the base colour."""
    skeleton = motion.skeleton
    index = {name: i for i, name in enumerate(skeleton.names)}
    objects: list[int] = []
    binds: list[FloatArray] = []
    parts: list[CharacterPart] = []
    positions_all, joints_all, weights_all = [], [], []
    for mesh in meshes:
        names = _object_names(motion, mesh)
        missing = [n for n in names if n not in index]
        if missing:
            notes.append(f"mesh {mesh.name!r}: its skin's joint {missing[0]!r} is not in the motion's "
                         "skeleton (another skin's?); not drawn")
            continue
        offset = len(objects)
        objects.extend(index[n] for n in names)
        scale = np.zeros((len(names), 4, 4))
        scale[:, [0, 1, 2], [0, 1, 2]] = mesh.joint_scales
        scale[:, 3, 3] = 1.0
        binds.append(scale @ mesh.inverse_bind)
        for prim in mesh.primitives:
            texture = None
            if prim.material.texture is not None:
                try:
                    texture = decode_texture(prim.material.texture)
                except ValueError as exc:
                    notes.append(f"{exc}; the base colour is drawn instead")
            v = prim.positions.shape[0]
            uvs = prim.uvs if prim.uvs is not None and texture is not None else np.zeros((v, 2))
            vertices = np.concatenate([prim.positions, prim.normals, uvs, prim.joints + offset, prim.weights],
                                      axis=1).astype(np.float32)
            closed = prim.material.double_sided and closed_outward(prim.positions, prim.triangles)
            parts.append(CharacterPart(vertices, prim.triangles.astype(np.uint32), prim.material.base_color,
                                       texture, prim.material.double_sided, closed))
            positions_all.append(prim.positions)
            joints_all.append(prim.joints + offset)
            weights_all.append(prim.weights)
    if not parts:
        return None
    objects_arr = np.asarray(objects, dtype=np.intp)
    axes = np.array([skeleton.objects[i].segment.bone_axis for i in objects], dtype=np.float64).reshape(-1, 3)
    axes /= np.maximum(np.linalg.norm(axes, axis=1, keepdims=True), 1e-12)
    positions = np.concatenate(positions_all)
    joints = np.concatenate(joints_all)
    weights = np.concatenate(weights_all)
    count = objects_arr.size
    lo = np.full((count, 3), np.inf)
    hi = np.full((count, 3), -np.inf)
    for slot in range(joints.shape[1]):
        used = weights[:, slot] > 0.0
        np.minimum.at(lo, joints[used, slot], positions[used])
        np.maximum.at(hi, joints[used, slot], positions[used])
    influenced = np.all(np.isfinite(lo), axis=1)
    lo = np.where(influenced[:, None], lo, 0.0)
    hi = np.where(influenced[:, None], hi, 0.0)
    corners = np.ones((count, 8, 4))
    for c in range(8):
        pick = [(c >> axis) & 1 for axis in range(3)]
        corners[:, c, :3] = np.where(np.array(pick, dtype=bool), hi, lo)
    subset = _framing_subset(positions, joints, weights, FRAMING_VERTICES)
    triangles = sum(int(p.triangles.shape[0]) for p in parts)
    return Character(skeleton, objects_arr, np.concatenate(binds), axes, tuple(parts), corners, influenced,
                     (positions[subset], joints[subset], weights[subset]), triangles, source,
                     shadow_proxy(tuple(parts)), detail_levels(tuple(parts)))


def load_character(path: str | os.PathLike[str] | None, motion: Motion) -> CharacterLoad:
    """The character in ``path`` for ``motion`` (read from that file), or none and why.

    Not a glTF file, or one without skinned meshes: no character and no note (BVH and
    JSON motions are drawn with boxes). A file whose meshes cannot be read: no character
    and the reader's error as the note; it never raises for what the file holds.
    """
    if path is None or not has_character_file(path):
        return CharacterLoad(None, ())
    from engine.formats.gltf_mesh import read_skinned_meshes

    p = Path(path)
    try:
        found = read_skinned_meshes(p)
    except EmphasisError as exc:
        return CharacterLoad(None, (f"the mesh cannot be read: {exc}",))
    notes = list(found.notes)
    if not found.meshes:
        return CharacterLoad(None, tuple(notes))
    character = build_character(found.meshes, motion, p, notes)
    return CharacterLoad(character, tuple(notes))


def joint_matrices(character: Character, pose: Pose) -> FloatArray:
    """``(F, J, 4, 4)`` skinning matrices of every joint at every frame of ``pose`` (a pose of
    ``character.skeleton``, e.g. from :func:`app.render.poses.poses_at`)."""
    obj = character.objects
    rot = pose.rotation[:, obj]
    size = pose.size[:, obj]
    cross = size if pose.cross is None else pose.cross[:, obj]
    b = character.bone_axis
    along = np.einsum("ji,jk->jik", b, b)
    scale = cross[..., None, None] * np.eye(3) + (size - cross)[..., None, None] * along
    world = np.zeros((*rot.shape[:2], 4, 4))
    world[..., :3, :3] = rot @ scale
    world[..., :3, 3] = pose.joint[:, obj]
    world[..., 3, 3] = 1.0
    out: FloatArray = world @ character.bind
    return out


def mesh_corners(character: Character, matrices: FloatArray) -> FloatArray:
    """``(M, 4)`` homogeneous points whose convex hull holds the skinned mesh posed by
    ``matrices`` ``(F, J, 4, 4)`` (:func:`joint_matrices`): a conservative bound."""
    m = matrices[:, character.influenced]
    corners = character.joint_corners[character.influenced]
    out: FloatArray = np.einsum("fjab,jcb->fjca", m, corners).reshape(-1, 4)
    return out


def skinned_points(character: Character, matrices: FloatArray) -> FloatArray:
    """``(F * S, 3)`` the framing vertices skinned by ``matrices`` ``(F, J, 4, 4)``."""
    positions, joints, weights = character.framing
    homogeneous = np.concatenate([positions, np.ones((positions.shape[0], 1))], axis=1)
    blended = np.einsum("sk,fskab->fsab", weights, matrices[:, joints])
    out: FloatArray = np.einsum("fsab,sb->fsa", blended, homogeneous)[..., :3].reshape(-1, 3)
    return out
