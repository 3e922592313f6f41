"""Blender's Butterworth Smooth (Graph Editor > Key > Smooth > Butterworth Smooth) as a rule,
without Qt (issue 26).

Blender's operator smooths each *segment* (a run of consecutive selected keys of a channel,
:mod:`engine.edits.blend_tools`) as ``butterworth_smooth_fcurve_segment`` in its
``keyframes_general.cc`` does, and this module follows its semantics:

1. **Samples.** The channel's curve (its interpolant and extrapolation) is sampled at
   ``samples_per_frame`` samples a frame from ``order`` frames before the run's first key
   ``t_1``: ``x[i] = c(t_1 - order + i / samples_per_frame)``, ``i = 0 .. n - 1`` with
   ``n = (int(t_m - t_1) + 1 + 2 order) samples_per_frame + 60`` (Blender adds 60 samples so the
   backward pass starts past the phase delay), ``t_m`` the run's last key.
2. **The filter.** ``order`` cascaded second-order low-pass sections at ``cutoff`` Hz for the
   sample rate ``fs = fps * samples_per_frame`` (so a filter of order ``2 order``): with
   ``a = tan(pi cutoff / fs)`` and, for section ``k``, ``r = sin(pi (2 k + 1) / (4 order))``,
   ``s = a^2 + 2 a r + 1``: ``A = a^2 / s``, ``d1 = 2 (1 - a^2) / s``,
   ``d2 = -(a^2 - 2 a r + 1) / s``; each section runs ``w0 = d1 w1 + d2 w2 + x``,
   ``y = A (w0 + 2 w1 + w2)`` from a zero state. The samples are filtered forward with the
   first sample subtracted (and added back), then backward with the last forward value
   subtracted (zero phase). The cutoff is clamped to ``fs / 2`` as Blender clamps it.
3. **Blend in / out.** With ``b = min(blend_in_out, (e - s) // 2)`` samples, ``s = order
   samples_per_frame`` the run's first key's sample and ``e = int(t_m - t_1 + order)
   samples_per_frame`` its last's, the run's ``j``-th key of ``m`` (from 0) takes the weight
   ``w = min(j / b, 1)`` in the first half (``j < m // 2``) and ``min((m - 1 - j) / b, 1)``
   after (``w = 1`` when ``b = 0``). At its sample ``p = round((t - t_1 + order)
   samples_per_frame)`` the key's smoothed value is ``w y[p] + (1 - w) q``, where ``q`` runs
   linearly from the original curve at the run's end into the filtered curve ``b`` samples in:
   for ``p - s <= b``, with ``u = (p - s) / b``, ``q = u (y[s + b] + (y[s + b - 1] - y[s + b])
   (b - (p - s))) + (1 - u) (x[s] + (x[s] - x[s - 1]) (p - s))`` (the same from the end with
   ``e``). So with Blender's default ``blend_in_out = 1`` a run's first and last keys keep
   their values and the keys between take the filtered curve. (Where Blender's ``q`` would be
   0, a key fewer than ``b`` keys but more than ``b`` samples from an end, the filtered value
   is taken.)

A run of one key has ``b = 0`` and takes the filtered curve. The modal Blend entry blends
between each key's value and this (:func:`butterworth_target`, computed once a gesture):
``v0 + f (s - v0)``; Blender's operator blends towards the same from the curve's sample at the
key (the key's own value for a key on a sample).
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
import numpy.typing as npt

from engine.edits.channel_batch import with_rotations
from engine.edits.selection import KeyRef, by_channel, runs
from engine.errors import EditError
from engine.model.curves import Channel
from engine.model.motion import ChannelKey, Motion
from engine.signal import next_fast_len
from engine.types import FloatArray

#: Blender's Butterworth Smooth defaults: cutoff (Hz), filter order (sections), samples per
#: frame and blend in / out (samples).
CUTOFF = 3.0
ORDER = 4
SAMPLES_PER_FRAME = 1
BLEND_IN_OUT = 1
#: Samples Blender adds past a run's end for the backward pass.
EXTRA_SAMPLES = 60


def section_coefficients(cutoff: float, rate: float,
                         order: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``A``, ``d1``, ``d2`` of the ``order`` sections at ``cutoff`` Hz for ``rate`` samples a
    second (the module docstring's formulas; ``cutoff`` clamped to ``[0, rate / 2]``).

    Raises
    ------
    EditError
        When ``rate`` is not positive, ``cutoff`` not a number of at least 0, ``order`` below 1.
    """
    if not (math.isfinite(rate) and rate > 0.0):
        raise EditError(f"a sample rate must be a positive number; {rate!r} is not taken")
    if not (math.isfinite(cutoff) and cutoff >= 0.0):
        raise EditError(f"a Butterworth cutoff must be a number of Hz of at least 0; {cutoff!r} is not taken")
    if int(order) != order or order < 1:
        raise EditError(f"a Butterworth filter order must be a whole number of at least 1; {order!r} "
                        "is not taken")
    a = math.tan(math.pi * min(float(cutoff), rate / 2.0) / rate)
    a2 = a * a
    r = np.sin(math.pi * (2.0 * np.arange(int(order)) + 1.0) / (4.0 * int(order)))
    s = a2 + 2.0 * a * r + 1.0
    return a2 / s, 2.0 * (1.0 - a2) / s, -(a2 - 2.0 * a * r + 1.0) / s


