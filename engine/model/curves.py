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

Per-key interpolation
---------------------
A channel may also carry ``modes``: one code per key (:data:`KEY_MODES`) for the
interval from that key to the next. ``0`` (:data:`INHERIT`) follows the interpolant
the curve is evaluated with (the motion's); ``1`` pchip, ``2`` linear, ``3`` constant
(the key's value held until the next key), ``4`` Bézier (the cubic through the key's
right handle and the next key's left handle, :mod:`engine.model.bezier`) override it.
Derivatives are always PCHIP's rules over all the channel's keys, whatever the
neighbouring intervals' modes, so a pchip interval next to a linear one is shaped
exactly as if all were pchip. ``modes is None`` means every key inherits; evaluation
then costs what it always did.

Handles
-------
A channel may carry ``handles``: one row per key (:mod:`engine.model.bezier`: each
side's offset from its key and its type), read by its Bézier intervals only. ``None``
means every handle is auto-clamped; a channel without Bézier keys evaluates as if it
had none.

Extrapolation
-------------
A channel carries ``extrapolation``, its ``(pre, post)`` infinity codes
(:mod:`engine.model.extrapolation`: constant, the default, linear, cycle, cycle with
offset): how its curve goes on before its first key and after its last. Code that builds
a new channel from an old one's arrays keeps it with :meth:`Channel.with_extrapolation`.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from engine.errors import KeyListError
from engine.model.bezier import (
    HANDLE_COLUMNS,
    BezierPieces,
    ShapeTable,
    bezier_pieces,
    effective_handles,
    frozen_handles,
    handle_columns,
    piece_columns,
    piece_values,
    shape_table,
    table_values,
)
from engine.model.extrapolation import (
    CONSTANT_EXTRAPOLATION,
    CYCLE_OFFSET,
    LINEAR_EXTRAPOLATION,
    NO_EXTRAPOLATION,
    Extrapolation,
    cycled,
    frozen_extrapolation,
    handle_ends,
)
from engine.types import FloatArray as FloatArray
from engine.types import IntArray as IntArray
from engine.types import ModeArray as ModeArray

Interpolant = Literal["pchip", "linear"]
INTERPOLANTS: tuple[Interpolant, ...] = ("pchip", "linear")
KeyMode = Literal["inherit", "pchip", "linear", "constant", "bezier"]
#: Per-key interpolation codes: index into this tuple.
KEY_MODES: tuple[KeyMode, ...] = ("inherit", "pchip", "linear", "constant", "bezier")
INHERIT, PCHIP, LINEAR, CONSTANT, BEZIER = 0, 1, 2, 3, 4


def _canonical_handles(handles: npt.ArrayLike | None, times: FloatArray) -> FloatArray | None:
    """Validated, read-only handle rows (:func:`engine.model.bezier.frozen_handles`), None
    when every handle is auto-clamped (all rows zero: the default)."""
    h = frozen_handles(handles, times)
    return None if h is None or not h.any() else h


def _frozen_modes(modes: npt.ArrayLike | None, size: int) -> ModeArray | None:
    """Validated, read-only int8 codes of length ``size``, or None when all inherit."""
    if modes is None:
        return None
    m = np.array(modes, dtype=np.int8).reshape(-1)
    if m.size != size:
        raise KeyListError(f"{size} keys but {m.size} interpolation modes")
    if m.size and (int(m.min()) < 0 or int(m.max()) >= len(KEY_MODES)):
        raise KeyListError(f"interpolation mode codes must be 0..{len(KEY_MODES) - 1}")
    if not m.any():
        return None
    m.setflags(write=False)
    return m


def _frozen(array: npt.ArrayLike) -> FloatArray:
    out = np.array(array, dtype=np.float64)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class Channel:
    """One channel's keys: ``times`` strictly increasing, ``values`` the same length.

    Both arrays are read-only float64 copies, so a ``Channel`` can be shared freely.
    ``modes`` is None (every key inherits the motion's interpolant) or one int8 code
    per key (:data:`KEY_MODES`, not all 0). ``handles`` is None (every handle
    auto-clamped) or ``(n, 6)`` rows (:mod:`engine.model.bezier`, not all zero), read
    by Bézier intervals. Construct through :meth:`Channel.make`, which validates.
    """

    times: FloatArray
    values: FloatArray
    modes: ModeArray | None = None
    handles: FloatArray | None = None
    extrapolation: Extrapolation = NO_EXTRAPOLATION

    @staticmethod
    def make(times: npt.ArrayLike, values: npt.ArrayLike, modes: npt.ArrayLike | None = None,
             handles: npt.ArrayLike | None = None, extrapolation: object = None) -> Channel:
        """Validate and freeze a key list (``modes``: optional per-key codes, see :data:`KEY_MODES`;
        ``handles``: optional handle rows, see :mod:`engine.model.bezier`; ``extrapolation``:
        ``(pre, post)`` codes or names, :mod:`engine.model.extrapolation`, None: constant).

        Raises
        ------
        KeyListError
            If the arrays differ in length, are empty, hold NaN or infinity, or the
            times do not increase strictly, or ``modes`` has the wrong length or codes,
            or ``handles`` the wrong shape, non-finite numbers or unknown type codes, or
            ``extrapolation`` is not two known modes.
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
        return Channel(t, v, _frozen_modes(modes, t.size), _canonical_handles(handles, t),
                       frozen_extrapolation(extrapolation))

    def mode_codes(self) -> ModeArray:
        """The per-key codes as an array (zeros when ``modes`` is None; a new array)."""
        return np.zeros(self.times.size, dtype=np.int8) if self.modes is None else self.modes.copy()

    def handle_rows(self) -> FloatArray:
        """The handle rows as an array (zeros, auto-clamped, when ``handles`` is None; a new array)."""
        if self.handles is None:
            return np.zeros((self.times.size, HANDLE_COLUMNS))
        return self.handles.copy()

    def handle_points(self) -> FloatArray:
        """Every key's handles as evaluation uses them (automatic types recomputed), absolute:
        ``(n, 4)`` columns left time, left value, right time, right value (a new array)."""
        flat, cyclic = handle_ends(np.array([self.extrapolation], dtype=np.int8))
        return effective_handles(self.times, self.values, np.array([0, self.times.size], dtype=np.intp),
                                 self.handles, flat, cyclic)

    def has_bezier(self) -> bool:
        """Whether some key's interval is Bézier (its handles shape the curve)."""
        return self.modes is not None and bool(np.any(self.modes == BEZIER))

    def with_modes(self, modes: npt.ArrayLike | None) -> Channel:
        """Return a copy with per-key interpolation ``modes`` (codes, one per key), handles kept."""
        return Channel(self.times, self.values, _frozen_modes(modes, self.times.size), self.handles,
                       self.extrapolation)

    def with_handles(self, handles: npt.ArrayLike | None) -> Channel:
        """Return a copy with handle rows ``handles`` (:mod:`engine.model.bezier`; None: auto-clamped)."""
        return Channel(self.times, self.values, self.modes, _canonical_handles(handles, self.times),
                       self.extrapolation)

    def with_extrapolation(self, extrapolation: object) -> Channel:
        """Return a copy with ``(pre, post)`` infinity modes (codes or names; None: constant).

        Raises
        ------
        KeyListError
            If it is not two known modes.
        """
        return Channel(self.times, self.values, self.modes, self.handles, frozen_extrapolation(extrapolation))

    def __len__(self) -> int:
        return int(self.times.size)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Channel):
            return NotImplemented
        if other is self:
            return True
        # Values first: an edit (a key dragged) changes them more often than the times.
        return bool(
            self.values.shape == other.values.shape
            and (self.modes is None) == (other.modes is None)
            and (self.handles is None) == (other.handles is None)
            and self.extrapolation == other.extrapolation
            and np.array_equal(self.values, other.values) and np.array_equal(self.times, other.times)
            and (self.modes is None or other.modes is None or np.array_equal(self.modes, other.modes))
            and (self.handles is None or other.handles is None or np.array_equal(self.handles, other.handles))
        )

    def __hash__(self) -> int:
        modes = b"" if self.modes is None else self.modes.tobytes()
        handles = b"" if self.handles is None else self.handles.tobytes()
        return hash((self.times.tobytes(), self.values.tobytes(), modes, handles, self.extrapolation))

    def evaluate(self, query: npt.ArrayLike, method: Interpolant = "pchip") -> FloatArray:
        """Interpolate the channel at ``query`` (any shape); returns an array of that shape."""
        return interpolate(self.times, self.values, query, method, self.modes, self.handles,
                           self.extrapolation)

    def with_key(self, index: int, time: float, value: float) -> Channel:
        """Return a copy with key ``index`` moved (its mode and handles, relative to it, kept); the
        caller keeps it between its neighbours."""
        t = self.times.copy()
        v = self.values.copy()
        t[index] = time
        v[index] = value
        return Channel.make(t, v, self.modes, self.handles, self.extrapolation)

    def with_inserted(self, time: float, value: float) -> Channel:
        """Return a copy with a new key at ``time``; ``time`` must not equal an existing key.

        The new key takes the mode of the interval it splits (before the first key: inherit)
        and auto-clamped handles.
        """
        i = int(np.searchsorted(self.times, time))
        modes = None
        if self.modes is not None:
            modes = np.insert(self.modes, i, self.modes[i - 1] if i > 0 else INHERIT)
        handles = None if self.handles is None else np.insert(self.handles, i, 0.0, axis=0)
        return Channel.make(np.insert(self.times, i, time), np.insert(self.values, i, value), modes, handles,
                            self.extrapolation)

    def without(self, indices: Sequence[int]) -> Channel:
        """Return a copy without the keys at ``indices`` (at least one key must remain); the
        interval that absorbs a deleted key's keeps its own start key's mode."""
        keep = np.ones(self.times.size, dtype=bool)
        keep[list(indices)] = False
        modes = None if self.modes is None else self.modes[keep]
        handles = None if self.handles is None else self.handles[keep]
        return Channel.make(self.times[keep], self.values[keep], modes, handles, self.extrapolation)


@dataclass(frozen=True, eq=False)
class PackedCurves:
    """Many channels in flat arrays.

    Channel ``c`` owns ``times[offsets[c]:offsets[c + 1]]`` and the same slice of
    ``values`` (and of ``modes``, per-key interpolation codes, or None when every key
    inherits the evaluation's interpolant, and the same rows of ``handles``, ``(K, 6)``
    handle rows, or None when every handle is auto-clamped; ``extrapolation``, ``(count, 2)``
    int8 pre and post codes, or None when every channel is constant both sides: curves
    built by hand without it hold their end values). Every channel has at least
    one key and strictly increasing times (the constructors guarantee it; code building
    one by hand must too, and must carry ``handles`` wherever it carries ``modes``: a
    Bézier key without its row reads as auto-clamped).
    """

    times: FloatArray
    values: FloatArray
    offsets: IntArray
    modes: ModeArray | None = None
    handles: FloatArray | None = None
    extrapolation: npt.NDArray[np.int8] | None = None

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
        modes: ModeArray | None = None
        handles: FloatArray | None = None
        if channels:
            times = np.concatenate([c.times for c in channels])
            values = np.concatenate([c.values for c in channels])
            if any(c.modes is not None for c in channels):
                modes = np.concatenate([np.zeros(len(c), dtype=np.int8) if c.modes is None else c.modes
                                        for c in channels])
            if any(c.handles is not None for c in channels):
                handles = np.concatenate([c.handle_rows() for c in channels])
        else:
            times = np.zeros(0)
            values = np.zeros(0)
        extrapolation = None
        if any(c.extrapolation != NO_EXTRAPOLATION for c in channels):
            extrapolation = np.array([c.extrapolation for c in channels], dtype=np.int8).reshape(-1, 2)
        return PackedCurves(times, values, offsets, modes, handles, extrapolation)

    def channel(self, index: int) -> Channel:
        """Channel ``index`` as a read-only :class:`Channel` (no validation: already valid)."""
        lo, hi = int(self.offsets[index]), int(self.offsets[index + 1])
        modes = None if self.modes is None else _frozen_modes(self.modes[lo:hi], hi - lo)
        times = _frozen(self.times[lo:hi])
        handles = None if self.handles is None else _canonical_handles(self.handles[lo:hi], times)
        ext = NO_EXTRAPOLATION if self.extrapolation is None else \
            (int(self.extrapolation[index, 0]), int(self.extrapolation[index, 1]))
        return Channel(times, _frozen(self.values[lo:hi]), modes, handles, ext)

    def mode_codes(self) -> ModeArray:
        """Per-key codes for every key (zeros when ``modes`` is None; a new array)."""
        return np.zeros(self.times.size, dtype=np.int8) if self.modes is None else self.modes.copy()

    def handle_rows(self) -> FloatArray:
        """Handle rows for every key (zeros, auto-clamped, when ``handles`` is None; a new array)."""
        if self.handles is None:
            return np.zeros((self.times.size, HANDLE_COLUMNS))
        return self.handles.copy()

    def evaluate(
        self,
        query: npt.ArrayLike,
        method: Interpolant = "pchip",
        frames_first: bool = False,
        out: FloatArray | None = None,
    ) -> FloatArray:
        """Interpolate every channel at the same ``query`` times.

        Returns ``(count, len(query))``, or ``(len(query), count)`` when
        ``frames_first`` (the layout per-frame poses want, without a transposing copy).
        Times outside a channel's keys follow its ``extrapolation`` (held end values by
        default; :mod:`engine.model.extrapolation`). ``out``, if given, is a
        writable float64 array of the returned shape that receives the values.
        """
        q = np.asarray(query, dtype=np.float64).reshape(-1)
        return _hermite_shared_grid(self, method, q, frames_first, out)


def interpolate(
    times: npt.ArrayLike,
    values: npt.ArrayLike,
    query: npt.ArrayLike,
    method: Interpolant = "pchip",
    modes: npt.ArrayLike | None = None,
    handles: npt.ArrayLike | None = None,
    extrapolation: Extrapolation = NO_EXTRAPOLATION,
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
    modes
        Optional per-key interpolation codes (:data:`KEY_MODES`), one per key; keys
        with code 0 follow ``method``.
    handles
        Optional ``(n, 6)`` handle rows (:mod:`engine.model.bezier`) for Bézier keys;
        None: auto-clamped.
    extrapolation
        ``(pre, post)`` codes (:mod:`engine.model.extrapolation`); constant by default.

    Returns
    -------
    numpy.ndarray
        Values with the shape of ``query``.
    """
    q = np.asarray(query, dtype=np.float64)
    t = np.asarray(times, dtype=np.float64).reshape(-1)
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    m = None if modes is None else np.asarray(modes, dtype=np.int8).reshape(-1)
    h = None if handles is None else np.asarray(handles, dtype=np.float64).reshape(-1, HANDLE_COLUMNS)
    ext = None if tuple(extrapolation) == NO_EXTRAPOLATION else np.array([extrapolation], dtype=np.int8)
    packed = PackedCurves(t, v, np.array([0, t.size], dtype=np.intp), m, h, ext)
    return packed.evaluate(q.reshape(-1), method).reshape(q.shape)


#: Values evaluated per block in :func:`_hermite_shared_grid`: small enough that a
#: block's temporaries stay in the CPU cache (and are recycled by the allocator
#: instead of faulted in afresh), large enough that numpy's per-call overhead is small.
_BLOCK_VALUES = 1 << 15
#: Keys per group for the per-key work (derivatives, pieces, runs), for the same reason.
_BLOCK_KEYS = 1 << 15


def _first_last(offsets: IntArray) -> tuple[IntArray, IntArray]:
    """Global indices of each channel's first and last key."""
    return offsets[:-1], offsets[1:] - 1


def _widths_and_slopes(curves: PackedCurves) -> tuple[FloatArray, FloatArray]:
    """``h[g] = t[g+1] - t[g]`` and the slope of every consecutive key pair, as whole-array
    differences: the pairs that straddle two channels are meaningless (possibly
    infinite) and every user overwrites or discards them."""
    t, v = curves.times, curves.values
    h = t[1:] - t[:-1]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        slope = (v[1:] - v[:-1]) / h
    return h, slope


def _harmonic_slopes(m0: FloatArray, m1: FloatArray, h0: FloatArray, h1: FloatArray) -> FloatArray:
    """PCHIP's interior derivative from the slopes ``m0``, ``m1`` and widths ``h0``, ``h1`` of
    the segments before and after each key (NaN where it is zero by 0 * inf or 0 / 0:
    callers zero those). One implementation for every caller, so the same bits.

    (w1 + w2) / (w1 / m0 + w2 / m1) with w1 = 2 h1 + h0, w2 = h1 + 2 h0, as
    3 (h0 + h1) m0 m1 / (w1 m1 + w2 m0): one division, in place. Only used where m0 and
    m1 have the same sign, so the denominator is never 0; zero where the slopes differ in
    sign or one is zero, arithmetically (a masked copy is several times slower on
    unpredictable masks). Call within an errstate that ignores float warnings.
    """
    product = m0 * m1
    w1 = h1 * 2.0
    w1 += h0
    w2 = h0 * 2.0
    w2 += h1
    w1 *= m1
    w2 *= m0
    w1 += w2  # the denominator
    harmonic = h0 + h1
    harmonic *= 3.0
    harmonic *= product
    harmonic /= w1
    harmonic *= product > 0.0
    return harmonic


def _end_slopes(m0: FloatArray, m1: FloatArray, h0: FloatArray, h1: FloatArray) -> FloatArray:
    """PCHIP's three-point end derivative from the end segment (slope ``m0``, width ``h0``)
    and its neighbour (``m1``, ``h1``), shape preserving (call within an errstate that
    ignores float warnings)."""
    edge = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    sign0 = np.sign(m0)
    edge = np.where(np.sign(edge) != sign0, 0.0, edge)
    clip = (sign0 != np.sign(m1)) & (np.abs(edge) > np.abs(3.0 * m0))
    result: FloatArray = np.where(clip, 3.0 * m0, edge)
    return result


def key_derivatives(
    curves: PackedCurves,
    method: Interpolant,
    widths_and_slopes: tuple[FloatArray, FloatArray] | None = None,
) -> FloatArray | None:
    """Key derivatives for Hermite evaluation, vectorised over all keys (None: linear).

    The rules are :class:`scipy.interpolate.PchipInterpolator`'s: at an interior key
    the Fritsch-Carlson weighted harmonic mean of the neighbouring slopes, zero
    where they differ in sign or one is zero; at the ends the three-point
    shape-preserving formula; a two-key channel is a straight line. The interior
    formula runs on whole arrays (slices, no fancy indexing); its values at channel
    boundaries mix two channels and are overwritten by the end rule.
    """
    if method not in INTERPOLANTS:
        raise ValueError(f"unknown interpolant {method!r}; known: {', '.join(INTERPOLANTS)}")
    if method == "linear":
        return None
    off = curves.offsets
    k = curves.times.size
    d = np.zeros(k)
    if k < 2:
        return d
    h, m = widths_and_slopes if widths_and_slopes is not None else _widths_and_slopes(curves)
    if k > 2:
        m0, m1, h0, h1 = m[:-1], m[1:], h[:-1], h[1:]
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            harmonic = _harmonic_slopes(m0, m1, h0, h1)
        nan = np.isnan(harmonic)
        if nan.any():
            harmonic[nan] = 0.0
        d[1:-1] = harmonic
    first, last = _first_last(off)
    several = (last - first) >= 1
    starts, ends = first[several], last[several]
    d[first] = 0.0  # single-key channels, and a clean slate for the end rule
    d[last] = 0.0
    if starts.size:
        # Both ends of every channel at once: the end segment (0) and its neighbour
        # (1); for a two-key channel the neighbour is a dummy the ``three`` mask discards.
        sel = np.concatenate([starts, ends])
        seg0 = np.concatenate([starts, ends - 1])
        seg1 = np.concatenate([np.minimum(starts + 1, k - 2), np.maximum(ends - 2, 0)])
        three = np.tile(ends - starts >= 2, 2)
        e_m0, e_m1, e_h0, e_h1 = m[seg0], m[seg1], h[seg0], h[seg1]
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            edge = _end_slopes(e_m0, e_m1, e_h0, e_h1)
        d[sel] = np.where(three, edge, e_m0)
    return d


def _pieces(
    curves: PackedCurves, d: FloatArray | None, widths_and_slopes: tuple[FloatArray, FloatArray]
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Every key's piece as a polynomial in ``u = q - t_g``: ``(c0, c1, c2, c3)``.

    Piece ``g`` is the segment from key ``g`` to the next key of its channel (the
    Hermite cubic rescaled by the segment width, so evaluation needs no division);
    at a channel's last key it is the constant that holds the end value. Queries
    before a channel's first key are handled by the caller clamping ``u`` at 0.
    """
    v, off = curves.values, curves.offsets
    k = v.size
    c1 = np.empty(k)
    c2 = np.zeros(k)
    c3 = np.zeros(k)
    if k > 1:
        h, slope = widths_and_slopes
        if d is None:
            c1[:-1] = slope
        else:
            d0, d1 = d[:-1], d[1:]
            c1[:-1] = d0
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                inv_h = 1.0 / h
                # c2 = (3 slope - 2 d0 - d1) / h, c3 = (d0 + d1 - 2 slope) / h**2, in place
                square = c2[:-1]
                np.multiply(slope, 3.0, out=square)
                square -= d0
                square -= d0
                square -= d1
                square *= inv_h
                cube = c3[:-1]
                np.add(d0, d1, out=cube)
                cube -= slope
                cube -= slope
                cube *= inv_h
                cube *= inv_h
    # The pair (g, g + 1) at a channel's last key straddles two channels: the
    # piece there is the constant end value instead.
    last = off[1:] - 1
    c1[last] = 0.0
    c2[last] = 0.0
    c3[last] = 0.0
    return v, c1, c2, c3


#: Key widths and slopes within these bounds (and above their reciprocal) keep every
#: piece coefficient finite (see :func:`values_at_own_keys`).
_TAME = 1e100


def values_at_own_keys(curves: PackedCurves) -> npt.NDArray[np.bool_]:
    """Per channel, whether :meth:`PackedCurves.evaluate` at the channel's own key times
    gives its key values exactly (bit for bit), with either interpolant and any modes.

    Parameters
    ----------
    curves
        Packed channels (not modified).

    Returns
    -------
    numpy.ndarray
        ``(count,)`` bools; True where evaluating can be skipped.

    Notes
    -----
    At a key the piece's argument ``u = q - t_g`` is exactly +0, so the value is the key
    value ``c0`` plus a Horner sum of finite coefficients times +0: a signed zero, which
    leaves a nonzero ``c0`` unchanged. The coefficients are finite when every key width
    lies in [1e-100, 1e100] and every slope is at most 1e100 in magnitude (PCHIP
    derivatives are at most three times the neighbouring slopes). A channel with a key
    value of exactly 0 (where the zero's sign would depend on the coefficients) or
    outside those bounds gets False: evaluate it.
    """
    t, v, off = curves.times, curves.values, curves.offsets
    if curves.count == 0:
        return np.zeros(0, dtype=bool)
    bad = (v == 0.0).astype(np.intp)
    if curves.modes is not None:
        bad += curves.modes == BEZIER  # handles are not bounded like slopes: evaluate
    if t.size > 1:
        h = t[1:] - t[:-1]
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            slope = (v[1:] - v[:-1]) / h
        wild = ~((h >= 1.0 / _TAME) & (h <= _TAME) & (np.abs(slope) <= _TAME))
        wild[off[1:-1] - 1] = False  # pairs straddling two channels
        bad[1:] += wild  # counted at the pair's second key: within its channel
    return np.asarray(np.add.reduceat(bad, off[:-1]) == 0, dtype=np.bool_)


def own_key_values_exact(t: list[float], v: list[float], lo: int, hi: int) -> bool:
    """Whether :func:`scalar_values_at` of the keys ``t``, ``v`` (no per-key modes, either
    interpolant) at their own key times ``t[lo:hi]`` gives exactly (bit for bit) ``v[lo:hi]``:
    :func:`values_at_own_keys`' rule, in Python floats, for a few keys (a key drag's window).

    True when every value ``v[lo:hi]`` is nonzero and every key width of ``t`` lies in
    [1e-100, 1e100] with every slope at most 1e100 in magnitude: the pieces' coefficients are
    then finite, ``u`` is +0 at a key, and a nonzero key value plus a signed zero is the key
    value. ``t`` strictly increasing (the caller's obligation)."""
    if any(x == 0.0 for x in v[lo:hi]):
        return False
    for g in range(len(t) - 1):
        h = t[g + 1] - t[g]
        if not (1.0 / _TAME <= h <= _TAME and abs((v[g + 1] - v[g]) / h) <= _TAME):
            return False  # NaN too
    return True


def _sign(x: float) -> float:
    """``np.sign`` of one float (NaN for NaN)."""
    return 1.0 if x > 0.0 else -1.0 if x < 0.0 else 0.0 if x == 0.0 else math.nan


def _divided(a: float, b: float) -> float:
    """``a / b`` as numpy divides (IEEE: no exception at ``b == 0``)."""
    if b != 0.0:
        return a / b
    if a == 0.0 or a != a:
        return math.nan
    return math.copysign(math.inf, a) * math.copysign(1.0, b)


def _scalar_derivative(t: list[float], v: list[float], j: int) -> float:
    """:func:`key_derivatives` (PCHIP) at key ``j`` of one channel's keys, in Python floats:
    the same IEEE operations in the same order, so the same bits."""
    n = len(t)
    if n == 1:
        return 0.0

    def width(g: int) -> float:
        return t[g + 1] - t[g]

    def slope(g: int) -> float:
        return (v[g + 1] - v[g]) / width(g)  # widths are > 0 (strictly increasing times)

    if j == 0 or j == n - 1:
        seg0, seg1 = (0, 1) if j == 0 else (n - 2, n - 3)
        if n == 2:
            return slope(seg0)
        e_m0, e_m1, e_h0, e_h1 = slope(seg0), slope(seg1), width(seg0), width(seg1)
        edge = ((2.0 * e_h0 + e_h1) * e_m0 - e_h0 * e_m1) / (e_h0 + e_h1)
        sign0 = _sign(e_m0)
        if _sign(edge) != sign0:
            edge = 0.0
        if sign0 != _sign(e_m1) and abs(edge) > abs(3.0 * e_m0):
            edge = 3.0 * e_m0
        return edge
    m0, m1, h0, h1 = slope(j - 1), slope(j), width(j - 1), width(j)
    product = m0 * m1
    w1 = (h1 * 2.0 + h0) * m1 + (h0 * 2.0 + h1) * m0
    harmonic = _divided((h0 + h1) * 3.0 * product, w1) * (1.0 if product > 0.0 else 0.0)
    return 0.0 if harmonic != harmonic else harmonic


def _scalar_piece(t: list[float], v: list[float], g: int, mode: int) -> tuple[float, float, float]:
    """The coefficients ``(c1, c2, c3)`` of piece ``g`` of one channel for key mode ``mode``
    (PCHIP, LINEAR or CONSTANT; at the last key the constant end value), in Python floats:
    the same IEEE operations in the same order as :func:`_pieces` and :func:`_mixed_pieces`."""
    if g == len(t) - 1 or mode == CONSTANT:
        return (0.0, 0.0, 0.0)
    h = t[g + 1] - t[g]
    slope = (v[g + 1] - v[g]) / h
    if mode == LINEAR:
        return (slope, 0.0, 0.0)
    d0, d1 = _scalar_derivative(t, v, g), _scalar_derivative(t, v, g + 1)
    inv_h = 1.0 / h
    return (d0, (slope * 3.0 - d0 - d0 - d1) * inv_h, (d0 + d1 - slope - slope) * inv_h * inv_h)


def scalar_value_at(t: list[float], v: list[float], modes: list[int] | None, q: float,
                  method: Interpolant) -> float:
    """One channel's value at one finite time ``q``, exactly (bit for bit) what
    :meth:`PackedCurves.evaluate` gives, in Python floats: for a few keys (those
    :func:`engine.method.sampling.keys_near` picks), where numpy's per-call cost is
    most of the work. ``modes``: the per-key codes, None when every key inherits.

    ``q`` must not be -0.0: there the packed evaluation's zero signs depend on the other
    channels it is packed with (whether any starts later and clamps ``u``)."""
    g = max(bisect.bisect_right(t, q) - 1, 0)  # the piece: the last key at or before q
    u = max(q - t[g], 0.0)  # before the first key: clamped, the end value held
    mixed = modes is not None and any(modes)
    if mixed and modes is not None and BEZIER in modes:
        raise ValueError("Bézier keys need their handles: evaluate them packed")
    mode = modes[g] if mixed and modes is not None and g < len(t) - 1 else INHERIT
    if mode == INHERIT:
        mode = PCHIP if method == "pchip" else LINEAR
    c1, c2, c3 = _scalar_piece(t, v, g, mode)
    if not mixed and method == "linear":  # the linear interpolant's two-coefficient pieces
        return c1 * u + v[g]
    return ((c3 * u + c2) * u + c1) * u + v[g]


def scalar_values_at(t: list[float], v: list[float], queries: Sequence[float],
                   method: Interpolant) -> list[float]:
    """:func:`scalar_value_at` (no per-key modes) at each of ``queries``: the same operations,
    each piece's coefficients computed once for the queries it covers (a few keys' worth
    of queries, as after a key drag)."""
    mode = PCHIP if method == "pchip" else LINEAR
    pieces: dict[int, tuple[float, float, float]] = {}
    out: list[float] = []
    for q in queries:
        g = max(bisect.bisect_right(t, q) - 1, 0)
        u = max(q - t[g], 0.0)
        piece = pieces.get(g)
        if piece is None:
            piece = pieces[g] = _scalar_piece(t, v, g, mode)
        c1, c2, c3 = piece
        if method == "linear":  # the two-coefficient pieces (an end value: c1 = 0)
            out.append(c1 * u + v[g])
        else:
            out.append(((c3 * u + c2) * u + c1) * u + v[g])
    return out


def values_at_one_frame(curves: PackedCurves, q: float, method: Interpolant) -> FloatArray | None:
    """Every channel's value at one finite time ``q``, ``(count,)``: exactly (bit for bit)
    what :meth:`PackedCurves.evaluate` gives there, for many channels at once.

    Parameters
    ----------
    curves
        Packed channels (not modified).
    q
        One finite time.
    method
        The interpolant.

    Returns
    -------
    numpy.ndarray or None
        A fresh array; None when some key has its own mode, some channel another
        extrapolation than constant, or ``q`` is -0.0 (the
        caller evaluates packed: per-key modes take the mixed pieces, and at -0.0 the
        zero signs depend on the channels packed together).

    Notes
    -----
    The packed evaluation computes every key's derivative and piece; one time needs
    per channel only its piece (the last key at or before ``q``) and the derivatives
    at the piece's two keys. Those are computed here by the same IEEE operations in
    the same order as :func:`key_derivatives` and :func:`_pieces` (both PCHIP rules
    evaluated for every channel, the applicable one chosen), then Horner's rule as
    :func:`_expand_pieces` runs it.
    """
    if method not in INTERPOLANTS:
        raise ValueError(f"unknown interpolant {method!r}; known: {', '.join(INTERPOLANTS)}")
    if (curves.modes is not None and curves.modes.any()) or (q == 0.0 and math.copysign(1.0, q) < 0.0) \
            or (curves.extrapolation is not None and curves.extrapolation.any()):
        return None
    t, v, off = curves.times, curves.values, curves.offsets
    if t.size < 2:
        return None  # no segment at all: evaluated packed
    first, last = off[:-1], off[1:] - 1
    n = last - first + 1
    at_or_before = np.add.reduceat((t <= q).astype(np.intp), first)
    g = first + np.minimum(np.maximum(at_or_before - 1, 0), n - 1)  # the piece's key
    u = q - t[g]
    np.maximum(u, 0.0, out=u)  # before the first key: the end value held
    end = g == last
    k = g.size
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        # Both keys of every piece in one pass (half the numpy calls); a channel's last
        # key's piece is the constant end value (its coefficients zeroed below).
        d, widths, slopes = _derivative_at(t, v, np.concatenate([g, g + 1]), np.tile(first, 2),
                                           np.tile(last, 2))
        h, slope = widths[:k], slopes[:k]
        if method == "linear":
            c1 = np.where(end, 0.0, slope)
            out: FloatArray = c1 * u
            out += v[g]
            return out
        d0, d1 = d[:k], d[k:]
        inv_h = 1.0 / h
        c2 = slope * 3.0
        c2 -= d0
        c2 -= d0
        c2 -= d1
        c2 *= inv_h
        c3 = d0 + d1
        c3 -= slope
        c3 -= slope
        c3 *= inv_h
        c3 *= inv_h
        c1 = np.where(end, 0.0, d0)
        c2 = np.where(end, 0.0, c2)
        c3 = np.where(end, 0.0, c3)
        r = c3 * u
        r += c2
        r *= u
        r += c1
        r *= u
        result: FloatArray = r + v[g]
    return result


def _derivative_at(t: FloatArray, v: FloatArray, j: IntArray, first: IntArray,
                   last: IntArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """:func:`key_derivatives` (PCHIP) at global keys ``j`` (channel bounds ``first`` and
    ``last`` per entry), with the width and slope of the segment from each (the same
    operations in the same order, so the same bits; called within an errstate that
    ignores float warnings, with at least two keys in all)."""
    # The segments from keys j - 2 .. j + 1 (clamped into the arrays: a clamped one is
    # never chosen), gathered once: widths and slopes (4, K).
    seg = np.stack([j - 2, j - 1, j, j + 1])
    np.clip(seg, 0, t.size - 2, out=seg)
    h = t[seg + 1] - t[seg]
    m = (v[seg + 1] - v[seg]) / h
    # Interior: the weighted harmonic mean (zero where the slopes differ in sign or one is zero).
    harmonic = _harmonic_slopes(m[1], m[2], h[1], h[2])
    harmonic[np.isnan(harmonic)] = 0.0
    # The ends: the three-point formula on the end segment (0) and its neighbour (1).
    at_start = j == first
    e_m0, e_h0 = np.where(at_start, m[2], m[1]), np.where(at_start, h[2], h[1])
    e_m1, e_h1 = np.where(at_start, m[3], m[0]), np.where(at_start, h[3], h[0])
    edge = np.where(last - first >= 2, _end_slopes(e_m0, e_m1, e_h0, e_h1), e_m0)
    at_end = at_start | (j == last)
    d: FloatArray = np.where(last == first, 0.0, np.where(at_end, edge, harmonic))
    return d, h[2], m[2]


def effective_modes(modes: ModeArray, method: Interpolant) -> ModeArray:
    """Per-key codes with ``INHERIT`` replaced by ``method``'s code (a new array)."""
    out = np.array(modes, dtype=np.int8)
    out[out == INHERIT] = PCHIP if method == "pchip" else LINEAR
    return out


def _mixed_pieces(
    curves: PackedCurves, modes: ModeArray, method: Interpolant,
    widths_and_slopes: tuple[FloatArray, FloatArray],
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """:func:`_pieces` where keys choose their interval's interpolation: PCHIP pieces
    everywhere, then linear and constant intervals overwritten (vectorised)."""
    if method not in INTERPOLANTS:
        raise ValueError(f"unknown interpolant {method!r}; known: {', '.join(INTERPOLANTS)}")
    eff = effective_modes(modes, method)
    d = key_derivatives(curves, "pchip", widths_and_slopes)
    c0, c1, c2, c3 = _pieces(curves, d, widths_and_slopes)
    k = c0.size
    if k > 1:
        flat = eff[:-1] != PCHIP
        lin = np.flatnonzero(eff[:-1] == LINEAR)
        c1[lin] = widths_and_slopes[1][lin]
        c1[:-1][eff[:-1] == CONSTANT] = 0.0
        c2[:-1][flat] = 0.0
        c3[:-1][flat] = 0.0
        last = curves.offsets[1:] - 1  # the end-value constants again (a straddling pair)
        c1[last] = 0.0
    return c0, c1, c2, c3


def piece_coefficients(curves: PackedCurves,
                       method: Interpolant) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Every key's polynomial piece ``(c0, c1, c2, c3)`` in ``u = q - t_g``, as
    :meth:`PackedCurves.evaluate` computes them (the same bits): between key ``g`` and the next
    key of its channel the value is ``((c3 u + c2) u + c1) u + c0``; at a channel's last key the
    constant end value. Not for Bézier intervals (solved, not a polynomial in ``u``) nor for
    extrapolation, which the caller must exclude (``Channel.has_bezier``, ``extrapolation``).
    """
    widths_and_slopes = _widths_and_slopes(curves)
    if curves.modes is not None and curves.modes.any():
        return _mixed_pieces(curves, curves.modes, method, widths_and_slopes)
    return _pieces(curves, key_derivatives(curves, method, widths_and_slopes), widths_and_slopes)


def _uniform_grid(q: FloatArray) -> tuple[float, float] | None:
    """``(q0, step)`` when sorted ``q`` is exactly ``q0 + step * arange(n)`` (whole frames), else None."""
    n = q.size
    if n < 2:
        return None
    q0, step = float(q[0]), float(q[1] - q[0])
    if step > 0.0 and np.array_equal(q, q0 + step * np.arange(n)):
        return q0, step
    return None


def _queries_before(q: FloatArray, t: FloatArray, grid: tuple[float, float] | None) -> IntArray:
    """For every key time, how many sorted queries ``q`` lie strictly before it.

    Equals ``np.searchsorted(q, t, side="left")``. On a uniform ``grid`` (from
    :func:`_uniform_grid`) the position is computed arithmetically and corrected by
    one exact comparison each way, several times faster than a binary search per key.
    """
    if grid is None:
        return np.searchsorted(q, t, side="left")
    n = q.size
    q0, step = grid
    j = t - q0
    with np.errstate(over="ignore"):  # a tiny step: far keys go to +-inf, then clip
        j /= step
    np.ceil(j, out=j)
    # The division may round across a grid point: correct by one exact comparison
    # each way on the (virtually extended) grid q0 + step * j, then clip to 0..n.
    with np.errstate(invalid="ignore"):  # inf * step - inf for keys far off the grid
        j += q0 + step * j < t
        j -= q0 + step * (j - 1.0) >= t
    np.maximum(j, 0.0, out=j)
    np.minimum(j, float(n), out=j)
    return j.astype(np.intp)


def _expand_pieces(
    t: FloatArray,
    pieces: tuple[FloatArray, ...],
    runs: IntArray,
    q_tiled: FloatArray,
    clamp_start: bool,
    dest: FloatArray,
) -> None:
    """Evaluate consecutive pieces over their runs of queries into ``dest``.

    Piece ``g`` (time ``t[g]``, coefficients ``pieces[i][g]`` of ``u**i``) covers
    ``runs[g]`` consecutive queries; ``q_tiled`` holds the queries in the same flat
    order. ``np.repeat`` expands each coefficient to its queries, then Horner's
    rule, written to ``dest`` (``(channels, queries)``, any strides, e.g. a
    transposed view of a frames-first result). ``clamp_start`` clamps ``u``
    at 0, for queries before a channel's first key.
    """
    u = np.repeat(t, runs)
    np.subtract(q_tiled[: u.size], u, out=u)
    if clamp_start:
        np.maximum(u, 0.0, out=u)
    r = np.repeat(pieces[-1], runs)
    for c in pieces[-2:0:-1]:
        r *= u
        r += np.repeat(c, runs)
    r *= u
    if dest.flags.c_contiguous:
        np.add(r.reshape(dest.shape), np.repeat(pieces[0], runs).reshape(dest.shape), out=dest)
    else:  # a strided (transposed) destination: add contiguously, then one copy
        r += np.repeat(pieces[0], runs)
        dest[...] = r.reshape(dest.shape)


def _only_bezier(modes: ModeArray, last: IntArray) -> bool:
    """Whether every key but each channel's last starts a Bézier interval, and some does (a
    group of one-key channels has no interval: it takes the ordinary pieces, whose zero signs
    the scalar evaluation reproduces)."""
    other = modes != BEZIER
    other[last] = False
    starts = ~other
    starts[last] = False
    return not bool(other.any()) and bool(starts.any())


def _evaluate_group(
    curves: PackedCurves, a: int, b: int, method: Interpolant, qs: FloatArray, q_tiled: FloatArray,
    block: int, grid: tuple[float, float] | None, out: FloatArray, frames_first: bool,
) -> None:
    """Evaluate channels ``a..b-1`` at sorted ``qs`` into their rows (or columns) of ``out``."""
    off = curves.offsets
    p0, p1 = int(off[a]), int(off[b])
    sub = PackedCurves(curves.times[p0:p1], curves.values[p0:p1], off[a: b + 1] - p0)
    t, sub_off = sub.times, sub.offsets
    n_q = qs.size
    # Per key: derivatives, polynomial pieces and runs.
    modes = None if curves.modes is None else curves.modes[p0:p1]
    pieces: tuple[FloatArray, ...] = ()
    first, last = _first_last(sub_off)
    # Every interval Bézier: no polynomial pieces at all (each channel's end value is held
    # after its last key; the Bézier pieces write every other value).
    all_bezier = modes is not None and _only_bezier(modes, last)
    if all_bezier:
        pass
    elif modes is not None and modes.any():
        pieces = _mixed_pieces(sub, modes, method, _widths_and_slopes(sub))
    else:
        widths_and_slopes = _widths_and_slopes(sub)
        d = key_derivatives(sub, method, widths_and_slopes)
        c0, c1, c2, c3 = _pieces(sub, d, widths_and_slopes)
        pieces = (c0, c1) if d is None else (c0, c1, c2, c3)
    pos = _queries_before(qs, t, grid)
    # Runs: piece g covers the queries from key g (from the first query, for a
    # channel's first key) to the next key of its channel (to the last query).
    runs = np.empty_like(pos)
    runs[:-1] = pos[1:]
    runs[last] = n_q
    runs -= pos
    clamp_start = bool(np.any(pos[first]))  # some channel starts after the first query
    runs[first] += pos[first]
    if all_bezier:
        # Only what the Bézier pieces leave: each channel's end value from its last key on, and
        # its first value before its first key (the pieces write every other value).
        tail = n_q - pos[last]
        head = pos[first]
        lanes = np.arange(a, b)
        lane = np.concatenate([np.repeat(lanes, tail), np.repeat(lanes, head)])
        column = np.concatenate([_ranges(pos[last], tail), _ranges(np.zeros_like(head), head)])
        value = np.concatenate([np.repeat(sub.values[last], tail), np.repeat(sub.values[first], head)])
        if frames_first:
            out[column, lane] = value
        else:
            out[lane, column] = value
    # Per value: blocks of channels, so the expanded temporaries stay in cache.
    for c in range(0, b - a, block) if not all_bezier else ():
        e = min(c + block, b - a)
        k0, k1 = int(sub_off[c]), int(sub_off[e])
        dest = out[:, a + c: a + e].T if frames_first else out[a + c: a + e]
        _expand_pieces(t[k0:k1], tuple(x[k0:k1] for x in pieces), runs[k0:k1], q_tiled, clamp_start, dest)
    if modes is not None:
        handles = None if curves.handles is None else curves.handles[p0:p1]
        dest_ab = out[:, a:b].T if frames_first else out[a:b]
        _overwrite_bezier(sub, modes, handles, pos, runs, qs, dest_ab, grid, (curves, (a, b)))


@dataclass(frozen=True)
class _BezierSetup:
    """What a group of channels' Bézier intervals need whatever the queries: the intervals'
    first keys ``g`` (group-local), their channels, whether each is its channel's first,
    their pieces, and (keys all on whole frames) their :func:`shape_table`."""

    g: IntArray
    channel: IntArray
    starts_channel: npt.NDArray[np.bool_]
    pieces: BezierPieces
    table: ShapeTable | None


def _bezier_setup(memo_owner: PackedCurves, span: tuple[int, int], curves: PackedCurves, modes: ModeArray,
                  handles: FloatArray | None) -> _BezierSetup:
    """The :class:`_BezierSetup` of ``curves`` (channels ``span`` of ``memo_owner``, whose
    extrapolation says which end handles are flat), computed once per ``memo_owner`` and span
    and kept on it (the curves are immutable: sampling the same curves again, a playback or a
    second grid, reuses the handles, pieces and table)."""
    memo: dict[tuple[int, int], _BezierSetup] = memo_owner.__dict__.setdefault("_bezier_memo", {})
    setup = memo.get(span)
    if setup is not None:
        return setup
    ext = memo_owner.extrapolation
    ends = None if ext is None else handle_ends(ext[span[0]:span[1]])
    setup = _new_bezier_setup(curves, modes, handles, ends)
    memo[span] = setup
    return setup


def _new_bezier_setup(curves: PackedCurves, modes: ModeArray, handles: FloatArray | None,
                      ends: tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]] | None) -> _BezierSetup:
    """:func:`_bezier_setup` computed."""
    first, last = _first_last(curves.offsets)
    bez = modes == BEZIER
    bez[last] = False  # a channel's last key starts no interval
    g = np.flatnonzero(bez)
    channel = np.searchsorted(curves.offsets, g, side="right") - 1
    t, v = curves.times, curves.values
    flat_ends, cyclic = (None, None) if ends is None else ends
    lt, lv, rt, rv = handle_columns(t, v, curves.offsets, handles, flat_ends, cyclic)
    g1 = g + 1
    t0, t1 = t[g], t[g1]
    pieces = piece_columns(t0, v[g], t1, v[g1], (rt[g], rv[g], lt[g1], lv[g1]))
    whole = (bool(np.all(np.floor(t0) == t0)) and bool(np.all(np.floor(t1) == t1))
             and bool(np.all(np.abs(t0) < 2.0**52)))
    table = shape_table(pieces) if whole and g.size else None
    return _BezierSetup(g, channel, g == first[channel], pieces, table)


def _table_values_into(setup: _BezierSetup, hit: IntArray | None, g: IntArray, channel: IntArray,
                       pos: IntArray, n: IntArray, first_q: float, table: ShapeTable, row: int,
                       flat_dest: FloatArray, before_first: IntArray) -> None:
    """:func:`_overwrite_bezier`'s whole-frame path into a C-contiguous ``(count, n_q)`` result
    (``flat_dest`` its flat view, ``row`` its row length; ``n`` each piece's run of queries):
    each piece's values from its queries at and after its first key (``before_first``: each
    piece's count of the queries before its channel's first key, which its run includes, left
    as the caller evaluated them: the key's value), one index per value into the shape table
    and one into the result."""
    pieces = setup.pieces
    _t0, _w, _a1, _a2, _a3, v0, c1, c2, c3 = pieces
    inverse, t_start, _last, params = table
    start = pos[g]  # the first query at or after the piece's key
    n = n - before_first
    if hit is not None:  # some pieces have no queries: those that do
        v0, c1, c2, c3 = v0.take(hit), c1.take(hit), c2.take(hit), c3.take(hit)
        shape_first = t_start.take(inverse.take(hit))
        key_frame = pieces[0].take(hit).astype(np.int64)
    else:
        shape_first = t_start.take(inverse)
        key_frame = pieces[0].astype(np.int64)
    ends = np.cumsum(n)
    before = ends - n  # each run's first value's place among all the values
    # Value j of the call (piece p's run) takes table entry table_shift[p] + j: the piece's
    # shape's first entry plus its first query's offset from the key, less its run's place.
    table_shift = shape_first - key_frame
    table_shift += int(first_q)
    table_shift += start
    table_shift -= before
    # Where each piece's run goes in the result; runs that follow one another there (a
    # channel's Bézier pieces) form stretches, each copied as one slice.
    dest_first = channel * row
    dest_first += start
    dest_stop = dest_first + n
    cuts = np.flatnonzero(dest_first[1:] != dest_stop[:-1]) + 1  # pieces that start a stretch
    slices = cuts.size <= max(_MAX_STRETCHES, g.size // 8)
    # Python ints for the per-stretch bookkeeping (a handful of stretches per block).
    stretch_starts = [0, *cuts.tolist()] if slices else []
    first_list = dest_first.tolist() if slices else []
    stop_list = dest_stop.tolist() if slices else []
    before_list = before.tolist() if slices else []
    place = np.arange(max(_BLOCK_VALUES, int(n.max()) if n.size else 0))
    stretch = 0  # the stretch the block's first piece is in
    p0 = 0
    while p0 < g.size:  # blocks of pieces with about _BLOCK_VALUES values: temporaries in cache
        done = int(before[p0])
        p1 = max(int(np.searchsorted(ends, done + _BLOCK_VALUES, side="right")), p0 + 1)
        runs_here = n[p0:p1]
        total = int(ends[p1 - 1]) - done
        if total:
            index = np.repeat(table_shift[p0:p1] + done, runs_here)
            index += place[:total]
            s = params.take(index)
            # horner_into's operations, the last one (+ c0) written straight into the result.
            r = np.repeat(c3[p0:p1], runs_here)  # each piece's coefficients over its run
            r *= s
            r += np.repeat(c2[p0:p1], runs_here)
            r *= s
            r += np.repeat(c1[p0:p1], runs_here)
            r *= s
            c0 = np.repeat(v0[p0:p1], runs_here)
            if slices:
                while stretch + 1 < len(stretch_starts) and stretch_starts[stretch + 1] <= p0:
                    stretch += 1
                k = stretch
                while k < len(stretch_starts) and stretch_starts[k] < p1:
                    a = max(stretch_starts[k], p0)
                    b = min(stretch_starts[k + 1] if k + 1 < len(stretch_starts) else g.size, p1)
                    lo, hi = first_list[a], stop_list[b - 1]
                    at = before_list[a] - done
                    np.add(r[at: at + hi - lo], c0[at: at + hi - lo], out=flat_dest[lo:hi])
                    k += 1
            else:
                r += c0
                flat = np.repeat(dest_first[p0:p1] - before[p0:p1], runs_here)
                flat += place[:total]
                flat_dest[flat] = r
        p0 = p1


#: Runs of a call's pieces are copied as slices when they form at most this many stretches (or
#: an eighth of the pieces); more (runs with gaps between them) are scattered value by value.
_MAX_STRETCHES = 64


def _overwrite_bezier(curves: PackedCurves, modes: ModeArray, handles: FloatArray | None, pos: IntArray,
                      runs: IntArray, qs: FloatArray, dest: FloatArray,
                      grid: tuple[float, float] | None = None,
                      memo: tuple[PackedCurves, tuple[int, int]] | None = None) -> None:
    """Write the values of the Bézier intervals of ``curves`` into ``dest`` (``(count, n_q)``,
    any strides), over what the polynomial pieces left there: each interval's run of the
    sorted queries ``qs`` (``pos``, ``runs`` as :func:`_evaluate_group` computes them;
    ``grid`` :func:`_uniform_grid`'s of ``qs``; ``memo``: the curves and channel span whose
    :func:`_bezier_setup` ``curves`` is, to keep it there)."""
    owner, span = memo if memo is not None else (curves, (0, curves.count))
    setup = _bezier_setup(owner, span, curves, modes, handles)
    hit = np.flatnonzero(runs.take(setup.g) > 0)
    if hit.size == 0:
        return
    every = hit.size == setup.g.size
    g = setup.g if every else setup.g[hit]
    channel = setup.channel if every else setup.channel[hit]
    piece_of = None if every else hit  # values index the setup's pieces
    # Per Bézier piece its first query (a channel's first piece also covers the queries
    # before its first key: clamped onto it, the key's value).
    start = np.where(setup.starts_channel if every else setup.starts_channel[hit], 0, pos[g])
    n = runs[g]
    t = curves.times
    pieces = setup.pieces
    first_q = float(qs[0]) if qs.size else 0.0
    table = None
    if (setup.table is not None and grid is not None and grid[1] == 1.0 and first_q.is_integer()
            and abs(first_q) < 2.0**52):
        # Whole frames at whole-frame keys: one solve per distinct piece shape and offset.
        table = setup.table
        key_frame = t[g].astype(np.int64)
    # A channel's first piece's queries before its key: the key's value, which the caller's
    # evaluation left there (the fast path skips them).
    starts = setup.starts_channel if every else setup.starts_channel[hit]
    table_filled = np.where(starts, pos[g], 0) if table is not None else None
    contiguous = dest.flags.c_contiguous
    flat_dest = dest.reshape(-1) if contiguous else dest.T.reshape(-1) if dest.T.flags.c_contiguous else None
    row = dest.shape[1] if contiguous else dest.shape[0]
    if table is not None and contiguous and flat_dest is not None and table_filled is not None:
        _table_values_into(setup, hit if not every else None, g, channel, pos, n, first_q, table, row,
                           flat_dest, table_filled)
        return
    ends = np.cumsum(n)
    p0 = 0
    while p0 < g.size:  # blocks of pieces with about _BLOCK_VALUES values: temporaries in cache
        done = int(ends[p0 - 1]) if p0 else 0
        p1 = max(int(np.searchsorted(ends, done + _BLOCK_VALUES, side="right")), p0 + 1)
        runs_here = n[p0:p1]
        local = np.repeat(np.arange(p0, p1), runs_here)  # into g, channel, start, n
        piece = local if piece_of is None else piece_of.take(local)  # into the setup's pieces
        # Each value's query: its piece's first query plus its place in the piece's run.
        query_index = np.arange(local.size)
        query_index += np.repeat(start[p0:p1] - (ends[p0:p1] - runs_here - done), runs_here)
        if table is not None:
            offset = query_index + int(first_q)
            offset -= key_frame.take(local)
            values = table_values(pieces, table, piece, offset)
        else:
            values = piece_values(pieces, piece, qs[query_index])
        lane = channel.take(local)
        if flat_dest is not None and contiguous:  # (count, n_q) rows: one flat scatter
            lane *= row
            lane += query_index
            flat_dest[lane] = values
        elif flat_dest is not None:  # a frames-first result's transposed view
            query_index *= row
            query_index += lane
            flat_dest[query_index] = values
        else:
            dest[lane, query_index] = values
        p0 = p1


def _ranges(starts: IntArray, counts: IntArray) -> IntArray:
    """``starts[i] + arange(counts[i])`` for every ``i``, concatenated."""
    total = int(counts.sum())
    ends = np.cumsum(counts)
    out = np.arange(total)
    out += np.repeat(starts - (ends - counts), counts)
    return out


def _extrapolate(curves: PackedCurves, method: Interpolant, qs: FloatArray, dest: FloatArray) -> None:
    """Overwrite the values of ``dest`` (``(count, n_q)``, any strides) at the sorted queries
    ``qs`` outside each channel's keys by its extrapolation (:mod:`engine.model.extrapolation`;
    constant sides are left as evaluated: the end values)."""
    ext = curves.extrapolation
    assert ext is not None
    t, v, off = curves.times, curves.values, curves.offsets
    first, last = _first_last(off)
    several = last > first
    # Per channel: the queries before its first key and after its last, where its side extrapolates.
    n_pre = np.where((ext[:, 0] != CONSTANT_EXTRAPOLATION) & several,
                     np.searchsorted(qs, t[first], side="left"), 0)
    post_from = np.searchsorted(qs, t[last], side="right")
    n_post = np.where((ext[:, 1] != CONSTANT_EXTRAPOLATION) & several, qs.size - post_from, 0)
    if not (n_pre.any() or n_post.any()):
        return
    channels = np.arange(curves.count)
    lane = np.concatenate([np.repeat(channels, n_pre), np.repeat(channels, n_post)])
    column = np.concatenate([_ranges(np.zeros_like(n_pre), n_pre), _ranges(post_from, n_post)])
    side = np.repeat(np.array([0, 1], dtype=np.intp), [int(n_pre.sum()), int(n_post.sum())])
    q = qs[column]
    mode = ext[lane, side]
    end = np.where(side == 0, first[lane], last[lane])
    values = np.empty(q.size)
    linear = mode == LINEAR_EXTRAPOLATION
    if linear.any():
        slope = _end_slope(curves, method)
        e = end[linear]
        values[linear] = v[e] + slope[lane[linear], side[linear]] * (q[linear] - t[e])
    cyc = ~linear
    if cyc.any():
        c = lane[cyc]
        t0, t1 = t[first[c]], t[last[c]]
        mapped, added = cycled(q[cyc], t0, t1, v[first[c]], v[last[c]], mode[cyc] == CYCLE_OFFSET)
        values[cyc] = _values_at(curves, method, c, mapped) + added
    dest[lane, column] = values


def _end_slope(curves: PackedCurves, method: Interpolant) -> FloatArray:
    """:func:`_new_end_slope`, kept on the curves per interpolant."""
    memo: dict[str, FloatArray] = curves.__dict__.setdefault("_slope_memo", {})
    slope = memo.get(method)
    if slope is None:
        slope = memo[method] = _new_end_slope(curves, method)
    return slope


def _new_end_slope(curves: PackedCurves, method: Interpolant) -> FloatArray:
    """``(count, 2)``: each channel's slope at its first and last key for linear extrapolation
    (:mod:`engine.model.extrapolation`: the end interval's own slope, 0 for a constant one,
    PCHIP's end derivative, a Bézier end key's outer handle)."""
    t, v, off = curves.times, curves.values, curves.offsets
    first, last = _first_last(off)
    out = np.zeros((curves.count, 2))
    several = last > first
    if not several.any():
        return out
    f, l_ = first[several], last[several]
    eff = effective_modes(curves.mode_codes(), method)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        h, slope = _widths_and_slopes(curves)
        d = key_derivatives(curves, "pchip", (h, slope))
        assert d is not None
        mode_pre, mode_post = eff[f], eff[l_ - 1]
        pre = np.where(mode_pre == LINEAR, slope[f], np.where(mode_pre == CONSTANT, 0.0, d[f]))
        post = np.where(mode_post == LINEAR, slope[l_ - 1], np.where(mode_post == CONSTANT, 0.0, d[l_]))
        if np.any(mode_pre == BEZIER) or np.any(mode_post == BEZIER):
            points = _extrapolated_handles(curves)
            run = t[f] - points[f, 0]
            handle_pre = np.where(run > 0.0, (v[f] - points[f, 1]) / run, 0.0)
            run = points[l_, 2] - t[l_]
            handle_post = np.where(run > 0.0, (points[l_, 3] - v[l_]) / run, 0.0)
            pre = np.where(mode_pre == BEZIER, handle_pre, pre)
            post = np.where(mode_post == BEZIER, handle_post, post)
    out[several, 0] = pre
    out[several, 1] = post
    return out


def _extrapolated_handles(curves: PackedCurves) -> FloatArray:
    """Every key's effective handles with the curves' extrapolation (kept on the curves)."""
    memo: dict[str, FloatArray] = curves.__dict__.setdefault("_handles_memo", {})
    points = memo.get("points")
    if points is None:
        ext = curves.extrapolation
        flat, cyclic = (None, None) if ext is None else handle_ends(ext)
        points = memo["points"] = effective_handles(curves.times, curves.values, curves.offsets,
                                                    curves.handles, flat, cyclic)
    return points


def _values_at(curves: PackedCurves, method: Interpolant, channel: IntArray, q: FloatArray) -> FloatArray:
    """The value of channel ``channel[j]`` at ``q[j]`` (inside its keys), for every ``j``: its
    piece found by one search over all channels' keys, then as :meth:`PackedCurves.evaluate`
    (Horner on the same pieces; Bézier pieces solved)."""
    t, v, off = curves.times, curves.values, curves.offsets
    first, last = _first_last(off)
    memo: dict[str, tuple[float, FloatArray, tuple[FloatArray, FloatArray, FloatArray, FloatArray]]] = \
        curves.__dict__.setdefault("_pair_memo", {})
    kept = memo.get(method)
    if kept is None:
        # Per curves (immutable) and interpolant, once: the lifted key times (channel c's
        # moved c spans on, for one search over every channel) and the pieces.
        span = float(t.max() - t.min()) + 1.0
        lifted = t + np.repeat(np.arange(curves.count) * span, np.diff(off))
        ws = _widths_and_slopes(curves)
        if curves.modes is not None and curves.modes.any():
            polynomial = _mixed_pieces(curves, curves.modes, method, ws)
        else:
            polynomial = _pieces(curves, key_derivatives(curves, method, ws), ws)
        kept = memo[method] = (span, lifted, polynomial)
    span, lifted, (c0, c1, c2, c3) = kept
    modes = curves.modes
    g = np.searchsorted(lifted, q + channel * span, side="right") - 1
    np.clip(g, first[channel], last[channel], out=g)
    u = q - t[g]
    out: FloatArray = ((c3[g] * u + c2[g]) * u + c1[g]) * u + c0[g]
    if modes is not None:
        bez = (modes[g] == BEZIER) & (g != last[channel])
        if bez.any():
            points = _extrapolated_handles(curves)
            k = g[bez]
            pieces = bezier_pieces(t[k], v[k], t[k + 1], v[k + 1], points[k, 2:4], points[k + 1, 0:2])
            out[bez] = piece_values(pieces, np.arange(k.size), q[bez])
    return out


def _hermite_shared_grid(
    curves: PackedCurves,
    method: Interpolant,
    q: FloatArray,
    frames_first: bool = False,
    out: FloatArray | None = None,
) -> FloatArray:
    """Evaluate every channel at the shared times ``q``.

    Returns ``(count, q.size)``, or ``(q.size, count)`` with ``frames_first``,
    written into ``out`` when given. Query times must be finite (the caller's
    obligation). Unsorted ``q`` is sorted once and the result put back in the
    caller's order.

    The channels are processed in groups of at most :data:`_BLOCK_KEYS` keys (the
    per-key work: derivatives, pieces, runs) and, within a group, in blocks of
    about :data:`_BLOCK_VALUES` values (the per-value work), so that every temporary
    stays small: in cache, and recycled by the allocator rather than returned to
    the system and faulted in again, which dominated the time of whole-array code.
    """
    if method not in INTERPOLANTS:
        raise ValueError(f"unknown interpolant {method!r}; known: {', '.join(INTERPOLANTS)}")
    off = curves.offsets
    count, n_q = curves.count, q.size
    shape = (n_q, count) if frames_first else (count, n_q)
    if out is not None and out.shape != shape:
        raise ValueError(f"out has shape {out.shape}, expected {shape}")
    order: IntArray | None = None
    qs = q
    if n_q > 1 and not bool(np.all(q[1:] >= q[:-1])):
        order = np.argsort(q, kind="stable")
        qs = q[order]
    target = out
    if target is None or order is not None:
        target = np.empty(shape)
    if n_q == 0 or count == 0:
        return target
    grid = _uniform_grid(qs)
    block = max(1, _BLOCK_VALUES // n_q)  # channels per block of values
    q_tiled = np.tile(qs, min(block, count))
    a = 0
    while a < count:
        # A group of whole channels with at most _BLOCK_KEYS keys (at least one channel).
        b = int(np.searchsorted(off, off[a] + _BLOCK_KEYS, side="right")) - 1
        b = min(max(b, a + 1), count)
        _evaluate_group(curves, a, b, method, qs, q_tiled, block, grid, target, frames_first)
        a = b
    if curves.extrapolation is not None and curves.extrapolation.any():
        _extrapolate(curves, method, qs, target.T if frames_first else target)
    if order is not None:
        unsorted = np.empty(shape) if out is None else out
        if frames_first:
            unsorted[order] = target
        else:
            unsorted[:, order] = target
        return unsorted
    return target
