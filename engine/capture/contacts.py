"""Limb chains, the figure's up axis, and the ground contacts of any limb, from the motion.

Nothing is matched by name and nothing is read from the rest pose's orientation: the
rest pose gives bone lengths only (a rig whose offsets all lie along one axis works).

**Limb chains** (:func:`limb_chain`). Walking up from an effector (the object whose
far end touches: a toe, a hand), the chain is the first object ``end`` on the way
(the effector itself included) such that ``end`` and its parent ``lower`` both hang
at a *long* offset from their parents: the bones ``lower -> end`` (shin, forearm) and
``upper -> lower`` (thigh, upper arm). A bone is long when it is at least
:data:`LONG_BONE_FRACTION` (0.1) of the figure's size (the rest pose's extent along its
largest axis) and the two bones differ by at most :data:`BONE_RATIO` (2.5) times in
length (the two segments of a limb are comparable; foot, toe, hip-joint and zero-length
offsets are short).

**Limbs and their points.** Every leaf's chain is a candidate limb, one per
``(upper, lower, end)`` (the fingers of a hand share the arm); limbs never overlap: the
chains nearest the leaves are kept first, and a chain whose joints or whose ``end``'s
subtree hold a kept chain's joint is dropped (a spine "chain" ending above the arms and the
neck is no limb). A limb
touches with any *point* of the objects from its ``end`` down: their joints and far ends
(ankle, ball, toe tip, a heel leaf; a short or zero-length end site is its joint). A
point's *kind* is its depth below the limb's ``end`` and whether it is a joint or a far
end (all ankles are one kind, all toe tips another).

**Contacts along an up axis** (heights are ``sign * coordinate``), over the considered
frames (from ``start``; earlier frames, a calibration pose, are never contacts):

- the *body height* is the median over frames of the figure's extent along up (every
  joint and far end), the *ground* the median over frames of the lowest point's height;
- a limb *touches* on a frame when one of its points is within
  :data:`CONTACT_HEIGHT_FRACTION` (0.03) body heights of the ground;
- each kind of point has a *floor*: the :data:`FLOOR_PERCENTILE` th (5th) percentile of
  the heights of the points of that kind over the frames their limb touches (pooled over
  the limbs: a toe tip's floor is the ground, an ankle's its height when a foot stands, so
  a heel-planted foot whose toe is raised still counts); a kind that never touches has
  none;
- a point is *down* when it is within 0.03 body heights of its floor and moves slower
  than :data:`CONTACT_SPEED_FRACTION` (0.25) body heights per second (3-D speed, central
  differences, one-sided at the ends); a limb is in contact when one of its points is down.
  Without a frame rate (or with one frame) there is no speed: the height rule decides;
- gaps shorter than :data:`GAP_SECONDS` (0.05 s) are filled and contacts shorter than
  :data:`MIN_CONTACT_SECONDS` (0.08 s) dropped (in frames ``ceil(seconds * fps)``, at
  least one; a contact spanning every considered frame is kept however short).

So hands are planted exactly where they are low and slow like feet, on any number of
legs; fingers that hang lowest in the rest pose but never reach the ground are not.
The ground is one level for the clip (flat ground; stairs are not followed).

**Up axis** (:func:`figure`). Each of the six signed world axes is tried as up: its
*support* is the sum, over the contact frames of every limb found along it, of how much
the limb's ``upper -> end`` points down (``max(0, -up . direction)``: a leg carries the
body along gravity, a toe tip that is merely the frontmost point of a figure standing
still does not), counted only when at least two limbs touch over the clip (limbs come in
pairs or more; a lone chain may be a neck). Up is the axis with the largest support net
of its opposite's (a T-pose "stands" on either hand alike: no evidence), ties in the
order +Y, +Z, +X, -Y, -Z, -X (the BVH convention first). Without a net support of at
least :data:`MIN_SUPPORT` (0.1) per considered frame (nothing rests: a flight, a figure
without limbs, a walk animated in place whose feet slide back) up is opposite the limbs'
mean ``upper -> end`` direction over the frames when there are at least two limbs and
that mean's length is at least 0.5 (limbs hang), else +Y. Without a pose the rest pose is
taken as a one-frame motion.

**Feet** (:func:`foot_effectors`): the limbs with at least one contact along the up axis,
each named by the leaf below its ``end`` that is lowest (median height over the limb's
contact frames).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from engine.errors import EmphasisError
from engine.model.skeleton import JointPositions, Pose, Skeleton, forward_kinematics
from engine.signal import median, percentile, sorted_unique
from engine.types import BoolArray, FloatArray

#: A bone (a joint's offset from its parent) is long from this fraction of the figure's size.
LONG_BONE_FRACTION = 0.1
#: The longer of a limb's two bones is at most this many times the shorter.
BONE_RATIO = 2.5
#: Percentile of a kind of point's heights (over its limbs' touching frames) that is its floor.
FLOOR_PERCENTILE = 5.0
#: A point touches within this many body heights of the ground, and is low this close to its floor.
CONTACT_HEIGHT_FRACTION = 0.03
#: A point is still when it moves slower than this many body heights per second.
CONTACT_SPEED_FRACTION = 0.25
#: The up axis needs at least this net support per frame (a tenth of a limb standing straight
#: all along); weaker evidence (a clip animated in place, whose feet never rest) is none.
MIN_SUPPORT = 0.1
#: Gaps in a contact shorter than this are filled.
GAP_SECONDS = 0.05
#: Contacts shorter than this (after filling gaps) are dropped.
MIN_CONTACT_SECONDS = 0.08


class LimbChainError(EmphasisError):
    """An object has no two-joint limb chain above it (or the chains overlap)."""


@dataclass(frozen=True)
class LimbChain:
    """A two-joint limb: object indices (skeleton order) and their names.

    ``upper`` (thigh) has its joint at the hip, ``lower`` (shin) at the knee, ``end``
    (foot) at the ankle; ``effector`` is the object whose far end touches (the toe;
    ``end`` itself or one of its descendants).
    """

    upper: int
    lower: int
    end: int
    effector: int
    upper_name: str
    lower_name: str
    end_name: str
    effector_name: str


@dataclass(frozen=True)
class Figure:
    """The up axis and body height of a figure in motion: heights are ``sign * point[..., axis]``."""

    up_axis: int
    up_sign: float
    body_height: float

    def heights(self, points: FloatArray) -> FloatArray:
        """Height of ``(..., 3)`` points along the up axis (a new array)."""
        out: FloatArray = self.up_sign * np.asarray(points, dtype=np.float64)[..., self.up_axis]
        return out

    @property
    def up(self) -> FloatArray:
        """The unit up vector."""
        v = np.zeros(3)
        v[self.up_axis] = self.up_sign
        return v


def _rest_pose(skeleton: Skeleton) -> Pose:
    return forward_kinematics(skeleton, np.zeros((1, len(skeleton), 3)))


def _extent(pose: Pose | JointPositions) -> FloatArray:
    points = np.concatenate([pose.joint[0], pose.far_end[0]])
    out: FloatArray = np.ptp(points, axis=0)
    return out


def _bone_lengths(skeleton: Skeleton) -> FloatArray:
    out: FloatArray = np.linalg.norm(skeleton.offsets(), axis=1)
    return out


def _chain_from(skeleton: Skeleton, effector: int, bones: FloatArray, long: float) -> LimbChain | None:
    parent = skeleton.parent_index
    j = effector
    while j >= 0 and parent[j] >= 0 and parent[parent[j]] >= 0:
        lower = parent[j]
        shin, thigh = bones[j], bones[lower]
        if shin >= long and thigh >= long and max(shin, thigh) <= BONE_RATIO * min(shin, thigh):
            upper = parent[lower]
            names = skeleton.names
            return LimbChain(upper, lower, j, effector, names[upper], names[lower], names[j], names[effector])
        j = lower
    return None


def _figure_size(skeleton: Skeleton) -> float:
    return float(_extent(_rest_pose(skeleton)).max())


def limb_chain(skeleton: Skeleton, effector_name: str) -> LimbChain:
    """The two-joint limb chain above ``effector_name`` (see the module notes).

    Parameters
    ----------
    skeleton
        The rig.
    effector_name
        The object whose far end touches (a toe, a hand); must be in ``skeleton``.

    Returns
    -------
    LimbChain

    Raises
    ------
    LimbChainError
        When the object is unknown or no two consecutive long bones lie above it.
    """
    try:
        effector = skeleton.index(effector_name)
    except KeyError:
        raise LimbChainError(f"no object {effector_name!r} to plant") from None
    size = _figure_size(skeleton)
    chain = _chain_from(skeleton, effector, _bone_lengths(skeleton), LONG_BONE_FRACTION * size)
    if chain is None:
        raise LimbChainError(
            f"{effector_name!r} has no limb above it: planting needs two consecutive long bones "
            f"(each at least {LONG_BONE_FRACTION:g} of the figure's size, like a thigh and a shin)")
    return chain


def _leaf_chains(skeleton: Skeleton, size: float) -> list[LimbChain]:
    has_child = set(p for p in skeleton.parent_index if p >= 0)
    bones = _bone_lengths(skeleton)
    chains = []
    for i in range(len(skeleton)):
        if i not in has_child:
            chain = _chain_from(skeleton, i, bones, LONG_BONE_FRACTION * size)
            if chain is not None:
                chains.append(chain)
    return chains


def _depths(skeleton: Skeleton) -> list[int]:
    depth: list[int] = []
    for p in skeleton.parent_index:  # parents come before their children
        depth.append(0 if p < 0 else depth[p] + 1)
    return depth


def _subtree(skeleton: Skeleton, top: int) -> list[int]:
    inside = {top}
    for i, p in enumerate(skeleton.parent_index):
        if p in inside:
            inside.add(i)
    return sorted(inside)


def _limbs(skeleton: Skeleton) -> list[LimbChain]:
    """One chain per limb: the leaves' chains, one per ``(upper, lower, end)``, without
    overlaps: the chains nearest the leaves first, a chain whose joints or whose ``end``'s
    subtree hold a kept chain's joint is dropped (a spine "chain" above the arms and the
    neck is no limb); skeleton order of their ``end``."""
    chains = _leaf_chains(skeleton, _figure_size(skeleton))
    depth = _depths(skeleton)
    kept: list[LimbChain] = []
    taken: set[int] = set()
    for c in sorted(chains, key=lambda c: (-depth[c.end], c.end, c.effector)):
        if ({c.upper, c.lower} | set(_subtree(skeleton, c.end))) & taken:
            continue
        kept.append(c)
        taken |= {c.upper, c.lower, c.end}
    return sorted(kept, key=lambda c: c.end)


@dataclass(frozen=True)
class _Points:
    """The points a limb may touch with: joints and far ends of every object from the
    chain's ``end`` down (ankle, ball, toe tip, any heel), as ``(kind, object)`` columns."""

    is_far: BoolArray
    objects: npt.NDArray[np.intp]
    owner: npt.NDArray[np.intp]
    #: ``2 * depth below the chain's end + is_far``: the points of one kind (ankles, toe tips)
    #: share a floor across the limbs.
    role: npt.NDArray[np.intp]


