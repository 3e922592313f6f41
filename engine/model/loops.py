"""Looping clips: when a clip is a loop, and its channels' periodic extension.

A clip loops when its last pose is its first again (:func:`poses_loop`): every joint's
rotation within :data:`LOOP_ROTATION_DEGREES` (geodesic) and every translation but the
root's within :data:`LOOP_TRANSLATION_FRACTION` of the body height. The root's
translation is the travel: a walk cycle that moves forward (or climbs) repeats its poses
from wherever it got to, so its root's displacement over the clip is not compared (the
emphasis never changes translations; a looping translation channel continues with its
travel added once per period).

On a looping :class:`~engine.model.motion.Motion` (``Motion.loop``), the period is its
frame range ``[lo, hi]`` (:func:`loop_span`) and a channel *wraps* when it has a key on
both ``lo`` and ``hi`` (:func:`wrapping`): its key ``n`` (at ``hi``) is key 0 again, one
period on. Its periodic extension (:func:`periodic_extension`) repeats keys ``0 .. n-1``
every period, each copy shifted in value by ``theta_n - theta_0`` per period (zero for a
channel that returns to its first value; a whole turn for one that winds, the travel for
a translation): so the key before key 0 is key ``n - 1`` shifted back one period, and the
key after key ``n`` is key 1 shifted on one. Emphasis and sampling read that extension,
so the key tests, the control points and the interpolation see a key's true neighbours
across the seam, and the curve's value and slope at ``hi`` are those at ``lo`` (plus the
per-period shift). ``docs/method.md`` ("Loops") states the rules.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from engine.model.curves import Channel, FloatArray, IntArray, PackedCurves
from engine.model.motion import Motion
from engine.model.skeleton import Skeleton, forward_kinematics, local_rotations
from engine.types import BoolArray

#: Largest geodesic angle (degrees) between a joint's first and last rotation of a loop.
LOOP_ROTATION_DEGREES = 1.0
#: Largest difference between a non-root translation's first and last value of a loop, as
#: a fraction of the body height (the rest pose's largest extent along a world axis).
LOOP_TRANSLATION_FRACTION = 0.01
#: A dense clip is an *open* loop (its last frame one frame short of its first, the glTF and
#: game-engine convention) when the motion runs on from its last frame into its first as it
#: runs from frame to frame elsewhere: it is smooth (the median error of extrapolating a pose
#: one frame on from the two before it is at most :data:`OPEN_LOOP_SMOOTHNESS` of the median
#: frame-to-frame step: a capture, not noise), the step across the seam is no larger than the
#: largest inside the clip, and the poses extrapolated across the seam (from the last two
#: frames onto the first, from the first two back onto the last) are no farther off than the
#: farthest extrapolation inside it (or :data:`OPEN_LOOP_MIN_DEGREES`, for a clip that barely
#: moves); and it has at least :data:`OPEN_LOOP_MIN_FRAMES` frames. Angles are geodesic, of the
#: joint where they are largest.
OPEN_LOOP_SMOOTHNESS = 0.5
OPEN_LOOP_MIN_DEGREES = 1.0
#: Fewest frames of an open loop: fewer are too few to tell a seam from an ordinary step.
OPEN_LOOP_MIN_FRAMES = 12

def body_height(skeleton: Skeleton) -> float:
    """The rest pose's largest extent along a world axis (at least 1e-9)."""
    rest = forward_kinematics(skeleton, np.zeros((1, len(skeleton), 3)))
    points = np.concatenate([rest.joint[0], rest.far_end[0]])
    return max(float(np.ptp(points, axis=0).max()), 1e-9)


