"""Planted limbs: analytic two-joint IK that keeps an emphasised limb's end where the
unemphasised motion has it.

**The IK** (:func:`two_joint_ik`). From the world positions of a limb's hip ``a``,
knee ``b`` and ankle ``c`` and a target ``t``, with bone lengths ``l1 = |b - a|`` and
``l2 = |c - b|``: the ankle goes to ``t`` when ``|t - a|`` lies in the reachable range
``[|l1 - l2|, l1 + l2]``, otherwise to the nearest reachable point on the line from
``a`` through ``t``. The knee stays in the limb's plane: the new plane contains the
hip-target line and, of those planes, has the normal nearest the current bend axis
``n = (b - a) x (c - b)`` (the same plane when ``t`` lies in the plane of ``a, b, c``), the
knee on the same side. The knee angle follows from the law of cosines. A straight
limb (``|(b - a) x (c - b)| <= 1e-9 l1 l2``) has no plane: it bends about the given
``hinge`` axis (in :func:`plant_limbs`, the unemphasised limb's bend axis carried by
the lower object), or without one about an axis perpendicular to the limb (the
coordinate axis least aligned with it, made perpendicular).

**The bend side.** The ``hinge`` also says which side the knee bends to. A limb bent
the other way (``n . h < 0``, with ``h`` the hinge made perpendicular to the hip-ankle
line: an emphasised knee that passed straight) has its bend axis turned about that
line toward its mirror image across the plane of the line and ``h``, by ``turn`` of
the way (in :func:`plant_limbs`, the weight): in the plane perpendicular to the line,
from its angle ``alpha`` (measured from ``h``, in (90, 270) degrees) to
``alpha + turn (180 - 2 alpha)``, always through the same quarter (line x ``h``). At
``turn = 1`` it is the mirror image, for a hinge joint the axis reversed: the knee is
back on the hinge's side, bent about its own axis, with no twist of the bones. The
turn is continuous in the axis, in the hinge and in ``turn``, and changes nothing where
the axis is perpendicular to ``h``: the knee never flips between frames. The outputs are the world
rotations that carry each bone to its new place, its frame (bone direction, bend
axis) moved rigidly, so the knee's hinge keeps its place in the shin. Nothing is
NaN: zero lengths and coincident points fall back to defined directions.

**Planting** (:func:`plant_limbs`). Where a chain's weight ``w`` is above 0 on a
frame: the sizes of the chain's ``upper``, ``lower``, ``end`` and everything below
``end`` blend to 1 (a planted limb is neither stretched nor squashed, so the size
emphasis cannot push its foot through the floor; sizes above the hip still move the
hip, and the IK absorbs that); the angles of the objects below ``end`` blend to the
unemphasised ones; the ankle target is ``lerp(current ankle, unemphasised ankle, w)``
and the end's world rotation ``slerp(current, unemphasised, w)``. The IK re-aims
``upper`` and ``lower``, and the three objects' local rotations become Euler angles
nearest the uncorrected ones (no flips). At ``w = 1`` the end and everything below
it are where the unemphasised motion has them whenever the ankle target is
reachable from the emphasised hip and the ankle bound below leaves the foot alone.

The hinge (:func:`plant_targets`) is the unemphasised limb's own bend axis in its
lower object's frame (its length the sine of the knee's bend: the knee's side of the
hip-ankle line) plus :data:`SIDE_WEIGHT` (the sine of 2 degrees) times the side the
limb usually bends to over the whole capture (:func:`bend_sides`), made unit: the
capture's own side wherever the knee is bent, turning continuously to the usual side
as it straightens.

**The ankle bound.** The end's world rotation target is first turned (slerp) toward
the one the unemphasised local rotation gives on the planted lower object, so that
the angle between the two, ``delta``, becomes ``delta`` up to :data:`ANKLE_EASE_DEGREES`
(20) and ``20 + 10 tanh((delta - 20) / 10)`` past it: never more than
:data:`ANKLE_BOUND_DEGREES` (30), with a continuous slope. Past the bound the ankle's
position is still held and the foot's orientation follows the leg.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from engine.capture.contacts import LimbChain, LimbChainError
from engine.capture.euler import EVEN_ORDERS, LOCK_COSINE, euler_from_matrices, matrices_from_euler_many
from engine.errors import EmphasisError
from engine.model.skeleton import Pose, Skeleton, forward_kinematics
from engine.types import FloatArray

#: A limb whose bend axis is shorter than this times ``l1 * l2`` is straight.
STRAIGHT_SINE = 1e-9
#: The weight of a limb's usual bend side in its hinge (:func:`plant_targets`): the sine of
#: 2 degrees, so a knee bent less than about that bends to the side it usually bends to.
SIDE_WEIGHT = math.sin(math.radians(2.0))
#: Largest angle, degrees, between a planted end object's local rotation and the
#: unemphasised one (:func:`plant_limbs`); deviations past :data:`ANKLE_EASE_DEGREES` are
#: eased smoothly toward it.
ANKLE_BOUND_DEGREES = 30.0
#: Below this deviation, degrees, the planted end keeps the unemphasised world orientation.
ANKLE_EASE_DEGREES = 20.0
TINY_NORM = 1e-300


@dataclass(frozen=True)
class IkSolution:
    """What :func:`two_joint_ik` returns, every array ``(..., 3)`` or ``(..., 3, 3)``.

    ``upper`` and ``lower`` are world rotations to left-multiply onto the upper and
    lower objects' world rotations; ``knee`` and ``ankle`` are the new joint positions.
    """

    upper: FloatArray
    lower: FloatArray
    knee: FloatArray
    ankle: FloatArray


# Vectors as (x, y, z) component arrays: on the studio's one frame a numpy call costs the
# same whatever its size, and component arithmetic needs the fewest calls.
Vec = tuple[FloatArray, FloatArray, FloatArray]


def _split(v: FloatArray) -> Vec:
    return v[..., 0], v[..., 1], v[..., 2]


def _join(v: Vec) -> FloatArray:
    out: FloatArray = np.empty((*v[0].shape, 3))
    out[..., 0], out[..., 1], out[..., 2] = v
    return out


def _sub(a: Vec, b: Vec) -> Vec:
    return a[0] - b[0], a[1] - b[1], a[2] - b[2]


def _scaled(s: FloatArray, v: Vec) -> Vec:
    return s * v[0], s * v[1], s * v[2]


def _dot(a: Vec, b: Vec) -> FloatArray:
    out: FloatArray = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    return out


def _norm(a: Vec) -> FloatArray:
    out: FloatArray = np.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
    return out


def _cross(a: Vec, b: Vec) -> Vec:
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]


def _reject(v: Vec, u: Vec) -> Vec:
    """``v`` without its component along the unit vectors ``u``."""
    return _sub(v, _scaled(_dot(v, u), u))


def _unit_or(v: Vec, fallback: Callable[[], Vec], threshold: FloatArray | float) -> Vec:
    """``v / |v|`` where ``|v| > threshold``, else ``fallback()`` (unit; only called when needed)."""
    n = _norm(v)
    ok = n > threshold
    if ok.all():
        inverse = 1.0 / n
        return v[0] * inverse, v[1] * inverse, v[2] * inverse
    inverse = 1.0 / np.where(ok, n, 1.0)
    other = fallback()
    return (np.where(ok, v[0] * inverse, other[0]), np.where(ok, v[1] * inverse, other[1]),
            np.where(ok, v[2] * inverse, other[2]))


def _pick(mask: npt.NDArray[np.bool_], a: Vec, b: Vec) -> Vec:
    """``a`` where ``mask``, else ``b``."""
    return np.where(mask, a[0], b[0]), np.where(mask, a[1], b[1]), np.where(mask, a[2], b[2])


def _perpendicular(u: Vec) -> Vec:
    """A unit vector perpendicular to the unit vectors ``u``: the coordinate axis least
    aligned with each, with its ``u`` component removed."""
    ax, ay, az = np.abs(u[0]), np.abs(u[1]), np.abs(u[2])
    pick_x = (ax <= ay) & (ax <= az)
    pick_y = ~pick_x & (ay <= az)
    axis = (pick_x.astype(np.float64), pick_y.astype(np.float64), (~(pick_x | pick_y)).astype(np.float64))
    v = _reject(axis, u)
    return _scaled(1.0 / _norm(v), v)


def _rows(first: Vec, second: Vec, third: Vec) -> FloatArray:
    """Matrices ``(..., 3, 3)`` with these rows."""
    out: FloatArray = np.empty((*first[0].shape, 3, 3))
    for r, row in enumerate((first, second, third)):
        out[..., r, 0], out[..., r, 1], out[..., r, 2] = row
    return out


def _delta(new_direction: Vec, new_normal: Vec, old_direction: Vec, old_normal: Vec) -> FloatArray:
    """The rotation ``(..., 3, 3)`` taking the frame (direction, normal, direction x normal)
    of the old bone to that of the new one."""
    new = _rows(new_direction, new_normal, _cross(new_direction, new_normal))
    old = _rows(old_direction, old_normal, _cross(old_direction, old_normal))
    out: FloatArray = new.swapaxes(-1, -2) @ old
    return out


def _hip_angle(l1: FloatArray, l2: FloatArray, d: FloatArray) -> FloatArray:
    """Angle at the hip of the triangle with sides ``l1`` (thigh), ``l2`` (shin), ``d``
    (hip to ankle), radians; the sine in factored form (``1 - cos^2`` loses half the
    digits near a straight limb)."""
    twice = np.maximum(2.0 * l1 * d, TINY_NORM)
    cosine = (l1 * l1 + d * d - l2 * l2) / twice
    sine = np.sqrt(np.maximum(d + l2 - l1, 0.0) * np.maximum(d + l1 - l2, 0.0)
                   * np.maximum(l1 + l2 - d, 0.0) * (l1 + l2 + d)) / twice
    out: FloatArray = np.arctan2(sine, cosine)
    return out


def two_joint_ik(
    hip: npt.ArrayLike,
    knee: npt.ArrayLike,
    ankle: npt.ArrayLike,
    target: npt.ArrayLike,
    hinge: npt.ArrayLike | None = None,
    turn: npt.ArrayLike | None = None,
) -> IkSolution:
    """Re-aim a two-bone limb so that its ankle reaches ``target`` (see the module notes).

    Parameters
    ----------
    hip, knee, ankle
        ``(..., 3)`` world positions of the upper, lower and end joints (not modified).
    target
        ``(..., 3)`` where the ankle should go.
    hinge
        ``(..., 3)`` world bend axis (any length; zero or ``None``: none): the side the
        knee bends to, and the axis a straight limb bends about (else a perpendicular).
    turn
        ``(...)`` in [0, 1], how far a limb bent away from the hinge's side is turned to
        it (``None``: 1; see the module notes). :func:`plant_limbs` passes the weight.

    Returns
    -------
    IkSolution
        World rotations for the upper and lower objects (identity, to rounding, when
        ``target`` is the current ankle) and the new knee and ankle. The ankle is on
        the target when reachable; bone lengths are kept.
    """
    points = [np.asarray(x, dtype=np.float64) for x in (hip, knee, ankle, target)]
    if any(x.shape != points[0].shape for x in points):
        points = list(np.broadcast_arrays(*points))
    a, b, c, t = (_split(x) for x in points)
    thigh, shin, line, reach = _sub(b, a), _sub(c, b), _sub(c, a), _sub(t, a)
    l1, l2 = _norm(thigh), _norm(shin)
    scale = l1 + l2
    tiny = 1e-12 * scale
    # Direction from the hip to the target, else to the ankle, else along the thigh.
    zero = np.zeros_like(l1)
    thigh_dir = _unit_or(thigh, lambda: (zero + 1.0, zero, zero), tiny)
    shin_dir = _unit_or(shin, lambda: thigh_dir, tiny)
    u = _unit_or(reach, lambda: _unit_or(line, lambda: thigh_dir, tiny), tiny)
    shortest = np.abs(l1 - l2)
    d = np.minimum(np.maximum(_norm(reach), shortest), scale)
    # The current bend axis; a straight limb takes the hinge, else a perpendicular.
    bend = _cross(thigh, shin)

    def straight_axis() -> Vec:
        if hinge is None:
            return _perpendicular(thigh_dir)
        h = _split(np.broadcast_to(np.asarray(hinge, dtype=np.float64), (*l1.shape, 3)))
        return _unit_or(_reject(h, thigh_dir), lambda: _perpendicular(thigh_dir), 1e-12)

    straight = STRAIGHT_SINE * l1 * l2 + TINY_NORM
    old_normal = _unit_or(bend, straight_axis, straight)
    upper_normal = lower_normal = plane_normal = old_normal
    if hinge is not None:
        # The knee bends to the hinge's side. A limb bent the other way (an emphasised knee
        # past straight) has its bend axis turned about the hip-ankle line toward its mirror
        # image across the plane of that line and the hinge, by ``turn`` of the way: at 1
        # the mirror (for a hinge joint the axis reversed: the knee back on the hinge's
        # side, bent about its own axis), at 0 nothing. The turn always passes the same
        # quarter (line x hinge), so it is continuous in the axis and in ``turn``, and
        # changes nothing where the axis is perpendicular to the hinge.
        h = _split(np.broadcast_to(np.asarray(hinge, dtype=np.float64), (*l1.shape, 3)))
        line_dir = _unit_or(line, lambda: thigh_dir, tiny)
        side = _unit_or(_reject(h, line_dir), lambda: (zero, zero, zero), 1e-12)
        along = _dot(old_normal, side)
        fold = (along < 0.0) & (_norm(bend) > straight)
        if fold.any():
            quarter = _cross(line_dir, side)
            alpha = np.arctan2(_dot(old_normal, quarter), along)
            alpha = np.where(alpha > 0.0, alpha, alpha + 2.0 * np.pi)  # in (pi/2, 3 pi/2) where folded
            fraction = (np.ones_like(l1) if turn is None
                        else np.broadcast_to(np.asarray(turn, dtype=np.float64), l1.shape))
            theta = alpha + fraction * (np.pi - 2.0 * alpha)
            cos_t, sin_t = np.cos(theta), np.sin(theta)
            turned = (cos_t * side[0] + sin_t * quarter[0], cos_t * side[1] + sin_t * quarter[1],
                      cos_t * side[2] + sin_t * quarter[2])
            plane_normal = _pick(fold, turned, old_normal)
            # Each bone's frame keeps its normal perpendicular to the bone.
            upper_normal, lower_normal = (
                _pick(fold, _unit_or(_reject(turned, bone), lambda: old_normal, 1e-9), old_normal)
                for bone in (thigh_dir, shin_dir))
    # The new plane holds the hip-target line, its normal nearest the (reflected) old one.
    new_normal = _unit_or(_reject(plane_normal, u),
                          lambda: _unit_or(_cross(thigh, u), lambda: _perpendicular(u), tiny), 1e-9)
    toward_knee = _cross(u, new_normal)
    # The hip angle moves by the law of cosines' change from the current distance to
    # the new one, added to the angle measured on the current limb: a target at the
    # current ankle changes nothing, even on a nearly straight limb, where the law of
    # cosines alone loses the angle in rounding.
    current = np.arctan2(_norm(_cross(thigh, line)), _dot(thigh, line))
    d_now = np.minimum(np.maximum(_norm(line), shortest), scale)
    change = _hip_angle(l1, l2, d) - _hip_angle(l1, l2, d_now)
    hip_angle = np.minimum(np.maximum(current + change, 0.0), np.pi)
    along, across = l1 * np.cos(hip_angle), l1 * np.sin(hip_angle)
    new_thigh = (along * u[0] + across * toward_knee[0], along * u[1] + across * toward_knee[1],
                 along * u[2] + across * toward_knee[2])
    new_shin = _sub(_scaled(d, u), new_thigh)
    new_thigh_dir = _unit_or(new_thigh, lambda: u, tiny)
    new_shin_dir = _unit_or(new_shin, lambda: new_thigh_dir, tiny)
    upper = _delta(new_thigh_dir, new_normal, thigh_dir, upper_normal)
    lower = _delta(new_shin_dir, new_normal, shin_dir, lower_normal)
    hip_point = _join(a)
    return IkSolution(upper, lower, hip_point + _join(new_thigh), hip_point + _join(_scaled(d, u)))


@dataclass(frozen=True)
class PlantTargets:
    """Where planted limbs go, from the unemphasised pose (see :func:`plant_targets`).

    ``ankle`` ``(F, K, 3)`` the end joints' world positions; ``end_rotation``
    ``(F, K, 3, 3)`` the end objects' world rotations; ``hinge`` ``(F, K, 3)`` each
    limb's unit bend axis in its lower object's frame (the side its knee bends to; 0
    where the limb is straight and no bend side is known); ``angles`` ``(F, N, 3)`` the
    unemphasised angles (for the objects below the ends); ``end_local`` ``(F, K, 3, 3)``
    the end objects' local rotations (relative to the lower objects), the reference of
    :data:`ANKLE_BOUND_DEGREES`.
    """

    ankle: FloatArray
    end_rotation: FloatArray
    hinge: FloatArray
    angles: FloatArray
    end_local: FloatArray


def limb_bend_axes(chains: Sequence[LimbChain], pose: Pose) -> FloatArray:
    """``(F, K, 3)`` each limb's bend axis ``(b - a) x (c - b) / (l1 l2)`` (length: the sine
    of the knee's bend) in its lower object's frame."""
    upper = np.array([c.upper for c in chains], dtype=np.intp)
    lower = np.array([c.lower for c in chains], dtype=np.intp)
    end = np.array([c.end for c in chains], dtype=np.intp)
    a, b, c = (_split(pose.joint[:, i]) for i in (upper, lower, end))
    thigh, shin = _sub(b, a), _sub(c, b)
    bend = _scaled(1.0 / np.maximum(_norm(thigh) * _norm(shin), TINY_NORM), _cross(thigh, shin))
    out: FloatArray = np.einsum("fkji,fkj->fki", pose.rotation[:, lower], _join(bend))
    return out


def bend_sides(chains: Sequence[LimbChain], pose: Pose) -> FloatArray:
    """``(K, 3)`` each limb's usual bend side over the frames of ``pose``: the unit sum of
    its bend axes in its lower object's frame, each as long as the sine of the knee's bend
    (a well-bent frame counts most), or 0 for a limb that is never bent.

    Parameters
    ----------
    chains
        The limbs.
    pose
        Forward kinematics of the unemphasised motion (a capture's frames).
    """
    total = limb_bend_axes(chains, pose).sum(axis=0)
    norm = np.sqrt((total * total).sum(axis=-1, keepdims=True))
    bent = norm > 1e-9 * max(pose.joint.shape[0], 1)
    out: FloatArray = np.where(bent, total / np.maximum(norm, TINY_NORM), 0.0)
    return out


def plant_targets(chains: Sequence[LimbChain], pose: Pose, angles: npt.ArrayLike,
                  sides: npt.ArrayLike | None = None) -> PlantTargets:
    """The plant targets of ``chains`` in the unemphasised ``pose``.

    Parameters
    ----------
    chains
        The limbs (from :func:`engine.capture.contacts.limb_chain`).
    pose
        Forward kinematics of the unemphasised ``angles`` (with its translations, sizes 1).
    angles
        ``(F, N, 3)`` the unemphasised angles ``pose`` was computed from.
    sides
        ``(K, 3)`` unit (or 0) bend sides from :func:`bend_sides` (over the whole
        capture), or ``None`` (0). A limb's hinge is the unit vector along its bend axis
        in the frame (as long as the sine of the knee's bend) plus :data:`SIDE_WEIGHT`
        times its bend side: the knee's own side of the hip-ankle line wherever it is
        bent, turning continuously to the side it usually bends to as it straightens (0
        where both vanish).

    Returns
    -------
    PlantTargets
        New arrays (the inputs are not modified).
    """
    lower = np.array([c.lower for c in chains], dtype=np.intp)
    end = np.array([c.end for c in chains], dtype=np.intp)
    bend = limb_bend_axes(chains, pose)
    if sides is not None:
        bend = bend + SIDE_WEIGHT * np.asarray(sides, dtype=np.float64)
    zero = np.zeros_like(bend[..., 0])
    local = _join(_unit_or(_split(bend), lambda: (zero, zero, zero), STRAIGHT_SINE))
    lower_rotation, end_rotation = pose.rotation[:, lower], pose.rotation[:, end]
    return PlantTargets(np.array(pose.joint[:, end]), np.array(end_rotation), local,
                        np.array(angles, dtype=np.float64),
                        np.swapaxes(lower_rotation, -1, -2) @ end_rotation)


def _check_chains(skeleton: Skeleton, chains: Sequence[LimbChain]) -> None:
    parent = skeleton.parent_index
    owner: dict[int, int] = {}
    for k, chain in enumerate(chains):
        if not (parent[chain.end] == chain.lower and parent[chain.lower] == chain.upper):
            raise LimbChainError(f"limb {chain.effector_name!r}: {chain.end_name!r}, {chain.lower_name!r} "
                                 f"and {chain.upper_name!r} are not a parent-child chain")
        j = chain.effector
        while j >= 0 and j != chain.end:
            j = parent[j]
        if j != chain.end:
            raise LimbChainError(f"limb {chain.effector_name!r} does not lie below {chain.end_name!r}")
        for i in (chain.upper, chain.lower, chain.end):
            if i in owner and owner[i] != k:
                raise LimbChainError(f"limbs {chains[owner[i]].effector_name!r} and {chain.effector_name!r} "
                                     f"share {skeleton.names[i]!r}: planted limbs must not overlap")
            owner[i] = k
    for chain in chains:
        j = parent[chain.upper]
        while j >= 0:
            if j in owner:
                raise LimbChainError(f"limb {chain.effector_name!r} hangs below limb "
                                     f"{chains[owner[j]].effector_name!r}: planted limbs must not overlap")
            j = parent[j]


def _below(skeleton: Skeleton, root: int) -> list[int]:
    """The descendants of ``root`` (not itself), parents first."""
    inside = {root}
    out = []
    for i, p in enumerate(skeleton.parent_index):
        if p in inside:
            inside.add(i)
            out.append(i)
    return out


#: Below this many frames full forward kinematics (a few batched products) beats walking
#: the limbs' paths object by object.
_FEW_FRAMES = 32


def _world(
    skeleton: Skeleton, objects: list[int], angles: FloatArray, translation: FloatArray | None,
    size: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """World rotations ``(F, N, 3, 3)`` and joints ``(F, N, 3)``, as
    :func:`engine.model.skeleton.forward_kinematics` computes them, valid for ``objects``
    (closed under parents, parents first; other rows are undefined)."""
    f = angles.shape[0]
    if f < _FEW_FRAMES:
        pose = forward_kinematics(skeleton, angles, translation, size)
        return pose.rotation, pose.joint
    offsets = skeleton.offsets()
    n = len(skeleton)
    rotation = np.empty((f, n, 3, 3))
    joint = np.empty((f, n, 3))
    orders = [skeleton.objects[i].rotation_order for i in objects]
    local = matrices_from_euler_many(angles[:, objects], orders)
    for row, i in enumerate(objects):
        rel = offsets[i] if translation is None else offsets[i] + translation[:, i]
        p = skeleton.parent_index[i]
        if p < 0:
            rotation[:, i] = local[:, row]
            joint[:, i] = rel
        else:
            np.matmul(rotation[:, p], local[:, row], out=rotation[:, i])
            joint[:, i] = joint[:, p] + np.einsum("fij,fj->fi", rotation[:, p], rel * size[:, p, None])
    return rotation, joint


def _slerp(start: FloatArray, stop: FloatArray, weight: FloatArray) -> FloatArray:
    """Rotation matrices ``weight`` of the way from ``start`` to ``stop`` (``(..., 3, 3)``).

    The relative rotation's axis comes from its skew part, or near a half turn (where
    that vanishes) from its symmetric part; then Rodrigues' formula for the part turn.
    """
    if (weight >= 1.0).all():  # fully planted, the common case inside a contact
        return stop.copy()
    relative = stop @ np.swapaxes(start, -1, -2)
    skew = np.stack([relative[..., 2, 1] - relative[..., 1, 2], relative[..., 0, 2] - relative[..., 2, 0],
                     relative[..., 1, 0] - relative[..., 0, 1]], axis=-1)
    twice_sine = np.sqrt((skew * skew).sum(axis=-1))
    cosine = 0.5 * (relative[..., 0, 0] + relative[..., 1, 1] + relative[..., 2, 2] - 1.0)
    angle = np.arctan2(0.5 * twice_sine, cosine)
    axis = skew / np.maximum(twice_sine, TINY_NORM)[..., None]
    half_turn = (twice_sine < 1e-6) & (cosine < 0.0)
    if np.any(half_turn):
        # R = c I + (1 - c) a a^T + s [a]x: the symmetric part's largest column is along a.
        outer = (0.5 * (relative + np.swapaxes(relative, -1, -2)) - cosine[..., None, None] * np.eye(3))
        column = np.argmax(np.diagonal(outer, axis1=-2, axis2=-1), axis=-1)
        pick = np.take_along_axis(outer, column[..., None, None], axis=-1)[..., 0]
        pick = pick / np.maximum(np.sqrt((pick * pick).sum(axis=-1)), TINY_NORM)[..., None]
        pick = np.where(((pick * skew).sum(axis=-1) < 0.0)[..., None], -pick, pick)
        axis = np.where(half_turn[..., None], pick, axis)
    turn = angle * weight
    c, s_ = np.cos(turn), np.sin(turn)
    x, y, z = axis[..., 0], axis[..., 1], axis[..., 2]
    k = 1.0 - c
    part = np.empty(start.shape)
    part[..., 0, 0], part[..., 0, 1], part[..., 0, 2] = c + k * x * x, k * x * y - s_ * z, k * x * z + s_ * y
    part[..., 1, 0], part[..., 1, 1], part[..., 1, 2] = k * x * y + s_ * z, c + k * y * y, k * y * z - s_ * x
    part[..., 2, 0], part[..., 2, 1], part[..., 2, 2] = k * x * z - s_ * y, k * y * z + s_ * x, c + k * z * z
    out: FloatArray = part @ start
    full = weight >= 1.0
    if np.any(full):
        out[full] = stop[full]
    return out


def _eased_degrees(angle: FloatArray) -> FloatArray:
    """The deviation ``angle`` (degrees) kept: itself up to :data:`ANKLE_EASE_DEGREES`, then
    eased (a tanh, with slope 1 where it starts) so that it stays below :data:`ANKLE_BOUND_DEGREES`."""
    span = ANKLE_BOUND_DEGREES - ANKLE_EASE_DEGREES
    out: FloatArray = np.where(angle <= ANKLE_EASE_DEGREES, angle,
                               ANKLE_EASE_DEGREES + span * np.tanh((angle - ANKLE_EASE_DEGREES) / span))
    return out


def _bounded_end(target: FloatArray, reference: FloatArray) -> FloatArray:
    """``target`` world rotations ``(..., 3, 3)`` turned toward ``reference`` (the end's
    world rotation with the unemphasised local rotation on the planted lower object) so
    that their angle is :func:`_eased_degrees` of what it was."""
    relative = target @ np.swapaxes(reference, -1, -2)
    skew = np.stack([relative[..., 2, 1] - relative[..., 1, 2], relative[..., 0, 2] - relative[..., 2, 0],
                     relative[..., 1, 0] - relative[..., 0, 1]], axis=-1)
    twice_sine = np.sqrt((skew * skew).sum(axis=-1))
    cosine = 0.5 * (relative[..., 0, 0] + relative[..., 1, 1] + relative[..., 2, 2] - 1.0)
    angle = np.degrees(np.arctan2(0.5 * twice_sine, cosine))
    past = angle > ANKLE_EASE_DEGREES
    if not past.any():
        return target
    turn = np.where(past, 1.0 - _eased_degrees(angle) / np.where(past, angle, 1.0), 0.0)
    return _slerp(target, reference, turn)


@dataclass(frozen=True)
class PlantedPose:
    """The angles ``(F, N, 3)`` and sizes ``(F, N)`` after :func:`plant_limbs` (new arrays)."""

    angles: FloatArray
    size: FloatArray


def plant_limbs(
    skeleton: Skeleton,
    chains: Sequence[LimbChain],
    angles: npt.ArrayLike,
    translation: npt.ArrayLike | None,
    size: npt.ArrayLike | None,
    targets: PlantTargets,
    weights: npt.ArrayLike,
) -> PlantedPose:
    """Keep each chain's end where ``targets`` has it, by the weight (see the module notes).

    Parameters
    ----------
    skeleton
        The rig.
    chains
        ``K`` limbs that do not overlap (no object in two chains, none below another).
    angles
        ``(F, N, 3)`` the emphasised angles (not modified).
    translation
        ``(F, N, 3)`` translations (the same as the unemphasised pose's) or ``None`` (not modified).
    size
        ``(F, N)`` the emphasised sizes or ``None`` for 1 (not modified).
    targets
        From :func:`plant_targets` at the same ``F`` frames.
    weights
        ``(F, K)`` in [0, 1] (values outside are clipped): 0 leaves a limb alone.

    Returns
    -------
    PlantedPose
        New arrays. Only frames with a weight above 0 are touched; with the
        unemphasised angles and sizes 1 the result equals the input to about 1e-9
        degrees.

    Raises
    ------
    LimbChainError
        When chains overlap or are not parent-child chains.
    EmphasisError
        When the shapes disagree.

    Notes
    -----
    One frame (the studio's viewport) is computed in Python floats by the same formulas
    (a few hundred numpy calls on ``(1, K)`` arrays cost more than the arithmetic), to
    within 1e-12 degrees of the batched code; the few cases the batched code resolves
    by a fallback (a straight or degenerate limb, a slerp near a half turn, gimbal
    lock) go to the batched code.
    """
    ang = np.asarray(angles, dtype=np.float64)
    f, n = ang.shape[0], len(skeleton)
    k = len(chains)
    if ang.shape != (f, n, 3):
        raise EmphasisError(f"angles must be (F, {n}, 3), got {ang.shape}")
    w_all = np.minimum(np.maximum(np.asarray(weights, dtype=np.float64), 0.0), 1.0)
    if w_all.shape != (f, k):
        raise EmphasisError(f"weights must be (F, K) = ({f}, {k}), got {w_all.shape}")
    if targets.ankle.shape != (f, k, 3) or targets.angles.shape != (f, n, 3):
        raise EmphasisError(f"plant targets are for {targets.ankle.shape[:2]} (frames, limbs), "
                            f"the pose has ({f}, {k})")
    trans = None if translation is None else np.asarray(translation, dtype=np.float64)
    if trans is not None and trans.shape != (f, n, 3):
        raise EmphasisError(f"translation must be (F, {n}, 3) = {(f, n, 3)}, got {trans.shape}")
    out_angles = ang.copy()
    out_size = np.ones((f, n)) if size is None else np.array(size, dtype=np.float64)
    if out_size.shape != (f, n):
        raise EmphasisError(f"size must be (F, N) = {(f, n)}, got {out_size.shape}")
    _check_chains(skeleton, chains)
    active = np.flatnonzero((w_all > 0.0).any(axis=1))
    if active.size == 0 or k == 0:
        return PlantedPose(out_angles, out_size)
    if f == 1:  # the viewport's frame: Python floats, unless a fallback is needed
        one = plant_one_frame(skeleton, chains, out_angles, trans, out_size, targets, w_all)
        if one is not None:
            return one
    # Every frame planted (the viewport's one frame, a long contact): views, no gathers.
    take: slice | npt.NDArray[np.intp] = slice(None) if active.size == f else active
    w = w_all[take]
    sub_angles = out_angles[take]
    sub_size = out_size[take]
    reference = targets.angles[take]
    for j, chain in enumerate(chains):
        below = _below(skeleton, chain.end)
        planted = np.array([chain.upper, chain.lower, chain.end, *below], dtype=np.intp)
        wj = w[:, j, None]
        sub_size[:, planted] += (1.0 - sub_size[:, planted]) * wj
        if below:
            sub_angles[:, below] += (reference[:, below] - sub_angles[:, below]) * wj[..., None]
    path: set[int] = set()
    for chain in chains:
        i = chain.end
        while i >= 0:
            path.add(i)
            i = skeleton.parent_index[i]
    rotation, joint = _world(skeleton, sorted(path), sub_angles, None if trans is None else trans[take],
                             sub_size)
    upper = [c.upper for c in chains]
    lower = [c.lower for c in chains]
    end = [c.end for c in chains]
    ankle = joint[:, end]
    goal = ankle + (targets.ankle[take] - ankle) * w[..., None]
    lower_world = rotation[:, lower]
    hinge = np.einsum("fkij,fkj->fki", lower_world, targets.hinge[take])
    ik = two_joint_ik(joint[:, upper], joint[:, lower], ankle, goal, hinge, w)
    new_upper = ik.upper @ rotation[:, upper]
    new_lower = ik.lower @ lower_world
    end_goal = _bounded_end(targets.end_rotation[take], new_lower @ targets.end_local[take])
    new_end = _slerp(rotation[:, end], end_goal, w)
    parents = [skeleton.parent_index[i] for i in upper]
    if min(parents) >= 0:
        parent_world = rotation[:, parents]
    else:  # a limb hanging from the root: its parent frame is the world's
        parent_world = np.stack([rotation[:, p] if p >= 0 else np.broadcast_to(np.eye(3), (active.size, 3, 3))
                                 for p in parents], axis=1)
    # One Euler conversion per rotation order, for the three objects of every limb.
    matrices = np.concatenate([np.swapaxes(parent_world, -1, -2) @ new_upper,
                               np.swapaxes(new_upper, -1, -2) @ new_lower,
                               np.swapaxes(new_lower, -1, -2) @ new_end], axis=1)  # (A, 3K, 3, 3)
    objects = upper + lower + end
    moved = np.tile(w > 0.0, 3)  # a limb at weight 0 keeps its angles bit for bit
    orders = [skeleton.objects[i].rotation_order for i in objects]
    for order in set(orders):
        rows = [r for r, o in enumerate(orders) if o == order]
        cols = [objects[r] for r in rows]
        before = sub_angles[:, cols]
        solved = euler_from_matrices(matrices[:, rows], order, before)
        sub_angles[:, cols] = np.where(moved[:, rows, None], solved, before)
    if isinstance(take, np.ndarray):
        out_angles[take] = sub_angles
        out_size[take] = sub_size
    return PlantedPose(out_angles, out_size)


# One frame (the studio's viewport) in Python floats: the same formulas as the batched code
# above, without its few hundred numpy calls on (1, K) arrays. Any case the batched code
# resolves with a fallback (a straight or degenerate limb, a half-turn slerp, gimbal lock,
# non-finite values) returns None, and the batched code runs instead.

_V = list[float]
_M = list[list[float]]


def _v_sub(a: _V, b: _V) -> _V:
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def _v_dot(a: _V, b: _V) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _v_norm(a: _V) -> float:
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def _v_cross(a: _V, b: _V) -> _V:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _v_unit(a: _V, threshold: float) -> _V | None:
    n = _v_norm(a)
    if not n > threshold:
        return None
    inverse = 1.0 / n
    return [a[0] * inverse, a[1] * inverse, a[2] * inverse]


def _m_mul(a: _M, b: _M) -> _M:
    (a0, a1, a2), (a3, a4, a5), (a6, a7, a8) = a
    (b0, b1, b2), (b3, b4, b5), (b6, b7, b8) = b
    return [[a0 * b0 + a1 * b3 + a2 * b6, a0 * b1 + a1 * b4 + a2 * b7, a0 * b2 + a1 * b5 + a2 * b8],
            [a3 * b0 + a4 * b3 + a5 * b6, a3 * b1 + a4 * b4 + a5 * b7, a3 * b2 + a4 * b5 + a5 * b8],
            [a6 * b0 + a7 * b3 + a8 * b6, a6 * b1 + a7 * b4 + a8 * b7, a6 * b2 + a7 * b5 + a8 * b8]]


def _m_tmul(a: _M, b: _M) -> _M:
    """``a^T @ b``."""
    (a0, a3, a6), (a1, a4, a7), (a2, a5, a8) = a
    (b0, b1, b2), (b3, b4, b5), (b6, b7, b8) = b
    return [[a0 * b0 + a1 * b3 + a2 * b6, a0 * b1 + a1 * b4 + a2 * b7, a0 * b2 + a1 * b5 + a2 * b8],
            [a3 * b0 + a4 * b3 + a5 * b6, a3 * b1 + a4 * b4 + a5 * b7, a3 * b2 + a4 * b5 + a5 * b8],
            [a6 * b0 + a7 * b3 + a8 * b6, a6 * b1 + a7 * b4 + a8 * b7, a6 * b2 + a7 * b5 + a8 * b8]]


def _m_vec(a: _M, v: _V) -> _V:
    return [a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
            a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
            a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2]]


_IDENTITY: _M = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]


def _local_matrix(angles: _V, order: str) -> _M:
    """:func:`engine.model.skeleton.local_rotations` of one object: the product of its three
    axis rotations in ``order``. Right-multiplying by a rotation about axis i mixes the two
    other columns (``col_j' = c col_j + s col_k``, ``col_k' = c col_k - s col_j``)."""
    m = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    for letter in order:
        i = _AXIS[letter]
        j, k = (i + 1) % 3, (i + 2) % 3
        a = math.radians(angles[i])
        c, s = math.cos(a), math.sin(a)
        for row in m:
            row[j], row[k] = row[j] * c + row[k] * s, row[k] * c - row[j] * s
    return m


_AXIS = {"X": 0, "Y": 1, "Z": 2}


def _hip_angle_1(l1: float, l2: float, d: float) -> float:
    twice = max(2.0 * l1 * d, TINY_NORM)
    cosine = (l1 * l1 + d * d - l2 * l2) / twice
    sine = math.sqrt(max(d + l2 - l1, 0.0) * max(d + l1 - l2, 0.0)
                     * max(l1 + l2 - d, 0.0) * (l1 + l2 + d)) / twice
    return math.atan2(sine, cosine)


def _delta_1(new_direction: _V, new_normal: _V, old_direction: _V, old_normal: _V) -> _M:
    new = [new_direction, new_normal, _v_cross(new_direction, new_normal)]
    old = [old_direction, old_normal, _v_cross(old_direction, old_normal)]
    return _m_tmul(new, old)


def _ik_1(a: _V, b: _V, c: _V, t: _V, hinge: _V, turn: float) -> tuple[_M, _M] | None:
    """:func:`two_joint_ik`'s ``upper`` and ``lower`` for one bent limb, or None."""
    thigh, shin, line, reach = _v_sub(b, a), _v_sub(c, b), _v_sub(c, a), _v_sub(t, a)
    l1, l2 = _v_norm(thigh), _v_norm(shin)
    scale = l1 + l2
    tiny = 1e-12 * scale
    thigh_dir, shin_dir, u = _v_unit(thigh, tiny), _v_unit(shin, tiny), _v_unit(reach, tiny)
    bend = _v_cross(thigh, shin)
    old_normal = _v_unit(bend, STRAIGHT_SINE * l1 * l2 + TINY_NORM)
    if thigh_dir is None or shin_dir is None or u is None or old_normal is None:
        return None
    upper_normal = lower_normal = plane_normal = old_normal
    line_dir = _v_unit(line, tiny)
    if line_dir is None:
        return None
    along_line = _v_dot(hinge, line_dir)
    side = _v_unit([hinge[0] - along_line * line_dir[0], hinge[1] - along_line * line_dir[1],
                    hinge[2] - along_line * line_dir[2]], 1e-12)
    along = 0.0 if side is None else _v_dot(old_normal, side)
    if along < 0.0 and side is not None:  # bent away from the hinge's side: see two_joint_ik
        quarter = _v_cross(line_dir, side)
        alpha = math.atan2(_v_dot(old_normal, quarter), along)
        alpha = alpha if alpha > 0.0 else alpha + 2.0 * math.pi
        theta = alpha + turn * (math.pi - 2.0 * alpha)
        cos_t, sin_t = math.cos(theta), math.sin(theta)
        plane_normal = [cos_t * side[0] + sin_t * quarter[0], cos_t * side[1] + sin_t * quarter[1],
                        cos_t * side[2] + sin_t * quarter[2]]
        on_bones = []
        for direction in (thigh_dir, shin_dir):
            a_d = _v_dot(plane_normal, direction)
            n = _v_unit([plane_normal[0] - a_d * direction[0], plane_normal[1] - a_d * direction[1],
                         plane_normal[2] - a_d * direction[2]], 1e-9)
            if n is None:
                return None
            on_bones.append(n)
        upper_normal, lower_normal = on_bones
    shortest = abs(l1 - l2)
    d = min(max(_v_norm(reach), shortest), scale)
    along_u = _v_dot(plane_normal, u)
    new_normal = _v_unit([plane_normal[0] - along_u * u[0], plane_normal[1] - along_u * u[1],
                          plane_normal[2] - along_u * u[2]], 1e-9)
    if new_normal is None:
        return None
    toward_knee = _v_cross(u, new_normal)
    current = math.atan2(_v_norm(_v_cross(thigh, line)), _v_dot(thigh, line))
    d_now = min(max(_v_norm(line), shortest), scale)
    change = _hip_angle_1(l1, l2, d) - _hip_angle_1(l1, l2, d_now)
    hip_angle = min(max(current + change, 0.0), math.pi)
    along, across = l1 * math.cos(hip_angle), l1 * math.sin(hip_angle)
    new_thigh = [along * u[i] + across * toward_knee[i] for i in range(3)]
    new_shin = _v_sub([d * u[0], d * u[1], d * u[2]], new_thigh)
    new_thigh_dir, new_shin_dir = _v_unit(new_thigh, tiny), _v_unit(new_shin, tiny)
    if new_thigh_dir is None or new_shin_dir is None:
        return None
    return (_delta_1(new_thigh_dir, new_normal, thigh_dir, upper_normal),
            _delta_1(new_shin_dir, new_normal, shin_dir, lower_normal))


def _slerp_1(start: _M, stop: _M, weight: float) -> _M | None:
    """:func:`_slerp` of one pair, or None near a half turn."""
    if weight >= 1.0:
        return [row[:] for row in stop]
    r = [[_v_dot(stop[i], start[j]) for j in range(3)] for i in range(3)]  # stop @ start^T
    skew = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]]
    twice_sine = math.sqrt(skew[0] * skew[0] + skew[1] * skew[1] + skew[2] * skew[2])
    cosine = 0.5 * (r[0][0] + r[1][1] + r[2][2] - 1.0)
    if twice_sine < 1e-6 and cosine < 0.0:
        return None
    angle = math.atan2(0.5 * twice_sine, cosine)
    scale = max(twice_sine, TINY_NORM)
    x, y, z = skew[0] / scale, skew[1] / scale, skew[2] / scale
    turn = angle * weight
    c, s_ = math.cos(turn), math.sin(turn)
    k = 1.0 - c
    part = [[c + k * x * x, k * x * y - s_ * z, k * x * z + s_ * y],
            [k * x * y + s_ * z, c + k * y * y, k * y * z - s_ * x],
            [k * x * z - s_ * y, k * y * z + s_ * x, c + k * z * z]]
    return _m_mul(part, start)


def _bounded_end_1(target: _M, reference: _M) -> _M | None:
    """:func:`_bounded_end` of one pair, or None near a half turn."""
    r = [[_v_dot(target[i], reference[j]) for j in range(3)] for i in range(3)]  # target @ reference^T
    skew = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]]
    twice_sine = math.sqrt(skew[0] * skew[0] + skew[1] * skew[1] + skew[2] * skew[2])
    cosine = 0.5 * (r[0][0] + r[1][1] + r[2][2] - 1.0)
    angle = math.degrees(math.atan2(0.5 * twice_sine, cosine))
    if not angle > ANKLE_EASE_DEGREES:
        return target
    span = ANKLE_BOUND_DEGREES - ANKLE_EASE_DEGREES
    eased = ANKLE_EASE_DEGREES + span * math.tanh((angle - ANKLE_EASE_DEGREES) / span)
    return _slerp_1(target, reference, 1.0 - eased / angle)