def _limb_points(skeleton: Skeleton, chains: Sequence[LimbChain]) -> _Points:
    is_far: list[bool] = []
    objects: list[int] = []
    owner: list[int] = []
    role: list[int] = []
    depth = _depths(skeleton)
    for k, c in enumerate(chains):
        for o in _subtree(skeleton, c.end):
            for far in (False, True):
                is_far.append(far)
                objects.append(o)
                owner.append(k)
                role.append(2 * (depth[o] - depth[c.end]) + int(far))
    return _Points(np.array(is_far, dtype=bool), np.array(objects, dtype=np.intp),
                   np.array(owner, dtype=np.intp), np.array(role, dtype=np.intp))


def _positions(pose: Pose | JointPositions, points: _Points, first: int) -> FloatArray:
    # Each point's position gathered once, from the joints or the far ends (copies: the
    # same numbers as choosing between both gathers).
    out: FloatArray = pose.joint[first:, points.objects]
    if points.is_far.any():
        out[:, points.is_far] = pose.far_end[first:, points.objects[points.is_far]]
    return out


#: Candidate up axes ``(axis, sign)``, in the order that breaks a tie (the BVH convention first).
_AXES = ((1, 1.0), (2, 1.0), (0, 1.0), (1, -1.0), (2, -1.0), (0, -1.0))


