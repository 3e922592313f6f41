"""Euler angles that follow the rotation: the same rotations, no flips, no spurious jumps.

A rotation has many Euler triples. For a Tait-Bryan order with first, middle and
last angles ``(a, b, c)`` (``"ZYX"``: ``a`` about z, ``b`` about y, ``c`` about x;
the local rotation is ``Rz(a) @ Ry(b) @ Rx(c)``), the equivalent triples are

* the two *families* ``(a, b, c)`` and ``(a + 180, 180 - b, c + 180)`` (the middle
  angle mirrored about 90 degrees),
* each with any multiple of 360 added to any angle,
* and, at gimbal lock only (``b`` = +-90), a whole line of triples: the first and
  last angles are coupled (``a + t c`` is fixed, ``t`` = +-1 given by the order's
  parity and the sign of ``b``) and any split of that sum is the same rotation.

Capture files and solvers pick among them frame by frame with no regard for the
neighbouring frames, so a curve can jump by 180 or 360 degrees (or swap families)
while the body does not move. :func:`continuous_euler` re-expresses every frame as
the equivalent triple nearest (Euclidean distance in degrees) the previous output
frame, considering both families, every 360-degree shift and, at lock, every
split. A path that is continuous as a rotation then stays continuous in its angles,
except where no exact triple can be: a rotation passing *near* but not through gimbal
lock must swing its first and last angles (in opposite directions, their coupled sum
smooth) by up to 180 degrees over a short rotation, an unavoidable property of the
order (:func:`lock_margin` measures it; the cure is another rotation order, which
:func:`orders_farthest_from_lock` picks). Across a jump of the rotation itself (over
:data:`RESTART_STEP`) "nearest" means nothing, and the frame keeps its given family.

All functions are vectorised numpy; angle arrays hold x, y, z columns whatever the
order (:data:`engine.model.skeleton.AXES`), in degrees, and inputs are never modified.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from engine.errors import EmphasisError
from engine.model.skeleton import ROTATION_ORDERS, axis_rotation
from engine.types import BoolArray, FloatArray, IntArray

#: ``|cos b|`` below which a triple counts as at gimbal lock (its split is free). Moving
#: the split by up to 180 degrees there changes the rotation by at most ``2 * LOCK_COSINE``
#: radians (~1e-10 degrees), inside the exactness the functions promise (1e-9 degrees).
LOCK_COSINE = 1e-12

#: Orders whose axes are an even permutation of x, y, z (the others are odd).
EVEN_ORDERS = frozenset({"XYZ", "YZX", "ZXY"})


class EulerError(EmphasisError):
    """Bad input to an Euler-angle function (unknown order, wrong shape, non-finite values)."""


def _check_order(order: str) -> str:
    if not isinstance(order, str) or order.upper() not in ROTATION_ORDERS:
        raise EulerError(f"rotation order {order!r} is not one of {', '.join(ROTATION_ORDERS)}")
    return order.upper()


def _axes_of(order: str) -> tuple[int, int, int]:
    """Columns (0 x, 1 y, 2 z) of the first, middle and last angles of ``order``."""
    i, j, k = ("XYZ".index(letter) for letter in order)
    return i, j, k


def _parity(order: str) -> int:
    """+1 for an even permutation of XYZ, -1 for an odd one."""
    return 1 if order in EVEN_ORDERS else -1


def _angles(angles: npt.ArrayLike, what: str = "angles") -> FloatArray:
    a = np.asarray(angles, dtype=np.float64)
    if a.ndim < 1 or a.shape[-1] != 3:
        raise EulerError(f"{what} must have a last axis of 3 (x, y, z), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise EulerError(f"{what} must be finite (found NaN or infinity)")
    return a


def _wrap(degrees: FloatArray) -> FloatArray:
    """The same angles in [-180, 180] (a new array; one temporary, big captures fault pages in)."""
    out: FloatArray = np.array(degrees, dtype=np.float64)
    out *= 1.0 / 360.0
    np.round(out, out=out)
    out *= -360.0
    out += degrees
    return out


def _principal_range(degrees: FloatArray) -> FloatArray:
    """The same angles in (-180, 180]."""
    w = _wrap(degrees)
    return np.where(w <= -180.0, w + 360.0, w)


def matrices_from_euler(angles: npt.ArrayLike, order: str) -> FloatArray:
    """Rotation matrices of Euler triples: ``"ZYX"`` gives ``Rz @ Ry @ Rx``.

    The local rotation of an object of that rotation order, as
    :func:`engine.model.skeleton.local_rotations` computes it (the same
    :func:`~engine.model.skeleton.axis_rotation` factors).

    Parameters
    ----------
    angles
        ``(..., 3)`` degrees about x, y, z (columns in that order whatever ``order``).
    order
        One of :data:`engine.model.skeleton.ROTATION_ORDERS`.

    Returns
    -------
    ndarray
        ``(..., 3, 3)`` rotation matrices.

    Raises
    ------
    EulerError
        For an unknown order, a last axis other than 3 or non-finite angles.
    """
    order = _check_order(order)
    a = _angles(angles)
    first, middle, last = (axis_rotation(letter, a[..., "XYZ".index(letter)]) for letter in order)
    product: FloatArray = first @ middle @ last
    return product


def _principal_from_matrices(matrices: FloatArray, order: str) -> tuple[FloatArray, FloatArray, FloatArray]:
    """First, middle, last angles (degrees) of the principal solution; last angle 0 at lock.

    The order's axes are permuted to x, y, z: with ``P e_order[m] = e_m``,
    ``P R P^T = Rx(e a) Ry(e b) Rz(e c)`` (``e`` the order's parity: a reflection
    reverses the sense of rotation), so one set of XYZ formulas serves every order.

    Near gimbal lock the first and last angles are ill-conditioned one by one but
    their coupled sum is not. Both ``a + c`` and ``c - a`` come from a 2x2 block of
    the matrix, scaled by ``1 + sin b`` and ``1 - sin b``; the better conditioned of the
    two replaces the one formed from the separately computed angles, whose difference
    is kept (its error is multiplied by ``cos b`` in the rotation). The result is exact
    to rounding at and near lock.
    """
    i, j, k = _axes_of(order)
    m = matrices
    r00, r01, r02 = m[..., i, i], m[..., i, j], m[..., i, k]
    r10, r11, r12 = m[..., j, i], m[..., j, j], m[..., j, k]
    r20, r21, r22 = m[..., k, i], m[..., k, j], m[..., k, k]
    cos_b = 0.5 * (np.hypot(r00, r01) + np.hypot(r12, r22))
    b = np.degrees(np.arctan2(r02, cos_b))
    a0 = np.degrees(np.arctan2(-r12, r22))
    c0 = np.degrees(np.arctan2(-r01, r00))
    upper = r02 >= 0.0
    total = np.degrees(np.arctan2(r10 + r21, r11 - r20))  # a + c, well conditioned for sin b >= 0
    difference = np.degrees(np.arctan2(r10 - r21, r11 + r20))  # c - a, for sin b < 0
    correction = np.where(upper, _wrap(total - (a0 + c0)), _wrap(difference - (c0 - a0)))
    a = a0 + np.where(upper, 0.5, -0.5) * correction
    c = c0 + 0.5 * correction
    locked = cos_b < LOCK_COSINE
    if np.any(locked):
        # Any split is the rotation: put the whole coupled angle on the first axis.
        coupled = np.where(upper, total, -difference)  # a + c, or a - c
        a = np.where(locked, coupled, a)
        c = np.where(locked, 0.0, c)
    e = _parity(order)
    return e * _principal_range(a), e * b, e * _principal_range(c)


def _nearest_shift(values: FloatArray, reference: FloatArray) -> FloatArray:
    """``values`` plus the multiple of 360 that brings each nearest ``reference``."""
    return values + 360.0 * np.round((reference - values) / 360.0)


def _coupling(b: FloatArray, parity: int | FloatArray) -> FloatArray:
    """``t`` such that ``a + t c`` is the coupled angle at lock (``b`` near +-90)."""
    return np.where(np.sin(np.radians(b)) >= 0.0, 1.0, -1.0) * parity


def _nearest_triple(
    a: FloatArray, b: FloatArray, c: FloatArray, ra: FloatArray, rb: FloatArray, rc: FloatArray,
    parity: int | FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The triple equivalent to ``(a, b, c)`` (first, middle, last) nearest ``(ra, rb, rc)``."""
    shifted = [_nearest_shift(x, r) for x, r in ((a, ra), (b, rb), (c, rc))]
    mirrored = [_nearest_shift(x, r) for x, r in ((a + 180.0, ra), (180.0 - b, rb), (c + 180.0, rc))]
    d_same = sum((x - r) ** 2 for x, r in zip(shifted, (ra, rb, rc), strict=True))
    d_mirror = sum((x - r) ** 2 for x, r in zip(mirrored, (ra, rb, rc), strict=True))
    pick = d_mirror < d_same
    out_a, out_b, out_c = (np.where(pick, m, s) for s, m in zip(shifted, mirrored, strict=True))
    locked = np.abs(np.cos(np.radians(b))) < LOCK_COSINE
    if np.any(locked):
        t = _coupling(b, parity)
        half = 0.5 * _wrap(a + t * c - ra - t * rc)
        out_a = np.where(locked, ra + half, out_a)
        out_c = np.where(locked, rc + t * half, out_c)
    return out_a, out_b, out_c


