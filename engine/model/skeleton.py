"""Hierarchical skeletons and forward kinematics.

A skeleton is a tree of named objects (paper Fig. 2). Each object rotates about
the x, y and z axes of its own local frame at its joint with its parent. Its
joint sits at ``offset`` in the parent's frame; its segment is a box that starts
at the joint and runs ``length`` along ``bone_axis`` (a unit vector in the
object's frame), ``width`` and ``depth`` across, so it can be drawn and its far
end is known.

Rotation order ``"ZXY"`` means the local rotation is ``Rz @ Rx @ Ry``: intrinsic
rotations applied in the listed order, the BVH convention.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any, TypeVar

import numpy as np
import numpy.typing as npt

from engine.errors import EmphasisError
from engine.types import FloatArray, IntArray

AXES: tuple[str, str, str] = ("x", "y", "z")
ROTATION_ORDERS: tuple[str, ...] = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")


class SkeletonError(EmphasisError):
    """The object tree is malformed (unknown parent, cycle, duplicate name...)."""


@dataclass(frozen=True)
class Segment:
    """The drawable box of an object, in the object's own frame, starting at its joint."""

    length: float
    width: float = 0.1
    depth: float = 0.1
    bone_axis: tuple[float, float, float] = (0.0, 1.0, 0.0)

    def far_end(self) -> FloatArray:
        """The far end of the segment in the object's frame."""
        return np.asarray(self.bone_axis, dtype=np.float64) * self.length


@dataclass(frozen=True)
class SkeletonObject:
    """One node of the tree.

    ``check`` overrides the shape emphasis sign (+1 always opening, -1 always
    closing) for rigs whose geometry misleads; ``None`` lets forward kinematics decide.

    ``scale`` is a rest scale along the object's own x, y, z axes, applied after its
    rotation (a glTF node's static non-uniform scale): it scales the object's segment
    and its children's offsets, and so, as in glTF, everything below it. ``(1, 1, 1)``
    (every skeleton but an imported glTF rig's) leaves forward kinematics as it was.
    """

    name: str
    parent: str | None
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    segment: Segment = field(default_factory=lambda: Segment(0.0))
    rotation_order: str = "XYZ"
    check: int | None = None
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)


def find_cycle(names: Iterable[str], parent_of: Callable[[str], str | None]) -> list[str] | None:
    """The first cycle of a parent relation, as ``[a, b, ..., a]``, or None; linear in the objects.

    Parameters
    ----------
    names
        Every object's name; ``parent_of`` must be defined on each and return one of
        them or None (the caller checks unknown parents first).
    parent_of
        The parent's name of an object, or None for a root.

    Returns
    -------
    list of str or None
        The walk from the first object (in ``names`` order) whose ancestors loop, up to
        the name met twice; None when the relation is a forest.
    """
    done: set[str] = set()
    for start in names:
        walk: list[str] = []
        on_walk: set[str] = set()
        node: str | None = start
        while node is not None and node not in done:
            if node in on_walk:
                return [*walk, node]
            walk.append(node)
            on_walk.add(node)
            node = parent_of(node)
        done.update(walk)
    return None