def _level_and_height(all_heights: FloatArray) -> tuple[float, float]:
    """Ground level (the median over frames of the lowest point's height) and body height
    (the median over frames of the figure's extent) of ``(F, P)`` heights."""
    lowest = all_heights.min(axis=1)
    ground = median(lowest)
    height = median(all_heights.max(axis=1) - lowest)
    return ground, height


def _any_per_limb(mask: BoolArray, owner: npt.NDArray[np.intp], limbs: int) -> BoolArray:
    """``(F, limbs)``: whether any of a limb's points is set in the ``(F, P)`` mask."""
    out = np.zeros((mask.shape[0], limbs), dtype=bool)
    for k in range(limbs):
        out[:, k] = mask[:, owner == k].any(axis=1)
    return out


def _limb_contacts(heights: FloatArray, speeds: FloatArray | None, points: _Points,
                   limbs: int, ground: float, body_height: float, fps: float | None) -> BoolArray:
    """``(F, limbs)`` contacts (cleaned) from the limbs' points' ``(F, P)`` heights and speeds
    (None: the height rule alone), along one up axis (the rule in the module notes)."""
    f = heights.shape[0]
    owner = points.owner
    low = CONTACT_HEIGHT_FRACTION * body_height
    touching = _any_per_limb(heights <= ground + low, owner, limbs)
    touch_of_point = touching[:, owner]
    floor = np.full(heights.shape[1], -np.inf)  # a point of a kind that never touches is never down
    for role in sorted_unique(points.role):
        column = points.role == role
        touched = heights[:, column][touch_of_point[:, column]]
        if touched.size:
            floor[column] = percentile(touched, FLOOR_PERCENTILE)
    down = heights <= floor + low
    if speeds is not None:
        down &= speeds < CONTACT_SPEED_FRACTION * body_height
    contacts = _any_per_limb(down, owner, limbs)
    if fps is None:
        return contacts
    gap = max(1, math.ceil(GAP_SECONDS * fps))
    shortest = min(max(1, math.ceil(MIN_CONTACT_SECONDS * fps)), f)  # a short capture can be one hold
    return clean_contacts(contacts, gap, shortest)


