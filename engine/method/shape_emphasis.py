"""The paper's shape emphasis (equation 7, paper section 3.2): per object, size keys at its key
times, the sign from whether the joint opens or closes, floored at :data:`MIN_SIZE`.

:func:`shape_inputs` computes what no rate or switch changes (the speed, Check and the
chosen axis per key interval), :func:`object_shape` the sizes from them; the
``shape_work`` records keep the intermediates an edit of one channel's key values can
reuse (:mod:`engine.incremental` holds them between edits). It imports the model and
:mod:`engine.method.angle_emphasis` (the zero tolerance) only.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TypeAlias

import numpy as np
import numpy.typing as npt

from engine.errors import EmphasisError
from engine.method.angle_emphasis import ZERO_TOLERANCE
from engine.model.curve_spans import REACH
from engine.model.curves import (
    Channel,
    FloatArray,
    PackedCurves,
    own_key_values_exact,
    scalar_values_at,
    values_at_own_keys,
)
from engine.model.loops import loop_span
from engine.model.motion import ChannelKey, Motion
from engine.model.settings import EmphasisSettings
from engine.model.skeleton import AXES
from engine.types import BoolArray, IntArray

#: Sizes never fall below this (shape emphasis is clamped to a small positive floor).
MIN_SIZE = 0.05

#: Equation 7's angular speed is in degrees per reference frame of 1 / REFERENCE_FPS seconds
#: (the paper's demos are 24 fps): the same motion at any frame rate gets the same sizes.
REFERENCE_FPS = 24.0



@dataclass(frozen=True)
class ShapeKey:
    """Equation 7 at one object key: ``size`` with its ``check`` sign and chosen ``axis``.

    At the first and last key ``size`` is 1 by definition (on a loop's seam both are the
    last key's size, ``docs/method.md`` section 14); ``check`` and ``axis``
    there describe the adjacent interval.
    """

    object: str
    key: int
    time: float
    size: float
    check: int
    axis: str


@dataclass(frozen=True, eq=False)
class ObjectShape:
    """An object's size keys and the size curve through them.

    ``curve`` holds the key times and sizes; ``checks`` and ``axes`` (indices into
    ``"xyz"``) the Check sign and chosen axis per key. :attr:`keys` presents the
    same as records, built on first use (a capture-sized motion has thousands).
    """

    object: str
    curve: Channel
    checks: IntArray
    axes: IntArray
    #: The records of :attr:`keys`, built on first use: an explicit field, not compared.
    _records: list[tuple[ShapeKey, ...]] = field(default_factory=list, init=False, repr=False, compare=False)

    @property
    def keys(self) -> tuple[ShapeKey, ...]:
        """One :class:`ShapeKey` per object key."""
        if not self._records:
            self._records.append(tuple(
                ShapeKey(self.object, i, t, size, check, AXES[axis])
                for i, (t, size, check, axis) in enumerate(zip(
                    self.curve.times.tolist(), self.curve.values.tolist(), self.checks.tolist(),
                    self.axes.tolist(), strict=True,
                ))
            ))
        return self._records[0]


def same_shape_inputs(a: Motion, b: Motion) -> bool:
    """Whether shape emphasis (equation 7) of motions ``a`` and ``b`` must come out the same.

    True when they share the skeleton, the channel objects (rotations and
    translations), the capture, the interpolant and the frame rate (the speed is per
    1/24 s), and every object has the same shape rate and stretch / squash switches:
    equation 7 reads nothing else (not the angle rates, not the angle effect switches).
    Motions are immutable, so identity of the parts suffices; a False may be conservative.
    """
    if (a.skeleton is not b.skeleton or a.interpolant != b.interpolant or a.capture is not b.capture
            or a.fps != b.fps or loop_span(a) != loop_span(b)
            or a.rotations.keys() != b.rotations.keys() or a.translations.keys() != b.translations.keys()):
        return False
    if any(a.rotations[k] is not b.rotations[k] for k in a.rotations):
        return False
    if any(a.translations[k] is not b.translations[k] for k in a.translations):
        return False
    for name in a.skeleton.names:
        sa, sb = a.settings_for(name), b.settings_for(name)
        if (sa.shape_rate, sa.stretch, sa.squash) != (sb.shape_rate, sb.stretch, sb.squash):
            return False
    return True


#: A part of a motion shape inputs are computed from (compared by identity, then equality).
_Source: TypeAlias = object


@dataclass(frozen=True, eq=False)
class ShapeInputs:
    """What equation 7 reads at one object's keys that no rate or switch changes.

    ``times`` ``(n + 1,)`` are the object's key times t_0..t_n (the union of its
    rotation channels' key times); per key interval i = 1..n, ``speed`` holds
    ``|theta_i - theta_{i-1}| / (t_i - t_{i-1}) * fps / 24`` (degrees per reference frame of
    1/24 s, :data:`REFERENCE_FPS`) on the chosen ``axes`` (indices into
    ``"xyz"``) and ``checks`` the Check sign. ``sources`` are the motion's parts they
    were computed from (its rotation and translation channels of the object, the
    capture, the interpolant), compared by identity to decide whether an edited
    motion may share them. Every array is read-only.
    """

    object: str
    times: FloatArray
    speed: FloatArray
    checks: IntArray
    axes: IntArray
    sources: tuple[_Source, ...]
    #: The object's key times run from a looping motion's first frame to its last
    #: (``docs/method.md``, section 14): its first and last keys are the seam, sized by the
    #: interval before the last (equation 7 wraps); otherwise both are 1.
    wraps: bool = False


def shape_sources(motion: Motion, obj: str) -> tuple[object, ...]:
    """The parts of ``motion`` :func:`shape_inputs` reads for ``obj`` (see :class:`ShapeInputs`)."""
    rot, tr = motion.rotations, motion.translations
    x, y, z = (obj, "x"), (obj, "y"), (obj, "z")  # AXES, spelt out: called per object per edit
    return (motion.skeleton, motion.interpolant, motion.capture, motion.fps, loop_span(motion), rot.get(x),
            rot.get(y), rot.get(z), tr.get(x), tr.get(y), tr.get(z))


def same_sources(a: tuple[object, ...], b: tuple[object, ...]) -> bool:
    if len(a) != len(b):
        return False
    # The same objects (an object whose channels the edit left alone) before any ==: a
    # Channel compares its arrays.
    return all(map(operator.is_, a, b)) or all(x is y or x == y for x, y in zip(a, b, strict=True))


def _interior_in_parent_frame(motion: Motion, obj: str, times: FloatArray, theta: FloatArray) -> FloatArray:
    """The interior angle at ``obj``'s joint at ``times`` (``(n,)`` degrees, NaN where undefined),
    from its own angles ``theta`` ``(n, 3)`` and translations.

    The same angle :func:`~engine.model.skeleton.interior_angles` measures in world
    space, measured in the parent's frame (a rotation preserves angles): the way back
    is ``-(offset + translation)`` (the parent's segment reversed where the joints
    coincide), the own segment the far end rotated by the object's local rotation.
    So it reads the object's own channels only: no ancestor, no other object.
    """
    parts = _interior_parts(motion, obj, times, theta)
    return np.full(times.size, np.nan) if parts is None else _interior_from(parts)


@dataclass(frozen=True, eq=False)
class _InteriorParts:
    """What :func:`_interior_in_parent_frame` computes on the way, per object: the cosine and
    sine of each axis's angle, the own segment before each rotation and after the last
    (``chain``), and the way back with its length (which no rotation angle changes)."""

    turns: tuple[tuple[FloatArray, FloatArray], ...]
    chain: tuple[tuple[FloatArray, FloatArray, FloatArray], ...]
    back: tuple[FloatArray, FloatArray, FloatArray]
    nb: FloatArray


def _rotation_steps(motion: Motion, obj: str) -> list[int]:
    """The axes (indices into ``"xyz"``) of ``obj``'s local rotation, in the order applied."""
    return ["XYZ".index(letter) for letter in reversed(motion.skeleton.object(obj).rotation_order)]


def _rotated(chain: list[tuple[FloatArray, FloatArray, FloatArray]],
             turns: Sequence[tuple[FloatArray, FloatArray]], steps: Sequence[int]) -> None:
    """Append to ``chain`` the own segment after each of ``steps`` from the ones it holds on."""
    for i in steps[len(chain) - 1:]:
        j, k = (i + 1) % 3, (i + 2) % 3
        c, s = turns[i]
        own = list(chain[-1])
        own[j], own[k] = c * own[j] - s * own[k], s * own[j] + c * own[k]
        chain.append((own[0], own[1], own[2]))


def _interior_parts(motion: Motion, obj: str, times: FloatArray, theta: FloatArray) -> _InteriorParts | None:
    """:func:`_interior_in_parent_frame`'s parts (None: no parent)."""
    sk = motion.skeleton
    i_obj = sk.index(obj)
    n = times.size
    parent = sk.parent_index[i_obj]
    if parent < 0:
        return None
    spec = sk.objects[i_obj]
    # The segment's far end through the local rotation R = R_a R_b R_c (the letters of the
    # rotation order, applied to the vector right to left), entry by entry.
    x, y, z = (np.full(n, value) for value in spec.segment.far_end().tolist())
    radians = np.radians(theta)
    turns = tuple((np.cos(radians[:, i]), np.sin(radians[:, i])) for i in range(3))
    chain = [(x, y, z)]
    _rotated(chain, turns, _rotation_steps(motion, obj))
    back = [np.full(n, -value) for value in spec.offset]
    cap = motion.capture
    for a, axis in enumerate(AXES):
        dense = None if cap is None else cap.translations.get((obj, axis))
        if dense is not None:
            back[a] = back[a] - np.interp(times, cap.frames, dense)  # type: ignore[union-attr]
        elif (obj, axis) in motion.translations:
            back[a] = back[a] - motion.translations[(obj, axis)].evaluate(times, motion.interpolant)
    nb = np.sqrt(back[0] * back[0] + back[1] * back[1] + back[2] * back[2])
    coincide = nb < 1e-9
    if coincide.any():
        parent_end = sk.objects[parent].segment.far_end().tolist()
        back = [np.where(coincide, -value, b) for value, b in zip(parent_end, back, strict=True)]
        nb = np.sqrt(back[0] * back[0] + back[1] * back[1] + back[2] * back[2])
    return _InteriorParts(turns, tuple(chain), (back[0], back[1], back[2]), nb)


def _interior_from(parts: _InteriorParts) -> FloatArray:
    """The interior angle from its parts (see :func:`_interior_in_parent_frame`)."""
    own = parts.chain[-1]
    na = np.sqrt(own[0] * own[0] + own[1] * own[1] + own[2] * own[2])
    ax, ay, az = own
    bx, by, bz = parts.back
    nb = parts.nb
    sine = np.sqrt((ay * bz - az * by) ** 2 + (az * bx - ax * bz) ** 2 + (ax * by - ay * bx) ** 2)
    cosine = ax * bx + ay * by + az * bz
    ok = (na > 1e-12) & (nb > 1e-12)
    inner: FloatArray = np.where(ok, np.degrees(np.arctan2(sine, cosine)), np.nan)
    return inner


def _key_times(motion: Motion, obj: str) -> FloatArray | None:
    """The union of ``obj``'s rotation channels' key times (None: it has no rotation channel)."""
    present = [c for c in (motion.rotations.get((obj, axis)) for axis in AXES) if c is not None]
    if not present:
        return None
    first = present[0].times
    if all(c.times is first or (c.times.size == first.size and np.array_equal(c.times, first))
           for c in present[1:]):
        return first  # keyed together (a capture's channels): the union is any one of them
    return np.unique(np.concatenate([c.times for c in present]))


def _key_angles(motion: Motion, obj: str, times: FloatArray) -> FloatArray:
    """``(n, 3)`` angles of ``obj``'s rotation channels at ``times`` (0 for an axis without keys)."""
    channels = [motion.rotations.get((obj, axis)) for axis in AXES]
    present = [c for c in channels if c is not None]
    packed = PackedCurves.from_channels(present)
    # A channel keyed at every one of ``times`` (their union) needs no interpolation where
    # values_at_own_keys shows it: its key values, bit for bit (as in all_shape_inputs).
    direct = values_at_own_keys(packed)
    direct &= np.diff(packed.offsets) == times.size
    keyed = direct.tolist()
    rest = [c for c, d in zip(present, keyed, strict=True) if not d]
    values = PackedCurves.from_channels(rest).evaluate(times, motion.interpolant) if rest else None
    theta = np.zeros((times.size, 3))
    row = 0
    at = 0
    for a, channel in enumerate(channels):
        if channel is None:
            continue
        if keyed[at]:
            theta[:, a] = channel.values
        else:
            assert values is not None
            theta[:, a] = values[row]
            row += 1
        at += 1
    return theta


def shape_inputs(motion: Motion, obj: str) -> ShapeInputs | None:
    """Equation 7's rate-independent inputs at the keys of object ``obj`` (see :class:`ShapeInputs`).

    Parameters
    ----------
    motion
        The motion (not modified); ``obj`` must be one of its skeleton's objects.
    obj
        The object.

    Returns
    -------
    ShapeInputs or None
        None when the object gets no shape emphasis: no rotation channel, fewer
        than two key times, or no interior angle (no parent, a zero-length segment)
        and no ``check`` override.

    Notes
    -----
    Reads the object's own rotation channels (the angles at its key times) and
    translations, never another object's: the interior angle is measured in the
    parent's frame (:func:`_interior_in_parent_frame`). An edit of one object's
    channels therefore changes only that object's inputs.
    """
    times = _key_times(motion, obj)
    if times is None or times.size < 2:
        return None
    return _shape_inputs_at(motion, obj, times, _key_angles(motion, obj, times))


def _shape_inputs_at(motion: Motion, obj: str, times: FloatArray, theta: FloatArray,
                     inner: FloatArray | None = None) -> ShapeInputs | None:
    """:func:`shape_inputs` from the object's key ``times`` (at least two) and its angles
    ``theta`` ``(n, 3)`` there (the same values however they were interpolated: the
    interpolant is exact arithmetic per query, whatever the other queries); ``inner``:
    the interior angle there when the caller computed it."""
    override = motion.skeleton.object(obj).check
    if override is None:
        if inner is None:
            inner = _interior_in_parent_frame(motion, obj, times, theta)
        if np.isnan(inner).any():
            return None
        # A change within ZERO_TOLERANCE degrees is a tie (rounding, a pure twist): it
        # counts as opening.
        checks = np.where(inner[1:] - inner[:-1] >= -ZERO_TOLERANCE, 1, -1).astype(np.intp)
    else:
        checks = np.full(times.size - 1, override, dtype=np.intp)
    delta = np.abs(theta[1:] - theta[:-1])  # np.diff's arithmetic, without its call overhead
    axes_used = np.argmax(delta, axis=1).astype(np.intp)
    speed = delta[np.arange(delta.shape[0]), axes_used] / (times[1:] - times[:-1])
    if motion.fps != REFERENCE_FPS:
        # Degrees per frame to degrees per reference frame (1/24 s); at 24 fps untouched, bit for bit.
        speed *= motion.fps / REFERENCE_FPS
    frozen_times = np.array(times, dtype=np.float64)
    for array in (frozen_times, speed, checks, axes_used):
        array.setflags(write=False)
    span = loop_span(motion)
    wraps = span is not None and (float(frozen_times[0]), float(frozen_times[-1])) == span
    return ShapeInputs(obj, frozen_times, speed, checks, axes_used, shape_sources(motion, obj), wraps)


@dataclass(frozen=True, eq=False)
class ShapeWork:
    """One object's equation-7 intermediates at its key times, kept for the object an edit
    changed (a key drag) so that the next edit of one channel's key values recomputes only
    what that channel feeds (see :func:`shape_work_after`). Holds arrays only, never a
    result: one per object, replaced by each step."""

    channels: tuple[Channel | None, Channel | None, Channel | None]
    fixed: tuple[object, ...]  # everything else the inputs read (see _fixed_sources)
    times: FloatArray
    theta: FloatArray  # (n, 3): the channels' angles at ``times``
    interior: _InteriorParts | None  # None: a ``check`` override (no interior angle read)
    inputs: ShapeInputs | None


def _fixed_sources(motion: Motion, obj: str) -> tuple[object, ...]:
    """What :func:`shape_inputs` reads of ``motion`` for ``obj`` besides its rotation channels."""
    tr = motion.translations
    return (motion.skeleton, motion.interpolant, motion.capture, motion.fps, loop_span(motion),
            tr.get((obj, "x")), tr.get((obj, "y")), tr.get((obj, "z")))


def shape_work(motion: Motion, obj: str) -> tuple[ShapeInputs | None, ShapeWork | None]:
    """:func:`shape_inputs` of ``obj`` (the same values) with its intermediates (None where
    there is nothing to keep: fewer than two key times, no parent)."""
    times = _key_times(motion, obj)
    if times is None or times.size < 2:
        return None, None
    sk = motion.skeleton
    if sk.object(obj).check is None and sk.parent_index[sk.index(obj)] < 0:
        return None, None  # no parent: no interior angle, whatever the angles (as _work_from finds)
    theta = _key_angles(motion, obj, times)
    return _work_from(motion, obj, times, theta, None)


def _work_from(motion: Motion, obj: str, times: FloatArray, theta: FloatArray,
               parts: _InteriorParts | None) -> tuple[ShapeInputs | None, ShapeWork | None]:
    """The inputs and the work record from the angles ``theta`` at ``times`` and, when the
    caller has them, the interior parts of those angles."""
    inner = None
    if motion.skeleton.object(obj).check is None:
        if parts is None:
            parts = _interior_parts(motion, obj, times, theta)
            if parts is None:
                return None, None  # no parent: no interior angle, whatever the angles
        inner = _interior_from(parts)
    inputs = _shape_inputs_at(motion, obj, times, theta, inner)
    theta.setflags(write=False)
    rot = motion.rotations
    channels = (rot.get((obj, "x")), rot.get((obj, "y")), rot.get((obj, "z")))
    return inputs, ShapeWork(channels, _fixed_sources(motion, obj), times, theta, parts, inputs)


def _bits(values: FloatArray) -> npt.NDArray[np.int64]:
    return values.view(np.int64)


#: Beyond this many key times to evaluate again (many keys moved at once: a G on a whole
#: channel, a tween or a filter of keys all along it), :func:`shape_work_after` declines and
#: the vectorised path computes afresh, which is then quicker than the scalar evaluation (the
#: same values either way).
SCALAR_QUERIES = 96


def shape_work_after(motion: Motion, obj: str,
                     earlier: ShapeWork) -> tuple[ShapeInputs | None, ShapeWork | None] | None:
    """:func:`shape_work` of ``obj`` from the ``earlier`` work of another version of the
    motion, equal in every value; None when it does not apply (the caller computes afresh).

    It applies when only rotation channels' key values (and no key times) changed and
    none has a per-key mode: the key times, the other channels' angles there and their
    cosines and sines, the way back and the own segment before the first changed
    axis's rotation are the earlier ones. A changed channel's angles can differ only at
    the key times within ``REACH`` keys of its changed keys (both interpolants are
    local, see :mod:`engine.model.curve_spans`): those few are evaluated as the packed
    evaluation does, in Python floats (``curves.scalar_values_at``, on a window of keys
    wide enough that every derivative read is an interior one or a true end's), the
    rest kept. What follows runs on whole arrays as in :func:`_interior_parts`, the
    same operations on the same inputs.
    """
    if not same_sources(earlier.fixed, _fixed_sources(motion, obj)):
        return None
    rot = motion.rotations
    times = earlier.times
    method = motion.interpolant
    theta: FloatArray | None = None
    changed: list[int] = []
    for a, axis in enumerate(AXES):
        old, new = earlier.channels[a], rot.get((obj, axis))
        if new is old:
            continue
        if old is None or new is None or new.modes is not None or old.modes is not None:
            return None
        if not (new.times is old.times or np.array_equal(new.times, old.times)):
            return None
        moved = np.flatnonzero(_bits(new.values) != _bits(old.values))
        if moved.size == 0:
            continue
        k = new.times.size
        lo, hi = int(moved[0]) - REACH, int(moved[-1]) + REACH
        r0 = 0 if lo <= 0 else int(np.searchsorted(times, new.times[lo], side="left"))
        r1 = times.size if hi >= k - 1 else int(np.searchsorted(times, new.times[hi], side="right"))
        if r1 - r0 > SCALAR_QUERIES:
            return None  # the packed evaluation of the whole object is cheaper
        query = times[r0:r1].tolist()
        if any(q == 0.0 and math.copysign(1.0, q) < 0.0 for q in query):
            return None  # at -0.0 the packed evaluation's zero signs depend on its neighbours
        # Pieces lo .. hi read the derivatives at keys lo .. hi + 1, those the keys one further.
        w0, w1 = max(lo - 1, 0), min(hi + 3, k)
        tw, vw = new.times[w0:w1].tolist(), new.values[w0:w1].tolist()
        if theta is None:
            theta = earlier.theta.copy()
        if k == times.size and own_key_values_exact(tw, vw, r0 - w0, r1 - w0):
            # Keyed at every key time of the object (its keys are the union): the queries are
            # its own keys, where the evaluation gives the key values, bit for bit.
            theta[r0:r1, a] = new.values[r0:r1]
        else:
            theta[r0:r1, a] = scalar_values_at(tw, vw, query, method)
        changed.append(a)
    if theta is None:
        theta = earlier.theta.copy()
    parts = earlier.interior
    if parts is not None and changed:
        radians = np.radians(theta)
        turns = list(parts.turns)
        for a in changed:
            turns[a] = (np.cos(radians[:, a]), np.sin(radians[:, a]))
        steps = _rotation_steps(motion, obj)
        first = min(steps.index(a) for a in changed)
        chain = list(parts.chain[:first + 1])
        _rotated(chain, turns, steps)
        parts = _InteriorParts(tuple(turns), tuple(chain), parts.back, parts.nb)
    return _work_from(motion, obj, times, theta, parts)


def all_shape_inputs(motion: Motion, objects: Sequence[str]) -> dict[str, ShapeInputs | None]:
    """:func:`shape_inputs` of each of ``objects``, the same values, with the angles of all
    their channels interpolated in one pass at the union of their key times.

    A channel keyed at every key time of its object needs no interpolation: its key
    values are what evaluating it there gives, bit for bit, where
    :func:`~engine.model.curves.values_at_own_keys` shows it (a capture's channels, keyed
    together); only the other channels are evaluated.
    """
    times_of = {obj: ts for obj in objects if (ts := _key_times(motion, obj)) is not None and ts.size >= 2}
    out: dict[str, ShapeInputs | None] = dict.fromkeys(objects)
    if not times_of:
        return out
    keys = [(obj, axis) for obj in times_of for axis in AXES if (obj, axis) in motion.rotations]
    packed = PackedCurves.from_channels([motion.rotations[k] for k in keys])
    off = packed.offsets
    direct = values_at_own_keys(packed)
    direct &= np.diff(off) == np.array([times_of[obj].size for obj, _axis in keys], dtype=np.intp)
    rest = np.flatnonzero(~direct).tolist()
    union = np.zeros(0)
    values = np.zeros((0, 0))
    row_of = dict.fromkeys(keys, -1)  # -1: its key values; else its row of ``values``
    if rest:
        union = np.unique(np.concatenate([times_of[obj] for obj in dict.fromkeys(keys[r][0] for r in rest)]))
        values = PackedCurves.from_channels([motion.rotations[keys[r]] for r in rest]).evaluate(
            union, motion.interpolant)
        row_of.update((keys[r], j) for j, r in enumerate(rest))
    channel_of = {key: c for c, key in enumerate(keys)}
    for obj, ts in times_of.items():
        at: IntArray | None = None
        theta = np.zeros((ts.size, 3))
        for a, axis in enumerate(AXES):
            c = channel_of.get((obj, axis))
            if c is None:
                continue
            r = row_of[(obj, axis)]
            if r < 0:
                theta[:, a] = packed.values[off[c]: off[c + 1]]
            else:
                if at is None:
                    at = np.searchsorted(union, ts)
                theta[:, a] = values[r, at]
        out[obj] = _shape_inputs_at(motion, obj, ts, theta)
    return out


def object_shape(inputs: ShapeInputs, settings: EmphasisSettings) -> ObjectShape:
    """Equation 7 for one object: its size keys from its ``inputs`` and ``settings``.

    Parameters
    ----------
    inputs
        From :func:`shape_inputs` (not modified).
    settings
        The object's settings: ``shape_rate`` and the stretch / squash switches are read.

    Returns
    -------
    ObjectShape
        ``size_i = 1 + speed_i * Check_i * rate`` (1 where the switch of its sign is
        off), floored at :data:`MIN_SIZE`; ``size_0 = size_n = 1``, but on a wrapping object
        (``inputs.wraps``) ``size_0 = size_n`` by equation 7 at key n.

    Raises
    ------
    EmphasisError
        Naming the object and key, when a size overflows (a huge ``shape_rate``
        times the speed).
    """
    check, speed, ts = inputs.checks, inputs.speed, inputs.times
    enabled = np.where(check > 0, settings.stretch, settings.squash)
    with np.errstate(over="ignore", invalid="ignore"):
        size = 1.0 + speed * check * settings.shape_rate * enabled
    if not np.isfinite(size).all():
        bad = int(np.flatnonzero(~np.isfinite(size))[0]) + 1
        raise EmphasisError(
            f"{inputs.object}: the size at key {bad} (frame {ts[bad]:g}) overflows: shape_rate "
            f"{settings.shape_rate:g} times a speed of {speed[bad - 1]:g} degrees per 1/24 s"
        )
    sizes = np.empty(ts.size)
    sizes[0] = 1.0
    np.maximum(size, MIN_SIZE, out=sizes[1:])
    first = _seam_sizes(sizes, inputs.wraps)
    sizes.setflags(write=False)
    checks = np.concatenate([check[first], check])
    axes_used = np.concatenate([inputs.axes[first], inputs.axes])
    checks.setflags(write=False)
    axes_used.setflags(write=False)
    return ObjectShape(inputs.object, Channel(ts, sizes), checks, axes_used)


def _seam_sizes(sizes: FloatArray, wraps: bool) -> slice:
    """Set the end sizes of ``sizes`` (keys 1..n already by equation 7, key 0 at 1) in place:
    ``size_n = 1`` (the paper's: a stop), or on a wrapping object (``docs/method.md``, section
    14) ``size_0 = size_n`` (the seam, one key: sized by the interval before key n). Returns
    the interval whose Check and axis key 0 reports (the first, or on a wrap the last)."""
    if wraps:
        sizes[0] = sizes[-1]
        return slice(-1, None)
    sizes[-1] = 1.0
    return slice(0, 1)


#: Per object, what :func:`object_shape` computes from its inputs alone: ``speed * check``,
#: the largest magnitude in it, and where Check is +1 (stretch).
PreparedShape = tuple[FloatArray, float, BoolArray]


def prepared_shape(inputs: ShapeInputs) -> PreparedShape:
    product = inputs.speed * inputs.checks
    product.setflags(write=False)
    positive = inputs.checks > 0
    positive.setflags(write=False)
    bound = float(np.max(np.abs(product))) if product.size else 0.0
    return product, bound, positive


def object_shape_again(inputs: ShapeInputs, settings: EmphasisSettings, earlier: ObjectShape | None,
                        prepared: PreparedShape) -> ObjectShape | None:
    """:func:`object_shape` of ``inputs`` with other settings, equal in every value, from the
    ``prepared`` parts of the inputs and an ``earlier`` shape of them (its checks and axes;
    None: made here as object_shape makes them): a shape-rate step is then a few
    operations per object. None where a size could overflow (:func:`object_shape`
    reports it)."""
    product, bound, positive = prepared
    rate = settings.shape_rate
    if not bound * abs(rate) < 1e300:  # NaN too: object_shape decides
        return None
    # 1 + ((speed * check) * rate) * enabled, as object_shape computes it (x + 1.0 is 1.0 + x);
    # no product overflows below the bound, so an all-on switch pair multiplies by 1 exactly.
    size = product * rate
    if not (settings.stretch and settings.squash):
        size *= np.where(positive, settings.stretch, settings.squash)
    size += 1.0
    sizes = np.empty(inputs.times.size)
    sizes[0] = 1.0
    np.maximum(size, MIN_SIZE, out=sizes[1:])
    first = _seam_sizes(sizes, inputs.wraps)
    sizes.setflags(write=False)
    if earlier is not None:
        return ObjectShape(inputs.object, Channel(inputs.times, sizes), earlier.checks, earlier.axes)
    checks = np.concatenate([inputs.checks[first], inputs.checks])
    axes_used = np.concatenate([inputs.axes[first], inputs.axes])
    checks.setflags(write=False)
    axes_used.setflags(write=False)
    return ObjectShape(inputs.object, Channel(inputs.times, sizes), checks, axes_used)


def shape_settings(settings: EmphasisSettings) -> tuple[float, bool, bool]:
    """What :func:`object_shape` reads of ``settings``."""
    return (settings.shape_rate, settings.stretch, settings.squash)


def shape_emphasis(
    motion: Motion, original: PackedCurves, keys: Sequence[ChannelKey]
) -> dict[str, ObjectShape]:
    """Size keys by equation 7 for every object that has shape emphasis.

    Parameters
    ----------
    motion
        The motion (skeleton, channels, settings, translations; not modified).
    original, keys
        The unemphasised rotation keys packed in the order of ``keys`` (as in
        :class:`EmphasisResult`); the caller keeps them those of ``motion``. The
        objects of ``keys`` are the ones considered, in that order.

    Returns
    -------
    dict of str to ObjectShape
        Per object with shape emphasis, its size keys and curve.

    Notes
    -----
    For key i of an object (its key times: the union of its rotation channels'
    key times), with theta the axis whose |theta_i - theta_{i-1}| is largest on
    the unemphasised curves::

        size_i = 1 + |theta_i - theta_{i-1}| / (t_i - t_{i-1}) * fps / 24 * Check * rate

    The speed is per reference frame of 1/24 s (:data:`REFERENCE_FPS`, the paper's demos'
    rate): the same motion at any frame rate gets the same sizes.

    Check is +1 when the joint's interior angle (of the unemphasised pose at t_{i-1}
    and t_i) grows or stays (within :data:`ZERO_TOLERANCE` degrees), -1 when it
    shrinks; the object's ``check`` override replaces it. size_0 = size_n = 1 (on a
    looping motion's seam, size_0 = size_n by equation 7 at key n). A
    switched-off stretch (Check +1) or squash (Check -1) leaves size 1. Sizes are
    floored at :data:`MIN_SIZE`. Objects with no interior angle (no parent,
    zero-length segment) and no override, or with fewer than two key times, get no
    entry. Per object, :func:`shape_inputs` then :func:`object_shape`.

    Raises
    ------
    EmphasisError
        Naming the object and key, when a size overflows (a huge ``shape_rate``
        times the speed).
    """
    inputs = all_shape_inputs(motion, list(dict.fromkeys(obj for obj, _axis in keys)))
    return {obj: object_shape(i, motion.settings_for(obj)) for obj, i in inputs.items() if i is not None}
