"""The paper's emphasis method: angle emphasis (equations 1-6) and shape emphasis (7).

Angle emphasis, per channel (paper section 3.1, Fig. 3):

(a) classify every key from the angle differences around it
    (:func:`classify_keys`): start, stop, reversal, pass-through or hold;
(b) compute a control point for each start (anticipation, eqs. 1-2), stop
    (reaction, eqs. 3-4) and reversal (turn, eqs. 5-6);
(c) interpolate keys and control points with the same interpolant as the
    unemphasised curve.

Shape emphasis, per object (paper section 3.2): size keys by equation 7 at the
object's key times, the sign from whether the joint opens or closes.

Everything runs on :class:`~engine.model.curves.PackedCurves`, all channels at once.
Sampling the result (:func:`sample`) lives in :mod:`engine.method.sampling` and is
re-exported here, where callers have always found it.
Decisions on what the paper leaves open are documented in ``docs/method.md``
and restated where they are made below.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal, TypeAlias

import numpy as np
import numpy.typing as npt

from engine.errors import EmphasisError
from engine.method.effective import effective_sites, site_bases
from engine.method.sampling import MIN_SIZE as MIN_SIZE
from engine.method.sampling import SampledMotion as SampledMotion
from engine.method.sampling import _plan_sampling, _SamplePlan, _spliced_plan
from engine.method.sampling import keys_near as keys_near
from engine.method.sampling import sample as sample
from engine.method.site_scaling import apply_site_controls, control_arrays
from engine.model.curve_spans import REACH
from engine.model.curves import (
    Channel,
    FloatArray,
    Interpolant,
    PackedCurves,
    _scalar_values,
    values_at_own_keys,
)
from engine.model.loops import loop_span, periodic_extension, within_span, wrapped_keys, wrapping
from engine.model.motion import ChannelKey, Motion
from engine.model.settings import EmphasisSettings
from engine.model.skeleton import AXES

IntArray = npt.NDArray[np.intp]
BoolArray = npt.NDArray[np.bool_]

#: A difference of angles (degrees) at most this large counts as "zero" when
#: classifying keys: far below anything visible, far above float rounding.
ZERO_TOLERANCE = 1e-6
#: Where key i is a start and key i+1 a stop, their anticipation and reaction points
#: share the interval (t_i, t_{i+1}); each point's time factor is capped at
#: 1 - SHARED_GAP there, so at t_rate = 1 the two stay SHARED_GAP of the interval
#: apart instead of landing on one time (the curve must stay a function of time).
SHARED_GAP = 0.05
#: Equation 7's angular speed is in degrees per reference frame of 1 / REFERENCE_FPS seconds
#: (the paper's demos are 24 fps): the same motion at any frame rate gets the same sizes.
REFERENCE_FPS = 24.0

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
        codes = _classify(extended.values, np.array([0, extended.values.size], dtype=np.intp), tolerance)
        return [KEY_CLASSES[c] for c in codes[pad: pad + v.size]]
    codes = _classify(v, np.array([0, v.size], dtype=np.intp), tolerance)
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


def _classify(v: FloatArray, offsets: IntArray, tolerance: float) -> npt.NDArray[np.int8]:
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
class _PackedSites:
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
) -> tuple[PackedCurves, _PackedSites]:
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
    PackedCurves, _PackedSites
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
    codes = _classify(v, off, tolerance)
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
    sites = _PackedSites(s_chan, s_kind, s_idx - off[s_chan], s_time, s_angle)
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
        obj, axis, channel, emph.channel(0), tuple(_site_records(sites, [(obj, axis)]))
    )


def _site_records(sites: _PackedSites, keys: Sequence[ChannelKey]) -> list[Site]:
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


class EmphasisResult:
    """Everything the filter computed for one motion.

    Per channel: the unemphasised and emphasised keys and the sites; per object:
    the size keys and size curve (computed on first use). Holds packed arrays so
    that :func:`sample` evaluates every channel in one pass (its combined curves
    and row indices are built on first use and kept, read-only). Treat as immutable.
    """

    def __init__(
        self,
        motion: Motion,
        keys: list[ChannelKey],
        original: PackedCurves,
        emphasised: PackedCurves,
        sites: _PackedSites,
    ) -> None:
        self.motion = motion
        self.keys = keys
        self.original = original
        self.emphasised = emphasised
        self._sites = sites
        self._index = {key: i for i, key in enumerate(keys)}
        # Per object, equation 7's inputs with the motion parts they were computed from,
        # and the size keys with the shape settings and inputs they came from: filled by
        # :attr:`shapes`, or shared from an earlier result by :func:`emphasize_after`.
        self._known_inputs: dict[str, tuple[tuple[_Source, ...], ShapeInputs | None]] = {}
        self._known_shapes: dict[str, tuple[tuple[float, bool, bool], ShapeInputs, ObjectShape,
                                            _PreparedShape]] = {}
        # Per object the edit from an earlier result changed (a key drag), its intermediates
        # (_ShapeWork): kept so the next edit recomputes only what its channel feeds; and,
        # until the shapes are computed, the earlier result's (None: it kept none).
        self._known_work: dict[str, _ShapeWork] = {}
        self._prior_work: dict[str, _ShapeWork | None] = {}
        # Computed on first use (or shared by emphasize_after) and kept: explicit fields, so
        # the sharing below is plain assignment.
        self._shapes: dict[str, ObjectShape] | None = None
        self._plan: _SamplePlan | None = None
        self._site_effective: BoolArray | None = None
        # The unemphasised angle at each site's time (what the effective flags compare the
        # control point with) and, from emphasize_after, an earlier result's: its original
        # curves, sites and those angles, reused when this result has the same (a change of
        # a_rate moves the control points, not their times).
        self._site_bases: FloatArray | None = None
        self._base_hint: tuple[PackedCurves, _PackedSites, FloatArray] | None = None
        # An earlier result's sample plan and the channels whose emphasis differs from it
        # (set by emphasize_after): this result's plan is that one with those channels
        # replaced. Dropped once the plan is built; never a chain (see _next_plan_base).
        self._plan_base: tuple[_SamplePlan, frozenset[int]] | None = None

    @cached_property
    def sites(self) -> tuple[Site, ...]:
        """Every control point, ordered by channel (skeleton order, x, y, z), then time."""
        return tuple(_site_records(self._sites, self.keys))

    def channel(self, obj: str, axis: str) -> ChannelEmphasis:
        """The result for channel ``(obj, axis)``; ``KeyError`` if it has no keys."""
        c = self._index[(obj, axis)]
        sel = np.flatnonzero(self._sites.channel == c)
        sub = _PackedSites(
            np.zeros(sel.size, np.intp), self._sites.kind[sel], self._sites.key[sel],
            self._sites.time[sel], self._sites.angle[sel],
        )
        return ChannelEmphasis(
            obj, axis, self.original.channel(c), self.emphasised.channel(c),
            tuple(_site_records(sub, [(obj, axis)])),
        )

    def site_arrays(self, obj: str, axis: str) -> SiteArrays:
        """The control points of channel ``(obj, axis)`` as arrays (see :class:`SiteArrays`);
        ``KeyError`` if it has no keys. Cheap: a slice of the packed sites, no records."""
        c = self._index[(obj, axis)]
        s = self._sites
        lo, hi = (int(i) for i in np.searchsorted(s.channel, [c, c + 1]))  # ordered by channel
        arrays = SiteArrays(obj, axis, s.kind[lo:hi], s.key[lo:hi], s.time[lo:hi], s.angle[lo:hi],
                            self.site_effective[lo:hi])
        assert arrays.effective is not None
        for view in (arrays.kind, arrays.key, arrays.time, arrays.angle, arrays.effective):
            view.flags.writeable = False  # views of this result's arrays: look, don't touch
        return arrays

    @property
    def site_effective(self) -> BoolArray:
        """Per packed site (channel, then time order), whether its control point lies more than
        :data:`ZERO_TOLERANCE` degrees off the unemphasised curve (``engine.method.effective``):
        at rates 0 no site is effective. Read-only; computed on first use."""
        if self._site_effective is None:
            self._site_effective = self._compute_site_effective()
        return self._site_effective

    def _compute_site_effective(self) -> BoolArray:
        s = self._sites
        hint, self._base_hint = self._base_hint, None
        bases = None
        if hint is not None:
            original, sites, known = hint
            if original is self.original and all(
                    np.array_equal(a, b) for a, b in ((s.time, sites.time), (s.channel, sites.channel),
                                                      (s.key, sites.key), (s.kind, sites.kind))):
                bases = known  # the same curves at the same times: the same angles
        if bases is None:
            bases = site_bases(self.original, s.channel, s.kind, s.key, s.time, self.motion.interpolant)
            bases.flags.writeable = False
        self._site_bases = bases
        # effective_sites' comparison, on the angles (the same operations, so the same flags).
        flags = np.asarray(np.abs(np.asarray(s.angle, dtype=np.float64) - bases) > ZERO_TOLERANCE)
        flags.flags.writeable = False
        return flags

    def site_kinds_by_object(self, effective_only: bool = False) -> dict[str, frozenset[SiteKind]]:
        """For every object that has control points, the kinds it has (vectorised over all
        sites; builds no :class:`Site` records); with ``effective_only``, only the sites that
        move the curve count (:attr:`site_effective`)."""
        objects = list(dict.fromkeys(obj for obj, _axis in self.keys))
        position = {obj: i for i, obj in enumerate(objects)}
        object_of_channel = np.array([position[obj] for obj, _axis in self.keys], dtype=np.intp)
        s = self._sites
        chosen = self.site_effective if effective_only else slice(None)
        pairs = np.unique(object_of_channel[s.channel[chosen]] * len(SITE_KINDS) + s.kind[chosen])
        found: dict[str, set[SiteKind]] = {}
        for pair in pairs.tolist():
            found.setdefault(objects[pair // len(SITE_KINDS)], set()).add(SITE_KINDS[pair % len(SITE_KINDS)])
        return {obj: frozenset(kinds) for obj, kinds in found.items()}

    def _shapes_computed(self) -> bool:
        return self._shapes is not None

    def _adopt_shapes(self, other: EmphasisResult) -> None:
        """Take ``other``'s computed shape emphasis as this result's (see :func:`emphasize_after`)."""
        self._shapes = other._shapes
        self._known_inputs = dict(other._known_inputs)
        self._known_shapes = dict(other._known_shapes)
        self._known_work = dict(other._known_work)
        self._plan = None  # built from the shapes: rebuild on next use

    def _inherit_shape_parts(self, other: EmphasisResult) -> None:
        """Share ``other``'s equation-7 inputs of every object whose sources are this motion's
        too, and its size keys of those whose shape settings also agree (see :func:`emphasize_after`)."""
        motion = self.motion
        names = set(motion.skeleton.names)
        for obj, (sources, inputs) in other._known_inputs.items():
            if obj not in names:
                continue
            if _same_sources(sources, _shape_sources(motion, obj)):
                self._known_inputs[obj] = (sources, inputs)
                known = other._known_shapes.get(obj)
                if known is not None:
                    self._known_shapes[obj] = known
            else:
                # Edited: the earlier work, if any, for _compute_shapes (only the objects
                # of the latest edit keep theirs, so at most a few records live).
                self._prior_work[obj] = other._known_work.get(obj)

    @property
    def _sample_plan(self) -> _SamplePlan:
        """What :func:`sample` needs that does not depend on the frames (built on first use)."""
        if self._plan is None:
            base, self._plan_base = self._plan_base, None
            plan = None if base is None else _spliced_plan(self, *base)
            self._plan = _plan_sampling(self) if plan is None else plan
        return self._plan

    @property
    def shapes(self) -> dict[str, ObjectShape]:
        """Shape emphasis per object that has it (equation 7); see :func:`shape_emphasis`.

        Equal in every value to :func:`shape_emphasis` of the motion. An object whose
        inputs (:class:`ShapeInputs`) were shared from an earlier result by
        :func:`emphasize_after` is not computed again; its size keys are shared too
        when its shape rate and switches are the same, else they are the arithmetic of
        :func:`object_shape` on the shared inputs.
        """
        if self._shapes is None:
            self._shapes = self._compute_shapes()
        return self._shapes

    def _compute_shapes(self) -> dict[str, ObjectShape]:
        motion = self.motion
        objects = list(dict.fromkeys(obj for obj, _axis in self.keys))
        missing = [obj for obj in objects if obj not in self._known_inputs]
        prior, self._prior_work = self._prior_work, {}
        batch = []
        for obj in missing:
            if obj not in prior:
                batch.append(obj)
                continue
            # Edited since the earlier result: from its work when that applies, and keep
            # this one's for the next edit.
            earlier = prior[obj]
            done = None if earlier is None else _shape_work_after(motion, obj, earlier)
            inputs, work = _shape_work(motion, obj) if done is None else done
            if work is not None:
                self._known_work[obj] = work
            self._known_inputs[obj] = (_shape_sources(motion, obj), inputs)
        for obj, inputs in _all_shape_inputs(motion, batch).items():
            self._known_inputs[obj] = (_shape_sources(motion, obj), inputs)
        shapes: dict[str, ObjectShape] = {}
        for obj in objects:
            inputs = self._known_inputs[obj][1]
            if inputs is None:
                continue
            wanted = _shape_settings(motion.settings_for(obj))
            known = self._known_shapes.get(obj)
            if known is None or known[0] != wanted or known[1] is not inputs:
                settings = motion.settings_for(obj)
                # The same inputs: a shape-rate or switch change; else new inputs (an edit).
                same = known if known is not None and known[1] is inputs else None
                prepared = _prepared_shape(inputs) if same is None else same[3]
                shape = _object_shape_again(inputs, settings, None if same is None else same[2], prepared)
                if shape is None:
                    shape = object_shape(inputs, settings)
                known = (wanted, inputs, shape, prepared)
                self._known_shapes[obj] = known
            shapes[obj] = known[2]
        return shapes


def emphasize(motion: Motion) -> EmphasisResult:
    """Run angle emphasis on every rotation channel of ``motion`` with its settings.

    Parameters
    ----------
    motion
        The motion; its global settings and per-object overrides apply (not modified).

    Returns
    -------
    EmphasisResult
        Original and emphasised curves and the sites. Shape emphasis is computed on
        first access of :attr:`EmphasisResult.shapes`.
    """
    keys = motion.channel_keys()
    original = PackedCurves.from_channels([motion.rotations[k] for k in keys])
    return _emphasize_packed_original(motion, keys, original)


def _emphasize_packed_original(motion: Motion, keys: list[ChannelKey],
                               original: PackedCurves) -> EmphasisResult:
    """:func:`emphasize` with the channels ``keys`` of ``motion`` already packed as ``original``."""
    emph, sites = _emphasize_channels(motion, keys, original)
    return EmphasisResult(motion, keys, original, emph, sites)


def _emphasize_channels(motion: Motion, keys: Sequence[ChannelKey],
                        curves: PackedCurves) -> tuple[PackedCurves, _PackedSites]:
    """:func:`emphasize_packed` of the channels ``keys`` of ``motion``, packed as ``curves``,
    each with its object's settings."""
    per_object = {obj: motion.settings_for(obj) for obj in dict.fromkeys(obj for obj, _ in keys)}
    chosen = [per_object[obj] for obj, _ in keys]
    rates_and_switches = (
        np.array([s.t_rate for s in chosen], dtype=np.float64),
        np.array([s.a_rate for s in chosen], dtype=np.float64),
        np.array([s.anticipation for s in chosen], dtype=bool),
        np.array([s.turn for s in chosen], dtype=bool),
        np.array([s.reaction for s in chosen], dtype=bool),
    )
    beat = None
    if any(s.spacing == "beat" for s in per_object.values()):
        beat = np.array([s.spacing == "beat" for s in chosen], dtype=bool)
    span = loop_span(motion)
    if span is not None and wrapping(curves, span).any():
        emph, sites = _emphasize_wrapped(curves, span, rates_and_switches, beat, motion.interpolant)
    elif beat is not None:
        # Spacing-independent emphasis where an object asks for it (beyond the paper).
        from engine.method.beat import emphasize_packed_beat  # it imports this module

        emph, sites = emphasize_packed_beat(curves, *rates_and_switches, beat, motion.interpolant)
    else:
        emph, sites = emphasize_packed(curves, *rates_and_switches)
    if not motion.site_controls:
        return emph, sites
    # Single sites switched off or scaled: a separate step (engine.method.site_scaling).
    controls = control_arrays(motion.site_controls, keys)
    emph, keep, angle = apply_site_controls(curves, emph, sites.channel, sites.kind, sites.key,
                                            sites.time, sites.angle, controls)
    if angle is not sites.angle:
        sites = _PackedSites(sites.channel[keep], sites.kind[keep], sites.key[keep], sites.time[keep],
                             angle[keep])
    return emph, sites