def pose_differences(skeleton: Skeleton, first: npt.ArrayLike, last: npt.ArrayLike,
                     first_translation: npt.ArrayLike | None = None,
                     last_translation: npt.ArrayLike | None = None) -> tuple[float, float]:
    """How far two poses are apart, as a loop's test reads them.

    Parameters
    ----------
    skeleton
        The rig (its rotation orders and which objects are roots).
    first, last
        ``(N, 3)`` degrees, objects in skeleton order.
    first_translation, last_translation
        ``(N, 3)`` translations (scene units) or None (no translation channels).

    Returns
    -------
    (float, float)
        The largest geodesic angle (degrees) between an object's two rotations, and the
        largest distance between a non-root object's two translations in body heights.
    """
    rotations = local_rotations(skeleton, np.stack([np.asarray(first, float), np.asarray(last, float)]))
    relative = np.einsum("nji,njk->nik", rotations[0], rotations[1])
    cosine = (np.trace(relative, axis1=1, axis2=2) - 1.0) / 2.0
    angle = float(np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0))).max(initial=0.0))
    distance = 0.0
    if first_translation is not None and last_translation is not None:
        moved = np.asarray(last_translation, float) - np.asarray(first_translation, float)
        not_root = np.asarray(skeleton.parent_index) >= 0
        if not_root.any():
            distance = float(np.linalg.norm(moved[not_root], axis=1).max()) / body_height(skeleton)
    return angle, distance


def poses_loop(skeleton: Skeleton, first: npt.ArrayLike, last: npt.ArrayLike,
               first_translation: npt.ArrayLike | None = None,
               last_translation: npt.ArrayLike | None = None) -> bool:
    """Whether a clip from pose ``first`` to pose ``last`` is a loop (the module's rule).

    The arguments are those of :func:`pose_differences`.
    """
    angle, distance = pose_differences(skeleton, first, last, first_translation, last_translation)
    return angle <= LOOP_ROTATION_DEGREES and distance <= LOOP_TRANSLATION_FRACTION


def _geodesic_max(skeleton: Skeleton, a: FloatArray, b: FloatArray) -> FloatArray:
    """Per pose pair of ``(K, N, 3)`` degrees, the largest geodesic angle (degrees) between an
    object's two rotations."""
    k = a.shape[0]
    rotations = local_rotations(skeleton, np.concatenate([a, b]))
    relative = np.einsum("knji,knjl->knil", rotations[:k], rotations[k:])
    cosine = (np.trace(relative, axis1=2, axis2=3) - 1.0) / 2.0
    angle: FloatArray = np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0))).max(axis=1, initial=0.0)
    return angle


def dense_loop_kind(skeleton: Skeleton, angles: FloatArray,
                    translations: FloatArray | None = None) -> str | None:
    """How a dense clip loops: ``"closed"`` (its last pose is its first, :func:`poses_loop`),
    ``"open"`` (its last frame is one frame short of its first: see
    :data:`OPEN_LOOP_MIN_DEGREES`; its non-root translations return within
    :data:`LOOP_TRANSLATION_FRACTION`), or None (not a loop; also for fewer than two frames).

    Parameters
    ----------
    skeleton
        The rig.
    angles
        ``(F, N, 3)`` degrees, objects in skeleton order (not modified).
    translations
        ``(F, N, 3)`` or None.
    """
    f = angles.shape[0]
    if f < 2:
        return None
    first_t = None if translations is None else translations[0]
    last_t = None if translations is None else translations[-1]
    seam, moved = pose_differences(skeleton, angles[0], angles[-1], first_t, last_t)
    if moved > LOOP_TRANSLATION_FRACTION:
        return None
    if seam <= LOOP_ROTATION_DEGREES:
        return "closed"
    if f < OPEN_LOOP_MIN_FRAMES:
        return None
    # One frame on from each frame's two predecessors, compared with the frame itself: inside
    # the clip, then across the seam both ways (the last two frames onto the first, the first
    # two back onto the last).
    steps = _geodesic_max(skeleton, angles[:-1], angles[1:])
    inside = _geodesic_max(skeleton, 2.0 * angles[1:-1] - angles[:-2], angles[2:])
    if not float(np.median(inside)) <= OPEN_LOOP_SMOOTHNESS * float(np.median(steps)) or seam > steps.max():
        return None
    across = _geodesic_max(skeleton, np.stack([2.0 * angles[-1] - angles[-2], 2.0 * angles[0] - angles[1]]),
                           np.stack([angles[0], angles[-1]])).max()
    return "open" if across <= max(float(inside.max()), OPEN_LOOP_MIN_DEGREES) else None


