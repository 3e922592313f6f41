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

#: Samples per evaluated block (a piece's samples in blocks of this many, the last one clamped).
CHUNK = 8
_LANES = np.arange(CHUNK)


@dataclass(frozen=True, eq=False)
class Samples:
    """The keys and the original curves at their channels' samples, flat (read-only use).

    ``times``, ``values``: every key (channels concatenated); ``modes``: each key's effective
    interval code (``PCHIP``, ``LINEAR``, ``CONSTANT``; None: every interval the
    interpolant's); ``linear``: the interpolant is linear (with ``modes`` None: straight
    pieces); ``query``, ``target``: each channel's sample times and the original curve there,
    concatenated by channel; ``at``: each key's sample (index into ``query``); ``end``: per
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


def _slopes(s: FloatArray, h: FloatArray) -> FloatArray:
    """PCHIP's derivative at the rows' positions 1..4 (``(m, 4)``) from the widths ``h`` and
    slopes ``s`` (``(m, 5)``) of consecutive row keys; a width of 0 marks a repeated key (a
    channel's end): there the end rule (or a two-key line, or 0 for a single key)."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        d = _harmonic_slopes(s[:, :4], s[:, 1:], h[:, :4], h[:, 1:])
    nan = np.isnan(d)
    if nan.any():
        d[nan] = 0.0
    edge = np.flatnonzero((h[:, 0] == 0.0) | (h[:, 4] == 0.0))
    if edge.size == 0:
        return d
    se, he = s[edge], h[edge]
    exists = he > 0.0
    left, right = exists[:, :4], exists[:, 1:]
    # First keys (positions 1..3): the segment after and the next; last keys (2..4): the
    # segment before and the one before it. One end-rule call for both.
    m0 = np.concatenate([se[:, 1:4], se[:, 1:4]], axis=1)
    m1 = np.concatenate([se[:, 2:5], se[:, 0:3]], axis=1)
    h0 = np.concatenate([he[:, 1:4], he[:, 1:4]], axis=1)
    h1 = np.concatenate([he[:, 2:5], he[:, 0:3]], axis=1)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        ends = np.where(h1 > 0.0, _end_slopes(m0, m1, h0, h1), m0)
    de = d[edge]
    first = ~left & right
    last = left & ~right
    de[:, :3] = np.where(first[:, :3], ends[:, :3], de[:, :3])
    de[:, 1:] = np.where(last[:, 1:], ends[:, 3:], de[:, 1:])
    de[~left & ~right] = 0.0
    d[edge] = de
    return d


def _pieces(samples: Samples, rows: IntArray, t: FloatArray, v: FloatArray
            ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """The trial's pieces at the rows' positions 1, 2, 3 (``(m, 3)`` each: c0..c3) and the
    widths of consecutive row keys (``(m, 5)``, 0 at a repeated key)."""
    h = t[:, 1:] - t[:, :-1]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        s = (v[:, 1:] - v[:, :-1]) / h
    c0 = v[:, 1:4]
    slope, width = s[:, 1:4], h[:, 1:4]
    if samples.linear and samples.modes is None:
        c1 = slope.copy()
        c2 = np.zeros_like(c1)
        c3 = np.zeros_like(c1)
    else:
        d = _slopes(s, h)
        d0, d1 = d[:, :3], d[:, 1:]
        c1 = d0.copy()
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            inv_h = 1.0 / width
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
        if samples.modes is not None:
            eff = samples.modes[rows[:, 1:4]]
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
    return c0, c1, c2, c3, h


def removal_errors(samples: Samples, k: IntArray, rows: IntArray,
                   tolerance: float) -> tuple[FloatArray, FloatArray]:
    """Per removal of key ``k[i]`` (flat index), given its six kept neighbours ``rows[i]`` (the
    three kept keys before it and the three after, in order, a channel's end repeated where
    there are fewer; after a channel's last key, its previous one): the difference between the
    curve without it and the original at its own sample, and the largest at the channel's
    samples from the kept key two before to the one two after (excluded; to the channel's end
    after its last keys), NaN where the first is over ``tolerance`` (not evaluated).

    The keys at ``rows`` must be the curve's only keys there (the caller's obligation: other
    removals of the same trial at least four kept keys away).
    """
    t, v = samples.times[rows], samples.values[rows]
    c0, c1, c2, c3, h = _pieces(samples, rows, t, v)
    # The removed key's own sample lies on the middle piece (position 2).
    u = samples.times[k] - t[:, 2]
    value = ((c3[:, 1] * u + c2[:, 1]) * u + c1[:, 1]) * u + c0[:, 1]
    own: FloatArray = np.abs(value - samples.target[samples.at[k]])
    full = np.full(k.size, np.nan)
    rest = np.flatnonzero(own <= tolerance)
    if rest.size == 0:
        return own, full
    # The pieces' sample ranges [e_i, e_i+1): a repeated key ends its channel.
    e = samples.at[rows[rest, 1:5]]
    hr = h[rest]
    end = samples.end[k[rest]]
    e[:, 2] = np.where(hr[:, 2] == 0.0, end, e[:, 2])
    e[:, 3] = np.where(hr[:, 3] == 0.0, end, e[:, 3])
    start = e[:, :3].reshape(-1)
    length = (e[:, 1:] - e[:, :3]).reshape(-1)
    # Each piece's samples in blocks of CHUNK (the last block's extra lanes repeat its last
    # sample), every block with its piece's coefficients.
    blocks = (length + (CHUNK - 1)) // CHUNK
    piece = np.repeat(np.arange(start.size), blocks)
    done = np.cumsum(blocks)
    lane0 = start[piece] + (np.arange(piece.size) - (done - blocks)[piece]) * CHUNK
    last = (start + length - 1)[piece]
    index = np.minimum(lane0[:, None] + _LANES, last[:, None])
    coef = np.stack([c3[rest].reshape(-1), c2[rest].reshape(-1), c1[rest].reshape(-1),
                     c0[rest].reshape(-1), t[rest, 1:4].reshape(-1)], axis=1)[piece]
    uu = samples.query[index]
    uu -= coef[:, 4:5]
    r = coef[:, 0:1] * uu
    r += coef[:, 1:2]
    r *= uu
    r += coef[:, 2:3]
    r *= uu
    r += coef[:, 3:4]
    r -= samples.target[index]
    np.abs(r, out=r)
    worst = r.max(axis=1)
    per_row = blocks.reshape(-1, 3).sum(axis=1)
    full[rest] = np.maximum.reduceat(worst, np.cumsum(per_row) - per_row)
    return own, full
