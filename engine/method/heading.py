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
from engine.types import FloatArray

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


def _times_axis(p: Sequence[FloatArray], c: FloatArray, s: FloatArray, axis: int) -> list[FloatArray]:
    """``p q`` for quaternions ``p`` (w, x, y, z arrays) and ``q = (c, s e_axis)``, elementwise."""
    i, j, k = 1 + axis, 1 + (axis + 1) % 3, 1 + (axis + 2) % 3
    out = [p[0] * c - p[i] * s, p[1], p[2], p[3]]
    out[i] = p[i] * c + p[0] * s
    out[j] = p[j] * c + p[k] * s
    out[k] = p[k] * c - p[j] * s
    return out


def _axis_times(c: FloatArray, s: FloatArray, axis: int, p: Sequence[FloatArray]) -> list[FloatArray]:
    """``q p`` for ``q = (c, s e_axis)`` and quaternions ``p`` (w, x, y, z arrays), elementwise."""
    i, j, k = 1 + axis, 1 + (axis + 1) % 3, 1 + (axis + 2) % 3
    out = [c * p[0] - s * p[i], p[1], p[2], p[3]]
    out[i] = c * p[i] + s * p[0]
    out[j] = c * p[j] - s * p[k]
    out[k] = c * p[k] + s * p[j]
    return out


def _quaternions(columns: FloatArray, order: str) -> list[FloatArray]:
    """Unit quaternions (w, x, y, z arrays) of Euler angles ``columns`` ``(3, K)`` (x, y, z
    degrees, contiguous): order ``"ZYX"`` is ``Rz Ry Rx``
    (:func:`engine.capture.euler.matrices_from_euler`)."""
    half = np.radians(columns)
    half *= 0.5
    c, s = np.cos(half), np.sin(half)
    first, middle, last = ("XYZ".index(letter) for letter in order)
    zero = np.zeros(columns.shape[1])
    q = [c[first], zero, zero, zero]
    q[1 + first] = s[first]
    q = _times_axis(q, c[middle], s[middle], middle)
    return _times_axis(q, c[last], s[last], last)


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
    cap = motion.capture
    if cap is None:
        return []
    sk = motion.skeleton
    roots = []
    for i, parent in enumerate(sk.parent_index):
        if parent >= 0:
            continue
        name = sk.objects[i].name
        if motion.settings_for(name).bound_heading and any(
                (name, axis) in motion.rotations or (name, axis) in cap.rotations for axis in AXES):
            roots.append(i)
    return roots


def _root_deviation(motion: Motion, root: int, original: FloatArray, emphasised: FloatArray,
                    up: tuple[int, float]) -> tuple[FloatArray, list[FloatArray], FloatArray]:
    """Per frame, the heading deviation of the emphasised root from the unemphasised one
    (degrees), the emphasised quaternions and angles ``(3, F)`` (copies)."""
    f = original.shape[0]
    columns = np.empty((3, 2 * f))  # unemphasised then emphasised, one contiguous row per axis
    for a in range(3):
        columns[a, :f] = original[:, root, a]
        columns[a, f:] = emphasised[:, root, a]
    q = _quaternions(columns, motion.skeleton.objects[root].rotation_order)
    heading = np.arctan2(up[1] * q[1 + up[0]], q[0])
    deviation = _wrapped(np.degrees(heading[f:] - heading[:f]) * 2.0)
    return deviation, [part[f:] for part in q], columns[:, f:]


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
        half = np.radians(bounded_deviation(d) - d)
        half *= 0.5 * up[1]
        w, x, y, z = _axis_times(np.cos(half), np.sin(half), up[0], [part[turn] for part in q_emph])
        # Rotation matrices laid out (3, 3, F) so that every entry is a contiguous row.
        m = np.empty((3, 3, turn.size))
        m[0, 0], m[0, 1], m[0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)
        m[1, 0], m[1, 1], m[1, 2] = 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)
        m[2, 0], m[2, 1], m[2, 2] = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)
        reference = np.ascontiguousarray(emph[:, turn])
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