def keys_loop(motion: Motion) -> bool:
    """Whether a keyframed motion's pose at its last frame is its pose at its first
    (:func:`poses_loop` on its channels evaluated there); False for a motion of one frame.

    ``motion`` is not modified.
    """
    lo, hi = motion.frame_range()
    if not hi > lo:
        return False
    sk = motion.skeleton
    ends = np.array([lo, hi])
    angles = np.zeros((2, len(sk), 3))
    for (obj, axis), channel in motion.rotations.items():
        angles[:, sk.index(obj), "xyz".index(axis)] = channel.evaluate(ends, motion.interpolant)
    moved = np.zeros((2, len(sk), 3))
    for (obj, axis), channel in motion.translations.items():
        moved[:, sk.index(obj), "xyz".index(axis)] = channel.evaluate(ends, motion.interpolant)
    return poses_loop(sk, angles[0], angles[1], moved[0], moved[1])


def loop_span(motion: Motion) -> tuple[float, float] | None:
    """``(lo, hi)``, the frames a looping motion's period runs between (its frame range), or
    None when it does not loop (``Motion.loop`` False, or a range of one frame)."""
    if not motion.loop:
        return None
    lo, hi = motion.frame_range()
    return (lo, hi) if hi > lo else None


def channel_wraps(motion: Motion, channel: Channel) -> bool:
    """Whether ``channel`` (of ``motion``) wraps around the motion's loop (:func:`wrapping`)."""
    span = loop_span(motion)
    ends = (float(channel.times[0]), float(channel.times[-1]))
    return span is not None and len(channel) > 1 and ends == span


def wrapped_keys(channel: Channel, depth: int = 1) -> tuple[Channel, int]:
    """``channel`` as a wrapping channel of a loop from its first key to its last, extended by
    ``depth`` keys of its periodic extension on each side (:func:`periodic_extension`), and
    how many keys come before its first: what a key's neighbours across the seam are."""
    one = PackedCurves.from_channels([channel])
    extended, pad = periodic_extension(one, (float(channel.times[0]), float(channel.times[-1])), depth)
    return extended.channel(0), int(pad[0])


def wrapping(curves: PackedCurves, span: tuple[float, float]) -> BoolArray:
    """Per channel of ``curves``, whether it wraps around the loop ``span``: at least two
    keys, the first on ``lo`` and the last on ``hi``."""
    lo, hi = span
    first, last = curves.offsets[:-1], curves.offsets[1:] - 1
    if curves.count == 0:
        return np.zeros(0, dtype=bool)
    return np.asarray((last > first) & (curves.times[first] == lo) & (curves.times[last] == hi))


def periodic_extension(curves: PackedCurves, span: tuple[float, float],
                       depth: int | IntArray) -> tuple[PackedCurves, IntArray]:
    """``curves`` with every wrapping channel (:func:`wrapping`) extended by ``depth`` keys
    of its periodic extension on each side (see the module notes).

    Parameters
    ----------
    curves
        Packed channels (not modified).
    span
        The loop's ``(lo, hi)``, ``hi > lo``.
    depth
        Keys added before the first key and after the last of each wrapping channel (one
        number, or one per channel), at least 0.

    Returns
    -------
    PackedCurves, IntArray
        The extended channels (the keys of ``curves`` keep their exact times and values;
        the added keys take the mode of the key they repeat) and, per channel, how many
        keys were added before its first (0 for a channel that does not wrap). A channel
        whose added keys would not increase strictly (times rounding onto each other) is
        left as it is.
    """
    wraps = wrapping(curves, span)
    pad = np.where(wraps, np.asarray(depth, dtype=np.intp), 0).astype(np.intp)
    if not pad.any():
        return curves, pad
    extended = _extended(curves, span, pad)
    off = extended.offsets
    bad = np.diff(extended.times) <= 0.0
    bad[off[1:-1] - 1] = False  # pairs straddling two channels
    if bad.any():
        channel = np.searchsorted(off, np.flatnonzero(bad), side="right") - 1
        pad[channel] = 0
        extended = _extended(curves, span, pad)
    return extended, pad