#: Keys of the periodic extension added on each side of a wrapping channel before the
#: paper's emphasis runs on it: a key's class reads its two neighbours, its control point
#: the same keys, the shared-interval cap the next key's class (docs/method.md, "Loops").
WRAP_DEPTH = 2


def _emphasize_wrapped(curves: PackedCurves, span: tuple[float, float],
                       rates_and_switches: tuple[FloatArray, FloatArray, BoolArray, BoolArray, BoolArray],
                       beat: BoolArray | None, method: Interpolant) -> tuple[PackedCurves, _PackedSites]:
    """:func:`emphasize_packed` (or the beat spacing's, where ``beat`` says) of ``curves`` in a
    looping motion of period ``span``: each wrapping channel is emphasised on its periodic
    extension (:func:`engine.model.loops.periodic_extension`) and the result kept inside the
    span, so its first and last keys are classified from their neighbours across the seam
    and the control points near one end are those near the other (none is a start or a
    stop because the clip begins or ends there). Channels that do not wrap are emphasised
    as in a clip that does not loop."""
    n_keys = np.diff(curves.offsets)
    depth = np.full(curves.count, WRAP_DEPTH, dtype=np.intp)
    if beat is not None:
        # A beat key's neighbours may lie anywhere in the cycle: a whole period each side.
        depth = np.where(beat, np.maximum(n_keys, WRAP_DEPTH), depth)
    extended, pad = periodic_extension(curves, span, depth)
    wraps = pad > 0
    if beat is not None:
        from engine.method.beat import emphasize_packed_beat  # it imports this module

        emph, sites = emphasize_packed_beat(extended, *rates_and_switches, beat, method)
    else:
        emph, sites = emphasize_packed(extended, *rates_and_switches)
    emph, _kept = within_span(emph, span, wraps)
    # A channel's own keys are 0 .. n after the ``pad`` added before them; the sites of added
    # keys, and those of its own that fall outside the span (key 0's reaction before lo, key
    # n's anticipation after hi: the same points as key n's reaction and key 0's anticipation
    # one period away), are dropped.
    lo, hi = span
    own_key = sites.key - pad[sites.channel]
    keep = ((own_key >= 0) & (own_key < n_keys[sites.channel])
            & (~wraps[sites.channel] | ((sites.time >= lo) & (sites.time <= hi))))
    sites = _PackedSites(sites.channel[keep], sites.kind[keep], own_key[keep], sites.time[keep],
                         sites.angle[keep])
    return emph, sites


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