def _to_columns(first: FloatArray, middle: FloatArray, last: FloatArray, order: str) -> FloatArray:
    out = np.empty((*first.shape, 3))
    i, j, k = _axes_of(order)
    out[..., i], out[..., j], out[..., k] = first, middle, last
    return out


def euler_from_matrices(
    matrices: npt.ArrayLike, order: str, reference: npt.ArrayLike | None = None
) -> FloatArray:
    """Euler triples of rotation matrices: the principal one, or the one nearest a reference.

    Parameters
    ----------
    matrices
        ``(..., 3, 3)`` rotation matrices (orthonormal up to float rounding; the
        caller ensures they are rotations, not reflections or arbitrary matrices).
    order
        One of :data:`engine.model.skeleton.ROTATION_ORDERS`; the triple satisfies
        ``matrices_from_euler(triple, order) == matrices``.
    reference
        ``(..., 3)`` degrees (broadcast against the matrices' leading shape) or ``None``.

    Returns
    -------
    ndarray
        ``(..., 3)`` degrees about x, y, z. Without a reference, the principal triple:
        middle angle in [-90, 90], first and last in (-180, 180], and at gimbal lock
        (middle angle +-90) the last angle 0. With one, the equivalent triple nearest
        the reference in Euclidean distance over both families and all 360-degree
        shifts, and at lock the split of the coupled angle nearest the reference. The
        rotation is exact to about 1e-9 degrees, at and near lock included.

    Raises
    ------
    EulerError
        For an unknown order, a shape other than ``(..., 3, 3)``, a reference that
        does not broadcast, or non-finite values.
    """
    order = _check_order(order)
    m = np.asarray(matrices, dtype=np.float64)
    if m.ndim < 2 or m.shape[-2:] != (3, 3):
        raise EulerError(f"matrices must be (..., 3, 3), got shape {m.shape}")
    if not np.all(np.isfinite(m)):
        raise EulerError("matrices must be finite (found NaN or infinity)")
    a, b, c = _principal_from_matrices(m, order)
    if reference is None:
        return _to_columns(a, b, c, order)
    ref = _angles(reference, "reference")
    try:
        shape = np.broadcast_shapes(a.shape, ref.shape[:-1])
    except ValueError:
        raise EulerError(f"reference of shape {ref.shape} does not broadcast against matrices "
                         f"of shape {m.shape}") from None
    i, j, k = _axes_of(order)
    a, b, c = (np.broadcast_to(x, shape) for x in (a, b, c))
    ra, rb, rc = (np.broadcast_to(ref[..., col], shape) for col in (i, j, k))
    return _to_columns(*_nearest_triple(a, b, c, ra, rb, rc, _parity(order)), order)


