"""The paper's angle emphasis (equations 1-6), per channel (paper section 3.1, Fig. 3).

(a) classify every key from the angle differences around it
    (:func:`classify_keys`): start, stop, reversal, pass-through or hold;
(b) compute a control point for each start (anticipation, eqs. 1-2), stop
    (reaction, eqs. 3-4) and reversal (turn, eqs. 5-6);
(c) interpolate keys and control points with the same interpolant as the
    unemphasised curve.

Everything runs on :class:`~engine.model.curves.PackedCurves`, all channels at once.
Decisions on what the paper leaves open are documented in ``docs/method.md`` and
restated where they are made below. It imports the model only.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from engine.model.curves import (
    Channel,
    FloatArray,
    PackedCurves,
)
from engine.model.loops import wrapped_keys
from engine.model.motion import ChannelKey
from engine.model.settings import EmphasisSettings
from engine.types import BoolArray, IntArray

#: A difference of angles (degrees) at most this large counts as "zero" when
#: classifying keys: far below anything visible, far above float rounding.
ZERO_TOLERANCE = 1e-6
#: Where key i is a start and key i+1 a stop, their anticipation and reaction points
#: share the interval (t_i, t_{i+1}); each point's time factor is capped at
#: 1 - SHARED_GAP there, so at t_rate = 1 the two stay SHARED_GAP of the interval
#: apart instead of landing on one time (the curve must stay a function of time).
SHARED_GAP = 0.05
KeyClass = Literal["start", "stop", "reversal", "pass", "hold"]
KEY_CLASSES: tuple[KeyClass, ...] = ("start", "stop", "reversal", "pass", "hold")
SiteKind = Literal["anticipation", "turn", "reaction"]
SITE_KINDS: tuple[SiteKind, ...] = ("anticipation", "turn", "reaction")
_ANTICIPATION, _TURN, _REACTION = 0, 1, 2


@dataclass(frozen=True)
class Site:
    """One emphasis control point.

    ``key`` is the index of the key the effect belongs to (key i of the paper);
    ``time`` and ``angle`` are the control point (T, Theta).
    """

    object: str
    axis: str
    kind: SiteKind
    key: int
    time: float
    angle: float


@dataclass(frozen=True)
class ChannelEmphasis:
    """One channel's unemphasised keys, emphasised keys (keys plus control points) and sites."""

    object: str
    axis: str
    original: Channel
    emphasised: Channel
    sites: tuple[Site, ...]


def classify_keys(values: npt.ArrayLike, tolerance: float = ZERO_TOLERANCE,
                  wrap: bool = False) -> list[KeyClass]:
    """Classify each key of one channel (METHOD.md section 3, step (a)).

    Parameters
    ----------
    values
        The key angles theta_0..theta_n.
    tolerance
        Differences of at most this magnitude count as zero.
    wrap
        The channel wraps around a loop (``docs/method.md``, section 14): key n is key 0
        again, so key 0's incoming difference is key n's and key n's outgoing one key 0's
        (at least two keys).

    Returns
    -------
    list of str
        One of ``"start"``, ``"stop"``, ``"reversal"``, ``"pass"``, ``"hold"`` per key.
    """
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    if wrap and v.size > 1:
        extended, pad = wrapped_keys(Channel.make(np.arange(v.size, dtype=np.float64), v))
        codes = packed_key_classes(extended.values,
                                   np.array([0, extended.values.size], dtype=np.intp), tolerance)
        return [KEY_CLASSES[c] for c in codes[pad: pad + v.size]]
    codes = packed_key_classes(v, np.array([0, v.size], dtype=np.intp), tolerance)
    return [KEY_CLASSES[c] for c in codes]


def _class_table() -> npt.NDArray[np.int8]:
    """Key class code for each 4-bit pattern (d_in zero, d_in > 0, d_out zero, d_out > 0)."""
    table = np.empty(16, dtype=np.int8)
    for pattern in range(16):
        zin, up_in, zout, up_out = (bool(pattern & bit) for bit in (8, 4, 2, 1))
        if zin and zout:
            table[pattern] = 4  # hold
        elif zin:
            table[pattern] = 0  # start
        elif zout:
            table[pattern] = 1  # stop
        else:
            table[pattern] = 2 if up_in != up_out else 3  # reversal, pass-through
    return table


