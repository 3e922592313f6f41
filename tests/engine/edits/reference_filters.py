"""The rule as it was before it was planned and flattened (the reference for
tests/engine/edits/test_planned_rules.py; not used by the studio).

Curve tools on the selected keys: Euler filter, Gaussian and Butterworth smoothing,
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
from collections.abc import Callable, Iterable

import numpy as np
import numpy.typing as npt

from engine.capture.euler import continuous_euler_many
from engine.edits.keys import EditResult
from engine.edits.selection import KeyRef
from engine.errors import EditError
from engine.model.curves import Channel, Interpolant, PackedCurves
from engine.model.motion import ChannelKey, Motion
from engine.model.skeleton import AXES
from engine.signal import gaussian_filter1d, next_fast_len
from engine.types import FloatArray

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


def _with_values(motion: Motion, key: ChannelKey, channel: Channel, values: FloatArray) -> tuple[Motion, int]:
    # Equal up to rounding is unchanged (a triple re-expressed as itself, a flat curve filtered).
    same = np.abs(values - channel.values) <= ROUNDING * (1.0 + np.abs(channel.values))
    values[same] = channel.values[same]
    changed = int(np.count_nonzero(values != channel.values))
    if not changed:
        return motion, 0
    return motion.with_channel(key[0], key[1], Channel.make(channel.times, values, channel.modes,
                                                            channel.handles, channel.extrapolation)), changed


def _result(motion: Motion, new: Motion, chosen: Iterable[KeyRef], changed: int, what: str) -> EditResult:
    if not changed:
        return EditResult(motion, frozenset(chosen), f"{what}: nothing changed")
    return EditResult(new, frozenset(chosen), f"{what}: {_plural(changed)} changed", changed)



def by_channel(selected: Iterable[KeyRef]) -> dict[ChannelKey, list[int]]:
    """engine.edits.selection.by_channel as it was (sorting every reference)."""
    out: dict[ChannelKey, list[int]] = {}
    for key, index in sorted(selected):
        out.setdefault(key, []).append(int(index))
    return out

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
    new = motion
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
            channel = new.rotations[key]
            values = channel.values.copy()
            values[ranges[key]] = columns[key]
            new, count = _with_values(new, key, channel, values)
            changed += count
    return _result(motion, new, refs, changed, "Euler filter")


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


def _smooth(motion: Motion, selected: Iterable[KeyRef], what: str,
            smooth: Callable[[FloatArray], FloatArray]) -> EditResult:
    chosen = _chosen(selected)
    refs = frozenset((k, i) for k, ids in chosen.items() for i in ids)
    new = motion
    changed = 0
    for key, indices in chosen.items():
        channel = motion.rotations[key]
        if len(channel) < 2:
            continue
        t = channel.times
        frames = np.arange(math.floor(float(t[0])), math.ceil(float(t[-1])) + 1, dtype=np.float64)
        curve = channel.evaluate(frames, motion.interpolant)
        smoothed = smooth(curve)
        values = channel.values.copy()
        values[indices] = np.interp(t[indices], frames, smoothed)
        new, count = _with_values(new, key, channel, values)
        changed += count
    return _result(motion, new, refs, changed, what)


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
    return _smooth(motion, selected, f"Gaussian smooth (sigma {sigma:g} frames)",
                   lambda curve: gaussian_filter1d(curve, float(sigma)))


def smooth_butterworth(motion: Motion, selected: Iterable[KeyRef], cutoff: float) -> EditResult:
    """Each selected key's value from its channel's curve low-passed at ``cutoff`` Hz
    (:func:`butterworth_filtfilt` at the motion's fps over whole-frame samples).

    Raises
    ------
    EditError
        When ``cutoff`` is not between 0 and half the motion's fps, or nothing is selected.
    """
    butterworth_coefficients(cutoff, motion.fps)  # the one clear error, before any work
    return _smooth(motion, selected, f"Butterworth smooth ({cutoff:g} Hz)",
                   lambda curve: butterworth_filtfilt(curve, float(cutoff), motion.fps))


# -- fewer keys --------------------------------------------------------------------------------
def _tolerance(tolerance: float) -> float:
    if not (np.isfinite(tolerance) and tolerance >= 0.0):
        raise EditError(f"a tolerance must be a number of degrees, 0 or more; {tolerance!r} is not taken")
    return float(tolerance)


def _subset(channel: Channel, keep: np.ndarray) -> Channel:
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
    tol = _tolerance(tolerance)
    chosen = _chosen(selected)
    return _drop(motion, chosen, _masks(chosen, motion, tol, flat_only=False), f"Decimate ({tol:g} degrees)")


def _removed_in_batches(channels: list[Channel], removables: list[np.ndarray], tolerance: float,
                        interpolant: Interpolant, flat_only: bool) -> list[np.ndarray]:
    """Each channel's keep mask after removing its ``removable`` keys bottom-up while its curve
    stays within ``tolerance`` of the original at every sample, in batches.

    A batch tries every fourth kept key of every channel at once (one evaluation of all the
    channels' curves) and keeps out those whose removal stayed within the tolerance between the
    kept keys two either side: the only samples a removal can change (PCHIP slopes, their end
    rule and automatic handles read the neighbours; four kept keys apart, two removals never
    change the same piece). Batches run at offsets 0..3 until a round removes nothing; a key
    needed once stays. ``flat_only``: only keys within ``tolerance`` of their kept neighbours'
    values are tried (Blender's Clean Keys); otherwise a channel's last key stays too.
    """
    times = [c.times for c in channels]
    values = [c.values for c in channels]
    samples = [sample_times(c) for c in channels]
    grid: FloatArray = np.unique(np.concatenate(samples))
    at = [np.searchsorted(grid, q) for q in samples]  # each channel's samples on the shared grid
    target = PackedCurves.from_channels(channels).evaluate(grid, interpolant)
    keeps = [np.ones(len(c), dtype=bool) for c in channels]
    removables = [r.copy() for r in removables]
    for r in removables:
        r[0] = False  # a channel's first key stays (its range starts there)
        if not flat_only:
            r[-1] = False
    while True:
        removed = False
        for offset in range(4):
            tried: list[tuple[int, np.ndarray, np.ndarray]] = []  # (channel, kept, positions)
            trials: list[Channel] = []
            for c, (keep, removable) in enumerate(zip(keeps, removables, strict=True)):
                kept = np.flatnonzero(keep)
                positions = np.arange(offset, kept.size, 4)
                positions = positions[removable[kept[positions]]]
                if flat_only and positions.size:
                    v = values[c]
                    here = v[kept[positions]]
                    before = v[kept[positions - 1]]
                    after = v[kept[np.minimum(positions + 1, kept.size - 1)]]
                    positions = positions[(np.abs(here - before) <= tolerance)
                                          & (np.abs(here - after) <= tolerance)]
                if positions.size == 0:
                    continue
                trial = keep.copy()
                trial[kept[positions]] = False
                ch = channels[c]
                trials.append(Channel(times[c][trial], values[c][trial],
                                      None if ch.modes is None else ch.modes[trial],
                                      None if ch.handles is None else ch.handles[trial], ch.extrapolation))
                tried.append((c, kept, positions))
            if not trials:
                continue
            curves = PackedCurves.from_channels(trials).evaluate(grid, interpolant)
            for (c, kept, positions), curve in zip(tried, curves, strict=True):
                q = samples[c]
                err = np.append(np.abs(curve[at[c]] - target[c][at[c]]), 0.0)
                t = times[c]
                # Each removal's samples: from the kept key two before to the one two after,
                # that one excluded (a kept key is on both curves: no error there), to the end
                # after a channel's last keys. Disjoint, so one reduceat finds every maximum.
                lo = np.searchsorted(q, t[kept[np.maximum(positions - 2, 0)]], side="left")
                hi = np.searchsorted(q, t[kept[np.minimum(positions + 2, kept.size - 1)]], side="left")
                hi[positions + 2 > kept.size - 1] = q.size
                worst = np.maximum.reduceat(err, np.stack([lo, hi], axis=1).reshape(-1))[0::2]
                ok = (worst <= tolerance) | (hi <= lo)
                keeps[c][kept[positions[ok]]] = False
                removables[c][kept[positions[~ok]]] = False  # needed once, it stays (no second try)
                removed |= bool(ok.any())
        if not removed:
            return keeps


def _masks(chosen: dict[ChannelKey, list[int]], motion: Motion, tolerance: float,
           flat_only: bool) -> list[np.ndarray]:
    channels = [motion.rotations[key] for key in chosen]
    removables = []
    for channel, indices in zip(channels, chosen.values(), strict=True):
        removable = np.zeros(len(channel), dtype=bool)
        removable[indices] = True
        removables.append(removable)
    return _removed_in_batches(channels, removables, tolerance, motion.interpolant, flat_only)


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
    tol = _tolerance(tolerance)
    chosen = _chosen(selected)
    return _drop(motion, chosen, _masks(chosen, motion, tol, flat_only=True), f"Clean ({tol:g} degrees)")


def _drop(motion: Motion, chosen: dict[ChannelKey, list[int]], masks: list[np.ndarray],
          what: str) -> EditResult:
    new = motion
    removed = 0
    selection: set[KeyRef] = set()
    for (key, indices), keep in zip(chosen.items(), masks, strict=True):
        channel = motion.rotations[key]
        gone = int((~keep).sum())
        renumber = np.cumsum(keep) - 1
        selection.update((key, int(renumber[i])) for i in indices if keep[i])
        if gone:
            new = new.with_channel(key[0], key[1], _subset(channel, keep))
            removed += gone
    if not removed:
        return EditResult(motion, frozenset(selection), f"{what}: no key removed")
    return EditResult(new, frozenset(selection), f"{what}: {_plural(removed)} removed", removed)


__all__ = ["IMPULSE_CUT", "butterworth_coefficients", "butterworth_filtfilt", "clean_keys", "decimate_keys",
           "euler_filter", "max_deviation", "sample_times", "smooth_butterworth", "smooth_gaussian"]