def _check_orders(orders: Sequence[str], joints: int) -> list[str]:
    if isinstance(orders, str):
        raise EulerError("orders must be a sequence of rotation orders, one per joint, not one string")
    checked = [_check_order(o) for o in orders]
    if len(checked) != joints:
        raise EulerError(f"{len(checked)} rotation orders for {joints} joints")
    return checked


def _gather_axes(angles: FloatArray, orders: Sequence[str]) -> tuple[IntArray, IntArray, IntArray]:
    """Per joint, the columns of its first, middle and last angles."""
    cols = np.array([_axes_of(o) for o in orders], dtype=np.intp).reshape(len(orders), 3)
    return cols[:, 0], cols[:, 1], cols[:, 2]


def _with_lock_splits(fam: FloatArray, locked: BoolArray, t: FloatArray) -> FloatArray:
    """``fam`` with the locked frames' triples replaced by their output given the state.

    ``fam`` is ``(2 family, 3 angle, F, J)`` (any turns); ``locked`` ``(F, J)`` (frame 0
    never); ``t`` ``(F, J)`` the coupling of every frame. A locked frame passes the state
    of the chain on and its output depends on it: a run of locked frames (one sign of
    ``t``) takes the split nearest the frame before the run, then follows the coupled
    angle, a cumulative sum. A run entered from a locked frame of the other sign
    depends on that frame's output, so such chains are resolved in as many passes as
    they are long (one pass for any real capture).
    """
    f = fam.shape[2]
    frames = np.arange(f)[:, None]
    run_start = locked.copy()
    run_start[1:] &= ~(locked[:-1] & (t[1:] == t[:-1]))
    start = np.maximum.accumulate(np.where(run_start, frames, 0), axis=0)  # first frame of the run
    entry = np.maximum(start - 1, 0)  # the frame before it
    coupled = fam[0, 0] + t * fam[0, 2]
    step = np.zeros_like(coupled)
    step[1:] = 0.5 * _wrap(coupled[1:] - coupled[:-1])
    step[run_start] = 0.0
    walk = np.cumsum(step, axis=0)
    walk -= np.take_along_axis(walk, start, axis=0)
    first_coupled = np.take_along_axis(coupled, start, axis=0)
    # Passes needed: the most changes of sign within one block of consecutive locked frames.
    changes = np.cumsum(run_start & np.take_along_axis(locked, entry, axis=0), axis=0)
    block_start = locked.copy()
    block_start[1:] &= ~locked[:-1]
    block = np.maximum.accumulate(np.where(block_start, frames, 0), axis=0)
    depth = int(np.where(locked, changes - np.take_along_axis(changes, block, axis=0), 0).max(initial=0))
    out = fam
    for _ in range(depth + 1):
        entry_values = np.take_along_axis(out, np.broadcast_to(entry, fam.shape), axis=2)
        half = 0.5 * _wrap(first_coupled - entry_values[:, 0] - t * entry_values[:, 2]) + walk
        lock_out = np.stack([entry_values[:, 0] + half, np.broadcast_to(fam[0, 1], half.shape),
                             entry_values[:, 2] + t * half], axis=1)
        out = np.where(locked, _wrap(lock_out), fam)
    return out