_CLASS_TABLE = _class_table()


def packed_key_classes(v: FloatArray, offsets: IntArray, tolerance: float) -> npt.NDArray[np.int8]:
    """Key class codes (indices into KEY_CLASSES) for packed channels.

    Each difference theta_{i+1} - theta_i becomes two bits (zero, positive); a key's
    class is a table look-up of its incoming and outgoing pair. ``d_in`` counts as
    zero at each channel's first key and ``d_out`` at its last (the whole-array
    differences there straddle two channels and are overwritten).
    """
    k = v.size
    if k == 0:
        return np.zeros(0, dtype=np.int8)
    diff = v[1:] - v[:-1]
    step = ((diff <= tolerance) & (diff >= -tolerance)).view(np.uint8) << 1
    step |= (diff > 0.0).view(np.uint8)
    zero_step = np.uint8(2)
    incoming = np.empty(k, dtype=np.uint8)
    incoming[0] = zero_step
    incoming[1:] = step
    incoming[offsets[:-1]] = zero_step
    outgoing = np.empty(k, dtype=np.uint8)
    outgoing[-1] = zero_step
    outgoing[:-1] = step
    outgoing[offsets[1:] - 1] = zero_step
    incoming <<= 2
    incoming |= outgoing
    return _CLASS_TABLE[incoming]


@dataclass(frozen=True, eq=False)
class PackedSites:
    channel: IntArray
    kind: npt.NDArray[np.int8]
    key: IntArray
    time: FloatArray
    angle: FloatArray