@dataclass(frozen=True)
class _Analysis:
    figure: Figure
    limbs: tuple[LimbChain, ...]
    ground: float
    contacts: BoolArray  # (considered frames, limbs) along the figure's up axis
    heights: FloatArray  # (considered frames, points) along the figure's up axis
    points: _Points


def _analyse(skeleton: Skeleton, pose: Pose | JointPositions | None, fps: float | None,
             start: int) -> _Analysis:
    """The up axis, body height, limbs and their contacts over the frames from ``start``."""
    if pose is None or pose.joint.shape[0] <= start:
        pose, start = _rest_pose(skeleton), 0
    first = max(0, int(start))
    limbs = _limbs(skeleton)
    points = _limb_points(skeleton, limbs)
    limb_xyz = _positions(pose, points, first)
    speeds = None if fps is None else _speeds(limb_xyz, fps)
    if limbs:
        bone = pose.joint[first:, [c.end for c in limbs]] - pose.joint[first:, [c.upper for c in limbs]]
        direction = bone / np.maximum(np.linalg.norm(bone, axis=-1, keepdims=True), 1e-300)
    support: dict[tuple[int, float], float] = {}
    found: dict[tuple[int, float], tuple[float, float, BoolArray, FloatArray]] = {}
    for axis, sign in _AXES:
        # One axis of every point (F, 2N), not all three joined: a third of the copy a step.
        ground, height = _level_and_height(
            sign * np.concatenate([pose.joint[first:, :, axis], pose.far_end[first:, :, axis]], axis=1))
        h = sign * limb_xyz[..., axis]
        contacts = _limb_contacts(h, speeds, points, len(limbs), ground, height, fps)
        found[axis, sign] = (ground, height, contacts, h)
        support[axis, sign] = 0.0
        if limbs and height > 0:
            # A limb carrying the body points down: weigh each contact frame by how much
            # the limb's upper -> end points along -up (a leg standing, not a toe tip that
            # happens to be the frontmost point of a figure standing still).
            # Limbs come in pairs (or more): one limb alone (a neck) is no evidence.
            if np.count_nonzero(contacts.any(axis=0)) >= 2:
                along = np.clip(-sign * direction[..., axis], 0.0, None)
                support[axis, sign] = float((contacts * along).sum())
    # Gravity has a side: the support along an axis counts net of the support along its
    # opposite (a T-posed figure "stands" on either hand alike: no evidence either way).
    net = {(axis, sign): support[axis, sign] - support[axis, -sign] for axis, sign in _AXES}
    best = max(_AXES, key=lambda a: net[a])  # the first of the best: _AXES breaks ties
    if net[best] > 0 and net[best] >= MIN_SUPPORT * (pose.joint.shape[0] - first):
        axis, sign = best
    else:
        axis, sign = _hanging_axis(direction if limbs else None)
    ground, height, contacts, h = found[axis, sign]
    return _Analysis(Figure(axis, sign, max(height, 0.0)), tuple(limbs), ground, contacts, h, points)