@dataclass(frozen=True)
class Skeleton:
    """A validated object tree, objects stored parents-first.

    Construct with :meth:`Skeleton.build`, which validates and orders the objects.
    """

    objects: tuple[SkeletonObject, ...]
    parent_index: tuple[int, ...]
    #: Answers derived once from the (immutable) objects: an explicit field, neither
    #: compared nor hashed nor pickled (a copy derives its own).
    _derived: dict[str, Any] = field(default_factory=dict, init=False, repr=False, compare=False, hash=False)

    @staticmethod
    def build(objects: Iterable[SkeletonObject]) -> Skeleton:
        """Validate a set of objects and order them parents-first (input order kept otherwise).

        Raises
        ------
        SkeletonError
            On an empty tree, duplicate names, an unknown parent, a cycle, a bad
            rotation order or check value.
        """
        objs = list(objects)
        if not objs:
            raise SkeletonError("a skeleton needs at least one object")
        seen: set[str] = set()
        for o in objs:
            if not o.name:
                raise SkeletonError("object names must not be empty")
            if o.name in seen:
                raise SkeletonError(f"duplicate object name {o.name!r}")
            seen.add(o.name)
            if o.rotation_order not in ROTATION_ORDERS:
                raise SkeletonError(
                    f"object {o.name!r}: rotation order {o.rotation_order!r} is not one of "
                    + ", ".join(ROTATION_ORDERS)
                )
            if isinstance(o.check, bool) or o.check not in (None, 1, -1):
                raise SkeletonError(f"object {o.name!r}: check must be 1, -1 or null")
            if o.scale != (1.0, 1.0, 1.0) and (
                    len(o.scale) != 3 or not all(math.isfinite(x) and x > 0.0 for x in o.scale)):
                raise SkeletonError(f"object {o.name!r}: a rest scale must be three positive finite numbers")
        for o in objs:
            if o.parent is not None and o.parent not in seen:
                raise SkeletonError(f"object {o.name!r}: unknown parent {o.parent!r}")
        by_name = {o.name: o for o in objs}
        cycle = find_cycle([o.name for o in objs], lambda name: by_name[name].parent)
        if cycle is not None:
            raise SkeletonError("cycle in the hierarchy: " + " -> ".join(cycle))
        # Parents first, input order kept otherwise: an object goes in the pass after its
        # parent's, or in the same pass when it comes after its parent in the input. Levels
        # are computed parents-first in one walk (no recursion, no re-walk per level).
        position = {o.name: i for i, o in enumerate(objs)}
        level: dict[str, int] = {}
        for o in objs:
            path: list[SkeletonObject] = []
            node: SkeletonObject | None = o
            while node is not None and node.name not in level:
                path.append(node)
                node = by_name[node.parent] if node.parent is not None else None
            for item in reversed(path):
                if item.parent is None:
                    level[item.name] = 0
                else:
                    up = level[item.parent]
                    level[item.name] = up if position[item.parent] < position[item.name] else up + 1
        ordered = sorted(objs, key=lambda o: (level[o.name], position[o.name]))
        index = {o.name: i for i, o in enumerate(ordered)}
        parents = tuple(-1 if o.parent is None else index[o.parent] for o in ordered)
        return Skeleton(tuple(ordered), parents)

    def __len__(self) -> int:
        return len(self.objects)

    @property
    def names(self) -> tuple[str, ...]:
        """Object names, parents first."""
        return tuple(o.name for o in self.objects)

    def index(self, name: str) -> int:
        """Position of object ``name``; raises ``KeyError`` naming the known objects."""
        found = self._positions.get(name)
        if found is None:
            raise KeyError(f"no object {name!r}; known: {', '.join(self.names)}")
        return found

    @property
    def _positions(self) -> dict[str, int]:
        """Name -> position, built once (a lookup per channel stays constant-time in deep trees)."""
        positions: dict[str, int] | None = self._derived.get("positions")
        if positions is None:
            positions = self._derived["positions"] = {o.name: i for i, o in enumerate(self.objects)}
        return positions

    def object(self, name: str) -> SkeletonObject:
        """The object called ``name``."""
        return self.objects[self.index(name)]

    def children(self, name: str) -> tuple[str, ...]:
        """Names of the direct children of ``name``."""
        return tuple(o.name for o in self.objects if o.parent == name)

    def offsets(self) -> FloatArray:
        """``(N, 3)`` joint offsets in the parents' frames (cached, read-only)."""
        return self._kinematics.offsets

    def far_ends(self) -> FloatArray:
        """``(N, 3)`` segment far ends in each object's own frame (cached, read-only)."""
        return self._kinematics.far_ends

    @property
    def _kinematics(self) -> _Kinematics:
        """Arrays derived once from the (immutable) objects, for forward kinematics."""
        kinematics: _Kinematics | None = self._derived.get("kinematics")
        if kinematics is None:
            kinematics = self._derived["kinematics"] = _Kinematics.of(self)
        return kinematics

    def __getstate__(self) -> dict[str, Any]:
        """The fields only: a copy or an unpickled skeleton derives its arrays afresh (read-only)."""
        return {"objects": self.objects, "parent_index": self.parent_index}

    def __setstate__(self, state: dict[str, Any]) -> None:
        object.__setattr__(self, "objects", state["objects"])
        object.__setattr__(self, "parent_index", state["parent_index"])
        object.__setattr__(self, "_derived", {})