def emphasize_packed(
    curves: PackedCurves,
    t_rate: FloatArray,
    a_rate: FloatArray,
    anticipation: BoolArray,
    turn: BoolArray,
    reaction: BoolArray,
    tolerance: float = ZERO_TOLERANCE,
) -> tuple[PackedCurves, PackedSites]:
    """Angle emphasis of every channel at once (equations 1-6).

    Parameters
    ----------
    curves
        The unemphasised keys (not modified).
    t_rate, a_rate, anticipation, turn, reaction
        Per-channel rates in [0, 1] and effect switches, shape ``(curves.count,)``.
        The caller validates them (:class:`~engine.model.settings.EmphasisSettings` does).
    tolerance
        Zero tolerance for the key tests (:data:`ZERO_TOLERANCE`).

    Returns
    -------
    PackedCurves, PackedSites
        The emphasised keys (keys with turns applied, plus anticipation and reaction
        points, strictly increasing in time within each channel) and the sites,
        ordered by channel, then time.

    Notes
    -----
    Every key carries at most one effect (a key has exactly one class), a
    reaction point lies just before its key and an anticipation point just after
    it, and where both share an interval the anticipation comes first (the
    :data:`SHARED_GAP` cap keeps them apart). So the emphasised key order is known
    without sorting: per key, [its reaction point], the key, [its anticipation
    point]; positions are one cumulative sum.
    """
    t, v, off = curves.times, curves.values, curves.offsets
    k = t.size
    n_keys = np.diff(off)
    codes = packed_key_classes(v, off, tolerance)
    moves = t_rate > 0.0  # t_rate 0 puts P_p / P_r on key i: not inserted
    is_start = codes == 0
    is_stop = codes == 1
    ant = is_start & np.repeat(anticipation & moves, n_keys)
    rea = is_stop & np.repeat(reaction & moves, n_keys)
    trn = (codes == 2) & np.repeat(turn, n_keys)
    del codes

    def channel_of(index: IntArray) -> IntArray:
        return np.searchsorted(off, index, side="right") - 1

    # A start at key i and a stop at key i+1 share the interval (t_i, t_{i+1}): the
    # anticipation and reaction points' time factors are capped at 1 - SHARED_GAP
    # there. The test uses the key classes only, not the switches or rates, so that
    # switching one effect off never moves another effect's point. (A stop is never
    # at a channel's first key, so i and i+1 are one channel.)
    ia = np.flatnonzero(ant)
    ir = np.flatnonzero(rea)
    ia_shared = is_stop[ia + 1] if ia.size else np.zeros(0, dtype=bool)
    ir_shared = is_start[ir - 1] if ir.size else np.zeros(0, dtype=bool)
    del ant, rea, is_start, is_stop

    ca = channel_of(ia)
    factor = np.where(ia_shared, np.minimum(t_rate[ca], 1.0 - SHARED_GAP), t_rate[ca])
    t_i, t_next = t[ia], t[ia + 1]
    tp = t_i + (t_next - t_i) / 2.0 * factor  # (1)
    thp = v[ia] - (v[ia + 1] - v[ia]) / 2.0 * a_rate[ca]  # (2)
    ok = (tp > t_i) & (tp < t_next)  # a point that rounds onto a key is dropped
    ia, tp, thp = ia[ok], tp[ok], thp[ok]

    cr = channel_of(ir)
    factor = np.where(ir_shared, np.minimum(t_rate[cr], 1.0 - SHARED_GAP), t_rate[cr])
    t_i, t_prev = t[ir], t[ir - 1]
    trr = t_i - (t_i - t_prev) / 2.0 * factor  # (3)
    thr = v[ir] + (v[ir] - v[ir - 1]) / 2.0 * a_rate[cr]  # (4)
    ok = (trr > t_prev) & (trr < t_i)
    ir, trr, thr = ir[ok], trr[ok], thr[ok]

    it = np.flatnonzero(trn)
    del trn
    tht = v[it] + (v[it] - (v[it - 1] + v[it + 1]) / 2.0) / 2.0 * a_rate[channel_of(it)]  # (5), (6)

    new_v = v.copy()
    new_v[it] = tht
    if ia.size == 0 and ir.size == 0:
        emphasised = PackedCurves(t, new_v, off, curves.modes, curves.handles)
    else:
        # Per key, in time order: [its reaction point], the key, [its anticipation point].
        # inserted[g] = points placed before key g = reactions up to g + anticipations before g.
        marks = np.zeros(k + 1, dtype=np.intp)
        marks[ir] += 1
        marks[ia + 1] += 1
        np.cumsum(marks, out=marks)
        key_at = marks[:k]
        key_at += np.arange(k)
        all_t = np.empty(k + ia.size + ir.size)
        all_v = np.empty_like(all_t)
        all_t[key_at] = t
        all_v[key_at] = new_v
        all_t[key_at[ia] + 1] = tp
        all_v[key_at[ia] + 1] = thp
        all_t[key_at[ir] - 1] = trr
        all_v[key_at[ir] - 1] = thr
        # A channel's first key never has a reaction point before it, so channel c
        # starts at its first key's new position.
        new_off = np.empty_like(off)
        new_off[:-1] = key_at[off[:-1]]
        new_off[-1] = all_t.size
        all_m = None
        if curves.modes is not None:
            # A control point takes the interpolation of the key interval it lies in
            # (docs/method.md): an anticipation point after key i that of i, a reaction
            # point before key i that of i - 1.
            m = curves.modes
            all_m = np.empty(all_t.size, dtype=np.int8)
            all_m[key_at] = m
            all_m[key_at[ia] + 1] = m[ia]
            all_m[key_at[ir] - 1] = m[ir - 1]
        all_h = None
        if curves.handles is not None:
            # The keys keep their handles (relative to them: a turned key's move with it);
            # control points get auto-clamped ones, the zero rows (docs/method.md).
            all_h = np.zeros((all_t.size, curves.handles.shape[1]))
            all_h[key_at] = curves.handles
        emphasised = PackedCurves(all_t, all_v, new_off, all_m, all_h)

    # Sites: at most one per key (a key has one class), so key order is (channel,
    # time) order. The three groups are each sorted: a stable sort merges them.
    s_idx = np.concatenate([ia, it, ir])
    order = np.argsort(s_idx, kind="stable")
    s_idx = s_idx[order]
    s_kind = np.repeat(np.array([_ANTICIPATION, _TURN, _REACTION], dtype=np.int8),
                       [ia.size, it.size, ir.size])[order]
    s_time = np.concatenate([tp, t[it], trr])[order]
    s_angle = np.concatenate([thp, tht, thr])[order]
    s_chan = channel_of(s_idx)
    sites = PackedSites(s_chan, s_kind, s_idx - off[s_chan], s_time, s_angle)
    return emphasised, sites