def emphasize_after(motion: Motion, previous: EmphasisResult | None) -> EmphasisResult:
    """:func:`emphasize` ``motion``, recomputing only what changed since ``previous``.

    Parameters
    ----------
    motion
        The motion to emphasise (not modified).
    previous
        The result of an earlier motion (the one before an edit, or after it for an
        undo; any result, or None); not modified. Nothing of it is trusted but the
        identity of the motion parts it was computed from.

    Returns
    -------
    EmphasisResult
        Equal to ``emphasize(motion)`` in every value (curves, sites, shapes, samples).

    Notes
    -----
    For an editor that re-runs the filter on every change. With the same skeleton and
    rotation channel names:

    - angle emphasis runs again only for the channels whose key objects changed or
      whose object's angle settings (rates, anticipation / turn / reaction switches)
      changed, and is spliced into ``previous``'s packed arrays (the rest is shared;
      past half of the channels, one pass over all of them instead);
    - shape emphasis shares, per object, the equation-7 inputs (|dtheta/dt|, Check
      and the chosen axis at its keys; :class:`ShapeInputs`) of every object whose
      own channels, translations, capture and interpolant are the same objects, and
      its size keys when its shape rate and switches also agree. A shape-rate or
      stretch / squash change is then arithmetic on the shared inputs, and a key edit
      recomputes the inputs of the edited object alone: Check reads only the
      object's own channels (:func:`shape_inputs`). When nothing equation 7 reads
      changed (:func:`same_shape_inputs`) the computed shapes are shared whole.
    """
    if previous is None:
        return emphasize(motion)
    before = previous.motion
    if (before.skeleton is not motion.skeleton or before.rotations.keys() != motion.rotations.keys()
            or loop_span(before) != loop_span(motion)):
        # A loop switched on or off, or its period changed: every wrapping channel's
        # neighbours across the seam may have changed.
        result = emphasize(motion)
    else:
        result = _emphasize_changed(motion, previous)
    if previous._shapes_computed() and same_shape_inputs(before, motion):
        result._adopt_shapes(previous)
    else:
        result._inherit_shape_parts(previous)
    return result