def _cascade(x: FloatArray, coefficients: tuple[FloatArray, FloatArray, FloatArray]) -> FloatArray:
    """The sections run along the last axis of ``x`` (rows at once) from a zero state, sample by
    sample (the recursion itself: for the degenerate sections :func:`_impulse` does not take)."""
    big_a, d1, d2 = coefficients
    rows, n = x.shape
    w1 = np.zeros((big_a.size, rows))
    w2 = np.zeros((big_a.size, rows))
    out = np.empty_like(x)
    for i in range(n):
        y = x[:, i]
        for k in range(big_a.size):
            w0 = d1[k] * w1[k] + d2[k] * w2[k] + y
            y = big_a[k] * (w0 + 2.0 * w1[k] + w2[k])
            w2[k] = w1[k]
            w1[k] = w0
        out[:, i] = y
    return out


def _impulse(coefficients: tuple[FloatArray, FloatArray, FloatArray], n: int,
             size: int) -> npt.NDArray[np.complex128] | None:
    """The spectrum (``rfft`` of ``size`` points) of the cascade's impulse response cut at ``n``
    samples, each section's response in closed form (its poles ``r e^(+-i theta)`` are complex
    for every cutoff strictly between 0 and ``rate / 2``: ``g[k] = r^k sin((k + 1) theta) /
    sin theta``, times ``A (1 + 2 z^-1 + z^-2)``); at 0 Hz every section gives 0 (``A = 0``), at
    ``rate / 2`` its poles sit on its zeros and it is the gain ``A``; None for a section too near
    a double real pole for the closed form (the recursion runs)."""
    big_a, d1, d2 = coefficients
    k = np.arange(n, dtype=np.float64)
    spectrum: npt.NDArray[np.complex128] | None = None
    for a, one, two in zip(big_a, d1, d2, strict=True):
        if a == 0.0:  # cutoff 0: the section's output is 0 (A = 0)
            return np.zeros(size // 2 + 1, dtype=np.complex128)
        r = math.sqrt(-float(two)) if two < 0.0 else 0.0
        cos_theta = float(one) / (2.0 * r) if r > 0.0 else 0.0
        if cos_theta <= -1.0 + 1e-12:  # at rate / 2: poles on the zeros at -1, the section is A
            h = np.zeros(n)
            h[0] = float(a)
        elif r == 0.0 or not abs(cos_theta) < 1.0 - 1e-12:
            return None
        else:
            theta = math.acos(cos_theta)
            with np.errstate(under="ignore"):
                g = r**k * np.sin((k + 1.0) * theta) / math.sin(theta)
            h = float(a) * g
            h[1:] += 2.0 * float(a) * g[:-1]
            h[2:] += float(a) * g[:-2]
        section = np.fft.rfft(h, size)
        if spectrum is None:
            spectrum = section
        else:  # the product cut back to n samples, so the next product is a linear convolution too
            spectrum = np.fft.rfft(np.fft.irfft(spectrum * section, size)[:n], size)
    return spectrum


def _run_sections(x: FloatArray, coefficients: tuple[FloatArray, FloatArray, FloatArray]) -> FloatArray:
    """:func:`_cascade`'s result, as a convolution with the cascade's impulse response (exact
    for a causal filter from a zero state over a finite signal) where the sections allow."""
    n = x.shape[-1]
    size = next_fast_len(2 * n)
    spectrum = _impulse(coefficients, n, size)
    if spectrum is None:
        return _cascade(x, coefficients)
    out: FloatArray = np.fft.irfft(np.fft.rfft(x, size) * spectrum, size)[..., :n]
    return out


def filter_forward_backward(rows: list[FloatArray], cutoff: float, rate: float,
                            order: int) -> list[FloatArray]:
    """Blender's two passes (the module docstring, step 2) over each row of samples.

    Parameters
    ----------
    rows
        1-D sample arrays (not modified), of any lengths of at least 1.
    cutoff, rate, order
        As :func:`section_coefficients`.

    Returns
    -------
    list of FloatArray
        Each row filtered, its length kept.
    """
    coefficients = section_coefficients(cutoff, rate, order)
    if not rows:
        return []
    lengths = [row.size for row in rows]
    width = max(lengths)
    padded = np.empty((len(rows), width))
    for i, row in enumerate(rows):
        padded[i, :row.size] = row
        padded[i, row.size:] = row[-1]  # after the row: never read back by the forward pass
    offset = padded[:, :1].copy()
    forward = _run_sections(padded - offset, coefficients) + offset
    ends = np.array([forward[i, size - 1] for i, size in enumerate(lengths)])[:, None]
    for i, size in enumerate(lengths):
        forward[i, size:] = ends[i]  # zero input after the row's end: the state stays zero
    backward = _run_sections((forward - ends)[:, ::-1], coefficients)[:, ::-1] + ends
    return [backward[i, :size].copy() for i, size in enumerate(lengths)]


def _blend_value(x: FloatArray, y: FloatArray, s: int, e: int, p: int, b: int) -> float | None:
    """``q`` of the module docstring (None where the filtered value is taken)."""
    if s == e or b == 0:
        return float(x[s])
    if p - s <= b:
        j = p - s
        u = min(max(j / b, 0.0), 1.0)
        filtered = float(y[s + b]) + float(y[s + b - 1] - y[s + b]) * (b - j)
        original = float(x[s]) + float(x[s] - x[s - 1]) * j
        return u * filtered + (1.0 - u) * original
    if e - p <= b:
        j = e - p
        u = min(max(j / b, 0.0), 1.0)
        filtered = float(y[e - b]) + float(y[e - b] - y[e - b - 1]) * (b - j)
        original = float(x[e]) + float(x[e] - x[e + 1]) * j
        return u * filtered + (1.0 - u) * original
    return None


def butterworth_target(motion: Motion, selected: Iterable[KeyRef], *, cutoff: float = CUTOFF,
                       order: int = ORDER, samples_per_frame: int = SAMPLES_PER_FRAME,
                       blend_in_out: int = BLEND_IN_OUT) -> Motion:
    """``motion`` with each selected key at Blender's Butterworth-smoothed value (the module
    docstring; Blender's operator at blend 1), what the modal Butterworth smooth blends towards.

    Parameters
    ----------
    motion
        The motion (not modified); its ``fps`` is the frame rate.
    selected
        Valid key references into ``motion`` (the caller's obligation).
    cutoff
        Hz (Blender's default 3), clamped to half of ``fps * samples_per_frame``.
    order
        Sections of the filter (Blender's "Filter Order", default 4).
    samples_per_frame
        Whole number of at least 1 (default 1).
    blend_in_out
        Samples at a run's ends blended into the filtered curve (default 1), at least 0.

    Returns
    -------
    Motion
        A new motion whose selected keys' values changed (times, handles relative to the keys
        and everything else as they were); ``motion`` itself when nothing is selected.

    Raises
    ------
    EditError
        For a parameter out of range (:func:`section_coefficients`, and the two counts).
    """
    if int(samples_per_frame) != samples_per_frame or samples_per_frame < 1:
        raise EditError(f"samples per frame must be a whole number of at least 1; {samples_per_frame!r} "
                        "is not taken")
    if int(blend_in_out) != blend_in_out or blend_in_out < 0:
        raise EditError(f"blend in / out must be a whole number of at least 0; {blend_in_out!r} is not taken")
    spf, order, blend_in_out = int(samples_per_frame), int(order), int(blend_in_out)
    section_coefficients(cutoff, motion.fps * spf, order)  # the one clear error, before any work
    grouped = by_channel(selected)
    jobs: list[tuple[ChannelKey, int, int]] = []
    rows: list[FloatArray] = []
    for key, indices in grouped.items():
        channel = motion.rotations[key]
        t = channel.times
        spans = runs(indices)
        queries = []
        for first, last in spans:
            count = (int(float(t[last]) - float(t[first])) + 1 + 2 * order) * spf + EXTRA_SAMPLES
            queries.append(float(t[first]) - order + np.arange(count) / spf)
        sampled = channel.evaluate(np.concatenate(queries), motion.interpolant)
        start = 0
        for (first, last), q in zip(spans, queries, strict=True):
            rows.append(sampled[start:start + q.size])
            jobs.append((key, first, last))
            start += q.size
    filtered = filter_forward_backward(rows, float(cutoff), motion.fps * spf, order)
    values: dict[ChannelKey, FloatArray] = {}
    for (key, first, last), x, y in zip(jobs, rows, filtered, strict=True):
        channel = motion.rotations[key]
        t = channel.times
        new = values.setdefault(key, channel.values.copy())
        s = order * spf
        e = int(float(t[last]) - float(t[first]) + order) * spf
        b = min(blend_in_out, (e - s) // 2)
        length = last - first + 1
        for j in range(length):
            if b == 0:
                weight = 1.0
            elif j < length // 2:
                weight = min(j / b, 1.0)
            else:
                weight = min((length - 1 - j) / b, 1.0)
            p = int(math.floor((float(t[first + j]) - float(t[first]) + order) * spf + 0.5))
            ramp = _blend_value(x, y, s, e, p, b)
            smooth = float(y[p]) if ramp is None else weight * float(y[p]) + (1.0 - weight) * ramp
            new[first + j] = smooth
    replaced: dict[ChannelKey, Channel] = {}
    for key, new in values.items():
        channel = motion.rotations[key]
        if np.array_equal(new, channel.values):
            continue
        new.setflags(write=False)
        replaced[key] = Channel(channel.times, new, channel.modes, channel.handles, channel.extrapolation)
    return with_rotations(motion, replaced) if replaced else motion


__all__ = ["BLEND_IN_OUT", "CUTOFF", "EXTRA_SAMPLES", "ORDER", "SAMPLES_PER_FRAME", "butterworth_target",
           "filter_forward_backward", "section_coefficients"]