def emphasize_channel(
    channel: Channel, settings: EmphasisSettings, obj: str = "", axis: str = "x"
) -> ChannelEmphasis:
    """Angle emphasis of one channel (equations 1-6); see :func:`emphasize_packed`.

    Parameters
    ----------
    channel
        The unemphasised keys (not modified).
    settings
        The rates and switches to apply (validated by :class:`EmphasisSettings`).
    obj, axis
        Names recorded in the result and its sites.

    Returns
    -------
    ChannelEmphasis
        The original and emphasised keys and the sites, ordered by time.
    """
    packed = PackedCurves.from_channels([channel])
    emph, sites = emphasize_packed(
        packed,
        np.array([settings.t_rate]),
        np.array([settings.a_rate]),
        np.array([settings.anticipation]),
        np.array([settings.turn]),
        np.array([settings.reaction]),
    )
    return ChannelEmphasis(
        obj, axis, channel, emph.channel(0), tuple(site_records(sites, [(obj, axis)]))
    )


def site_records(sites: PackedSites, keys: Sequence[ChannelKey]) -> list[Site]:
    return [
        Site(keys[c][0], keys[c][1], SITE_KINDS[kd], int(i), float(tm), float(an))
        for c, kd, i, tm, an in zip(
            sites.channel.tolist(), sites.kind.tolist(), sites.key.tolist(),
            sites.time.tolist(), sites.angle.tolist(), strict=True,
        )
    ]


@dataclass(frozen=True, eq=False)
class SiteArrays:
    """One channel's control points as read-only arrays, in time order (no records).

    ``kind`` holds indices into :data:`SITE_KINDS`; ``key``, ``time`` and ``angle``
    are as in :class:`Site`. A view drawing hundreds of sites per channel reads
    these; :meth:`record` makes the :class:`Site` of one when it is needed (a tooltip).
    """

    object: str
    axis: str
    kind: npt.NDArray[np.int8]
    key: IntArray
    time: FloatArray
    angle: FloatArray
    #: Per site, whether it moves the curve (``engine.method.effective``): False where the
    #: rates leave its point on the unemphasised curve (a turn at a_rate 0). None: all are.
    effective: BoolArray | None = None

    def __len__(self) -> int:
        return int(self.time.size)

    def record(self, index: int) -> Site:
        """Site ``index`` as a :class:`Site`."""
        return Site(self.object, self.axis, SITE_KINDS[int(self.kind[index])], int(self.key[index]),
                    float(self.time[index]), float(self.angle[index]))

    def same_as(self, other: SiteArrays | None) -> bool:
        """Whether ``other`` holds the same channel and the same sites (exactly equal arrays)."""
        # Angles first: a rate change moves them, so most comparisons stop after one array.
        return other is not None and (self.object, self.axis) == (other.object, other.axis) and all(
            np.array_equal(a, b) for a, b in ((self.angle, other.angle), (self.time, other.time),
                                              (self.key, other.key), (self.kind, other.kind))) and (
            (self.effective is None) == (other.effective is None)
            and (self.effective is None or other.effective is None
                 or np.array_equal(self.effective, other.effective)))