def _angle_settings(settings: EmphasisSettings) -> tuple[float, float, bool, bool, bool, str]:
    """What angle emphasis reads of ``settings``."""
    return (settings.t_rate, settings.a_rate, settings.anticipation, settings.turn, settings.reaction,
            settings.spacing)


def _emphasize_changed(motion: Motion, previous: EmphasisResult) -> EmphasisResult:
    """:func:`emphasize_after` when ``motion`` has ``previous.motion``'s skeleton and channel names."""
    before = previous.motion
    keys = list(previous.keys)
    edited = [c for c, key in enumerate(keys) if motion.rotations[key] is not before.rotations[key]]
    retuned = {name for name in motion.skeleton.names
               if _angle_settings(motion.settings_for(name)) != _angle_settings(before.settings_for(name))}
    redo = sorted(set(edited).union(c for c, (obj, _axis) in enumerate(keys) if obj in retuned)
                  .union(_recontrolled(motion, before, keys)))
    original = previous.original
    if edited:
        original = _spliced_curves(original, edited,
                                   PackedCurves.from_channels([motion.rotations[keys[c]] for c in edited]))
    if not redo:
        result = EmphasisResult(motion, keys, original, previous.emphasised, previous._sites)
        _inherit_effective(result, previous, redo, original, previous._sites)
        result._plan_base = _next_plan_base(previous, redo)
        return result
    if 2 * len(redo) >= len(keys):
        # A rate change: one pass over every channel; the plan still splices (rows, fills,
        # series and the capture layer are the same; the emphasised rotations go whole).
        result = _emphasize_packed_original(motion, keys, original)
        result._plan_base = _next_plan_base(previous, redo)
        if previous._site_bases is not None:
            result._base_hint = (previous.original, previous._sites, previous._site_bases)
        return result
    sub = PackedCurves.from_channels([motion.rotations[keys[c]] for c in redo])
    emph, sites = _emphasize_channels(motion, [keys[c] for c in redo], sub)
    result = EmphasisResult(motion, keys, original, _spliced_curves(previous.emphasised, redo, emph),
                            _spliced_sites(previous._sites, redo, sites))
    _inherit_effective(result, previous, redo, sub, sites)
    result._plan_base = _next_plan_base(previous, redo)
    return result