def _jumps(angles: FloatArray, orders: Sequence[str], threshold: float, bound: FloatArray) -> BoolArray:
    """``(F, J)``: frames whose rotation is more than ``threshold`` degrees from the previous frame's.

    ``bound`` ``(F - 1, J)`` is the sum of the three wrapped Euler steps, at least the
    geodesic step (each axis rotation moves the result by its own angle), so only the
    frames where it exceeds the threshold are converted to rotations.
    """
    f, n = angles.shape[0], angles.shape[1]
    out = np.zeros((f, n), dtype=bool)
    frame, joint = np.nonzero(bound > threshold)
    if frame.size == 0:
        return out
    geodesic = np.empty(frame.size)
    for order in set(orders):
        pick = np.array([orders[j] == order for j in joint.tolist()], dtype=bool)
        before = _quaternions(angles[frame[pick], joint[pick]], order)
        after = _quaternions(angles[frame[pick] + 1, joint[pick]], order)
        geodesic[pick] = _quaternion_angle(before, after)
    big = geodesic > threshold
    out[frame[big] + 1, joint[big]] = True
    return out


#: Default ``restart`` of :func:`continuous_euler_many`: a rotation step (degrees, one
#: frame) beyond which continuity is meaningless (a calibration pose left, a glitch).
RESTART_STEP = 90.0