_ArrayT = TypeVar("_ArrayT", bound="np.ndarray[Any, Any]")


def _read_only(a: _ArrayT) -> _ArrayT:
    """``a`` itself, made read-only (cached arrays are shared by every caller)."""
    a.flags.writeable = False
    return a


@dataclass(frozen=True)
class _Kinematics:
    """A skeleton's objects as arrays, and its tree level by level.

    *Depth order* lists the roots first, then their children, then theirs...
    (skeleton order kept within a level), so that every level is a contiguous run
    of rows ``start:stop`` whose parents all sit in the level before. All arrays
    are read-only.
    """

    offsets: FloatArray  # (N, 3), skeleton order
    far_ends: FloatArray  # (N, 3), skeleton order
    order: IntArray  # (N,) object at each depth-order row
    rows: IntArray  # (N,) depth-order row of each object
    roots: int  # rows 0:roots are the roots
    levels: tuple[tuple[int, int, IntArray], ...]  # (start, stop, parent rows) per level below the roots
    parent_rows: IntArray  # (N - roots,) depth-order row of the parent of rows roots:N
    offsets_d: FloatArray  # (N, 3), depth order
    far_ends_d: FloatArray  # (N, 3), depth order
    factor_entries: IntArray  # (3, N, 3, 3) see _factor_entries
    groups: tuple[tuple[str, IntArray, slice | IntArray], ...]  # rotation order, objects, their rows
    scales_d: FloatArray | None = None  # (N, 3) rest scales, depth order; None when all are 1

    @staticmethod
    def of(skeleton: Skeleton) -> _Kinematics:
        """Derive the arrays of ``skeleton`` (any object order; :meth:`Skeleton.build`'s is parents-first)."""
        parent = skeleton.parent_index
        n = len(parent)
        depth: list[int] = [-1] * n
        for i in range(n):
            walk = []
            j = i
            while depth[j] < 0 and parent[j] >= 0:
                walk.append(j)
                j = parent[j]
                if len(walk) > n:
                    raise SkeletonError("cycle in the parent indices")
            if depth[j] < 0:
                depth[j] = 0
            for k in reversed(walk):
                depth[k] = depth[parent[k]] + 1
        order = np.argsort(np.array(depth, dtype=np.intp), kind="stable").astype(np.intp)
        row = np.empty(n, dtype=np.intp)
        row[order] = np.arange(n, dtype=np.intp)
        depth_d = np.array(depth, dtype=np.intp)[order]
        parent_d = np.array([row[parent[i]] if parent[i] >= 0 else -1 for i in order], dtype=np.intp)
        roots = int(np.count_nonzero(depth_d == 0))
        bounds = np.searchsorted(depth_d, np.arange(1, int(depth_d[-1]) + 2))
        levels = tuple((int(a), int(b), _read_only(parent_d[a:b].copy()))
                       for a, b in zip(bounds[:-1], bounds[1:], strict=True))
        offsets = np.array([o.offset for o in skeleton.objects], dtype=np.float64).reshape(-1, 3)
        ends = np.array([o.segment.far_end() for o in skeleton.objects], dtype=np.float64).reshape(-1, 3)
        rotation_order = [skeleton.objects[i].rotation_order for i in order]
        by_order: dict[str, list[int]] = {}
        for r, ro in enumerate(rotation_order):
            by_order.setdefault(ro, []).append(r)
        groups = tuple(
            (ro, _read_only(order[rows].copy()),
             slice(None) if len(rows) == n else _read_only(np.array(rows, dtype=np.intp)))
            for ro, rows in by_order.items())
        scales = np.array([o.scale for o in skeleton.objects], dtype=np.float64).reshape(-1, 3)
        scales_d = _read_only(scales[order]) if np.any(scales != 1.0) else None
        return _Kinematics(
            _read_only(offsets), _read_only(ends), _read_only(order), _read_only(row), roots, levels,
            _read_only(parent_d[roots:].copy()), _read_only(offsets[order]), _read_only(ends[order]),
            _read_only(_factor_entries(order, rotation_order)), groups, scales_d)