def _next_plan_base(previous: EmphasisResult,
                    redo: Sequence[int]) -> tuple[_SamplePlan, frozenset[int]] | None:
    """The sample plan a result re-emphasising channels ``redo`` of ``previous`` may splice
    its own from: ``previous``'s plan when it was built, else the one ``previous`` would
    have spliced from, with the channels redone since (so a result holds at most one
    earlier plan, never a chain of results); None when there is none. Past half of the
    channels the splice replaces the emphasised rotations whole (a rate change)."""
    if previous._plan is not None:
        return previous._plan, frozenset(redo)
    if previous._plan_base is not None:
        plan, before = previous._plan_base
        return plan, before.union(redo)
    return None


def _inherit_effective(result: EmphasisResult, previous: EmphasisResult, redo: Sequence[int],
                       sub: PackedCurves, sites: _PackedSites) -> None:
    """Give ``result`` its :attr:`EmphasisResult.site_effective` from ``previous``'s, when that
    was computed: a site's flag reads only its own channel's keys and the interpolant, so the
    flags of the channels not redone are shared and those of the ``redo`` channels (keys
    ``sub``, sites ``sites``, channel j being ``redo[j]``) computed alone and spliced in."""
    known = previous._site_effective
    if known is None or result.motion.interpolant != previous.motion.interpolant:
        return  # computed in full when first asked for
    if not redo:
        flags = known
    else:
        fresh = effective_sites(sub, sites.channel, sites.kind, sites.key, sites.time, sites.angle,
                                result.motion.interpolant, ZERO_TOLERANCE)
        chosen = np.asarray(redo, dtype=np.intp)
        old, new = previous._sites.channel, sites.channel
        bounds = np.searchsorted(old, np.stack([chosen, chosen + 1]).T.reshape(-1))
        new_bounds = np.searchsorted(new, np.arange(chosen.size + 1))
        parts, at = [], 0
        for j in range(chosen.size):
            parts += [known[at: int(bounds[2 * j])], fresh[int(new_bounds[j]): int(new_bounds[j + 1])]]
            at = int(bounds[2 * j + 1])
        parts.append(known[at:])
        flags = np.concatenate(parts)
        flags.flags.writeable = False
    result._site_effective = flags


