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

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from engine.errors import EmphasisError

FloatArray = npt.NDArray[np.float64]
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
    """

    name: str
    parent: str | None
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    segment: Segment = field(default_factory=lambda: Segment(0.0))
    rotation_order: str = "XYZ"
    check: int | None = None


@dataclass(frozen=True)
class Skeleton:
    """A validated object tree, objects stored parents-first.

    Construct with :meth:`Skeleton.build`, which validates and orders the objects.
    """

    objects: tuple[SkeletonObject, ...]
    parent_index: tuple[int, ...]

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
        names = [o.name for o in objs]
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
        for o in objs:
            if o.parent is not None and o.parent not in seen:
                raise SkeletonError(f"object {o.name!r}: unknown parent {o.parent!r}")
        by_name = {o.name: o for o in objs}
        for o in objs:
            walk: list[str] = [o.name]
            p = o.parent
            while p is not None:
                if p in walk:
                    raise SkeletonError("cycle in the hierarchy: " + " -> ".join([*walk, p]))
                walk.append(p)
                p = by_name[p].parent
        ordered: list[SkeletonObject] = []
        placed: set[str] = set()
        pending = objs
        while pending:
            rest = []
            for o in pending:
                if o.parent is None or o.parent in placed:
                    ordered.append(o)
                    placed.add(o.name)
                else:
                    rest.append(o)
            pending = rest
        index = {o.name: i for i, o in enumerate(ordered)}
        parents = tuple(-1 if o.parent is None else index[o.parent] for o in ordered)
        del names
        return Skeleton(tuple(ordered), parents)

    def __len__(self) -> int:
        return len(self.objects)

    @property
    def names(self) -> tuple[str, ...]:
        """Object names, parents first."""
        return tuple(o.name for o in self.objects)

    def index(self, name: str) -> int:
        """Position of object ``name``; raises ``KeyError`` naming the known objects."""
        for i, o in enumerate(self.objects):
            if o.name == name:
                return i
        raise KeyError(f"no object {name!r}; known: {', '.join(self.names)}")

    def object(self, name: str) -> SkeletonObject:
        """The object called ``name``."""
        return self.objects[self.index(name)]

    def children(self, name: str) -> tuple[str, ...]:
        """Names of the direct children of ``name``."""
        return tuple(o.name for o in self.objects if o.parent == name)

    def offsets(self) -> FloatArray:
        """``(N, 3)`` joint offsets in the parents' frames."""
        return np.array([o.offset for o in self.objects], dtype=np.float64).reshape(-1, 3)

    def far_ends(self) -> FloatArray:
        """``(N, 3)`` segment far ends in each object's own frame."""
        return np.array([o.segment.far_end() for o in self.objects]).reshape(-1, 3)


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


def _local_rotations_by_object(skeleton: Skeleton, angles: FloatArray) -> FloatArray:
    """Local rotation matrices ``(N, F, 3, 3)``, object-major, from ``angles`` ``(F, N, 3)`` degrees.

    Per rotation order, the product of the three axis rotations is built in closed
    form: right-multiplying by a rotation about axis i mixes the two other columns
    (``col_j' = c col_j + s col_k``, ``col_k' = c col_k - s col_j``), so every matrix
    entry is a few multiply-adds on ``(objects, frames)`` arrays instead of two
    batched 3x3 products; blocks of frames keep the temporaries small.
    """
    f, n = angles.shape[0], len(skeleton)
    out = np.empty((n, f, 3, 3))
    by_order: dict[str, list[int]] = {}
    for i, o in enumerate(skeleton.objects):
        by_order.setdefault(o.rotation_order, []).append(i)
    if f < _FEW_FRAMES:
        # A few frames (the studio's one pose): numpy call overhead dominates, and two
        # batched 3x3 products per order are the fewest calls.
        for order, idx in by_order.items():
            sel = angles[:, idx, :].transpose(1, 0, 2)  # (L, F, 3)
            product = axis_rotation(order[0], sel[..., "XYZ".index(order[0])])
            for letter in order[1:]:
                product = product @ axis_rotation(letter, sel[..., "XYZ".index(letter)])
            out[idx] = product
        return out
    radians = np.radians(angles.transpose(1, 2, 0))  # (N, 3, F)
    for order, idx in by_order.items():
        sel = radians[idx]  # (L, 3, F)
        rows: slice | list[int] = slice(None) if len(idx) == n else idx
        step = max(1, _BLOCK_VALUES // len(idx))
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
    return np.ascontiguousarray(_local_rotations_by_object(skeleton, np.asarray(angles, float))
                                .transpose(1, 0, 2, 3))


@dataclass(frozen=True)
class Pose:
    """World transforms for ``F`` frames of an ``N``-object skeleton.

    ``rotation`` ``(F, N, 3, 3)`` maps object frame to world; ``joint`` ``(F, N, 3)``
    is each joint's world position; ``far_end`` ``(F, N, 3)`` each segment's far
    end (after the object's own size); ``size`` ``(F, N)`` the uniform scales used.
    """

    rotation: FloatArray
    joint: FloatArray
    far_end: FloatArray
    size: FloatArray


def forward_kinematics(
    skeleton: Skeleton,
    angles: npt.ArrayLike,
    translation: npt.ArrayLike | None = None,
    size: npt.ArrayLike | None = None,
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

    Returns
    -------
    Pose
    """
    ang = np.asarray(angles, dtype=np.float64)
    if ang.ndim != 3 or ang.shape[1:] != (len(skeleton), 3):
        raise ValueError(f"angles must be (F, {len(skeleton)}, 3), got {ang.shape}")
    f, n = ang.shape[0], len(skeleton)
    offsets = skeleton.offsets()
    ends = skeleton.far_ends()
    trans = None if translation is None else np.asarray(translation, dtype=np.float64)
    sizes = np.ones((f, n)) if size is None else np.asarray(size, dtype=np.float64)
    # Object-major work arrays, so that each object's (F, 3, 3) block is contiguous
    # for the batched products; transposed to frame-major once at the end.
    local = _local_rotations_by_object(skeleton, ang)
    rot = np.empty((n, f, 3, 3))
    pos = np.empty((n, f, 3))
    far = np.empty((n, f, 3))
    for i, p in enumerate(skeleton.parent_index):
        rel = offsets[i] if trans is None else offsets[i] + trans[:, i]
        if p < 0:
            rot[i] = local[i]
            pos[i] = rel
        else:
            np.matmul(rot[p], local[i], out=rot[i])
            np.einsum("fij,fj->fi", rot[p], rel * sizes[:, p, None], out=pos[i])
            pos[i] += pos[p]
        np.matmul(rot[i], ends[i], out=far[i])
        far[i] *= sizes[:, i, None]
        far[i] += pos[i]
    return Pose(
        np.ascontiguousarray(rot.transpose(1, 0, 2, 3)),
        np.ascontiguousarray(pos.transpose(1, 0, 2)),
        np.ascontiguousarray(far.transpose(1, 0, 2)),
        sizes,
    )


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