def continuous_euler_many(
    angles: npt.ArrayLike, orders: Sequence[str], restart: float | None = RESTART_STEP
) -> FloatArray:
    """Every joint's Euler path re-expressed frame by frame nearest the previous frame.

    Parameters
    ----------
    angles
        ``(F, J, 3)`` degrees about x, y, z: frame ``f``, joint ``j`` (any ``F >= 0``).
    orders
        ``J`` rotation orders, one per joint (each one of
        :data:`engine.model.skeleton.ROTATION_ORDERS`).
    restart
        A frame whose rotation jumps more than this many degrees (geodesic) from the
        previous frame's keeps the family it is given (with the 360-degree shifts
        nearest the previous frame): across such a jump "nearest" has no meaning, and
        following it would express the whole rest of the capture in the mirrored
        family (a forearm at 143 instead of 37 degrees after a T-pose). ``None``
        continues through every jump. Positive.

    Returns
    -------
    ndarray
        ``(F, J, 3)``: frame 0 as given; every later frame the triple of the same
        rotation (to about 1e-9 degrees geodesic) nearest the previous *output*
        frame in Euclidean distance, over both families, every 360-degree shift and,
        at gimbal lock, every split of the coupled angle (see the module docstring).

    Raises
    ------
    EulerError
        For a shape other than ``(F, J, 3)``, orders not one per joint, non-finite
        angles or a restart that is not positive.

    Notes
    -----
    The result is that of the greedy frame-by-frame choice, computed without a loop
    over frames. Which of the two families a frame takes depends only on which its
    predecessor took (360-degree shifts do not change wrapped distances), so each
    frame is one of four maps of that two-valued state (keep, swap, always the given
    family, always the mirrored one) and the whole chain is a prefix composition:
    the last constant map, then the parity of the swaps since. Runs of frames at
    lock take the split nearest their entry frame then follow the coupled angle
    (a cumulative sum); the 360-degree shifts are an unwrap at the end.
    """
    a = _angles(angles)
    if a.ndim != 3:
        raise EulerError(f"angles must be (frames, joints, 3), got shape {a.shape}")
    if restart is not None and not (restart > 0.0):
        raise EulerError(f"restart must be a positive angle in degrees or None, got {restart!r}")
    f, n = a.shape[0], a.shape[1]
    checked = _check_orders(orders, n)
    if f < 2:
        return a.copy()
    first_col, middle_col, last_col = _gather_axes(a, checked)
    joint = np.arange(n)
    # First, middle and last angles (F, J) each: the given family and the mirrored one.
    given = np.stack([a[:, joint, first_col], a[:, joint, middle_col], a[:, joint, last_col]])
    # From one frame's family to the next's, the wrapped distances do not depend on the
    # shifts, and staying in a family is as far as staying in the other: a frame swaps the
    # state when the other family is nearer, else keeps it. With w the wrapped steps of
    # the given family, the mirrored one's first and last steps are 180 - |w|.
    w = _wrap(np.diff(given, axis=1))  # (3, F-1, J)
    size = np.abs(w)
    mirror_middle = _wrap(180.0 - given[1, 1:] - given[1, :-1])
    # cross - same = (180 - |w0|)^2 - w0^2 + (180 - |w2|)^2 - w2^2 + mirror_middle^2 - w1^2
    cross_minus_same = 2 * 180.0**2 - 360.0 * (size[0] + size[2]) + mirror_middle**2 - w[1] ** 2
    after0 = np.zeros((f, n), dtype=bool)  # the family taken given state 0 (the given family)...
    after0[1:] = cross_minus_same < 0.0
    after1 = ~after0  # ...and given state 1
    keep = np.zeros((f, n), dtype=bool) if restart is None else _jumps(a, checked, restart, size.sum(axis=0))
    keep[0] = True
    locked = (np.abs(np.cos(np.radians(given[1]))) < LOCK_COSINE) & ~keep
    out_given = None
    if np.any(locked):
        fam = np.stack([given, given])
        fam[1, 0, 1:] += 180.0
        fam[1, 1, 1:] = 180.0 - fam[1, 1, 1:]
        fam[1, 2, 1:] += 180.0  # frame 0 as given, whatever the state
        out_given = _with_lock_splits(fam, locked, _coupling(given[1], np.array([_parity(o) for o in checked],
                                                                                  dtype=np.float64)))
        # After a locked frame the reference depends on the state through its split.
        frame, joint_after = np.nonzero(locked[:-1])
        ref = out_given[:, :, frame, joint_after]  # (2 state, 3, L)
        cand = fam[:, :, frame + 1, joint_after]  # (2 family, 3, L)
        dist = (_wrap(cand[:, None] - ref[None]) ** 2).sum(axis=2)  # (family, state, L)
        after0[frame + 1, joint_after] = dist[1, 0] < dist[0, 0]
        after1[frame + 1, joint_after] = dist[1, 1] < dist[0, 1]
        after0[locked], after1[locked] = False, True  # locked frames pass the state on
    after0[keep], after1[keep] = False, False  # frame 0 and jumps: the given family
    frames = np.arange(f)[:, None]
    constant = after0 == after1
    last_constant = np.maximum.accumulate(np.where(constant, frames, 0), axis=0)
    swaps = np.cumsum(after0 & ~after1, axis=0)
    parity_since = (swaps - np.take_along_axis(swaps, last_constant, axis=0)) % 2
    state = np.take_along_axis(after0, last_constant, axis=0) ^ (parity_since == 1)

    state[0] = False  # frame 0 as given
    chosen = given.copy()  # (3, F, J), then the mirrored family where the state says so
    turn = 180.0 * state
    chosen[0] += turn
    chosen[2] += turn
    np.copyto(chosen[1], 180.0 - given[1], where=state)
    if out_given is not None:
        chosen = np.where(locked, np.where(state, out_given[1], out_given[0]), chosen)
    turns = np.zeros_like(chosen)
    turns[:, 1:] = np.round(np.diff(chosen, axis=1) / 360.0)
    chosen -= 360.0 * np.cumsum(turns, axis=1)
    out = np.empty_like(a)
    out[:, joint, first_col] = chosen[0]
    out[:, joint, middle_col] = chosen[1]
    out[:, joint, last_col] = chosen[2]
    return out