def _wrap_1(degrees: float) -> float:
    return float(round(degrees * (1.0 / 360.0))) * -360.0 + degrees


def _principal_range_1(degrees: float) -> float:
    w = _wrap_1(degrees)
    return w + 360.0 if w <= -180.0 else w


def _shift_1(value: float, reference: float) -> float:
    return value + 360.0 * float(round((reference - value) / 360.0))


def _euler_1(m: _M, order: str, reference: _V) -> _V | None:
    """:func:`engine.capture.euler.euler_from_matrices` of one matrix with a reference, or
    None at gimbal lock or for non-finite values."""
    if not math.isfinite(sum(m[0]) + sum(m[1]) + sum(m[2])):  # NaN and infinity propagate
        return None
    i, j, k = _AXIS[order[0]], _AXIS[order[1]], _AXIS[order[2]]
    r00, r01, r02 = m[i][i], m[i][j], m[i][k]
    r10, r11, r12 = m[j][i], m[j][j], m[j][k]
    r20, r21, r22 = m[k][i], m[k][j], m[k][k]
    cos_b = 0.5 * (math.hypot(r00, r01) + math.hypot(r12, r22))
    if cos_b < LOCK_COSINE:
        return None
    b = math.degrees(math.atan2(r02, cos_b))
    if abs(math.cos(math.radians(b))) < LOCK_COSINE:
        return None
    a0 = math.degrees(math.atan2(-r12, r22))
    c0 = math.degrees(math.atan2(-r01, r00))
    if r02 >= 0.0:
        correction = _wrap_1(math.degrees(math.atan2(r10 + r21, r11 - r20)) - (a0 + c0))
        a = a0 + 0.5 * correction
    else:
        correction = _wrap_1(math.degrees(math.atan2(r10 - r21, r11 + r20)) - (c0 - a0))
        a = a0 + -0.5 * correction
    c = c0 + 0.5 * correction
    e = 1.0 if order in EVEN_ORDERS else -1.0
    a, b, c = e * _principal_range_1(a), e * b, e * _principal_range_1(c)
    ra, rb, rc = reference[i], reference[j], reference[k]
    same = (_shift_1(a, ra), _shift_1(b, rb), _shift_1(c, rc))
    mirrored = (_shift_1(a + 180.0, ra), _shift_1(180.0 - b, rb), _shift_1(c + 180.0, rc))
    d_same = (same[0] - ra) ** 2 + (same[1] - rb) ** 2 + (same[2] - rc) ** 2
    d_mirror = (mirrored[0] - ra) ** 2 + (mirrored[1] - rb) ** 2 + (mirrored[2] - rc) ** 2
    pick = mirrored if d_mirror < d_same else same
    out = [0.0, 0.0, 0.0]
    out[i], out[j], out[k] = pick
    return out