def _hanging_axis(direction: FloatArray | None) -> tuple[int, float]:
    """Without any support: up is opposite the limbs' mean ``upper -> end`` direction
    (limbs hang), when there are at least two and they agree (the mean's length is at
    least 0.5); else +Y, the BVH convention."""
    if direction is None or direction.shape[1] < 2:
        return 1, 1.0
    down = direction.reshape(-1, 3).mean(axis=0)
    if np.linalg.norm(down) < 0.5:
        return 1, 1.0
    axis = int(np.argmax(np.abs(down)))
    return axis, -float(np.sign(down[axis]))


def figure(skeleton: Skeleton, pose: Pose | JointPositions | None = None, fps: float | None = None,
           start: int = 0) -> Figure:
    """The up axis and body height of the figure in motion (see the module notes).

    Parameters
    ----------
    skeleton
        The rig.
    pose
        Frames of the motion, in frame order (not modified); None (or no frame from
        ``start``): the rest pose as a one-frame motion.
    fps
        Frames per second (> 0) of ``pose``; None: no speed rule (height alone).
    start
        Frames before this one (a calibration pose) are ignored.

    Returns
    -------
    Figure
        ``body_height`` >= 0 (0 only when every point of the figure coincides).
    """
    return _analyse(skeleton, pose, fps, start).figure


def foot_effectors(skeleton: Skeleton, pose: Pose | JointPositions | None = None,
                   fps: float | None = None,
                   start: int = 0) -> tuple[str, ...]:
    """The effectors of the limbs that touch the ground in ``pose`` (see the module notes).

    Parameters
    ----------
    skeleton
        The rig.
    pose, fps, start
        As for :func:`figure` (None: the rest pose, the height rule alone).

    Returns
    -------
    tuple of str
        One effector per limb in contact on at least one frame (the leaf below the
        limb's end that is lowest, by median height over its contact frames), in skeleton
        order; ``()`` for a skeleton without limbs or a motion that never touches.
    """
    return _feet_of(skeleton, _analyse(skeleton, pose, fps, start))


def _feet_of(skeleton: Skeleton, a: _Analysis) -> tuple[str, ...]:
    """:func:`foot_effectors` from the analysis of the pose."""
    leaves_of: dict[tuple[int, int, int], list[int]] = {}
    for c in _leaf_chains(skeleton, _figure_size(skeleton)):  # only leaves whose own chain is the limb
        leaves_of.setdefault((c.upper, c.lower, c.end), []).append(c.effector)
    names = []
    for k, limb in enumerate(a.limbs):
        on = a.contacts[:, k]
        if not on.any():
            continue
        column = (a.points.owner == k) & a.points.is_far
        level = {o: median(a.heights[on][:, column & (a.points.objects == o)])
                 for o in leaves_of[limb.upper, limb.lower, limb.end]}
        names.append(min(level, key=lambda o: (level[o], o)))
    return tuple(skeleton.names[e] for e in sorted(names))


