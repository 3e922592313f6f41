"""Curve tools on the selected keys: Euler filter, Gaussian and Butterworth smoothing,
decimate to a tolerance, clean redundant keys (issue 26; Blender's Graph Editor > Channel >
Euler Discontinuity Filter, Key > Smooth (Gaussian), Butterworth Smooth, Decimate (Allowed
Change), Clean Keys).

Every function takes a motion and valid key references into it (the caller's obligation;
:func:`engine.edits.selection.valid` cleans a stale selection; locked channels are the
caller's to leave out) and returns an :class:`~engine.edits.keys.EditResult`; none mutates its
input. A channel is *sampled* at every whole frame from its first key to its last and at its
key times; "the curve" is the channel evaluated there with the motion's interpolant.

- **Euler filter** (:func:`euler_filter`): per object with a selected key, all the keys of its
  x, y and z rotation channels (as Blender filters whole channels). When the three have keys at
  the same times, each key's triple becomes the equivalent triple (the same rotation, the other
  Euler family and/or +-360 degrees) nearest the previous key's
  (:func:`engine.capture.euler.continuous_euler_many`, the first key as it is, a real jump of
  more than its restart angle keeping its family); otherwise each channel is unwrapped alone
  (+-360 degrees only, which never changes a rotation).
- **Smooth** (:func:`smooth_gaussian`, :func:`smooth_butterworth`): each selected key's value
  becomes the smoothed curve at its time: the curve sampled at whole frames over its channel's
  keys, filtered (a Gaussian of ``sigma`` frames, the ends repeated; or a 2nd-order Butterworth
  low-pass at ``cutoff`` Hz run forward and backward, :func:`butterworth_filtfilt`), read at
  the key's time (linearly between samples).
- **Decimate** (:func:`decimate_keys`): as few selected keys kept as a greedy removal finds
  (each channel's first and last key and the unselected keys stay) such that the curve stays
  within ``tolerance`` degrees of the original at every sample: selected keys are tried in
  batches, every fourth kept key at once, and one goes when the curve without it is still
  within the tolerance of the *original* curve wherever its removal changed it (between the
  kept keys two either side); a key needed once stays. Rounds of batches run until one removes
  nothing. (On CMU 01_01 this keeps fewer keys than a top-down insertion of the worst key.)
- **Clean** (:func:`clean_keys`): Blender's Clean Keys with a guarantee: the same removal, but
  a selected key (not its channel's first) is only tried when its value is within
  ``tolerance`` of its kept neighbours' values (the last key: of the previous one), a flat
  run's keys.

Both therefore never move the curve by more than ``tolerance`` at a sample: every sample's
last change was checked against the original curve.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Callable, Iterable
from functools import cached_property
from itertools import chain, repeat

import numpy as np
import numpy.typing as npt

from engine.capture.euler import continuous_euler_many
from engine.edits.channel_batch import with_rotations
from engine.edits.keys import EditResult
from engine.edits.local_removal import Samples, removal_errors
from engine.edits.selection import KeyRef, by_channel
from engine.errors import EditError
from engine.model.curves import Channel, Interpolant, PackedCurves, effective_modes, piece_coefficients
from engine.model.extrapolation import NO_EXTRAPOLATION
from engine.model.motion import ChannelKey, Motion
from engine.model.skeleton import AXES
from engine.signal import gaussian_filter1d, next_fast_len
from engine.types import FloatArray, IntArray

#: Impulse responses are cut where they fall below this fraction of their start.
IMPULSE_CUT = 1e-17
#: A filtered key value this close to its old value (relative, plus as much absolute) is unchanged.
ROUNDING = 1e-9


def _plural(count: int, word: str = "key") -> str:
    return f"{count} {word}{'' if count == 1 else 's'}"


def _chosen(selected: Iterable[KeyRef]) -> dict[ChannelKey, list[int]]:
    chosen = by_channel(selected)
    if not chosen:
        raise EditError("no keys selected")
    return chosen


def _grouped(selected: Iterable[KeyRef]) -> dict[ChannelKey, list[int]]:
    """:func:`engine.edits.selection.by_channel` (the same dict: channels sorted, each one's
    indices sorted ints), grouped without a Python call per reference."""
    groups: defaultdict[ChannelKey, list[int]] = defaultdict(list)
    for key, index in selected:
        groups[key].append(index)
    if not groups:
        raise EditError("no keys selected")
    return {key: sorted(map(int, groups[key])) for key in sorted(groups)}


def sample_times(channel: Channel) -> FloatArray:
    """Where a channel's curve is compared and filtered: every whole frame from its first key
    to its last, and its key times (sorted, no duplicates)."""
    t = channel.times
    frames = np.arange(math.ceil(float(t[0])), math.floor(float(t[-1])) + 1, dtype=np.float64)
    out: FloatArray = np.union1d(frames, t)
    return out


def max_deviation(original: Channel, new: Channel, interpolant: Interpolant = "pchip") -> float:
    """The largest difference between two versions of a channel's curve at the original's
    :func:`sample_times` (degrees)."""
    q = sample_times(original)
    return float(np.max(np.abs(new.evaluate(q, interpolant) - original.evaluate(q, interpolant))))


def _channel_with_values(channel: Channel, values: FloatArray) -> tuple[Channel | None, int]:
    """``channel`` with key values ``values`` (modified in place: equal up to :data:`ROUNDING`
    is unchanged) and how many changed; None when none did."""
    # Equal up to rounding is unchanged (a triple re-expressed as itself, a flat curve filtered).
    same = np.abs(values - channel.values) <= ROUNDING * (1.0 + np.abs(channel.values))
    values[same] = channel.values[same]
    changed = int(np.count_nonzero(values != channel.values))
    if not changed:
        return None, 0
    return Channel.make(channel.times, values, channel.modes, channel.handles, channel.extrapolation), changed


def _result(motion: Motion, new: Motion, chosen: Iterable[KeyRef], changed: int, what: str) -> EditResult:
    if not changed:
        return EditResult(motion, frozenset(chosen), f"{what}: nothing changed")
    return EditResult(new, frozenset(chosen), f"{what}: {_plural(changed)} changed", changed)


# -- Euler filter ------------------------------------------------------------------------------
def euler_filter(motion: Motion, selected: Iterable[KeyRef]) -> EditResult:
    """Remove Euler flips from the rotation channels of the objects with selected keys (see the
    module docstring): all the keys of their x, y and z channels.

    Returns
    -------
    EditResult
        The selection is kept when no key count changes (it never does).

    Raises
    ------
    EditError
        When nothing is selected.
    """
    chosen = _chosen(selected)
    refs = frozenset((k, i) for k, ids in chosen.items() for i in ids)
    objects = dict.fromkeys(obj for obj, _axis in chosen)
    replaced: dict[ChannelKey, Channel] = {}
    changed = 0
    for obj in objects:
        keys = [(obj, axis) for axis in AXES if (obj, axis) in motion.rotations]
        ranges = {key: np.arange(len(motion.rotations[key])) for key in keys}
        first = motion.rotations[keys[0]].times[ranges[keys[0]]]
        same = len(keys) == 3 and all(
            ranges[k].size == first.size and np.array_equal(motion.rotations[k].times[ranges[k]], first)
            for k in keys)
        if same and first.size >= 2:
            angles = np.stack([motion.rotations[k].values[ranges[k]] for k in keys], axis=1)
            order = motion.skeleton.object(obj).rotation_order
            out = continuous_euler_many(angles[:, None, :], [order])[:, 0, :]
            columns = {key: out[:, AXES.index(key[1])] for key in keys}
        else:
            columns = {}
            for key in keys:
                v = motion.rotations[key].values[ranges[key]]
                columns[key] = np.unwrap(v, period=360.0) if v.size >= 2 else v
        for key in keys:
            channel = motion.rotations[key]
            values = channel.values.copy()
            values[ranges[key]] = columns[key]
            filtered, count = _channel_with_values(channel, values)
            if filtered is not None:
                replaced[key] = filtered
                changed += count
    return _result(motion, with_rotations(motion, replaced), refs, changed, "Euler filter")


# -- smoothing ---------------------------------------------------------------------------------
def butterworth_coefficients(cutoff: float, rate: float) -> tuple[tuple[float, float, float],
                                                                  tuple[float, float, float]]:
    """A 2nd-order Butterworth low-pass biquad by the bilinear transform, prewarped at the
    cutoff: ``K = tan(pi * cutoff / rate)``, ``b = (K^2, 2 K^2, K^2) / D``,
    ``a = (1, 2 (K^2 - 1) / D, (1 - sqrt(2) K + K^2) / D)`` with ``D = 1 + sqrt(2) K + K^2``.

    Its gain is exactly 1 at 0 Hz and 0 at ``rate / 2`` (``b0 - b1 + b2 = 0``).

    Raises
    ------
    EditError
        When ``cutoff`` is not between 0 and ``rate / 2`` (exclusive) or ``rate`` is not positive.
    """
    if not (np.isfinite(rate) and rate > 0.0):
        raise EditError(f"a sample rate must be a positive number; {rate!r} is not taken")
    if not (np.isfinite(cutoff) and 0.0 < cutoff < rate / 2.0):
        raise EditError(f"the cutoff must be between 0 and {rate / 2.0:g} Hz (half the {rate:g} fps "
                        f"frame rate); {cutoff!r} is not taken")
    k = math.tan(math.pi * cutoff / rate)
    d = 1.0 + math.sqrt(2.0) * k + k * k
    b0 = k * k / d
    return (b0, 2.0 * b0, b0), (1.0, 2.0 * (k * k - 1.0) / d, (1.0 - math.sqrt(2.0) * k + k * k) / d)


def _impulse_response(b: tuple[float, float, float], a: tuple[float, float, float]) -> FloatArray:
    """The biquad's impulse response in closed form (its poles ``r e^{+-i theta}`` are complex
    for every Butterworth cutoff), cut where ``r^n`` falls below :data:`IMPULSE_CUT`."""
    r = math.sqrt(a[2])
    theta = math.acos(max(-1.0, min(1.0, -a[1] / (2.0 * r))))
    length = int(math.ceil(math.log(IMPULSE_CUT) / math.log(r))) + 3
    n = np.arange(length, dtype=np.float64)
    g = r**n * np.sin((n + 1.0) * theta) / math.sin(theta)  # 1 / (1 + a1 z^-1 + a2 z^-2)
    h = b[0] * g
    h[1:] += b[1] * g[:-1]
    h[2:] += b[2] * g[:-2]
    return h


def _causal(x: FloatArray, h: FloatArray) -> FloatArray:
    """The filter with impulse response ``h`` run forward over the last axis of ``x`` from its
    steady state at the first sample (as if the input had always been ``x[..., 0]``)."""
    n, m = x.shape[-1], h.size
    extended = np.concatenate([np.repeat(x[..., :1], m, axis=-1), x], axis=-1)
    size = next_fast_len(n + 2 * m)
    y = np.fft.irfft(np.fft.rfft(extended, size) * np.fft.rfft(h, size), size)
    out: FloatArray = y[..., m: m + n]
    return out


def butterworth_filtfilt(values: npt.ArrayLike, cutoff: float, rate: float) -> FloatArray:
    """Zero-phase Butterworth low-pass of the last axis (scipy's ``filtfilt`` of
    :func:`butterworth_coefficients`): the samples padded at each end by their odd reflection
    (``2 x[0] - x[k]``; ``max(9, rate / cutoff)`` samples, at most one fewer than there are),
    filtered forward from the steady state at the first sample, then backward the same way.

    Parameters
    ----------
    values
        ``(..., n)`` samples at ``rate`` per second (not modified).
    cutoff
        The -3 dB frequency of each pass (Hz), between 0 and ``rate / 2``.
    rate
        Samples per second (the motion's fps).

    Returns
    -------
    FloatArray
        ``(..., n)``: a constant passes exactly (to rounding), a signal at ``rate / 2`` is removed
        away from the ends.
    """
    b, a = butterworth_coefficients(cutoff, rate)
    x = np.asarray(values, dtype=np.float64)
    n = x.shape[-1]
    if n < 2:
        return x.copy()
    pad = min(n - 1, max(9, int(math.ceil(rate / cutoff))))
    head = 2.0 * x[..., :1] - x[..., pad:0:-1]
    tail = 2.0 * x[..., -1:] - x[..., -2:-pad - 2:-1]
    padded = np.concatenate([head, x, tail], axis=-1)
    h = _impulse_response(b, a)
    forward = _causal(padded, h)
    both = _causal(forward[..., ::-1], h)[..., ::-1]
    out: FloatArray = np.ascontiguousarray(both[..., pad: pad + n])
    return out


def smooth_gaussian(motion: Motion, selected: Iterable[KeyRef], sigma: float) -> EditResult:
    """Each selected key's value from its channel's curve smoothed by a Gaussian of standard
    deviation ``sigma`` frames (the curve sampled at whole frames, the ends repeated; see the
    module docstring).

    Raises
    ------
    EditError
        When ``sigma`` is not a positive number, or nothing is selected.
    """
    if not (np.isfinite(sigma) and sigma > 0.0):
        raise EditError(f"sigma must be a positive number of frames; {sigma!r} is not taken")
    return FilterPlan(motion, selected).gaussian(sigma)


def smooth_butterworth(motion: Motion, selected: Iterable[KeyRef], cutoff: float) -> EditResult:
    """Each selected key's value from its channel's curve low-passed at ``cutoff`` Hz
    (:func:`butterworth_filtfilt` at the motion's fps over whole-frame samples).

    Raises
    ------
    EditError
        When ``cutoff`` is not between 0 and half the motion's fps, or nothing is selected.
    """
    butterworth_coefficients(cutoff, motion.fps)  # the one clear error, before any work
    return FilterPlan(motion, selected).butterworth(cutoff)


# -- fewer keys --------------------------------------------------------------------------------
def _tolerance(tolerance: float) -> float:
    if not (np.isfinite(tolerance) and tolerance >= 0.0):
        raise EditError(f"a tolerance must be a number of degrees, 0 or more; {tolerance!r} is not taken")
    return float(tolerance)


def _subset(channel: Channel, keep: np.ndarray) -> Channel:
    if channel.modes is None and channel.handles is None:
        # Some keys of a valid channel are one: frozen copies, without Channel.make's checks.
        times, values = channel.times[keep], channel.values[keep]
        times.setflags(write=False)
        values.setflags(write=False)
        return Channel(times, values, None, None, channel.extrapolation)
    modes = None if channel.modes is None else channel.modes[keep]
    handles = None if channel.handles is None else channel.handles[keep]
    return Channel.make(channel.times[keep], channel.values[keep], modes, handles, channel.extrapolation)


def decimate_keys(motion: Motion, selected: Iterable[KeyRef], tolerance: float) -> EditResult:
    """As few of the selected keys kept as a greedy removal finds (see the module docstring) such that
    each channel's curve stays within ``tolerance`` degrees of the original at every sample;
    unselected keys and each channel's first and last key stay.

    Returns
    -------
    EditResult
        The selection is the selected keys that stayed (renumbered).

    Raises
    ------
    EditError
        When ``tolerance`` is negative or not a number, or nothing is selected.
    """
    _tolerance(tolerance)
    return FilterPlan(motion, selected).decimate(tolerance)


def clean_keys(motion: Motion, selected: Iterable[KeyRef], tolerance: float) -> EditResult:
    """The selected keys that are redundant within ``tolerance`` degrees removed (Blender's Clean
    Keys, each removal verified; see the module docstring).

    Returns
    -------
    EditResult
        The selection is the selected keys that stayed (renumbered).

    Raises
    ------
    EditError
        When ``tolerance`` is negative or not a number, or nothing is selected.
    """
    _tolerance(tolerance)
    return FilterPlan(motion, selected).clean(tolerance)


# -- one plan per gesture ----------------------------------------------------------------------
class FilterPlan:
    """The filters of one selection of one motion, planned once: a filter dialog's preview
    steps differ only in the parameter, so what does not depend on it (the selection grouped
    by channel, the curves sampled at whole frames for smoothing; the packed keys, the sample
    grid and the original curve on it for decimate and clean) is computed on first use and
    kept. Decimate and clean evaluate each trial removal from the three kept keys either side
    of it alone (:mod:`engine.edits.local_removal`) and keep each step's result by filter and
    tolerance (:data:`RESULTS_KEPT`), so a tolerance previewed again is answered without a
    search. Every method returns what the module's function of
    the same filter returns for the plan's motion and selection, bit for bit
    (:func:`smooth_gaussian` is ``FilterPlan(motion, selected).gaussian(sigma)``).

    The plan holds the motion and the selection it was made with (immutable): it never goes
    stale; a new motion or selection needs a new plan.

    Raises
    ------
    EditError
        When nothing is selected.
    """

    def __init__(self, motion: Motion, selected: Iterable[KeyRef]) -> None:
        self.motion = motion
        self.chosen = _grouped(selected)
        self._sampled: list[tuple[ChannelKey, Channel, IntArray, FloatArray, FloatArray]] | None = None
        self._packed: _Packed | None = None

    @cached_property
    def selection(self) -> frozenset[KeyRef]:
        """The selected references as :func:`engine.edits.selection.by_channel` normalises them
        (int indices; built on first use)."""
        return frozenset(chain.from_iterable(zip(repeat(k), ids) for k, ids in self.chosen.items()))

    # -- smoothing -----------------------------------------------------------------------
    def gaussian(self, sigma: float) -> EditResult:
        """:func:`smooth_gaussian` (the same checks and errors)."""
        if not (np.isfinite(sigma) and sigma > 0.0):
            raise EditError(f"sigma must be a positive number of frames; {sigma!r} is not taken")
        return self._smooth(f"Gaussian smooth (sigma {sigma:g} frames)",
                            lambda curve: gaussian_filter1d(curve, float(sigma)))

    def butterworth(self, cutoff: float) -> EditResult:
        """:func:`smooth_butterworth` (the same checks and errors)."""
        fps = self.motion.fps
        butterworth_coefficients(cutoff, fps)  # the one clear error, before any work
        return self._smooth(f"Butterworth smooth ({cutoff:g} Hz)",
                            lambda curve: butterworth_filtfilt(curve, float(cutoff), fps))

    def _curves(self) -> list[tuple[ChannelKey, Channel, IntArray, FloatArray, FloatArray]]:
        """Per channel of two keys or more: key, channel, selected indices, whole frames over its
        keys and its curve there (once per plan)."""
        if self._sampled is None:
            spans: dict[tuple[int, int], list[ChannelKey]] = {}
            for key in self.chosen:
                t = self.motion.rotations[key].times
                if t.size >= 2:
                    spans.setdefault((math.floor(float(t[0])), math.ceil(float(t[-1]))), []).append(key)
            curves: dict[ChannelKey, tuple[FloatArray, FloatArray]] = {}
            for (first, last), keys in spans.items():
                # Channels over the same frames evaluated at once (each row as Channel.evaluate).
                frames = np.arange(first, last + 1, dtype=np.float64)
                rows = PackedCurves.from_channels([self.motion.rotations[k] for k in keys]).evaluate(
                    frames, self.motion.interpolant)
                rows.setflags(write=False)
                curves.update((k, (frames, row)) for k, row in zip(keys, rows, strict=True))
            self._sampled = [(key, self.motion.rotations[key], np.asarray(indices, dtype=np.intp),
                              *curves[key])
                             for key, indices in self.chosen.items() if key in curves]
        return self._sampled

    def _smooth(self, what: str, smooth: Callable[[FloatArray], FloatArray]) -> EditResult:
        replaced: dict[ChannelKey, Channel] = {}
        changed = 0
        sampled = self._curves()
        # Channels over the same frames are filtered as the rows of one array (the same bits
        # per row: every filter here works along the last axis).
        rows: dict[tuple[float, int], list[int]] = {}
        for i, (_key, _channel, _indices, frames, _curve) in enumerate(sampled):
            rows.setdefault((float(frames[0]), frames.size), []).append(i)
        smoothed: dict[int, FloatArray] = {}
        for members in rows.values():
            out = smooth(np.stack([sampled[i][4] for i in members]))
            smoothed.update(zip(members, out, strict=True))
        for i, (key, channel, indices, frames, _curve) in enumerate(sampled):
            values = channel.values.copy()
            values[indices] = np.interp(channel.times[indices], frames, smoothed[i])
            new, count = _channel_with_values(channel, values)
            if new is not None:
                replaced[key] = new
                changed += count
        return _result(self.motion, with_rotations(self.motion, replaced), self.selection, changed, what)

    # -- fewer keys ----------------------------------------------------------------------
    def decimate(self, tolerance: float) -> EditResult:
        """:func:`decimate_keys` (the same checks and errors)."""
        tol = _tolerance(tolerance)
        return self._drop(self._keeps(tol, flat_only=False), f"Decimate ({tol:g} degrees)")

    def clean(self, tolerance: float) -> EditResult:
        """:func:`clean_keys` (the same checks and errors)."""
        tol = _tolerance(tolerance)
        return self._drop(self._keeps(tol, flat_only=True), f"Clean ({tol:g} degrees)")

    def _keeps(self, tolerance: float, flat_only: bool) -> npt.NDArray[np.bool_]:
        if self._packed is None:
            self._packed = _Packed(self.motion, self.chosen)
        return self._packed.removed_in_batches(tolerance, flat_only)

    def _drop(self, keep: npt.NDArray[np.bool_], what: str) -> EditResult:
        packed = self._packed
        assert packed is not None
        gone = np.flatnonzero(np.add.reduceat(~keep, packed.offsets[:-1]))  # channels with keys removed
        if gone.size == 0:
            return EditResult(self.motion, self.selection, f"{what}: no key removed")
        keys = list(self.chosen)
        replaced = {keys[c]: _subset(self.motion.rotations[keys[c]],
                                     keep[packed.offsets[c]: packed.offsets[c + 1]]) for c in gone.tolist()}
        # The selected keys that stay, renumbered within their channels (every channel at once).
        chosen = packed.chosen
        stay = chosen[keep[chosen]]
        done = np.cumsum(keep)
        owner = packed.channel_of[stay]
        renumbered: IntArray = done[stay] - done[packed.offsets[:-1]][owner]
        selection: frozenset[KeyRef] = frozenset(zip([keys[c] for c in owner.tolist()], renumbered.tolist(),
                                                     strict=True))
        removed = int(keep.size - done[-1])
        return EditResult(with_rotations(self.motion, replaced), selection,
                          f"{what}: {_plural(removed)} removed", removed)


def _offsets(channel_of: IntArray, count: int) -> IntArray:
    """Packed offsets of keys numbered by channel (in channel order; channels without keys left out)."""
    counts = np.bincount(channel_of, minlength=count)
    counts = counts[counts > 0]
    offsets = np.zeros(counts.size + 1, dtype=np.intp)
    np.cumsum(counts, out=offsets[1:])
    return offsets


def _around(k: IntArray, before: IntArray, after: IntArray) -> IntArray:
    """Each removal's six trial keys (flat indices, ``(6, k.size)``, a column each): the three
    kept keys before key ``k`` and the three after (``before`` and ``after``: the kept keys'
    links, each end linked to itself, so a missing neighbour repeats the channel's end; after a
    channel's last key, its new last, the key before). What a removal's error depends on."""
    rows = np.empty((6, k.size), dtype=np.intp)
    a = np.take(before, k, out=rows[2])
    b = np.take(before, a, out=rows[1])
    np.take(before, b, out=rows[0])
    x = np.take(after, k, out=rows[3])
    last_key = x == k  # (clean) the channel's last key: ``a`` is the trial's last
    if last_key.any():
        x[last_key] = a[last_key]
        y = np.take(after, x, out=rows[4])
        y[last_key] = a[last_key]
        z = np.take(after, y, out=rows[5])
        z[last_key] = a[last_key]
    else:
        y = np.take(after, x, out=rows[4])
        np.take(after, y, out=rows[5])
    return rows


#: Trial neighbourhoods remembered per key for decimate's and clean's removal errors.
MEMO_SLOTS = 4
#: Errors are remembered when the channels have this many samples per key or more: a long
#: window's evaluation costs more than looking its error up (with keys every few frames, the
#: lookups cost more than the evaluations they save).
MEMO_SAMPLES_PER_KEY = 10
_BIAS = 1 << 20
#: A neighbourhood (three keys' distances from the removed key, 21 bits each) as one word.
_WORDS = np.array([1 << 42, 1 << 21, 1], dtype=np.int64)

#: Decimate/clean results a plan keeps (by filter and tolerance), the oldest dropped first.
RESULTS_KEPT = 64


class _Packed:
    """Decimate's and clean's setup for the chosen channels (all keys in flat arrays, the
    shared sample grid, the original curves on it and on each channel's own samples), the greedy
    removal over it and the results of the steps run (by filter and tolerance)."""

    def __init__(self, motion: Motion, chosen: dict[ChannelKey, list[int]]) -> None:
        channels = [motion.rotations[key] for key in chosen]
        self.interpolant: Interpolant = motion.interpolant
        count = len(channels)
        lengths = np.array([len(c) for c in channels], dtype=np.intp)
        self.offsets = np.zeros(count + 1, dtype=np.intp)
        np.cumsum(lengths, out=self.offsets[1:])
        self.channel_of = np.repeat(np.arange(count), lengths)
        self.times = np.concatenate([c.times for c in channels])
        self.values = np.concatenate([c.values for c in channels])
        self.has_modes = np.array([c.modes is not None for c in channels])
        self.has_handles = np.array([c.handles is not None for c in channels])
        # Channels whose removals are evaluated locally (engine.edits.local_removal).
        self.local = np.array([not c.has_bezier() and c.extrapolation == NO_EXTRAPOLATION for c in channels])
        self.modes = np.concatenate([c.mode_codes() for c in channels]) if self.has_modes.any() else None
        self.handles = np.concatenate([c.handle_rows() for c in channels]) if self.has_handles.any() else None
        self.extrapolation = np.array([c.extrapolation for c in channels], dtype=np.int8).reshape(-1, 2)
        self.selectable = np.zeros(self.times.size, dtype=bool)
        for c, indices in enumerate(chosen.values()):
            self.selectable[self.offsets[c] + np.asarray(indices, dtype=np.intp)] = True
        self.chosen = np.flatnonzero(self.selectable)  # the selected keys (flat, in channel order)
        self.selectable[self.offsets[:-1]] = False  # a channel's first key stays (its range starts there)
        # Channels keyed at the same times (a capture's usual case) share their samples.
        shared: dict[bytes, FloatArray] = {}
        own: list[FloatArray] = []
        for channel in channels:
            key = channel.times.tobytes()
            if key not in shared:
                shared[key] = sample_times(channel)
            own.append(shared[key])
        self.grid: FloatArray = (next(iter(shared.values())) if len(shared) == 1
                                 else np.unique(np.concatenate(own)))
        self.columns = np.searchsorted(self.grid, self.times)  # each key's grid column (keys are samples)
        # Where each channel has a sample on the shared grid (None: every channel everywhere).
        self.sampled: npt.NDArray[np.bool_] | None = None
        if any(q.size != self.grid.size for q in own):
            self.sampled = np.zeros((count, self.grid.size), dtype=bool)
            for c, q in enumerate(own):
                self.sampled[c, np.searchsorted(self.grid, q)] = True
        self.target = PackedCurves.from_channels(channels).evaluate(self.grid, self.interpolant)
        # Each channel's own samples, flat (for the local removal errors, engine.edits.local_removal).
        sizes = np.array([q.size for q in own], dtype=np.intp)
        starts = np.zeros(count + 1, dtype=np.intp)
        np.cumsum(sizes, out=starts[1:])
        if self.sampled is None:  # every channel on the whole grid
            target, at = self.target.reshape(-1), self.columns + self.channel_of * self.grid.size
        else:
            target = np.concatenate([self.target[c, np.searchsorted(self.grid, q)]
                                     for c, q in enumerate(own)])
            at = np.concatenate([starts[c] + np.searchsorted(q, c_.times) for c, (q, c_) in
                                 enumerate(zip(own, channels, strict=True))])
        self.samples = Samples.make(
            self.times, self.values,
            None if self.modes is None else effective_modes(self.modes, self.interpolant),
            self.interpolant == "linear", np.concatenate(own), target, at, starts[1:][self.channel_of])
        # The kept keys' links (each channel's ends linked to themselves).
        self.before = np.arange(-1, self.times.size - 1)
        self.before[self.offsets[:-1]] = self.offsets[:-1]
        self.after = np.arange(1, self.times.size + 1)
        self.after[self.offsets[1:] - 1] = self.offsets[1:] - 1
        # The first batch's removal errors (see _opening_errors; None: not evaluated yet) and the
        # keep masks of the steps run (see _removed_locally), by (flat_only, tolerance).
        self.opening: FloatArray | None = None
        # Removal errors by key and trial neighbourhood (see _removable); no row matches -1.
        # (Rows as two words of 21-bit distances: with 2**20 keys or more, not remembered.)
        n = self.times.size
        self._memo_on = n < _BIAS and self.samples.query.size >= MEMO_SAMPLES_PER_KEY * n
        self._memo_used = False  # whether a step stored errors (the first looks none up)
        self._memo_low = np.full((n, MEMO_SLOTS), -1, dtype=np.int64)
        self._memo_high = np.full((n, MEMO_SLOTS), -1, dtype=np.int64)
        self._memo_bound = np.zeros((n, MEMO_SLOTS))
        self._memo_exact = np.zeros((n, MEMO_SLOTS), dtype=bool)
        self._memo_next = np.zeros(n, dtype=np.intp)
        rank = np.arange(self.times.size) - self.offsets[:-1][self.channel_of]
        self._opening_all = np.flatnonzero(self.selectable & ((rank & 3) == 0))  # (see _opening_keys)
        self.results: dict[tuple[bool, float], npt.NDArray[np.bool_]] = {}

    def _curves(self, keep: npt.NDArray[np.bool_], rows: IntArray, query: FloatArray) -> FloatArray:
        """Channels ``rows``' curves with only their ``keep`` keys at ``query`` (as
        ``PackedCurves.from_channels`` of such channels evaluates them)."""
        mine = keep & np.isin(self.channel_of, rows)
        counts = np.bincount(self.channel_of[mine], minlength=self.offsets.size - 1)[rows]
        offsets = np.zeros(rows.size + 1, dtype=np.intp)
        np.cumsum(counts, out=offsets[1:])
        modes = self.modes[mine] if self.modes is not None and self.has_modes[rows].any() else None
        handles = self.handles[mine] if self.handles is not None and self.has_handles[rows].any() else None
        ext = self.extrapolation[rows]
        packed = PackedCurves(self.times[mine], self.values[mine], offsets, modes, handles,
                              ext if ext.any() else None)
        return packed.evaluate(query, self.interpolant)

    def _removed_locally(self, tolerance: float, flat_only: bool) -> npt.NDArray[np.bool_]:
        """:meth:`removed_in_batches` when every channel is ``local``: the same batches and
        decisions, the kept keys as a doubly linked list (each end linked to itself) so that a
        removal's six neighbours are a few gathers, and each batch's removal errors from those
        neighbours alone (:func:`engine.edits.local_removal.removal_errors`). The result is
        kept per filter and tolerance (:data:`RESULTS_KEPT`; a read-only mask): a tolerance
        previewed again is not searched again (the plan's motion and selection never change)."""
        tolerance = float(tolerance)
        cached = self.results.get((flat_only, tolerance))
        if cached is not None:
            return cached
        keep = np.ones(self.times.size, dtype=bool)
        removable = self.selectable.copy()
        if not flat_only:
            removable[self.offsets[1:] - 1] = False
        before, after = self.before.copy(), self.after.copy()
        v, first, owner = self.values, self.offsets[:-1], self.channel_of
        removed, opening = True, True
        while removed:
            removed = False
            for offset in range(4):
                if opening:  # the first batch: the keys' own neighbourhoods, whatever the tolerance
                    opening = False
                    k = self._opening_keys(flat_only, tolerance)
                    if k.size:
                        removable[k] = False
                        gone = k[self._opening_errors()[k] <= tolerance]
                        if gone.size:
                            removed = True
                            keep[gone] = False
                            prev, nxt = before[gone], after[gone]
                            after[prev] = np.where(nxt == gone, prev, nxt)
                            before[nxt] = prev
                    continue
                done = np.cumsum(keep)
                rank = done - done[first][owner]
                rank &= 3
                k = np.flatnonzero(removable & (rank == offset))
                if flat_only and k.size:
                    here = v[k]
                    flat = np.abs(here - v[before[k]]) <= tolerance
                    flat &= np.abs(here - v[after[k]]) <= tolerance
                    k = k[flat]
                if k.size == 0:
                    continue
                removable[k] = False  # gone, or needed once: it stays (no second try)
                ok = self._removable(k, _around(k, before, after), tolerance)
                gone = k[ok]
                if gone.size == 0:
                    continue
                removed = True
                keep[gone] = False
                prev, nxt = before[gone], after[gone]
                after[prev] = np.where(nxt == gone, prev, nxt)  # a channel's last key: prev is last now
                before[nxt] = prev
        keep.setflags(write=False)
        self._memo_used = self._memo_on
        if len(self.results) >= RESULTS_KEPT:
            del self.results[next(iter(self.results))]
        self.results[(flat_only, tolerance)] = keep
        return keep

    def _removable(self, k: IntArray, rows: IntArray, tolerance: float) -> npt.NDArray[np.bool_]:
        """Whether each removal of a batch (keys ``k``, their :func:`_around` ``rows``) keeps its
        curve within ``tolerance``: from the errors remembered by key and neighbourhood (the
        rows: all an error depends on; :data:`MEMO_SLOTS` per key, the oldest replaced), the
        others evaluated (:func:`engine.edits.local_removal.removal_errors`) and remembered: the
        largest error when the windows were evaluated, else a lower bound (the own sample's)."""
        if not self._memo_on:
            direct: npt.NDArray[np.bool_] = removal_errors(self.samples, k, rows, tolerance)[1] <= tolerance
            return direct
        offsets = rows - k + _BIAS
        low, high = _WORDS @ offsets[:3], _WORDS @ offsets[3:]
        if not self._memo_used:  # the plan's first step: nothing to look up (a key is tried once)
            match = np.zeros((k.size, MEMO_SLOTS), dtype=bool)
        else:
            match = self._memo_low[k] == low[:, None]
            match &= self._memo_high[k] == high[:, None]
        slot = np.argmax(match, axis=1)
        hit = match[np.arange(k.size), slot]
        bound = self._memo_bound[k, slot]
        exact = self._memo_exact[k, slot] & hit
        ok: npt.NDArray[np.bool_] = exact & (bound <= tolerance)
        need = np.flatnonzero(~ok & ~(hit & ((exact & ~(bound <= tolerance)) | (tolerance < bound))))
        if need.size == 0:
            return ok
        kk = k[need]
        own, full = removal_errors(self.samples, kk, rows[:, need], tolerance)
        fresh = ~hit[need]
        at = np.where(fresh, self._memo_next[kk], slot[need])
        self._memo_next[kk[fresh]] = (self._memo_next[kk[fresh]] + 1) % MEMO_SLOTS
        evaluated = own <= tolerance  # full is the windows' largest error (or a NaN in them)
        self._memo_low[kk, at] = low[need]
        self._memo_high[kk, at] = high[need]
        self._memo_bound[kk, at] = np.where(evaluated, full, own)
        self._memo_exact[kk, at] = evaluated
        ok[need] = full <= tolerance
        return ok

    def _opening_keys(self, flat_only: bool, tolerance: float) -> IntArray:
        """The first batch's keys: every fourth key of each channel from its first (rank 0 mod 4
        with every key kept), selected, not a first key (nor a last one unless ``flat_only``;
        then only those within ``tolerance`` of both neighbours' values)."""
        k = self._opening_all
        if not flat_only:
            out: IntArray = k[self.after[k] != k]
            return out
        v = self.values
        flat = np.abs(v[k] - v[self.before[k]]) <= tolerance
        flat &= np.abs(v[k] - v[self.after[k]]) <= tolerance
        kept: IntArray = k[flat]
        return kept

    def _opening_errors(self) -> FloatArray:
        """Per key (flat; NaN where not evaluated), the largest difference from the original
        when the first batch removes it: every fourth key of each channel with all the other
        keys kept (its own neighbourhood, the same at every step and for both filters), every
        such selected key evaluated once per plan, whole windows (no tolerance)."""
        if self.opening is None:
            k = self._opening_all
            errors = np.full(self.times.size, np.nan)
            if k.size:
                errors[k] = removal_errors(self.samples, k, _around(k, self.before, self.after), math.inf)[1]
            errors.setflags(write=False)
            self.opening = errors
        return self.opening

    def _whole_pieces(self, trial: npt.NDArray[np.bool_], tried: IntArray, owner: IntArray, lo: IntArray,
                      hi: IntArray, tolerance: float) -> tuple[FloatArray, FloatArray]:
        """Per removal of key ``tried`` (flat index; of channel ``owner``): the difference between
        the ``trial`` keys' curve and the original at the removed key's own frame, and the
        largest at the channel's samples in grid columns ``[lo, hi)`` (a window holding that
        frame), NaN where the first is over ``tolerance`` already (not evaluated).

        The curves are evaluated at those samples alone: the trial's pieces as
        :meth:`PackedCurves.evaluate` computes them (``piece_coefficients``, the same bits),
        each sample on the piece of its channel's last key at or before it, Horner's rule in
        the same order. For channels without Bézier intervals or extrapolation (``local``; the
        caller's obligation).
        """
        count = self.offsets.size - 1
        curves = PackedCurves(self.times[trial], self.values[trial], _offsets(self.channel_of[trial], count),
                              None if self.modes is None else self.modes[trial])
        pieces = piece_coefficients(curves, self.interpolant)
        at = self.channel_of[trial] * self.grid.size + self.columns[trial]
        # First each removed key's own frame: most keys that must stay fail there.
        worst = self._sample_errors(curves.times, pieces, at, owner, self.columns[tried])
        full = np.full(tried.size, np.nan)
        rest = np.flatnonzero(worst <= tolerance)
        if rest.size == 0:
            return worst, full
        # The others' whole windows (grid columns), flat and in order: windows in order, columns
        # in order within each.
        lo, hi, owner = lo[rest], hi[rest], owner[rest]
        lengths = np.maximum(hi - lo, 0)
        window = np.repeat(np.arange(rest.size), lengths)
        column = np.arange(window.size) - np.repeat(np.cumsum(lengths) - lengths - lo, lengths)
        if self.sampled is not None:
            own = self.sampled[owner[window], column]
            window, column = window[own], column[own]
        err = self._sample_errors(curves.times, pieces, at, owner[window], column)
        counts = np.bincount(window, minlength=rest.size)
        has = counts > 0
        full[rest] = worst[rest]
        if has.any():
            full[rest[has]] = np.maximum.reduceat(err, (np.cumsum(counts) - counts)[has])
        return worst, full

    def _sample_errors(self, times: FloatArray, pieces: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
                at: IntArray, channel: IntArray, column: IntArray) -> FloatArray:
        """``|trial - original|`` at grid column ``column`` of channel ``channel`` (pairs in order:
        channel by channel, columns increasing), the trial's keys at flat grid positions ``at``
        (``channel * grid size + column``, increasing), their ``times`` and ``pieces``."""
        # A sample's piece: its channel's last key at or before it. Keys are samples, so on the
        # grid: a key's piece starts at the first sample not before it, and counting the starts
        # numbers the pieces.
        flat = channel * self.grid.size + column
        starts = np.searchsorted(flat, at)
        g = np.cumsum(np.bincount(starts, minlength=flat.size + 1)[:-1]) - 1
        c0, c1, c2, c3 = pieces
        u = self.grid[column] - times[g]
        value = ((c3[g] * u + c2[g]) * u + c1[g]) * u + c0[g]
        err: FloatArray = np.abs(value - self.target.reshape(-1)[flat])
        return err

    def removed_in_batches(self, tolerance: float, flat_only: bool) -> npt.NDArray[np.bool_]:
        """The keep mask (flat) after removing the selected keys bottom-up while every curve stays
        within ``tolerance`` of the original at each of its samples, in batches.

        A batch tries every fourth kept key of every channel at once (one evaluation of the
        channels' curves) and keeps out those whose removal stayed within the tolerance between
        the kept keys two either side: the only samples a removal can change (PCHIP slopes,
        their end rule and automatic handles read the neighbours; four kept keys apart, two
        removals never change the same piece). Batches run at offsets 0..3 until a round removes
        nothing; a key needed once stays. ``flat_only``: only keys within ``tolerance`` of their
        kept neighbours' values are tried (Blender's Clean Keys); otherwise a channel's last key
        stays too. Every channel at once, in flat arrays (the rule of the per-channel loop this
        replaced, the same keys removed).
        """
        if self.local.all():
            return self._removed_locally(tolerance, flat_only)
        grid_size = self.grid.size
        keep = np.ones(self.times.size, dtype=bool)
        removable = self.selectable.copy()
        if not flat_only:
            removable[self.offsets[1:] - 1] = False
        v, t = self.values, self.times
        count = self.offsets.size - 1
        while True:
            removed = False
            for offset in range(4):
                kept = np.flatnonzero(keep)
                owner = self.channel_of[kept]
                sizes = np.bincount(owner, minlength=count)
                first = np.zeros(count, dtype=np.intp)
                np.cumsum(sizes[:-1], out=first[1:])
                rank = np.arange(kept.size) - first[owner]
                j = np.flatnonzero((rank % 4 == offset) & removable[kept])  # into kept
                if flat_only and j.size:
                    here = v[kept[j]]
                    before = v[kept[j - 1]]
                    after = v[kept[np.where(rank[j] + 1 <= sizes[owner[j]] - 1, j + 1, j)]]
                    j = j[(np.abs(here - before) <= tolerance) & (np.abs(here - after) <= tolerance)]
                if j.size == 0:
                    continue
                rows = np.unique(owner[j])
                r, size = rank[j], sizes[owner[j]]
                # Each removal's samples: from the kept key two before to the one two after, that
                # one excluded (a kept key is on both curves: no error there), to the end after a
                # channel's last keys; disjoint, so one reduceat finds every maximum.
                lo = np.searchsorted(self.grid, t[kept[j - np.minimum(r, 2)]], side="left")
                to_end = r + 2 > size - 1
                hi = np.searchsorted(self.grid, t[kept[np.where(to_end, j, j + 2)]], side="left")
                hi[to_end] = grid_size
                trial = keep.copy()
                trial[kept[j]] = False
                if self.local[rows].all():
                    if rows.size < count:  # only the tried channels' keys
                        trial &= np.isin(self.channel_of, rows)
                    own, full = self._whole_pieces(trial, kept[j], owner[j], lo, hi, tolerance)
                    worst = np.where(own <= tolerance, full, own)
                else:  # Bézier intervals or extrapolation: the whole curves on the whole grid
                    curves = self._curves(trial, rows, self.grid)
                    err = np.abs(curves - self.target[rows])
                    if self.sampled is not None:
                        err = np.where(self.sampled[rows], err, 0.0)
                    flat = np.append(err.reshape(-1), 0.0)
                    base = np.searchsorted(rows, owner[j]) * grid_size
                    bounds = np.stack([base + lo, base + hi], axis=1).reshape(-1)
                    worst = np.maximum.reduceat(flat, bounds)[0::2]
                ok = (worst <= tolerance) | (hi <= lo)
                keep[kept[j[ok]]] = False
                removable[kept[j[~ok]]] = False  # needed once, it stays (no second try)
                removed |= bool(ok.any())
            if not removed:
                return keep


__all__ = ["IMPULSE_CUT", "FilterPlan", "butterworth_coefficients", "butterworth_filtfilt", "clean_keys",
           "decimate_keys", "euler_filter", "max_deviation", "sample_times", "smooth_butterworth",
           "smooth_gaussian"]
