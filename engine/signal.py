"""One-dimensional signal tools in numpy alone: peaks, smoothing, correlation, FFT lengths.

The engine runs inside Blender, which ships numpy and no scipy, and scipy's import costs
a command line run one to three seconds; so the few scipy routines the capture and
filter code used are here, each written to give scipy's result (the tests compare them
with scipy's within 1e-9):

- :func:`find_peaks` with a ``prominence`` threshold is ``scipy.signal.find_peaks``'s
  peaks (the middle of a flat top, never the first or last sample) and prominences
  (``scipy.signal.peak_prominences`` with no window), in vectorised form: the nearest
  higher sample on each side of every peak is found by a search over a sparse table of
  range maxima, and the lowest sample in between from a table of range minima, so a
  long capture costs ``O(n log n)`` array work, not a Python loop per sample.
- :func:`correlate1d` is ``scipy.ndimage.correlate1d`` with ``mode="nearest"`` (the
  ends repeated) and origin 0 (the weights' centre at ``len(weights) // 2``);
  :func:`gaussian_filter1d` and :func:`uniform_filter1d` are scipy's with the same mode
  (the Gaussian truncated at 4 standard deviations, its weights normalised to sum 1).
- :func:`next_fast_len` is the smallest 5-smooth length at least ``n``
  (``scipy.fft.next_fast_len(n, real=True)``); the transforms themselves are numpy's.
- :func:`sorted_unique` is ``np.unique(a)`` for integer arrays, :func:`percentile`
  ``np.percentile(a, q)`` (the default linear method, one ``q``) and :func:`median`
  ``np.median(a)``: the same numbers without importing ``numpy.ma`` (their first call does,
  a good part of ``emphasis import``'s start).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from engine.types import FloatArray, IntArray


def sorted_unique(values: npt.ArrayLike) -> IntArray:
    """The sorted distinct values of an integer array, flattened: ``np.unique(values)``
    (same values and dtype), without ``np.unique``'s check for masked arrays, whose first
    call imports ``numpy.ma`` (about 20 ms of a command's start).

    Parameters
    ----------
    values
        Integers (any shape; not modified). Floats are the caller's own risk: NaNs are
        not merged as ``np.unique`` merges them.
    """
    flat = np.sort(np.asarray(values).reshape(-1))
    if flat.size < 2:
        return flat
    keep = np.empty(flat.size, dtype=bool)
    keep[0] = True
    np.not_equal(flat[1:], flat[:-1], out=keep[1:])
    return flat[keep]


def median(values: npt.ArrayLike) -> float:
    """``float(np.median(values))``, the same number (the middle value, or the mean of the
    two middle values as ``np.mean`` computes it), without importing ``numpy.ma``.

    Parameters
    ----------
    values
        Floats (any shape, flattened; not modified). None: NaN, as numpy's (without its
        warning); with a NaN among them the result is NaN.
    """
    flat = np.asarray(values, dtype=np.float64).reshape(-1)
    n = flat.size
    if n == 0:
        return float("nan")
    half = n // 2
    ordered = np.partition(flat, [half - 1, half, n - 1] if n % 2 == 0 else [half, n - 1])
    if np.isnan(ordered[-1]):
        return float("nan")
    if n % 2:
        return float(ordered[half])
    return float((ordered[half - 1] + ordered[half]) / 2.0)


def percentile(values: npt.ArrayLike, q: float) -> float:
    """``float(np.percentile(values, q))`` with the default ``"linear"`` method, the same
    number (numpy's own operations in its order), without importing ``numpy.ma``.

    Parameters
    ----------
    values
        At least one float (any shape, flattened; not modified). With a NaN among them
        the result is NaN, as numpy's.
    q
        The percentile, 0..100 (the caller's obligation).
    """
    flat = np.asarray(values, dtype=np.float64).reshape(-1)
    n = flat.size
    virtual = (n - 1) * np.true_divide(q, 100)
    if virtual >= n - 1:
        previous = following = -1
    elif virtual < 0:
        previous = following = 0
    else:
        previous = int(np.floor(virtual))
        following = previous + 1
    gamma = float(virtual - previous)
    ordered = np.partition(flat, sorted({0, n - 1, previous % n, following % n}))
    if np.isnan(ordered[-1]):
        return float("nan")
    low, high = ordered[previous], ordered[following]
    step = high - low
    # numpy's _lerp: from the nearer end.
    return float(high - step * (1 - gamma) if gamma >= 0.5 else low + step * gamma)


#: The Gaussian's kernel reaches this many standard deviations either side (scipy's default).
GAUSSIAN_TRUNCATE = 4.0


def _plateau_peaks(x: FloatArray) -> IntArray:
    """scipy's ``_local_maxima_1d``: the middle (rounded down) of every run of equal samples
    higher than the samples on both sides of it; a run touching either end is no peak."""
    n = x.size
    if n < 3:
        return np.zeros(0, dtype=np.intp)
    starts = np.flatnonzero(np.concatenate(([True], x[1:] != x[:-1])))
    ends = np.concatenate((starts[1:], [n])) - 1
    values = x[starts]
    inner = (starts > 0) & (ends < n - 1)
    before = np.concatenate(([np.inf], values[:-1]))
    after = np.concatenate((values[1:], [np.inf]))
    peak = inner & (before < values) & (after < values)
    middles: IntArray = ((starts[peak] + ends[peak]) // 2).astype(np.intp)
    return middles


def _sparse_table(x: FloatArray, reduce: np.ufunc) -> list[FloatArray]:
    """``table[k][i]`` is ``reduce`` over ``x[i : i + 2**k]`` (for every ``i`` where that fits)."""
    table = [x]
    width = 1
    while 2 * width <= x.size:
        prev = table[-1]
        table.append(reduce(prev[:-width], prev[width:]))
        width *= 2
    return table


def _range_reduce(table: list[FloatArray], start: IntArray, stop: IntArray,
                  reduce: np.ufunc) -> FloatArray:
    """``reduce`` over ``x[start : stop]`` for each pair (``stop > start``), from the table."""
    length = stop - start
    level = np.floor(np.log2(length)).astype(np.intp)
    # log2 of an exact power of two is exact; guard the float anyway.
    level = np.where((1 << (level + 1)) <= length, level + 1, level)
    level = np.where((1 << level) > length, level - 1, level)
    out = np.empty(start.size)
    for k in sorted_unique(level):
        rows = level == k
        row = table[int(k)]
        out[rows] = reduce(row[start[rows]], row[stop[rows] - (1 << int(k))])
    return out


def _nearest_higher(maxima: list[FloatArray], peaks: IntArray, heights: FloatArray,
                    left: bool) -> IntArray:
    """For each peak, the index of the nearest sample strictly higher than it on one side,
    or -1 (left) / n (right) where there is none: a descent over the range-maximum table."""
    n = maxima[0].size
    if left:
        # ``edge`` is the first index of the run of samples <= height that ends at the peak.
        edge = peaks.copy()
        for k in range(len(maxima) - 1, -1, -1):
            width = 1 << k
            start = edge - width
            ok = start >= 0
            fits = np.zeros(peaks.size, dtype=bool)
            fits[ok] = maxima[k][start[ok]] <= heights[ok]
            edge = np.where(fits, start, edge)
        return (edge - 1).astype(np.intp)
    edge = peaks + 1  # one past the last index of the run of samples <= height
    for k in range(len(maxima) - 1, -1, -1):
        width = 1 << k
        ok = edge + width <= n
        fits = np.zeros(peaks.size, dtype=bool)
        fits[ok] = maxima[k][edge[ok]] <= heights[ok]
        edge = np.where(fits, edge + width, edge)
    return edge.astype(np.intp)


def peak_prominences(values: npt.ArrayLike, peaks: npt.ArrayLike) -> FloatArray:
    """Prominence of each peak: its height above the higher of the lowest samples between
    it and the nearest strictly higher sample on either side (or the end of the signal).

    Parameters
    ----------
    values
        ``(n,)`` finite samples (not modified).
    peaks
        Indices into ``values`` (local maxima, as :func:`find_peaks` gives them).

    Returns
    -------
    FloatArray
        ``(len(peaks),)`` prominences (>= 0), as ``scipy.signal.peak_prominences`` gives them.
    """
    x = np.asarray(values, dtype=np.float64).reshape(-1)
    p = np.asarray(peaks, dtype=np.intp).reshape(-1)
    if p.size == 0:
        return np.zeros(0)
    heights = x[p]
    maxima = _sparse_table(x, np.maximum)
    minima = _sparse_table(x, np.minimum)
    left = _nearest_higher(maxima, p, heights, left=True)
    right = _nearest_higher(maxima, p, heights, left=False)
    left_min = _range_reduce(minima, left + 1, p + 1, np.minimum)
    right_min = _range_reduce(minima, p, right, np.minimum)
    out: FloatArray = heights - np.maximum(left_min, right_min)
    return out


def find_peaks(values: npt.ArrayLike, prominence: float = 0.0) -> tuple[IntArray, FloatArray]:
    """The local maxima of ``values`` whose prominence is at least ``prominence``.

    Parameters
    ----------
    values
        ``(n,)`` finite samples (not modified).
    prominence
        The smallest prominence kept (``scipy.signal.find_peaks``'s ``prominence=``).

    Returns
    -------
    tuple of ndarray
        The peaks' indices, increasing (a flat top's middle sample, rounded down; the
        first and last samples are never peaks), and their prominences.
    """
    x = np.asarray(values, dtype=np.float64).reshape(-1)
    peaks = _plateau_peaks(x)
    prominences = peak_prominences(x, peaks)
    keep = prominences >= prominence
    return peaks[keep], prominences[keep]


def correlate1d(values: npt.ArrayLike, weights: npt.ArrayLike, axis: int = -1) -> FloatArray:
    """Correlate ``values`` along ``axis`` with ``weights``, the ends repeated:
    ``out[..., i] = sum_j weights[j] * x[..., clip(i + j - len(weights) // 2)]`` (``axis`` last).

    Parameters
    ----------
    values
        Samples (not modified), at least one along ``axis``.
    weights
        ``(m,)`` weights, ``m >= 1``.
    axis
        The axis filtered (default the last).

    Returns
    -------
    FloatArray
        A new array of ``values``' shape.
    """
    x = np.asarray(values, dtype=np.float64)
    if axis not in (-1, x.ndim - 1):
        moved = correlate1d(np.moveaxis(x, axis, -1), weights)
        out_moved: FloatArray = np.ascontiguousarray(np.moveaxis(moved, -1, axis))
        return out_moved
    w = np.asarray(weights, dtype=np.float64).reshape(-1)
    centre = w.size // 2
    before, after = centre, w.size - 1 - centre
    pad = [(0, 0)] * (x.ndim - 1) + [(before, after)]
    padded = np.pad(x, pad, mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(padded, w.size, axis=-1)
    out: FloatArray = np.ascontiguousarray(windows @ w)
    return out


def gaussian_weights(sigma: float, truncate: float = GAUSSIAN_TRUNCATE) -> FloatArray:
    """The normalised Gaussian kernel of standard deviation ``sigma`` samples, reaching
    ``int(truncate * sigma + 0.5)`` samples either side (scipy's ``_gaussian_kernel1d``)."""
    radius = int(truncate * float(sigma) + 0.5)
    if radius == 0 or sigma <= 0:
        return np.ones(1)
    offsets = np.arange(-radius, radius + 1, dtype=np.float64)
    phi = np.exp(-0.5 / (float(sigma) * float(sigma)) * offsets ** 2)
    out: FloatArray = phi / phi.sum()
    return out


def gaussian_filter1d(values: npt.ArrayLike, sigma: float, axis: int = -1) -> FloatArray:
    """Gaussian smoothing along ``axis`` (default the last), the ends repeated (see
    :func:`correlate1d`).

    Parameters
    ----------
    values
        Samples (not modified).
    sigma
        Standard deviation in samples (>= 0; 0 returns a copy).
    axis
        The axis smoothed.

    Returns
    -------
    FloatArray
        A new array of ``values``' shape.
    """
    return correlate1d(values, gaussian_weights(sigma), axis)


def uniform_filter1d(values: npt.ArrayLike, size: int) -> FloatArray:
    """The mean over a window of ``size`` samples along the last axis, the ends repeated:
    sample ``i`` averages ``i - size // 2 .. i - size // 2 + size - 1`` (scipy's convention).

    Parameters
    ----------
    values
        ``(..., n)`` samples (not modified).
    size
        Window length, >= 1.

    Returns
    -------
    FloatArray
        A new array of ``values``' shape.
    """
    if size < 1:
        raise ValueError(f"uniform_filter1d needs a window of at least 1 sample, got {size}")
    return correlate1d(values, np.full(size, 1.0 / size))


def next_fast_len(n: int) -> int:
    """The smallest length ``>= n`` whose only prime factors are 2, 3 and 5 (FFTs of such
    lengths are fast); 1 for ``n <= 1``."""
    if n <= 1:
        return 1
    best = 1 << (n - 1).bit_length()  # the power of two at or above n
    power5 = 1
    while power5 < best:
        power35 = power5
        while power35 < best:
            candidate = power35
            while candidate < n:
                candidate *= 2
            best = min(best, candidate)
            power35 *= 3
        power5 *= 5
    return best
