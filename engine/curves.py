"""Key lists and their interpolation, one channel at a time or many at once.

A channel is a key list: strictly increasing times (frames, fractions allowed)
and one value per key (degrees for rotations). Many channels are packed into
flat arrays (:class:`PackedCurves`) so that the emphasis filter and the sampler
run as a handful of numpy operations, whatever the number of channels.

Interpolants
------------
``"pchip"`` (the default) is the shape-preserving monotone cubic of Fritsch and
Carlson, with the same derivative rules as :class:`scipy.interpolate.PchipInterpolator`:
it never overshoots the keys by itself, is flat between equal keys, and so every
anticipation or overshoot the user sees comes from the emphasis. ``"linear"`` joins
keys with straight lines. Outside its first and last key a channel holds the end value.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from engine.errors import KeyListError

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]
Interpolant = Literal["pchip", "linear"]
INTERPOLANTS: tuple[Interpolant, ...] = ("pchip", "linear")


def _frozen(array: npt.ArrayLike) -> FloatArray:
    out = np.array(array, dtype=np.float64)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class Channel:
    """One channel's keys: ``times`` strictly increasing, ``values`` the same length.

    Both arrays are read-only float64 copies, so a ``Channel`` can be shared freely.
    Construct through :meth:`Channel.make`, which validates.
    """

    times: FloatArray
    values: FloatArray

    @staticmethod
    def make(times: npt.ArrayLike, values: npt.ArrayLike) -> Channel:
        """Validate and freeze a key list.

        Raises
        ------
        KeyListError
            If the arrays differ in length, are empty, hold NaN or infinity, or the
            times do not increase strictly.
        """
        t = _frozen(times).reshape(-1)
        v = _frozen(values).reshape(-1)
        if t.shape != v.shape:
            raise KeyListError(f"{t.size} key times but {v.size} values")
        if t.size == 0:
            raise KeyListError("a channel needs at least one key")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
            raise KeyListError("key times and values must be finite numbers")
        bad = np.flatnonzero(np.diff(t) <= 0.0)
        if bad.size:
            i = int(bad[0]) + 1
            raise KeyListError(
                f"key times must increase strictly: key {i} at frame {t[i]:g} "
                f"follows frame {t[i - 1]:g}"
            )
        return Channel(t, v)

    def __len__(self) -> int:
        return int(self.times.size)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Channel):
            return NotImplemented
        return bool(
            np.array_equal(self.times, other.times) and np.array_equal(self.values, other.values)
        )

    def __hash__(self) -> int:
        return hash((self.times.tobytes(), self.values.tobytes()))

    def evaluate(self, query: npt.ArrayLike, method: Interpolant = "pchip") -> FloatArray:
        """Interpolate the channel at ``query`` (any shape); returns an array of that shape."""
        return interpolate(self.times, self.values, query, method)

    def with_key(self, index: int, time: float, value: float) -> Channel:
        """Return a copy with key ``index`` moved; the caller keeps it between its neighbours."""
        t = self.times.copy()
        v = self.values.copy()
        t[index] = time
        v[index] = value
        return Channel.make(t, v)

    def with_inserted(self, time: float, value: float) -> Channel:
        """Return a copy with a new key at ``time``; ``time`` must not equal an existing key."""
        i = int(np.searchsorted(self.times, time))
        return Channel.make(np.insert(self.times, i, time), np.insert(self.values, i, value))

    def without(self, indices: Sequence[int]) -> Channel:
        """Return a copy without the keys at ``indices`` (at least one key must remain)."""
        keep = np.ones(self.times.size, dtype=bool)
        keep[list(indices)] = False
        return Channel.make(self.times[keep], self.values[keep])


@dataclass(frozen=True, eq=False)
class PackedCurves:
    """Many channels in flat arrays.

    Channel ``c`` owns ``times[offsets[c]:offsets[c + 1]]`` and the same slice of
    ``values``. Every channel has at least one key and strictly increasing times
    (the constructors guarantee it; code building one by hand must too).
    """

    times: FloatArray
    values: FloatArray
    offsets: IntArray

    @property
    def count(self) -> int:
        """Number of channels."""
        return int(self.offsets.size - 1)

    @staticmethod
    def from_channels(channels: Sequence[Channel]) -> PackedCurves:
        """Pack validated channels (order kept)."""
        lengths = np.fromiter((len(c) for c in channels), dtype=np.intp, count=len(channels))
        offsets = np.zeros(len(channels) + 1, dtype=np.intp)
        np.cumsum(lengths, out=offsets[1:])
        if channels:
            times = np.concatenate([c.times for c in channels])
            values = np.concatenate([c.values for c in channels])
        else:
            times = np.zeros(0)
            values = np.zeros(0)
        return PackedCurves(times, values, offsets)

    def channel(self, index: int) -> Channel:
        """Channel ``index`` as a read-only :class:`Channel` (no validation: already valid)."""
        lo, hi = int(self.offsets[index]), int(self.offsets[index + 1])
        return Channel(_frozen(self.times[lo:hi]), _frozen(self.values[lo:hi]))

    def channel_ids(self) -> IntArray:
        """For every key, the index of the channel it belongs to."""
        return np.repeat(np.arange(self.count, dtype=np.intp), np.diff(self.offsets))

    def evaluate(self, query: npt.ArrayLike, method: Interpolant = "pchip") -> FloatArray:
        """Interpolate every channel at the same ``query`` times: returns ``(count, len(query))``."""
        q = np.asarray(query, dtype=np.float64).reshape(-1)
        if self.count == 0:
            return np.zeros((0, q.size))
        return _hermite_shared_grid(self, _derivatives(self, method), q)


def interpolate(
    times: npt.ArrayLike,
    values: npt.ArrayLike,
    query: npt.ArrayLike,
    method: Interpolant = "pchip",
) -> FloatArray:
    """Interpolate one key list at ``query``.

    Parameters
    ----------
    times, values
        The keys. ``times`` must increase strictly (the caller's obligation; use
        :meth:`Channel.make` to validate untrusted data).
    query
        Times to evaluate at, any shape. Times outside the keys hold the end values.
    method
        ``"pchip"`` (monotone cubic, never overshoots) or ``"linear"``.

    Returns
    -------
    numpy.ndarray
        Values with the shape of ``query``.
    """
    q = np.asarray(query, dtype=np.float64)
    t = np.asarray(times, dtype=np.float64).reshape(-1)
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    packed = PackedCurves(t, v, np.array([0, t.size], dtype=np.intp))
    return packed.evaluate(q.reshape(-1), method).reshape(q.shape)


def _derivatives(curves: PackedCurves, method: Interpolant) -> FloatArray | None:
    """Key derivatives for Hermite evaluation, vectorised over all keys (None: linear)."""
    if method not in INTERPOLANTS:
        raise ValueError(f"unknown interpolant {method!r}; known: {', '.join(INTERPOLANTS)}")
    if method == "linear":
        return None
    t, v, off = curves.times, curves.values, curves.offsets
    k = t.size
    d = np.zeros(k)
    if k < 2:
        return d
    h = np.diff(t)
    with np.errstate(divide="ignore", invalid="ignore"):
        m = np.diff(v) / h
    # Segment j joins key j and j+1; it is real only inside one channel.
    starts = off[:-1]
    ends = off[1:] - 1  # index of the last key of each channel
    real = np.ones(k - 1, dtype=bool)
    real[ends[ends < k - 1]] = False
    m = np.where(real, m, 0.0)
    h = np.where(real, h, 1.0)
    # Interior keys: Fritsch-Carlson weighted harmonic mean, zero at extrema and flats.
    first = np.zeros(k, dtype=bool)
    first[starts] = True
    last = np.zeros(k, dtype=bool)
    last[ends] = True
    interior = ~(first | last)
    idx = np.flatnonzero(interior)
    if idx.size:
        m0, m1 = m[idx - 1], m[idx]
        h0, h1 = h[idx - 1], h[idx]
        w1 = 2.0 * h1 + h0
        w2 = h1 + 2.0 * h0
        same = (np.sign(m0) * np.sign(m1)) > 0
        with np.errstate(divide="ignore", invalid="ignore"):
            harmonic = (w1 + w2) / (w1 / m0 + w2 / m1)
        d[idx] = np.where(same, harmonic, 0.0)
    # Ends: scipy's three-point shape-preserving formula; two-key channels are linear.
    n_keys = np.diff(off)
    for side in ("start", "end"):
        if side == "start":
            sel = starts[n_keys >= 2]
            m0, m1 = m[sel], m[np.minimum(sel + 1, k - 2)]
            h0, h1 = h[sel], h[np.minimum(sel + 1, k - 2)]
        else:
            sel = ends[n_keys >= 2]
            m0, m1 = m[sel - 1], m[np.maximum(sel - 2, 0)]
            h0, h1 = h[sel - 1], h[np.maximum(sel - 2, 0)]
        three = np.diff(off)[n_keys >= 2] >= 3
        edge = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
        edge = np.where(np.sign(edge) != np.sign(m0), 0.0, edge)
        clip = (np.sign(m0) != np.sign(m1)) & (np.abs(edge) > np.abs(3.0 * m0))
        edge = np.where(clip, 3.0 * m0, edge)
        d[sel] = np.where(three, edge, m0)
    return d


def _hermite_shared_grid(curves: PackedCurves, d: FloatArray | None, q: FloatArray) -> FloatArray:
    """Evaluate every channel's cubic Hermite segments at the shared times ``q``.

    Each query belongs to exactly one segment of its channel, and because ``q`` is
    shared and sorted per channel the segment of every (channel, query) pair is a
    run-length code: one ``searchsorted`` of all keys into ``q`` gives the run
    lengths, and ``np.repeat`` expands per-segment polynomial coefficients to the
    queries. Queries outside a channel's keys clamp to its end segments' ends.
    """
    t, v, off = curves.times, curves.values, curves.offsets
    count, n_q = curves.count, q.size
    order = np.argsort(q, kind="stable")
    qs = q[order]
    k = t.size
    n_keys = np.diff(off)
    first = off[:-1]
    last = off[1:] - 1
    is_last = np.zeros(k, dtype=bool)
    is_last[last] = True
    is_first = np.zeros(k, dtype=bool)
    is_first[first] = True
    single = n_keys == 1
    # Segment j starts at key j; single-key channels get one constant pseudo-segment.
    seg_left = np.flatnonzero(~is_last | is_first & is_last)
    pos = np.searchsorted(qs, t, side="left")
    seg_is_single = is_first[seg_left] & is_last[seg_left]
    right = np.where(seg_is_single, seg_left, np.minimum(seg_left + 1, k - 1))
    start = np.where(is_first[seg_left], 0, pos[seg_left])
    end = np.where(is_last[right], n_q, pos[right])
    counts = end - start
    t0 = t[seg_left]
    v0 = v[seg_left]
    v1 = v[right]
    h = t[right] - t0
    h = np.where(seg_is_single, 1.0, h)
    inv_h = 1.0 / h
    if d is None:
        c1 = v1 - v0
        c2 = np.zeros_like(c1)
        c3 = c2
    else:
        dh0 = np.where(seg_is_single, 0.0, d[seg_left] * h)
        dh1 = np.where(seg_is_single, 0.0, d[right] * h)
        dv = v1 - v0
        c1 = dh0
        c2 = 3.0 * dv - 2.0 * dh0 - dh1
        c3 = -2.0 * dv + dh0 + dh1
    s = np.tile(qs, count)
    s -= np.repeat(t0, counts)
    s *= np.repeat(inv_h, counts)
    np.clip(s, 0.0, 1.0, out=s)
    r = np.repeat(c3, counts)
    r *= s
    r += np.repeat(c2, counts)
    r *= s
    r += np.repeat(c1, counts)
    r *= s
    r += np.repeat(v0, counts)
    del single
    out = r.reshape(count, n_q)
    if n_q > 1 and np.any(order != np.arange(n_q)):
        unsorted = np.empty_like(out)
        unsorted[:, order] = out
        return unsorted
    return out