def continuous_euler(angles: npt.ArrayLike, order: str, restart: float | None = RESTART_STEP) -> FloatArray:
    """One Euler path re-expressed frame by frame nearest the previous frame.

    Parameters
    ----------
    angles
        ``(F, 3)`` degrees about x, y, z.
    order
        One of :data:`engine.model.skeleton.ROTATION_ORDERS`.
    restart
        As in :func:`continuous_euler_many`.

    Returns
    -------
    ndarray
        ``(F, 3)``: see :func:`continuous_euler_many` (frame 0 as given).

    Raises
    ------
    EulerError
        For a shape other than ``(F, 3)``, an unknown order or non-finite angles.
    """
    a = _angles(angles)
    if a.ndim != 2:
        raise EulerError(f"angles must be (frames, 3), got shape {a.shape}")
    return continuous_euler_many(a[:, None, :], [order], restart)[:, 0, :]


def _quaternions(angles: FloatArray, order: str) -> FloatArray:
    """Unit quaternions ``(4, ...)`` (w, x, y, z) of triples ``(..., 3)``: those of the matrices.

    Cheaper than the matrices for angles between rotations (4 numbers, not 9).
    """
    half = np.radians(angles) * 0.5
    first = "XYZ".index(order[0])
    out = np.zeros((4, *angles.shape[:-1]))
    out[0] = np.cos(half[..., first])
    out[1 + first] = np.sin(half[..., first])
    for letter in order[1:]:
        axis = "XYZ".index(letter)
        out = _times_axis_quaternion(out, np.cos(half[..., axis]), np.sin(half[..., axis]), axis)
    return out


def _times_axis_quaternion(p: FloatArray, cos: FloatArray, sin: FloatArray, axis: int) -> FloatArray:
    """``p * (cos, sin e_axis)``: a quaternion times a rotation about one axis."""
    i, j, k = 1 + axis, 1 + (axis + 1) % 3, 1 + (axis + 2) % 3
    out = np.empty_like(p)
    out[0] = p[0] * cos - p[i] * sin
    out[i] = p[i] * cos + p[0] * sin
    out[j] = p[j] * cos + p[k] * sin
    out[k] = p[k] * cos - p[j] * sin
    return out


def _quaternions_many(angles: FloatArray, orders: Sequence[str]) -> FloatArray:
    """``(4, ..., J)`` unit quaternions of ``(..., J, 3)`` triples, joint ``j`` in ``orders[j]``."""
    distinct = set(orders)
    if len(distinct) == 1:
        return _quaternions(angles, orders[0])
    out = np.empty((4, *angles.shape[:-1]))
    for order in distinct:
        joints = np.array([j for j, o in enumerate(orders) if o == order], dtype=np.intp)
        out[..., joints] = _quaternions(angles[..., joints, :], order)
    return out


def _quaternion_angle(p: FloatArray, q: FloatArray) -> FloatArray:
    """Degrees of the rotation between unit quaternions ``(4, ...)`` (broadcast), small ones exact.

    With ``q`` on ``p``'s side of the sphere, ``p`` and ``q`` are an arc ``phi`` apart with
    ``|p - q| = 2 sin(phi / 2)`` and ``|p + q| = 2 cos(phi / 2)``, and the rotation is ``2 phi``.
    """
    side = np.where(np.einsum("i...,i...->...", p, q) < 0.0, -1.0, 1.0)
    apart = np.sqrt(((p - side * q) ** 2).sum(axis=0))
    together = np.sqrt(((p + side * q) ** 2).sum(axis=0))
    angle: FloatArray = np.degrees(4.0 * np.arctan2(apart, together))
    return angle