def _recontrolled(motion: Motion, before: Motion, keys: Sequence[ChannelKey]) -> set[int]:
    """The channels (indices into ``keys``) whose site controls differ between the motions."""
    if not motion.site_controls and not before.site_controls:
        return set()
    changed = {obj for obj in {*motion.site_controls, *before.site_controls}
               if motion.site_controls.get(obj, ()) != before.site_controls.get(obj, ())}
    if not changed:
        return set()
    return {c for c, (obj, axis) in enumerate(keys) if obj in changed
            and [x for x in motion.site_controls.get(obj, ()) if x.axis == axis]
            != [x for x in before.site_controls.get(obj, ()) if x.axis == axis]}


def _spliced_curves(curves: PackedCurves, channels: Sequence[int], new: PackedCurves) -> PackedCurves:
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
    """The handle rows of :func:`_spliced_curves`'s result (None when neither side has any)."""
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


def _spliced_sites(sites: _PackedSites, channels: Sequence[int], new: _PackedSites) -> _PackedSites:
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

    return _PackedSites(
        merged(sites.channel, new_channel).astype(np.intp, copy=False),
        merged(sites.kind, new.kind).astype(np.int8, copy=False),
        merged(sites.key, new.key).astype(np.intp, copy=False),
        merged(sites.time, new.time).astype(np.float64, copy=False),
        merged(sites.angle, new.angle).astype(np.float64, copy=False),
    )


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