def _speeds(points: FloatArray, fps: float) -> FloatArray:
    """``(F, ...)`` speeds of ``(F, ..., 3)`` points in units per second (0 for one frame)."""
    if points.shape[0] < 2:
        return np.zeros(points.shape[:-1])
    velocity = np.gradient(points, axis=0) * fps
    out: FloatArray = np.linalg.norm(velocity, axis=-1)
    return out


def _runs(mask: npt.NDArray[np.bool_]) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """Starts and (exclusive) stops of the runs of True in a 1-D mask."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)


def clean_contacts(contacts: npt.ArrayLike, gap_frames: int, min_frames: int) -> BoolArray:
    """Fill gaps of fewer than ``gap_frames`` between contacts, then drop contacts of fewer
    than ``min_frames`` frames.

    Parameters
    ----------
    contacts
        ``(F, E)`` booleans (not modified).
    gap_frames, min_frames
        Whole numbers >= 0 (the caller's obligation).

    Returns
    -------
    BoolArray
        A new ``(F, E)`` array.
    """
    out = np.array(contacts, dtype=bool, copy=True)
    for e in range(out.shape[1]):
        column = out[:, e]
        starts, stops = _runs(column)
        for stop, start in zip(stops[:-1], starts[1:], strict=True):
            if start - stop < gap_frames:
                column[stop:start] = True
        starts, stops = _runs(column)
        for start, stop in zip(starts, stops, strict=True):
            if stop - start < min_frames:
                column[start:stop] = False
    return out


def detect_contacts(
    skeleton: Skeleton,
    chains: Sequence[LimbChain],
    pose: Pose | JointPositions,
    fps: float,
    start: int = 0,
) -> BoolArray:
    """The frames on which each chain's limb touches the ground (rule in the module notes).

    The up axis, body height and ground are the motion's own (:func:`figure` of ``pose``);
    any chains may be given (a foot, a hand, a user's choice), each judged by the points
    from its ``end`` down.

    Parameters
    ----------
    skeleton
        The rig ``pose`` was computed for.
    chains
        The limbs, e.g. ``[limb_chain(skeleton, name) for name in foot_effectors(skeleton, pose, fps)]``.
    pose
        The unemphasised pose at every frame of the capture, in frame order, evenly
        spaced at ``fps`` (not modified).
    fps
        Frames per second (> 0).
    start
        Frames before this one are ignored (a calibration pose) and are never contacts.

    Returns
    -------
    BoolArray
        ``(F, len(chains))``; all False when there are no chains or frames.
    """
    if not (math.isfinite(fps) and fps > 0):
        raise EmphasisError(f"contacts need a frame rate above 0, got {fps!r}")
    f = pose.joint.shape[0]
    out = np.zeros((f, len(chains)), dtype=bool)
    first = max(0, int(start))
    if not chains or first >= f:
        return out
    return _contacts_of(skeleton, chains, pose, fps, first, _analyse(skeleton, pose, fps, first))


def _contacts_of(skeleton: Skeleton, chains: Sequence[LimbChain], pose: Pose | JointPositions, fps: float,
                 first: int,
                 analysis: _Analysis) -> BoolArray:
    """:func:`detect_contacts` (its checks passed) from the analysis of ``pose`` from ``first``."""
    out = np.zeros((pose.joint.shape[0], len(chains)), dtype=bool)
    points = _limb_points(skeleton, chains)
    xyz = _positions(pose, points, first)
    out[first:] = _limb_contacts(analysis.figure.heights(xyz), _speeds(xyz, fps), points, len(chains),
                                 analysis.ground, analysis.figure.body_height, fps)
    return out


def feet_and_contacts(skeleton: Skeleton, pose: Pose | JointPositions, fps: float, start: int = 0
                      ) -> tuple[tuple[str, ...], BoolArray]:
    """:func:`foot_effectors` and their :func:`detect_contacts` (the chains of
    :func:`limb_chain`) on ``pose``: the same values, the figure analysed once.

    Parameters are those of :func:`detect_contacts`; returns the feet and their ``(F, E)``
    contacts (``()`` and no columns when nothing touches or there are no frames).
    """
    if not (math.isfinite(fps) and fps > 0):
        raise EmphasisError(f"contacts need a frame rate above 0, got {fps!r}")
    f = pose.joint.shape[0]
    first = max(0, int(start))
    if f == 0:
        return (), np.zeros((0, 0), dtype=bool)
    analysis = _analyse(skeleton, pose, fps, first)
    feet = _feet_of(skeleton, analysis)
    if not feet:
        return (), np.zeros((f, 0), dtype=bool)
    chains = [limb_chain(skeleton, name) for name in feet]
    if first >= f:
        return feet, np.zeros((f, len(chains)), dtype=bool)
    return feet, _contacts_of(skeleton, chains, pose, fps, first, analysis)


def contact_weights(contacts: npt.ArrayLike, blend_frames: float) -> FloatArray:
    """Planting weights: 1 on every contact frame, easing to 0 over ``blend_frames`` around.

    Parameters
    ----------
    contacts
        ``(F, E)`` booleans, one row per (evenly spaced) frame (not modified).
    blend_frames
        Frames (>= 0) over which the weight falls to 0 outside a contact: at distance
        ``d`` frames from the nearest contact frame it is ``smoothstep(1 - d / blend_frames)``
        (0 from ``blend_frames`` away; 0 everywhere outside when ``blend_frames`` is 0).

    Returns
    -------
    FloatArray
        ``(F, E)`` weights in [0, 1].
    """
    c = np.asarray(contacts, dtype=bool)
    if c.ndim != 2:
        raise EmphasisError(f"contacts must be (frames, effectors), got shape {c.shape}")
    f, e = c.shape
    out = np.zeros((f, e))
    frames = np.arange(f, dtype=np.float64)
    for k in range(e):
        on = np.flatnonzero(c[:, k]).astype(np.float64)
        if on.size == 0:
            continue
        after = np.searchsorted(on, frames).clip(0, on.size - 1)
        before = (after - 1).clip(0, on.size - 1)
        distance = np.minimum(np.abs(on[after] - frames), np.abs(on[before] - frames))
        if blend_frames > 0:
            x = np.clip(1.0 - distance / blend_frames, 0.0, 1.0)
        else:
            x = (distance == 0).astype(np.float64)
        out[:, k] = x * x * (3.0 - 2.0 * x)
    return out


def foot_slide(
    reference: npt.ArrayLike,
    moved: npt.ArrayLike,
    contacts: npt.ArrayLike,
    fps: float,
    fig: Figure,
) -> float:
    """The slide ``moved`` adds to ``reference`` during contacts, in body heights per second.

    Parameters
    ----------
    reference, moved
        ``(F, E, 3)`` world positions of the effector points (e.g. the toes' far ends)
        in the unemphasised and the emphasised pose, evenly spaced at ``fps`` (not modified).
    contacts
        ``(F, E)`` booleans: the frames that count.
    fps
        Frames per second (> 0).
    fig
        Gives the up axis and the body height.

    Returns
    -------
    float
        The mean, over every (frame, effector) pair in contact, of the horizontal speed
        (the velocity with its up component removed, central differences in units per
        second) of the offset ``moved - reference``, divided by the body height; 0 when
        there is no contact or fewer than two frames.
    """
    a = np.asarray(reference, dtype=np.float64)
    b = np.asarray(moved, dtype=np.float64)
    c = np.asarray(contacts, dtype=bool)
    if a.shape != b.shape or a.shape[:2] != c.shape or a.shape[-1:] != (3,):
        raise EmphasisError(f"foot_slide needs (F, E, 3) positions and (F, E) contacts, got "
                            f"{a.shape}, {b.shape} and {c.shape}")
    if a.shape[0] < 2 or not c.any() or fig.body_height <= 0:
        return 0.0
    velocity = np.gradient(b - a, axis=0) * fps
    velocity[..., fig.up_axis] = 0.0
    speed = np.linalg.norm(velocity, axis=-1)
    return float(speed[c].mean() / fig.body_height)
