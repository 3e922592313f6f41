"""The heading follows the path: on a capture, the root's heading stays near the capture's.

Angle emphasis treats the root's rotation channels like any joint's. On a capture's 180
degree turn, anticipation then swings the hips the other way and the whole figure faces far
from where it walks (60-70 degrees for most of the clip). The *heading* is the root's
rotation about the figure's up axis (its twist in the swing-twist decomposition
``R = T_up(heading) * S``, S a swing about a horizontal axis); the rest of the root's
rotation (lean, tilt) keeps the paper's emphasis.

The rule (:func:`bound_root_heading`), per sampled frame and per root object, on a motion with
a capture whose root settings have ``bound_heading`` on (the default):

- ``d = wrap(heading(emphasised root) - heading(unemphasised root))`` in (-180, 180]
  degrees: how far the emphasis turns the figure away from the capture's own heading
  (which follows the direction of travel);
- ``d`` is mapped through :func:`bounded_deviation`: unchanged up to :data:`HEADING_KNEE`
  (15 degrees), then saturating smoothly (tanh, slope 1 at the knee: C2, no pop) towards
  :data:`HEADING_BOUND` (30 degrees), never reached;
- the emphasised root rotation is turned about the up axis by ``g(d) - d`` and written
  back as the Euler triple nearest the emphasised one (no flips).

The rule is a function of one frame's unemphasised and emphasised root angles, so the
batched sample, a viewport's single frame and the spliced plans of a key drag give the
same values. Frames where ``|d| <= HEADING_KNEE`` are not touched (rates 0 reproduce the
capture exactly). More heading emphasis: raise the root's own rates (an override) up to
the bound, or switch ``bound_heading`` off on it (the paper's emphasis on the root).
The up axis is that of :func:`engine.capture.contacts.figure` over the capture's frames.
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from engine.capture.contacts import figure
from engine.capture.euler import euler_from_matrices
from engine.model.motion import Capture, Motion
from engine.model.skeleton import AXES, Skeleton, forward_kinematics

FloatArray = npt.NDArray[np.float64]

#: The figure never faces more than this many degrees from the capture's heading.
HEADING_BOUND = 30.0
#: Heading deviations up to this many degrees are the paper's emphasis, untouched.
HEADING_KNEE = 15.0
#: Most capture frames the up axis is measured over (evenly spread).
_UP_FRAMES = 256

#: Per capture (weakly): (skeleton, up axis, up sign).
_UP: weakref.WeakKeyDictionary[Capture, tuple[Skeleton, int, float]] = weakref.WeakKeyDictionary()


def bounded_deviation(deviation: npt.ArrayLike, bound: float = HEADING_BOUND,
                      knee: float = HEADING_KNEE) -> FloatArray:
    """The heading deviation kept within ``bound``: ``d`` up to ``knee``, then saturating.

    Parameters
    ----------
    deviation
        Degrees, any shape (not modified).
    bound, knee
        ``0 <= knee < bound`` degrees (the caller's obligation).

    Returns
    -------
    ndarray
        ``d`` where ``|d| <= knee``; ``sign(d) * (knee + (bound - knee) * tanh((|d| - knee) /
        (bound - knee)))`` beyond: odd, increasing, slope 1 at the knee (C2), ``|g| < bound``.
    """
    d = np.asarray(deviation, dtype=np.float64)
    span = bound - knee
    magnitude = np.abs(d)
    beyond = knee + span * np.tanh((magnitude - knee) / span)
    out: FloatArray = np.where(magnitude <= knee, d, np.copysign(beyond, d))
    return out


def _axis_quaternion(letter: str, degrees: FloatArray) -> tuple[FloatArray, ...]:
    half = np.radians(degrees) * 0.5
    c, s = np.cos(half), np.sin(half)
    zero = np.zeros_like(c)
    parts = [zero, zero, zero]
    parts["XYZ".index(letter)] = s
    return (c, *parts)


def _product(p: Sequence[FloatArray], q: Sequence[FloatArray]) -> tuple[FloatArray, ...]:
    """Hamilton product ``p q`` of quaternions as (w, x, y, z) arrays, elementwise."""
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return (pw * qw - px * qx - py * qy - pz * qz,
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw)


def _quaternions(columns: Sequence[FloatArray], order: str) -> tuple[FloatArray, ...]:
    """Unit quaternions of Euler angles ``columns`` (x, y, z degrees, ``(F,)`` each): order
    ``"ZYX"`` is ``Rz Ry Rx`` (:func:`engine.capture.euler.matrices_from_euler`)."""
    first, middle, last = (_axis_quaternion(letter, columns["XYZ".index(letter)]) for letter in order)
    return _product(_product(first, middle), last)


def _wrapped(degrees: FloatArray) -> FloatArray:
    """The same angles in [-180, 180]."""
    out: FloatArray = degrees - 360.0 * np.round(degrees / 360.0)
    return out


def _headings(q: Sequence[FloatArray], up_axis: int, up_sign: float) -> FloatArray:
    """Twist angle (degrees, [-180, 180]) of quaternions ``q`` about the signed up axis."""
    out: FloatArray = _wrapped(2.0 * np.degrees(np.arctan2(up_sign * q[1 + up_axis], q[0])))
    return out


def capture_up(motion: Motion) -> tuple[int, float]:
    """The up axis and sign of ``motion``'s figure over its capture's frames (+Y without one).

    :func:`engine.capture.contacts.figure` of the unemphasised capture pose at up to
    :data:`_UP_FRAMES` evenly spread frames; remembered per capture.
    """
    cap = motion.capture
    sk = motion.skeleton
    if cap is None:
        fig = figure(sk)
        return fig.up_axis, fig.up_sign
    known = _UP.get(cap)
    if known is not None and known[0] is sk:
        return known[1], known[2]
    count = int(cap.frames.size)
    pick = np.unique(np.linspace(0, count - 1, min(count, _UP_FRAMES)).round().astype(np.intp))
    names = sk.names
    angles = np.zeros((pick.size, len(names), 3))
    translations = np.zeros_like(angles)
    for (obj, axis), series in cap.rotations.items():
        angles[:, sk.index(obj), AXES.index(axis)] = np.asarray(series)[pick]
    for (obj, axis), series in cap.translations.items():
        translations[:, sk.index(obj), AXES.index(axis)] = np.asarray(series)[pick]
    fig = figure(sk, forward_kinematics(sk, angles, translations) if pick.size else None)
    _UP[cap] = (sk, fig.up_axis, fig.up_sign)
    return fig.up_axis, fig.up_sign


def _bounded_roots(motion: Motion) -> list[int]:
    """The root objects whose heading :func:`bound_root_heading` bounds (none without a capture)."""
    if motion.capture is None:
        return []
    sk = motion.skeleton
    return [i for i, p in enumerate(sk.parent_index)
            if p < 0 and motion.settings_for(sk.names[i]).bound_heading
            and any((sk.names[i], axis) in motion.rotations or (sk.names[i], axis) in motion.capture.rotations
                    for axis in AXES)]


def _root_deviation(motion: Motion, root: int, original: FloatArray, emphasised: FloatArray,
                    up: tuple[int, float]) -> tuple[FloatArray, tuple[FloatArray, ...], list[FloatArray]]:
    """Per frame, the heading deviation of the emphasised root from the unemphasised one
    (degrees), the emphasised quaternions and angle columns (contiguous copies)."""
    order = motion.skeleton.objects[root].rotation_order
    base = [np.ascontiguousarray(original[:, root, a]) for a in range(3)]
    emph = [np.ascontiguousarray(emphasised[:, root, a]) for a in range(3)]
    q_emph = _quaternions(emph, order)
    deviation = _wrapped(_headings(q_emph, *up) - _headings(_quaternions(base, order), *up))
    return deviation, q_emph, emph


def bound_root_heading(motion: Motion, original: FloatArray, emphasised: FloatArray) -> None:
    """Bound the emphasised roots' heading to the unemphasised one's (see the module notes), in place.

    Parameters
    ----------
    motion
        The sampled motion (its capture, skeleton, rotation orders and root settings).
    original, emphasised
        ``(F, N, 3)`` unemphasised and emphasised angles (degrees) of the same frames;
        ``emphasised`` is updated (its root objects' rows only, frames beyond the knee only).

    Notes
    -----
    Nothing happens without a capture, or for a root whose settings have
    ``bound_heading`` off. The result at a frame depends on that frame's values only.
    """
    roots = _bounded_roots(motion)
    if not roots or original.shape[0] == 0:
        return
    up = capture_up(motion)
    for root in roots:
        deviation, q_emph, emph = _root_deviation(motion, root, original, emphasised, up)
        turn = np.flatnonzero(np.abs(deviation) > HEADING_KNEE)
        if turn.size == 0:
            continue
        d = deviation[turn]
        correction = bounded_deviation(d) - d
        axis, sign = up
        twist = _axis_quaternion("XYZ"[axis], sign * correction)
        w, x, y, z = _product(twist, [part[turn] for part in q_emph])
        # Rotation matrices laid out (3, 3, F) so that every entry is a contiguous row.
        m = np.empty((3, 3, turn.size))
        m[0, 0], m[0, 1], m[0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)
        m[1, 0], m[1, 1], m[1, 2] = 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)
        m[2, 0], m[2, 1], m[2, 2] = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)
        reference = np.empty((3, turn.size))
        for a in range(3):
            reference[a] = emph[a][turn]
        order = motion.skeleton.objects[root].rotation_order
        angles = euler_from_matrices(m.transpose(2, 0, 1), order, reference.T)
        for a in range(3):
            column = emphasised[:, root, a]
            column[turn] = angles[:, a]


def heading_deviation(motion: Motion, original: FloatArray, emphasised: FloatArray) -> float:
    """Largest heading deviation of the emphasised roots from the unemphasised ones, in degrees.

    Parameters
    ----------
    motion
        The motion the arrays were sampled from (its skeleton; the up axis of its capture).
    original, emphasised
        ``(F, N, 3)`` sampled angles (e.g. :func:`engine.method.emphasis.sample`'s).

    Returns
    -------
    float
        ``max over frames and root objects of |wrap(heading(emphasised) - heading(original))|``
        (0 for no frames or no root rotation); on a capture with ``bound_heading`` on, below
        :data:`HEADING_BOUND`.
    """
    sk = motion.skeleton
    roots = [i for i, p in enumerate(sk.parent_index) if p < 0]
    if original.shape[0] == 0 or not roots:
        return 0.0
    up = capture_up(motion)
    worst = 0.0
    for root in roots:
        deviation = _root_deviation(motion, root, original, emphasised, up)[0]
        worst = max(worst, float(np.max(np.abs(deviation))))
    return worst