def _shape_sources(motion: Motion, obj: str) -> tuple[object, ...]:
    """The parts of ``motion`` :func:`shape_inputs` reads for ``obj`` (see :class:`ShapeInputs`)."""
    rot, tr = motion.rotations, motion.translations
    x, y, z = (obj, "x"), (obj, "y"), (obj, "z")  # AXES, spelt out: called per object per edit
    return (motion.skeleton, motion.interpolant, motion.capture, motion.fps, loop_span(motion), rot.get(x),
            rot.get(y), rot.get(z), tr.get(x), tr.get(y), tr.get(z))


def _same_sources(a: tuple[object, ...], b: tuple[object, ...]) -> bool:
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
    values = PackedCurves.from_channels(present).evaluate(times, motion.interpolant)
    theta = np.zeros((times.size, 3))
    row = 0
    for a, channel in enumerate(channels):
        if channel is not None:
            theta[:, a] = values[row]
            row += 1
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
    return ShapeInputs(obj, frozen_times, speed, checks, axes_used, _shape_sources(motion, obj), wraps)


@dataclass(frozen=True, eq=False)
class _ShapeWork:
    """One object's equation-7 intermediates at its key times, kept for the object an edit
    changed (a key drag) so that the next edit of one channel's key values recomputes only
    what that channel feeds (see :func:`_shape_work_after`). Holds arrays only, never a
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


def _shape_work(motion: Motion, obj: str) -> tuple[ShapeInputs | None, _ShapeWork | None]:
    """:func:`shape_inputs` of ``obj`` (the same values) with its intermediates (None where
    there is nothing to keep: fewer than two key times, no parent)."""
    times = _key_times(motion, obj)
    if times is None or times.size < 2:
        return None, None
    theta = _key_angles(motion, obj, times)
    return _work_from(motion, obj, times, theta, None)


def _work_from(motion: Motion, obj: str, times: FloatArray, theta: FloatArray,
               parts: _InteriorParts | None) -> tuple[ShapeInputs | None, _ShapeWork | None]:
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
    return inputs, _ShapeWork(channels, _fixed_sources(motion, obj), times, theta, parts, inputs)


def _bits(values: FloatArray) -> npt.NDArray[np.int64]:
    return values.view(np.int64)


def _shape_work_after(motion: Motion, obj: str,
                      earlier: _ShapeWork) -> tuple[ShapeInputs | None, _ShapeWork | None] | None:
    """:func:`_shape_work` of ``obj`` from the ``earlier`` work of another version of the
    motion, equal in every value; None when it does not apply (the caller computes afresh).

    It applies when only rotation channels' key values (and no key times) changed and
    none has a per-key mode: the key times, the other channels' angles there and their
    cosines and sines, the way back and the own segment before the first changed
    axis's rotation are the earlier ones. A changed channel's angles can differ only at
    the key times within ``REACH`` keys of its changed keys (both interpolants are
    local, see :mod:`engine.model.curve_spans`): those few are evaluated as the packed
    evaluation does, in Python floats (``curves._scalar_values``, on a window of keys
    wide enough that every derivative read is an interior one or a true end's), the
    rest kept. What follows runs on whole arrays as in :func:`_interior_parts`, the
    same operations on the same inputs.
    """
    if not _same_sources(earlier.fixed, _fixed_sources(motion, obj)):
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
        query = times[r0:r1].tolist()
        if any(q == 0.0 and math.copysign(1.0, q) < 0.0 for q in query):
            return None  # at -0.0 the packed evaluation's zero signs depend on its neighbours
        # Pieces lo .. hi read the derivatives at keys lo .. hi + 1, those the keys one further.
        w0, w1 = max(lo - 1, 0), min(hi + 3, k)
        tw, vw = new.times[w0:w1].tolist(), new.values[w0:w1].tolist()
        if theta is None:
            theta = earlier.theta.copy()
        theta[r0:r1, a] = _scalar_values(tw, vw, query, method)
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


def _all_shape_inputs(motion: Motion, objects: Sequence[str]) -> dict[str, ShapeInputs | None]:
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
_PreparedShape = tuple[FloatArray, float, BoolArray]


def _prepared_shape(inputs: ShapeInputs) -> _PreparedShape:
    product = inputs.speed * inputs.checks
    product.setflags(write=False)
    positive = inputs.checks > 0
    positive.setflags(write=False)
    bound = float(np.max(np.abs(product))) if product.size else 0.0
    return product, bound, positive


def _object_shape_again(inputs: ShapeInputs, settings: EmphasisSettings, earlier: ObjectShape | None,
                        prepared: _PreparedShape) -> ObjectShape | None:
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


def _shape_settings(settings: EmphasisSettings) -> tuple[float, bool, bool]:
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
    inputs = _all_shape_inputs(motion, list(dict.fromkeys(obj for obj, _axis in keys)))
    return {obj: object_shape(i, motion.settings_for(obj)) for obj, i in inputs.items() if i is not None}
