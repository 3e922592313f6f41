"""The error of removing one key from a curve, from the six kept keys around it (decimate's and
clean's trial removals, :class:`engine.edits.filters.FilterPlan`).

Removing key ``k`` changes the curve only between the kept keys two either side of it: the
three pieces from the key two before to the key two after, whose coefficients depend on the
three kept keys either side (PCHIP slopes read a key's two neighbours; a channel's end slope
its two next keys). :func:`removal_errors` computes those three pieces for many removals at
once, from a ``(m, 6)`` array of the neighbours alone (no other key of the curve is read), with
the arithmetic of :func:`engine.model.curves.piece_coefficients` and the Horner evaluation of
:meth:`engine.model.curves.PackedCurves.evaluate` in the same order (the same bits), and
compares them with the original curve at the channel's samples there.

For channels without Bézier intervals or extrapolation (the caller's obligation).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from engine.model.curves import CONSTANT, LINEAR, PCHIP, _end_slopes, _harmonic_slopes
from engine.types import FloatArray, IntArray

#: Samples per evaluated block (a piece's samples in blocks of this many, the last one ending at its end).
CHUNK = 8
_LANES = np.arange(CHUNK)


@dataclass(frozen=True, eq=False)
class Samples:
    """The keys and the original curves at their channels' samples, flat (read-only use).

    ``times``, ``values``: every key (channels concatenated); ``modes``: each key's effective
    interval code (``PCHIP``, ``LINEAR``, ``CONSTANT``; None: every interval the
    interpolant's); ``linear``: the interpolant is linear (with ``modes`` None: straight
    pieces); ``query``, ``target``: each channel's sample times and the original curve there,
    concatenated by channel (then CHUNK zeros, :meth:`make`); ``at``: each key's sample (index
    into ``query``); ``end``: per
    key, one past its channel's last sample.
    """

    times: FloatArray
    values: FloatArray
    modes: npt.NDArray[np.int8] | None
    linear: bool
    query: FloatArray
    target: FloatArray
    at: IntArray
    end: IntArray

    @staticmethod
    def make(times: FloatArray, values: FloatArray, modes: npt.NDArray[np.int8] | None, linear: bool,
             query: FloatArray, target: FloatArray, at: IntArray, end: IntArray) -> Samples:
        """The record from flat ``query`` and ``target`` (each channel's sample times and the
        original curve there), padded by CHUNK zeros (a block may read past the last sample)."""
        pad = np.zeros(CHUNK)
        return Samples(times, values, modes, linear, np.concatenate([query, pad]),
                       np.concatenate([target, pad]), at, end)


def _slopes(s: FloatArray, h: FloatArray) -> FloatArray:
    """PCHIP's derivative at the rows' positions 1..4 (``(4, m)``) from the widths ``h`` and
    slopes ``s`` (``(5, m)``) of consecutive row keys; a width of 0 marks a repeated key (a
    channel's end): there the end rule (or a two-key line, or 0 for a single key). Call within
    an errstate that ignores float warnings."""
    d = _harmonic_slopes(s[:4], s[1:], h[:4], h[1:])
    d[np.isnan(d)] = 0.0
    edge = np.flatnonzero(h[0] * h[4] == 0.0)
    if edge.size == 0:
        return d
    se, he = s[:, edge], h[:, edge]
    exists = he > 0.0
    left, right = exists[:4], exists[1:]
    # First keys (positions 1..3): the segment after and the next; last keys (2..4): the
    # segment before and the one before it. One end-rule call for both.
    m0 = np.concatenate([se[1:4], se[1:4]])
    m1 = np.concatenate([se[2:5], se[0:3]])
    h0 = np.concatenate([he[1:4], he[1:4]])
    h1 = np.concatenate([he[2:5], he[0:3]])
    ends = np.where(h1 > 0.0, _end_slopes(m0, m1, h0, h1), m0)
    de = d[:, edge]
    first = ~left & right
    last = left & ~right
    de[:3] = np.where(first[:3], ends[:3], de[:3])
    de[1:] = np.where(last[1:], ends[3:], de[1:])
    de[~left & ~right] = 0.0
    d[:, edge] = de
    return d


def _pieces(samples: Samples, rows: IntArray, t: FloatArray, v: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The trial's pieces at the rows' positions 1, 2, 3 as one ``(5, 3, m)`` array (c3, c2,
    c1, c0 and the piece's start time) and the widths of consecutive row keys (``(5, m)``, 0 at
    a repeated key). Call within an errstate that ignores float warnings."""
    m = rows.shape[1]
    h = t[1:] - t[:-1]
    s = v[1:] - v[:-1]
    s /= h
    coef = np.empty((5, 3, m))
    c3, c2, c1 = coef[0], coef[1], coef[2]
    coef[3] = v[1:4]
    coef[4] = t[1:4]
    slope, width = s[1:4], h[1:4]
    if samples.linear and samples.modes is None:
        c1[...] = slope
        c2[...] = 0.0
        c3[...] = 0.0
    else:
        d = _slopes(s, h)
        d0, d1 = d[:3], d[1:]
        c1[...] = d0
        inv_h = 1.0 / width
        np.multiply(slope, 3.0, out=c2)
        c2 -= d0
        c2 -= d0
        c2 -= d1
        c2 *= inv_h
        np.add(d0, d1, out=c3)
        c3 -= slope
        c3 -= slope
        c3 *= inv_h
        c3 *= inv_h
        if samples.modes is not None:
            eff = samples.modes[rows[1:4]]
            lin = eff == LINEAR
            c1[lin] = slope[lin]
            c1[eff == CONSTANT] = 0.0
            flat = eff != PCHIP
            c2[flat] = 0.0
            c3[flat] = 0.0
    held = width == 0.0  # a channel's last key: the constant end value
    if held.any():
        c1[held] = 0.0
        c2[held] = 0.0
        c3[held] = 0.0
    return coef, h


def removal_errors(samples: Samples, k: IntArray, rows: IntArray,
                   tolerance: float) -> tuple[FloatArray, FloatArray]:
    """Per removal of key ``k[i]`` (flat index), given its six kept neighbours ``rows[:, i]``
    (``(6, m)``: the three kept keys before it and the three after, in order, a channel's end
    repeated where there are fewer; after a channel's last key, its previous one): the largest
    difference between the curve without it and the original at the channel's samples from the
    kept key two before to the one two after (excluded; to the channel's end after its last
    keys), NaN where the difference at the removed key's own sample (evaluated first, returned
    first) is over ``tolerance`` already (the rest not evaluated).

    The keys at ``rows`` must be the curve's only keys there (the caller's obligation: other
    removals of the same trial at least four kept keys away).
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return _removal_errors(samples, k, rows, tolerance)


def _removal_errors(samples: Samples, k: IntArray, rows: IntArray,
                    tolerance: float) -> tuple[FloatArray, FloatArray]:
    t, v = samples.times[rows], samples.values[rows]
    coef, h = _pieces(samples, rows, t, v)
    # The removed key's own sample lies on the middle piece (position 2).
    b3, b2, b1, b0, bt = coef[:, 1]
    u = samples.times[k] - bt
    value = b3 * u
    value += b2
    value *= u
    value += b1
    value *= u
    value += b0
    value -= samples.target[samples.at[k]]
    own = np.abs(value, out=value)
    full = np.full(k.size, np.nan)
    rest = np.flatnonzero(own <= tolerance)
    if rest.size == 0:
        return own, full
    # The pieces' sample ranges [e_i, e_i+1): a repeated key ends its channel.
    if rest.size < k.size:
        rows, h, coef = rows[:, rest], h[:, rest], coef[:, :, rest]
        k = k[rest]
    e = samples.at[rows[1:5]]
    repeated = h[2:4] == 0.0
    if repeated.any():
        e[2:4] = np.where(repeated, samples.end[k], e[2:4])
    start = e[:3].reshape(-1)
    length = (e[1:] - e[:3]).reshape(-1)
    pieces = coef.reshape(5, -1)
    # Each piece's samples in blocks of CHUNK consecutive samples (a column of lanes each),
    # every block with its piece's coefficients: a piece's last block ends at its last sample
    # (overlapping the one before: samples seen twice); a piece shorter than CHUNK has one
    # block from its first sample, its extra lanes ignored.
    blocks = (length + (CHUNK - 1)) // CHUNK
    first = np.cumsum(blocks)
    first -= blocks
    total = int(first[-1] + blocks[-1])
    short = length < CHUNK
    last0 = start + length
    last0 -= CHUNK
    lane0 = np.repeat(start - first * CHUNK, blocks)
    lane0 += np.arange(0, total * CHUNK, CHUNK)
    np.minimum(lane0, np.repeat(np.where(short, start, last0), blocks), out=lane0)
    r = _errors(samples, np.repeat(pieces, blocks, axis=1), lane0)
    if (short & (length > 0)).any():
        few = np.flatnonzero(np.repeat(short, blocks))
        r[:, few] = np.where(_LANES[:, None] < np.repeat(length, blocks)[few], r[:, few], 0.0)
    block_worst = r.max(axis=0)
    has = blocks > 0  # an empty piece (a repeated key): no sample, no error
    worst = np.zeros(blocks.size)
    worst[has] = np.maximum.reduceat(block_worst, first[has])
    full[rest] = worst.reshape(3, -1).max(axis=0)
    return own, full


def _errors(samples: Samples, pieces: FloatArray, lane0: IntArray) -> FloatArray:
    """``|piece - original|`` at the CHUNK samples from each of ``lane0`` (``(CHUNK, p)``, a
    column per block), with the block's piece ``pieces[:, block]`` (c3, c2, c1, c0, start time;
    ``(5, p)``), Horner's rule in :meth:`PackedCurves.evaluate`'s order."""
    index = lane0 + _LANES[:, None]
    u = samples.query[index]
    u -= pieces[4]
    r = pieces[0] * u
    r += pieces[1]
    r *= u
    r += pieces[2]
    r *= u
    r += pieces[3]
    r -= samples.target[index]
    out: FloatArray = np.abs(r, out=r)
    return out