def plant_one_frame(skeleton: Skeleton, chains: Sequence[LimbChain], angles: FloatArray,
                     translation: FloatArray | None, size: FloatArray, targets: PlantTargets,
                     weights: FloatArray) -> PlantedPose | None:
    """:func:`plant_limbs` of one frame (``angles`` ``(1, N, 3)``, ``weights`` clipped), in
    Python floats; None where the batched code takes a fallback (see above)."""
    ang = angles[0].tolist()
    sizes = size[0].tolist()
    reference = targets.angles[0].tolist()
    w = weights[0].tolist()
    parent = skeleton.parent_index
    for j, chain in enumerate(chains):
        below = _below(skeleton, chain.end)
        wj = w[j]
        for i in (chain.upper, chain.lower, chain.end, *below):
            sizes[i] += (1.0 - sizes[i]) * wj
        for i in below:
            ang[i] = [x + (r - x) * wj for x, r in zip(ang[i], reference[i], strict=True)]
    offsets = skeleton.offsets().tolist()
    trans = None if translation is None else translation[0].tolist()
    rotation: dict[int, _M] = {}
    joint: dict[int, _V] = {}

    def world(i: int) -> None:  # forward kinematics of i and its parents (memoised)
        if i in rotation:
            return
        rel = offsets[i] if trans is None else [o + t for o, t in zip(offsets[i], trans[i], strict=True)]
        local = _local_matrix(ang[i], skeleton.objects[i].rotation_order)
        p = parent[i]
        if p < 0:
            rotation[i], joint[i] = local, rel
            return
        world(p)
        rotation[i] = _m_mul(rotation[p], local)
        s = sizes[p]
        step = _m_vec(rotation[p], [rel[0] * s, rel[1] * s, rel[2] * s])
        joint[i] = [step[0] + joint[p][0], step[1] + joint[p][1], step[2] + joint[p][2]]

    solved: list[tuple[int, _V]] = []
    ankles = targets.ankle[0].tolist()
    end_rotations = targets.end_rotation[0].tolist()
    end_locals = targets.end_local[0].tolist()
    hinges = targets.hinge[0].tolist()
    for j, chain in enumerate(chains):
        world(chain.end)
        wj = w[j]
        ankle = joint[chain.end]
        goal = [a + (t - a) * wj for a, t in zip(ankle, ankles[j], strict=True)]
        if not wj > 0.0:
            continue  # a limb at weight 0 keeps its angles bit for bit
        lower_world = rotation[chain.lower]
        ik = _ik_1(joint[chain.upper], joint[chain.lower], ankle, goal, _m_vec(lower_world, hinges[j]), wj)
        if ik is None:
            return None
        new_upper = _m_mul(ik[0], rotation[chain.upper])
        new_lower = _m_mul(ik[1], lower_world)
        end_goal = _bounded_end_1(end_rotations[j], _m_mul(new_lower, end_locals[j]))
        new_end = None if end_goal is None else _slerp_1(rotation[chain.end], end_goal, wj)
        if new_end is None:
            return None
        p = parent[chain.upper]
        parent_world = _IDENTITY if p < 0 else rotation[p]
        for obj, matrix in ((chain.upper, _m_tmul(parent_world, new_upper)),
                            (chain.lower, _m_tmul(new_upper, new_lower)),
                            (chain.end, _m_tmul(new_lower, new_end))):
            triple = _euler_1(matrix, skeleton.objects[obj].rotation_order, ang[obj])
            if triple is None:
                return None
            solved.append((obj, triple))
    for obj, triple in solved:
        ang[obj] = triple
    return PlantedPose(np.array([ang], dtype=np.float64), np.array([sizes], dtype=np.float64))