def rotation_angle_between(a: npt.ArrayLike, b: npt.ArrayLike, order: str) -> FloatArray:
    """Geodesic angle between the rotations of two sets of Euler triples of one order.

    Parameters
    ----------
    a, b
        ``(..., 3)`` degrees about x, y, z (broadcast against each other).
    order
        One of :data:`engine.model.skeleton.ROTATION_ORDERS`.

    Returns
    -------
    ndarray
        ``(...)`` degrees in [0, 180]: the angle of the rotation taking one to the other
        (0 for equivalent triples, to about 1e-12 degrees).

    Raises
    ------
    EulerError
        For an unknown order, a last axis other than 3, shapes that do not
        broadcast, or non-finite angles.
    """
    order = _check_order(order)
    aa, bb = _angles(a), _angles(b, "b")
    try:
        return _quaternion_angle(_quaternions(aa, order), _quaternions(bb, order))
    except ValueError:
        raise EulerError(f"shapes {np.shape(a)} and {np.shape(b)} do not broadcast") from None


def matrices_from_euler_many(angles: npt.ArrayLike, orders: Sequence[str]) -> FloatArray:
    """Rotation matrices of joints with their own rotation orders.

    Parameters
    ----------
    angles
        ``(..., J, 3)`` degrees about x, y, z.
    orders
        ``J`` rotation orders, one per joint.

    Returns
    -------
    ndarray
        ``(..., J, 3, 3)``, joint ``j`` as :func:`matrices_from_euler` with ``orders[j]``.

    Raises
    ------
    EulerError
        For orders not one per joint, an unknown order, a bad shape or non-finite angles.
    """
    a = _angles(angles)
    if a.ndim < 2:
        raise EulerError(f"angles must be (..., joints, 3), got shape {a.shape}")
    checked = _check_orders(orders, a.shape[-2])
    out = np.empty((*a.shape, 3))
    for order in set(checked):
        joints = np.array([j for j, o in enumerate(checked) if o == order], dtype=np.intp)
        out[..., joints, :, :] = matrices_from_euler(a[..., joints, :], order)
    return out


def rotation_angles_between(a: npt.ArrayLike, b: npt.ArrayLike, orders: Sequence[str]) -> FloatArray:
    """Geodesic angles between two poses' rotations, joints with their own orders.

    Parameters
    ----------
    a, b
        ``(..., J, 3)`` degrees about x, y, z (broadcast against each other: one pose
        against many, for instance).
    orders
        ``J`` rotation orders, one per joint.

    Returns
    -------
    ndarray
        ``(..., J)`` degrees in [0, 180].

    Raises
    ------
    EulerError
        For shapes that do not broadcast, orders not one per joint, an unknown order or
        non-finite angles.
    """
    aa, bb = _angles(a), _angles(b, "b")
    if aa.ndim < 2 or bb.ndim < 2:
        raise EulerError(f"poses must be (..., joints, 3), got shapes {aa.shape} and {bb.shape}")
    checked = _check_orders(orders, aa.shape[-2])
    _check_orders(orders, bb.shape[-2])
    try:
        return _quaternion_angle(_quaternions_many(aa, checked), _quaternions_many(bb, checked))
    except ValueError:
        raise EulerError(f"poses of shapes {aa.shape} and {bb.shape} do not broadcast") from None


def rotation_steps(angles: npt.ArrayLike, orders: Sequence[str]) -> FloatArray:
    """Geodesic rotation of every joint from each frame to the next.

    Parameters
    ----------
    angles
        ``(F, J, 3)`` degrees about x, y, z.
    orders
        ``J`` rotation orders, one per joint.

    Returns
    -------
    ndarray
        ``(F - 1, J)`` degrees in [0, 180] (empty for fewer than two frames).

    Raises
    ------
    EulerError
        For a shape other than ``(F, J, 3)``, orders not one per joint or non-finite angles.
    """
    a = _angles(angles)
    if a.ndim != 3:
        raise EulerError(f"angles must be (frames, joints, 3), got shape {a.shape}")
    q = _quaternions_many(a, _check_orders(orders, a.shape[1]))
    return _quaternion_angle(q[:, :-1], q[:, 1:])