def _factor_entries(order: IntArray, rotation_order: Sequence[str]) -> IntArray:
    """``(3, N, 3, 3)``: where each depth-order row's three axis rotations take their entries.

    Factor ``a`` of row ``k`` is the rotation about the ``a``-th axis of its rotation
    order, its entries indices into a table of ``N * 3`` cosines, ``N * 3`` sines
    and ``N * 3`` negated sines (object-major, axes x, y, z), then 0 and 1.
    """
    n = len(order)
    zero, one = 9 * n, 9 * n + 1
    out = np.full((3, n, 3, 3), zero, dtype=np.intp)
    for k, (o, ro) in enumerate(zip(order.tolist(), rotation_order, strict=True)):
        for a, letter in enumerate(ro):
            i = "XYZ".index(letter)
            j, l_ = (i + 1) % 3, (i + 2) % 3
            angle = 3 * o + i
            out[a, k, i, i] = one
            out[a, k, j, j] = out[a, k, l_, l_] = angle
            out[a, k, l_, j] = 3 * n + angle
            out[a, k, j, l_] = 6 * n + angle
    return out


def axis_rotation(axis: str, degrees: npt.ArrayLike) -> FloatArray:
    """Rotation matrices about one axis.

    Parameters
    ----------
    axis
        ``"x"``, ``"y"`` or ``"z"``.
    degrees
        Angles of any shape (not modified).

    Returns
    -------
    ndarray
        ``(..., 3, 3)`` right-handed rotation matrices, one per angle.
    """
    a = np.radians(np.asarray(degrees, dtype=np.float64))
    c, s = np.cos(a), np.sin(a)
    out = np.zeros((*a.shape, 3, 3))
    i = "xyz".index(axis.lower())
    j, k = (i + 1) % 3, (i + 2) % 3
    out[..., i, i] = 1.0
    out[..., j, j] = c
    out[..., k, k] = c
    out[..., j, k] = -s
    out[..., k, j] = s
    return out


#: Values per block of the closed-form rotation products: small temporaries stay in
#: cache and are recycled by the allocator instead of faulted in afresh.
_BLOCK_VALUES = 1 << 14
#: Below this many frames the batched-product form is faster than the closed form.
_FEW_FRAMES = 32

Entry = FloatArray | float


def _mix(a: Entry, b: Entry, c: FloatArray, s: FloatArray) -> Entry:
    """``a * c + b * s`` skipping exact zeros (entries start as the identity's 0 and 1)."""
    if isinstance(a, float) and a == 0.0:
        return 0.0 if isinstance(b, float) and b == 0.0 else b * s
    if isinstance(b, float) and b == 0.0:
        return a * c
    return a * c + b * s


_ZERO_ONE = _read_only(np.array([0.0, 1.0]))