def spliced_curves(curves: PackedCurves, channels: Sequence[int], new: PackedCurves) -> PackedCurves:
    """``curves`` with its channels ``channels`` (increasing) replaced by the channels of
    ``new``, in order (the other channels' keys copied as they are)."""
    off = curves.offsets
    if (len(channels) == 1 and curves.modes is None and new.modes is None and curves.handles is None
            and new.handles is None):
        # One channel (a key drag): the later offsets shift by its change in length.
        c = channels[0]
        lo, hi = int(off[c]), int(off[c + 1])
        offsets = off.copy()
        offsets[c + 1:] += new.times.size - (hi - lo)
        return PackedCurves(np.concatenate((curves.times[:lo], new.times, curves.times[hi:])),
                            np.concatenate((curves.values[:lo], new.values, curves.values[hi:])), offsets)
    lengths = np.diff(off)
    lengths[list(channels)] = np.diff(new.offsets)
    offsets = np.zeros_like(off)
    np.cumsum(lengths, out=offsets[1:])
    times: list[FloatArray] = []
    values: list[FloatArray] = []
    with_modes = curves.modes is not None or new.modes is not None
    old_m, new_m = (curves.mode_codes(), new.mode_codes()) if with_modes else (curves.times, new.times)
    modes: list[npt.NDArray[np.generic]] = []
    at = 0
    for j, c in enumerate(channels):
        lo, hi = int(new.offsets[j]), int(new.offsets[j + 1])
        times += [curves.times[off[at]: off[c]], new.times[lo:hi]]
        values += [curves.values[off[at]: off[c]], new.values[lo:hi]]
        modes += [old_m[off[at]: off[c]], new_m[lo:hi]]
        at = c + 1
    times.append(curves.times[off[at]:])
    values.append(curves.values[off[at]:])
    modes.append(old_m[off[at]:])
    all_m = np.concatenate(modes).astype(np.int8) if with_modes else None
    return PackedCurves(np.concatenate(times), np.concatenate(values), offsets, all_m,
                        _spliced_handles(curves, channels, new))


def _spliced_handles(curves: PackedCurves, channels: Sequence[int], new: PackedCurves) -> FloatArray | None:
    """The handle rows of :func:`spliced_curves`'s result (None when neither side has any)."""
    if curves.handles is None and new.handles is None:
        return None
    off = curves.offsets
    old_h, new_h = curves.handle_rows(), new.handle_rows()
    rows: list[FloatArray] = []
    at = 0
    for j, c in enumerate(channels):
        rows += [old_h[off[at]: off[c]], new_h[new.offsets[j]: new.offsets[j + 1]]]
        at = c + 1
    rows.append(old_h[off[at]:])
    return np.concatenate(rows)


def spliced_sites(sites: PackedSites, channels: Sequence[int], new: PackedSites) -> PackedSites:
    """``sites`` (ordered by channel) with those of channels ``channels`` (increasing)
    replaced by ``new``'s, whose channel j is ``channels[j]``."""
    chosen = np.asarray(channels, dtype=np.intp)
    bounds = np.searchsorted(sites.channel, np.stack([chosen, chosen + 1]).T.reshape(-1))
    new_bounds = np.searchsorted(new.channel, np.arange(chosen.size + 1))
    picks: list[slice] = []
    at = 0
    for j in range(chosen.size):
        picks.append(slice(at, int(bounds[2 * j])))
        at = int(bounds[2 * j + 1])
    picks.append(slice(at, sites.channel.size))
    new_channel = chosen[new.channel]

    def merged(old: npt.NDArray[np.generic], fresh: npt.NDArray[np.generic]) -> npt.NDArray[np.generic]:
        parts = []
        for j in range(chosen.size):
            parts += [old[picks[j]], fresh[int(new_bounds[j]): int(new_bounds[j + 1])]]
        parts.append(old[picks[-1]])
        return np.concatenate(parts)

    return PackedSites(
        merged(sites.channel, new_channel).astype(np.intp, copy=False),
        merged(sites.kind, new.kind).astype(np.int8, copy=False),
        merged(sites.key, new.key).astype(np.intp, copy=False),
        merged(sites.time, new.time).astype(np.float64, copy=False),
        merged(sites.angle, new.angle).astype(np.float64, copy=False),
    )