def lock_margin(angles: npt.ArrayLike, order: str) -> FloatArray:
    """How far each triple's rotation is from gimbal lock of ``order``, in degrees.

    Parameters
    ----------
    angles
        ``(..., 3)`` degrees about x, y, z.
    order
        One of :data:`engine.model.skeleton.ROTATION_ORDERS`.

    Returns
    -------
    ndarray
        ``(...)`` degrees in [0, 90]: ``90 - |b|`` for the principal middle angle ``b``.
        Near 0 the first and last angles swing for small rotations (a step of the
        rotation can move them by about ``1 / sin(margin)`` times as much); a capture
        that keeps a joint far from 0 in another order reads better in that order.

    Raises
    ------
    EulerError
        For an unknown order, a last axis other than 3 or non-finite angles.
    """
    order = _check_order(order)
    a = _angles(angles)
    middle = a[..., "XYZ".index(order[1])]
    return np.degrees(np.arccos(np.minimum(1.0, np.abs(np.sin(np.radians(middle))))))


#: :func:`orders_farthest_from_lock` keeps a joint's order while the capture stays this
#: far (degrees) from its gimbal lock: Euler steps are then at most ``sqrt(2) / sin(30)``
#: (about 2.8) times the rotation's own steps.
SAFE_LOCK_MARGIN = 30.0


def orders_farthest_from_lock(
    angles: npt.ArrayLike, orders: Sequence[str], enough: float = SAFE_LOCK_MARGIN
) -> tuple[str, ...]:
    """Per joint, a rotation order whose gimbal lock the capture stays far from.

    Near lock a small rotation swings the first and last angles (:func:`lock_margin`),
    and a curve editor or the emphasis method then sees motion that is not there; in
    another order the same rotations can read as small, smooth curves (a Y-up root in
    ``"ZYX"`` locks whenever the performer faces sideways, its yaw being the middle
    angle; in ``"YXZ"`` it never does). Re-express with :func:`euler_from_matrices` and
    :func:`continuous_euler_many`.

    Parameters
    ----------
    angles
        ``(F, J, 3)`` degrees about x, y, z.
    orders
        ``J`` rotation orders, one per joint: each is kept while the capture's
        smallest margin in it is at least ``enough``.
    enough
        Degrees in [0, 90].

    Returns
    -------
    tuple of str
        ``J`` orders: the joint's own, or the order (of
        :data:`engine.model.skeleton.ROTATION_ORDERS`, first on ties) whose smallest
        margin over the frames is the largest.

    Raises
    ------
    EulerError
        For a shape other than ``(F, J, 3)``, orders not one per joint, non-finite
        angles or ``enough`` outside [0, 90].
    """
    if not 0.0 <= enough <= 90.0:
        raise EulerError(f"enough must be in [0, 90] degrees, got {enough!r}")
    a = _angles(angles)
    if a.ndim != 3:
        raise EulerError(f"angles must be (frames, joints, 3), got shape {a.shape}")
    checked = _check_orders(orders, a.shape[1])
    if a.shape[0] == 0:
        return tuple(checked)
    # The principal middle angle b has |sin b| = |R[first, last]|; the margin is 90 - |b|.
    # In a joint's own order that entry of R_first @ R_middle @ R_last is the middle factor's
    # sine itself, bit for bit (the other terms of its sums are products with 0, the first
    # and last factors' row and column 1): the own margins come from the angles, and only the
    # joints too near their lock need the matrices of every order.
    own = np.empty(a.shape[1])
    for order in set(checked):
        joints = np.array([j for j, o in enumerate(checked) if o == order], dtype=np.intp)
        middle = a[:, joints, _axes_of(order)[1]]
        sine = np.minimum(1.0, np.abs(np.sin(np.radians(middle))))
        own[joints] = np.degrees(np.arccos(sine)).min(axis=0)
    weak = np.flatnonzero(own < enough)
    if weak.size == 0:
        return tuple(checked)
    matrices = matrices_from_euler_many(a[:, weak], [checked[j] for j in weak])
    margins = np.empty((len(ROTATION_ORDERS), weak.size))
    for r, candidate in enumerate(ROTATION_ORDERS):
        i, _, k = _axes_of(candidate)
        sine = np.minimum(1.0, np.abs(matrices[..., i, k]))
        margins[r] = np.degrees(np.arccos(sine)).min(axis=0)
    best = dict(zip(weak.tolist(), margins.argmax(axis=0).tolist(), strict=True))
    return tuple(o if j not in best else ROTATION_ORDERS[best[j]] for j, o in enumerate(checked))