def _local_rotations_depth_order(kin: _Kinematics, angles: FloatArray) -> FloatArray:
    """Local rotation matrices ``(N, F, 3, 3)``, object-major, rows in depth order.

    ``angles`` are ``(F, N, 3)`` degrees, objects in skeleton order.

    A few frames (the studio's one pose), where numpy call overhead dominates: every
    cosine and sine once, one gather lays out each object's three axis rotations in
    its own order (the entries :func:`axis_rotation` writes), and two batched 3x3
    products serve all the objects, whatever their orders.

    Many frames: per rotation order, the product of the three axis rotations is
    built in closed form: right-multiplying by a rotation about axis i mixes the two
    other columns (``col_j' = c col_j + s col_k``, ``col_k' = c col_k - s col_j``), so
    every matrix entry is a few multiply-adds on ``(objects, frames)`` arrays instead
    of two batched 3x3 products; blocks of frames keep the temporaries small.
    """
    f, n = angles.shape[0], angles.shape[1]
    if f < _FEW_FRAMES:
        # Per frame: cosines, sines, negated sines of every angle, then 0 and 1.
        table = np.empty((f, 9 * n + 2))
        table[:, 9 * n:] = _ZERO_ONE
        rad = np.radians(angles).reshape(f, 3 * n)
        np.cos(rad, out=table[:, : 3 * n])
        sines = table[:, 3 * n: 6 * n]
        np.sin(rad, out=sines)
        np.negative(sines, out=table[:, 6 * n: 9 * n])
        factors = table.take(kin.factor_entries, axis=1)  # (F, 3, N, 3, 3)
        product: FloatArray = factors[:, 0].swapaxes(0, 1) @ factors[:, 1].swapaxes(0, 1)
        return product @ factors[:, 2].swapaxes(0, 1)
    out = np.empty((n, f, 3, 3))
    radians = np.radians(angles.transpose(1, 2, 0))  # (N, 3, F), skeleton order
    for order, objects, rows in kin.groups:
        sel = radians[objects]  # (L, 3, F)
        step = max(1, _BLOCK_VALUES // len(objects))
        for f0 in range(0, f, step):
            block = sel[:, :, f0: f0 + step]
            m: list[list[Entry]] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
            for letter in order:
                i = "XYZ".index(letter)
                j, k = (i + 1) % 3, (i + 2) % 3
                c, s_ = np.cos(block[:, i]), np.sin(block[:, i])
                for row in m:
                    row[j], row[k] = _mix(row[j], row[k], c, s_), _mix(row[k], -row[j], c, s_)
            frames = slice(f0, f0 + step)
            for r in range(3):
                for col in range(3):
                    out[rows, frames, r, col] = m[r][col]
    return out


def _to_skeleton_order(kin: _Kinematics, depth_major: FloatArray) -> FloatArray:
    """``(N, F, ...)`` rows in depth order to a fresh frame-major ``(F, N, ...)`` in skeleton order."""
    n, f, *rest = depth_major.shape
    if f == 1:  # the studio's one pose: the frame axis is a reshape away
        return depth_major.take(kin.rows, axis=0).reshape(1, n, *rest)
    out = np.empty((f, n, *rest))
    out[:, kin.order] = depth_major.swapaxes(0, 1)
    return out


def local_rotations(skeleton: Skeleton, angles: FloatArray) -> FloatArray:
    """Every object's local rotation matrix at every frame, in its rotation order.

    Parameters
    ----------
    skeleton
        Gives each object's rotation order.
    angles
        ``(F, N, 3)`` degrees about x, y, z, objects in skeleton order (not modified).

    Returns
    -------
    ndarray
        ``(F, N, 3, 3)`` rotation matrices.
    """
    kin = skeleton._kinematics
    return _to_skeleton_order(kin, _local_rotations_depth_order(kin, np.asarray(angles, float)))


@dataclass(frozen=True)
class Pose:
    """World transforms for ``F`` frames of an ``N``-object skeleton.

    ``rotation`` ``(F, N, 3, 3)`` maps object frame to world (a rotation, but below an
    object with a rest scale or an axis scale, where it is that linear map); ``joint`` ``(F, N, 3)``
    is each joint's world position; ``far_end`` ``(F, N, 3)`` each segment's far
    end (after the object's own size); ``size`` ``(F, N)`` the scales used along the
    bone. ``cross`` ``(F, N)`` scales the box's cross-section (width and depth); None:
    the same as ``size`` (the paper's uniform scale; see ``engine.method.volume``).
    """

    rotation: FloatArray
    joint: FloatArray
    far_end: FloatArray
    size: FloatArray
    cross: FloatArray | None = None


def forward_kinematics(
    skeleton: Skeleton,
    angles: npt.ArrayLike,
    translation: npt.ArrayLike | None = None,
    size: npt.ArrayLike | None = None,
    axis_scale: npt.ArrayLike | None = None,
) -> Pose:
    """World transforms of every object at every frame, in one vectorised call.

    Parameters
    ----------
    skeleton
        The tree.
    angles
        ``(F, N, 3)`` joint angles in degrees about x, y, z, objects in skeleton order.
    translation
        ``(F, N, 3)`` translations added to each joint's offset (root motion, BVH
        position channels) or ``None`` for none.
    size
        ``(F, N)`` uniform scale of each object's own geometry about its joint
        (shape emphasis) or ``None`` for 1. A child's joint offset is scaled by
        its parent's size, so children stay attached at the scaled far end while
        their own geometry keeps its size.
    axis_scale
        ``(F, N, 3)`` scale of each object along its own x, y, z axes after its rotation
        (a glTF node's animated scale where it differs between axes,
        :attr:`~engine.model.motion.Motion.axis_scales`), on top of its rest scale, or ``None``
        for 1. Like the rest scale it reaches the object's children (their offsets and
        frames), as glTF composes scales; ``size`` stays a separate, uniform factor.

    Returns
    -------
    Pose

    Notes
    -----
    The tree is walked level by level (all the objects at one depth in one batched
    product), so the Python work is per level of the tree, not per object. The
    inputs are not modified.
    """
    kin, rot, pos, far, sizes = _world_depth_order(skeleton, angles, translation, size, axis_scale)
    return Pose(
        _to_skeleton_order(kin, rot),
        _to_skeleton_order(kin, pos),
        _to_skeleton_order(kin, far),
        sizes,
    )


@dataclass(frozen=True)
class JointPositions:
    """World joint positions and segment far ends of ``F`` frames, ``(F, N, 3)`` each: the
    :attr:`Pose.joint` and :attr:`Pose.far_end` of :func:`forward_kinematics`, without its
    rotations (a long capture's analysis needs only these)."""

    joint: FloatArray
    far_end: FloatArray


def joint_positions(skeleton: Skeleton, angles: npt.ArrayLike,
                    translation: npt.ArrayLike | None = None) -> JointPositions:
    """:func:`forward_kinematics`'s joints and far ends (the same numbers), without building its
    ``(F, N, 3, 3)`` rotations in skeleton order: a six-minute take's analysis saves about
    100 MB and the copy.

    Parameters are those of :func:`forward_kinematics` (no shape emphasis, no axis scales);
    the inputs are not modified.
    """
    kin, rot, pos, far, _sizes = _world_depth_order(skeleton, angles, translation, None, None)
    del rot  # before the copies below: a long take's rotations are its largest array
    return JointPositions(_to_skeleton_order(kin, pos), _to_skeleton_order(kin, far))


def _world_depth_order(skeleton: Skeleton, angles: npt.ArrayLike, translation: npt.ArrayLike | None,
                       size: npt.ArrayLike | None, axis_scale: npt.ArrayLike | None
                       ) -> tuple[_Kinematics, FloatArray, FloatArray, FloatArray, FloatArray]:
    """:func:`forward_kinematics`'s work: the kinematics, then the world rotations, joints and
    far ends object-major in depth order, and the sizes ``(F, N)``."""
    ang = np.asarray(angles, dtype=np.float64)
    if ang.ndim != 3 or ang.shape[1:] != (len(skeleton), 3):
        raise ValueError(f"angles must be (F, {len(skeleton)}, 3), got {ang.shape}")
    f, n = ang.shape[0], len(skeleton)
    kin = skeleton._kinematics
    r = kin.roots
    # Work arrays are object-major (each object's (F, 3, 3) block contiguous for the
    # batched products), rows in depth order so that every level is a slice; gathers
    # with ndarray.take (a fraction of fancy indexing's overhead on small arrays).
    local = _local_rotations_depth_order(kin, ang)
    if kin.scales_d is not None:
        # Rest scales (SkeletonObject.scale) after each rotation: local = R @ diag(scale).
        local = local * kin.scales_d[:, None, None, :]
    if axis_scale is not None:
        # Animated axis scales the same way, frame by frame: local = R @ diag(axis_scale).
        axes = np.broadcast_to(np.asarray(axis_scale, dtype=np.float64), (f, n, 3))
        local = local * axes.transpose(1, 0, 2).take(kin.order, axis=0)[:, :, None, :]
    rel: FloatArray = kin.offsets_d[:, None, :]  # joint offsets in the parents' frames
    if translation is not None:
        trans = np.broadcast_to(np.asarray(translation, dtype=np.float64), (f, n, 3))
        rel = rel + trans.transpose(1, 0, 2).take(kin.order, axis=0)
    child_rel = rel[r:]
    if size is None:
        sizes = np.ones((f, n))
        sizes_d = None
    else:
        sizes = np.asarray(size, dtype=np.float64)
        sizes_d = np.broadcast_to(sizes, (f, n)).T.take(kin.order, axis=0)  # (N, F)
        child_rel = child_rel * sizes_d.take(kin.parent_rows, axis=0)[..., None]
    rot = np.empty((n, f, 3, 3))
    rot[:r] = local[:r]
    for start, stop, parents in kin.levels:
        np.matmul(rot.take(parents, axis=0), local[start:stop], out=rot[start:stop])
    del local  # a long take's local rotations go before the world ones' temporaries come
    # Each child's offset in world axes, then joints accumulated down the levels.
    step = np.einsum("nfij,nfj->nfi", rot.take(kin.parent_rows, axis=0), child_rel)
    pos = np.empty((n, f, 3))
    pos[:r] = rel[:r]
    for start, stop, parents in kin.levels:
        np.add(step[start - r: stop - r], pos.take(parents, axis=0), out=pos[start:stop])
    far = np.einsum("nfij,nj->nfi", rot, kin.far_ends_d)
    if sizes_d is not None:
        far *= sizes_d[..., None]
    far += pos
    return kin, rot, pos, far, sizes


def interior_angles(skeleton: Skeleton, pose: Pose) -> FloatArray:
    """Interior angle at every joint, ``(F, N)`` degrees; NaN where undefined.

    The angle between the segment back to the parent's joint and the object's own
    segment, measured in world space. When the joint coincides with the parent's
    joint, the parent's segment reversed stands for the way back. A straight chain
    is 180 degrees (fully open). Objects with no parent, or with a zero-length
    segment, get NaN: they have no interior angle.

    Parameters
    ----------
    skeleton
        The skeleton ``pose`` was computed for.
    pose
        From :func:`forward_kinematics` (not modified).

    Returns
    -------
    ndarray
        ``(F, N)`` degrees in [0, 180], NaN where undefined.
    """
    f, n = pose.joint.shape[:2]
    out = np.full((f, n), np.nan)
    child = np.array([i for i, p in enumerate(skeleton.parent_index) if p >= 0], dtype=np.intp)
    if child.size == 0:
        return out
    parent = np.array(skeleton.parent_index, dtype=np.intp)[child]
    joint, far = pose.joint, pose.far_end
    own = far[:, child] - joint[:, child]
    back = joint[:, parent] - joint[:, child]
    coincide = np.sqrt(np.einsum("fni,fni->fn", back, back)) < 1e-9
    if coincide.any():
        back = np.where(coincide[..., None], joint[:, parent] - far[:, parent], back)
    na = np.sqrt(np.einsum("fni,fni->fn", own, own))
    nb = np.sqrt(np.einsum("fni,fni->fn", back, back))
    ok = (na > 1e-12) & (nb > 1e-12)
    # atan2(|a x b|, a . b) rather than arccos of the cosine: accurate near 0 and 180
    # degrees, where a straight chain sits (arccos there loses half the digits).
    ax, ay, az = own[..., 0], own[..., 1], own[..., 2]
    bx, by, bz = back[..., 0], back[..., 1], back[..., 2]
    sine = np.sqrt((ay * bz - az * by) ** 2 + (az * bx - ax * bz) ** 2 + (ax * by - ay * bx) ** 2)
    cosine = np.einsum("fni,fni->fn", own, back)
    out[:, child] = np.where(ok, np.degrees(np.arctan2(sine, cosine)), np.nan)
    return out


def ordered_names(skeleton: Skeleton, names: Sequence[str]) -> list[str]:
    """``names`` sorted into skeleton order (unknown names raise ``KeyError``)."""
    return sorted(names, key=skeleton.index)