def _extended(curves: PackedCurves, span: tuple[float, float], pad: IntArray) -> PackedCurves:
    lo, hi = span
    t, v, off = curves.times, curves.values, curves.offsets
    first, last = off[:-1], off[1:] - 1
    n = last - first  # the index of each channel's last key
    lengths = n + 1 + 2 * pad
    new_off = np.zeros(curves.count + 1, dtype=np.intp)
    np.cumsum(lengths, out=new_off[1:])
    channel = np.repeat(np.arange(curves.count), lengths)
    i = np.arange(int(new_off[-1]), dtype=np.intp) - new_off[channel] - pad[channel]
    own = (i >= 0) & (i <= n[channel])  # the channel's own keys, exactly as they are
    cycle = np.where(pad > 0, n, n + 1)[channel]  # keys per period (key n is key 0 again)
    periods, index = np.divmod(i, cycle)
    src = first[channel] + np.where(own, i, index)
    shift = np.where(own, 0, periods).astype(np.float64)
    per_period = (v[last] - v[first])[channel]
    times = np.where(own, t[src], t[src] + shift * (hi - lo))
    values = np.where(own, v[src], v[src] + shift * per_period)
    modes = None if curves.modes is None else curves.modes[first[channel] + index]
    # Handles are relative to their key: a key repeated a period away keeps them.
    handles = None if curves.handles is None else curves.handles[src]
    return PackedCurves(times, values, new_off, modes, handles)


def within_span(curves: PackedCurves, span: tuple[float, float],
                wraps: BoolArray) -> tuple[PackedCurves, BoolArray]:
    """The keys of ``curves`` inside ``span`` (ends included) for the channels ``wraps`` marks,
    every key of the others; and the mask of the keys kept."""
    lo, hi = span
    off = curves.offsets
    lengths = np.diff(off)
    channel = np.repeat(np.arange(curves.count), lengths)
    keep = ~wraps[channel] | ((curves.times >= lo) & (curves.times <= hi))
    kept = np.add.reduceat(keep.astype(np.intp), off[:-1]) if curves.count and off[-1] else lengths
    new_off = np.zeros_like(off)
    np.cumsum(kept, out=new_off[1:])
    modes = None if curves.modes is None else curves.modes[keep]
    handles = None if curves.handles is None else curves.handles[keep]
    return PackedCurves(curves.times[keep], curves.values[keep], new_off, modes, handles), keep


def wrapped_frames(frames: FloatArray, span: tuple[float, float]) -> FloatArray:
    """``frames`` with those outside ``span`` brought into it by whole periods (a loop plays
    on forever); frames inside it are returned as they are (the same array when all are)."""
    lo, hi = span
    outside = (frames < lo) | (frames > hi)
    if not outside.any():
        return frames
    period = hi - lo
    return np.where(outside, lo + np.mod(frames - lo, period), frames)


__all__ = [
    "LOOP_ROTATION_DEGREES", "LOOP_TRANSLATION_FRACTION", "OPEN_LOOP_MIN_DEGREES", "OPEN_LOOP_MIN_FRAMES",
    "OPEN_LOOP_SMOOTHNESS", "body_height", "channel_wraps", "dense_loop_kind", "keys_loop", "loop_span",
    "periodic_extension", "pose_differences", "poses_loop", "within_span", "wrapped_frames", "wrapped_keys",
    "wrapping",
]
