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

Everything runs on :class:`~engine.curves.PackedCurves`, all channels at once.
Decisions on what the paper leaves open are documented in ``docs/method.md``
and restated where they are made below.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np
import numpy.typing as npt

from engine.curves import Channel, FloatArray, PackedCurves
from engine.motion import ChannelKey, Motion
from engine.settings import EmphasisSettings
from engine.skeleton import AXES, forward_kinematics, interior_angles

IntArray = npt.NDArray[np.intp]
BoolArray = npt.NDArray[np.bool_]

#: A difference of angles (degrees) at most this large counts as "zero" when
#: classifying keys: far below anything visible, far above float rounding.
ZERO_TOLERANCE = 1e-6
#: Where the anticipation of key i and the reaction of key i+1 share one interval,
#: each point's time factor is capped at 1 - SHARED_GAP, so at t_rate = 1 the two
#: points stay SHARED_GAP of the interval apart instead of landing on one time.
SHARED_GAP = 0.05
#: Sizes never fall below this (shape emphasis is clamped to a small positive floor).
MIN_SIZE = 0.05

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

    At the first and last key ``size`` is 1 by definition; ``check`` and ``axis``
    there describe the adjacent interval.
    """

    object: str
    key: int
    time: float
    size: float
    check: int
    axis: str


@dataclass(frozen=True)
class ObjectShape:
    """An object's size keys and the size curve through them."""

    object: str
    keys: tuple[ShapeKey, ...]
    curve: Channel


def classify_keys(values: npt.ArrayLike, tolerance: float = ZERO_TOLERANCE) -> list[KeyClass]:
    """Classify each key of one channel (METHOD.md section 3, step (a)).

    Parameters
    ----------
    values
        The key angles theta_0..theta_n.
    tolerance
        Differences of at most this magnitude count as zero.

    Returns
    -------
    list of str
        One of ``"start"``, ``"stop"``, ``"reversal"``, ``"pass"``, ``"hold"`` per key.
    """
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    codes = _classify(v, np.array([0, v.size], dtype=np.intp), tolerance)
    return [KEY_CLASSES[c] for c in codes]


def _classify(v: FloatArray, offsets: IntArray, tolerance: float) -> npt.NDArray[np.int8]:
    """Key class codes (indices into KEY_CLASSES) for packed channels."""
    k = v.size
    first = np.zeros(k, dtype=bool)
    first[offsets[:-1][offsets[:-1] < k]] = True
    last = np.zeros(k, dtype=bool)
    last[offsets[1:][offsets[1:] > 0] - 1] = True
    diff = np.diff(v)
    d_in = np.zeros(k)
    d_in[1:] = diff
    d_in[first] = 0.0
    d_out = np.zeros(k)
    d_out[:-1] = diff
    d_out[last] = 0.0
    zin = np.abs(d_in) <= tolerance
    zout = np.abs(d_out) <= tolerance
    codes = np.full(k, 3, dtype=np.int8)  # pass
    codes[zin & zout] = 4
    codes[zin & ~zout] = 0
    codes[~zin & zout] = 1
    codes[~zin & ~zout & (np.sign(d_in) != np.sign(d_out))] = 2
    return codes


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
        The caller validates them (:class:`~engine.settings.EmphasisSettings` does).
    tolerance
        Zero tolerance for the key tests.

    Returns
    -------
    PackedCurves, _PackedSites
        The emphasised keys (keys with turns applied, plus anticipation and reaction
        points, strictly increasing in time within each channel) and the sites.
    """
    t, v, off = curves.times, curves.values, curves.offsets
    k = t.size
    cid = curves.channel_ids()
    codes = _classify(v, off, tolerance)
    local = np.arange(k, dtype=np.intp) - off[cid]
    tr, ar = t_rate[cid], a_rate[cid]
    nxt = np.minimum(np.arange(k) + 1, k - 1)
    prv = np.maximum(np.arange(k) - 1, 0)

    ant = (codes == 0) & anticipation[cid] & (tr > 0.0)
    rea = (codes == 1) & reaction[cid] & (tr > 0.0)
    trn = (codes == 2) & turn[cid]
    # Shared interval (t_i, t_{i+1}): anticipation at i and reaction at i+1.
    shared_right = np.zeros(k, dtype=bool)  # key i whose next key reacts
    shared_right[:-1] = ant[:-1] & rea[1:] & (cid[:-1] == cid[1:])
    shared_left = np.zeros(k, dtype=bool)
    shared_left[1:] = shared_right[:-1]
    factor_ant = np.where(shared_right, np.minimum(tr, 1.0 - SHARED_GAP), tr)
    factor_rea = np.where(shared_left, np.minimum(tr, 1.0 - SHARED_GAP), tr)

    ia = np.flatnonzero(ant)
    tp = t[ia] + (t[nxt[ia]] - t[ia]) / 2.0 * factor_ant[ia]  # (1)
    thp = v[ia] - (v[nxt[ia]] - v[ia]) / 2.0 * ar[ia]  # (2)
    ok = (tp > t[ia]) & (tp < t[nxt[ia]])  # a point that rounds onto a key is dropped
    ia, tp, thp = ia[ok], tp[ok], thp[ok]

    ir = np.flatnonzero(rea)
    trr = t[ir] - (t[ir] - t[prv[ir]]) / 2.0 * factor_rea[ir]  # (3)
    thr = v[ir] + (v[ir] - v[prv[ir]]) / 2.0 * ar[ir]  # (4)
    ok = (trr > t[prv[ir]]) & (trr < t[ir])
    ir, trr, thr = ir[ok], trr[ok], thr[ok]

    it = np.flatnonzero(trn)
    tht = v[it] + (v[it] - (v[prv[it]] + v[nxt[it]]) / 2.0) / 2.0 * ar[it]  # (5), (6)

    new_v = v.copy()
    new_v[it] = tht
    all_t = np.concatenate([t, tp, trr])
    all_v = np.concatenate([new_v, thp, thr])
    all_c = np.concatenate([cid, cid[ia], cid[ir]])
    order = np.lexsort((all_t, all_c))
    counts = np.bincount(all_c, minlength=curves.count)
    new_off = np.zeros(curves.count + 1, dtype=np.intp)
    np.cumsum(counts, out=new_off[1:])
    emphasised = PackedCurves(all_t[order], all_v[order], new_off)

    s_idx = np.concatenate([ia, it, ir])
    s_kind = np.concatenate(
        [
            np.full(ia.size, _ANTICIPATION, np.int8),
            np.full(it.size, _TURN, np.int8),
            np.full(ir.size, _REACTION, np.int8),
        ]
    )
    s_time = np.concatenate([tp, t[it], trr])
    s_angle = np.concatenate([thp, tht, thr])
    s_order = np.lexsort((s_time, cid[s_idx]))
    sites = _PackedSites(
        cid[s_idx][s_order], s_kind[s_order], local[s_idx][s_order],
        s_time[s_order], s_angle[s_order],
    )
    return emphasised, sites


def emphasize_channel(
    channel: Channel, settings: EmphasisSettings, obj: str = "", axis: str = "x"
) -> ChannelEmphasis:
    """Angle emphasis of one channel (equations 1-6); see :func:`emphasize_packed`."""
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


class EmphasisResult:
    """Everything the filter computed for one motion.

    Per channel: the unemphasised and emphasised keys and the sites; per object:
    the size keys and size curve (computed on first use). Holds packed arrays so
    that :func:`sample` evaluates every channel in one pass. Treat as immutable.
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

    @cached_property
    def shapes(self) -> dict[str, ObjectShape]:
        """Shape emphasis per object that has it (equation 7); see :func:`shape_emphasis`."""
        return shape_emphasis(self.motion, self.original, self.keys)


def emphasize(motion: Motion) -> EmphasisResult:
    """Run angle emphasis on every rotation channel of ``motion`` with its settings.

    The motion is not modified. Shape emphasis is computed on first access of
    :attr:`EmphasisResult.shapes`.
    """
    keys = motion.channel_keys()
    original = PackedCurves.from_channels([motion.rotations[k] for k in keys])
    per_object = {name: motion.settings_for(name) for name in motion.skeleton.names}
    chosen = [per_object[obj] for obj, _ in keys]
    emph, sites = emphasize_packed(
        original,
        np.array([s.t_rate for s in chosen], dtype=np.float64),
        np.array([s.a_rate for s in chosen], dtype=np.float64),
        np.array([s.anticipation for s in chosen], dtype=bool),
        np.array([s.turn for s in chosen], dtype=bool),
        np.array([s.reaction for s in chosen], dtype=bool),
    )
    return EmphasisResult(motion, keys, original, emph, sites)


def _angles_at(
    motion: Motion, keys: Sequence[ChannelKey], curves: PackedCurves, frames: FloatArray
) -> FloatArray:
    """``(F, N, 3)`` angles from packed channels; channels without keys are 0."""
    sk = motion.skeleton
    out = np.zeros((frames.size, len(sk), 3))
    if keys:
        values = curves.evaluate(frames, motion.interpolant)
        rows = [sk.index(o) for o, _ in keys]
        cols = [AXES.index(a) for _, a in keys]
        out[:, rows, cols] = values.T
    return out


def _translations_at(motion: Motion, frames: FloatArray) -> FloatArray | None:
    if not motion.translations:
        return None
    sk = motion.skeleton
    keys = sorted(motion.translations, key=lambda k: (sk.index(k[0]), AXES.index(k[1])))
    packed = PackedCurves.from_channels([motion.translations[k] for k in keys])
    out = np.zeros((frames.size, len(sk), 3))
    values = packed.evaluate(frames, motion.interpolant)
    out[:, [sk.index(o) for o, _ in keys], [AXES.index(a) for _, a in keys]] = values.T
    if motion.capture is not None and motion.capture.translations:
        cap = motion.capture
        for (o, a), dense in cap.translations.items():
            out[:, sk.index(o), AXES.index(a)] = np.interp(frames, cap.frames, dense)
    return out


def shape_emphasis(
    motion: Motion, original: PackedCurves, keys: Sequence[ChannelKey]
) -> dict[str, ObjectShape]:
    """Size keys by equation 7 for every object that has shape emphasis.

    For key i of an object (its key times: the union of its rotation channels'
    key times), with theta the axis whose |theta_i - theta_{i-1}| is largest on
    the unemphasised curves::

        size_i = 1 + |theta_i - theta_{i-1}| / (t_i - t_{i-1}) * Check * rate

    Check is +1 when the joint's interior angle (forward kinematics of the
    unemphasised pose at t_{i-1} and t_i) grows or stays, -1 when it shrinks;
    the object's ``check`` override replaces it. size_0 = size_n = 1. A switched-off
    stretch (Check +1) or squash (Check -1) leaves size 1. Sizes are floored at
    :data:`MIN_SIZE`. Objects with no interior angle (no parent, zero-length
    segment) and no override, or with fewer than two key times, get no entry.
    """
    sk = motion.skeleton
    per_object: dict[str, list[int]] = {}
    for c, (obj, _axis) in enumerate(keys):
        per_object.setdefault(obj, []).append(c)
    times_of = {
        obj: np.unique(np.concatenate([original.channel(c).times for c in cs]))
        for obj, cs in per_object.items()
    }
    times_of = {o: ts for o, ts in times_of.items() if ts.size >= 2}
    if not times_of:
        return {}
    union = np.unique(np.concatenate(list(times_of.values())))
    angles = _angles_at(motion, keys, original, union)
    pose = forward_kinematics(sk, angles, _translations_at(motion, union))
    interior = interior_angles(sk, pose)
    result: dict[str, ObjectShape] = {}
    for obj, ts in times_of.items():
        i_obj = sk.index(obj)
        override = sk.objects[i_obj].check
        rows = np.searchsorted(union, ts)
        inner = interior[rows, i_obj]
        if override is None and np.isnan(inner).any():
            continue
        settings = motion.settings_for(obj)
        theta = angles[rows, i_obj, :]
        delta = np.abs(np.diff(theta, axis=0))
        axis_idx = np.argmax(delta, axis=1)
        speed = delta[np.arange(delta.shape[0]), axis_idx] / np.diff(ts)
        if override is None:
            check = np.where(np.diff(inner) >= 0.0, 1, -1)
        else:
            check = np.full(delta.shape[0], override)
        enabled = np.where(check > 0, settings.stretch, settings.squash)
        size = 1.0 + speed * check * settings.shape_rate * enabled
        size = np.maximum(size, MIN_SIZE)
        sizes = np.concatenate([[1.0], size])
        sizes[-1] = 1.0
        checks = np.concatenate([check[:1], check])
        axes_used = np.concatenate([axis_idx[:1], axis_idx])
        shape_keys = tuple(
            ShapeKey(obj, i, float(ts[i]), float(sizes[i]), int(checks[i]), AXES[axes_used[i]])
            for i in range(ts.size)
        )
        result[obj] = ObjectShape(obj, shape_keys, Channel.make(ts, sizes))
    return result


@dataclass(frozen=True, eq=False)
class SampledMotion:
    """A motion sampled at ``frames``: angles ``(F, N, 3)`` degrees, sizes ``(F, N)``,
    translations ``(F, N, 3)`` (zeros when the motion has none)."""

    frames: FloatArray
    original: FloatArray
    emphasised: FloatArray
    size: FloatArray
    translation: FloatArray


def sample(result: EmphasisResult, frames: npt.ArrayLike) -> SampledMotion:
    """Sample unemphasised and emphasised angles, sizes and translations at ``frames``.

    For a motion with a dense capture the emphasis is an offset layer:
    ``out(t) = capture(t) + E(t) - I(t)``, with I the interpolated keys and E the
    emphasised curve through them; the unemphasised output is the capture itself.
    The original figure always has size 1.
    """
    motion = result.motion
    q = np.asarray(frames, dtype=np.float64).reshape(-1)
    sk = motion.skeleton
    n_keys = len(result.keys)
    both = PackedCurves(
        np.concatenate([result.original.times, result.emphasised.times]),
        np.concatenate([result.original.values, result.emphasised.values]),
        np.concatenate(
            [result.original.offsets, result.emphasised.offsets[1:] + result.original.offsets[-1]]
        ),
    )
    values = both.evaluate(q, motion.interpolant) if n_keys else np.zeros((0, q.size))
    rows = [sk.index(o) for o, _ in result.keys]
    cols = [AXES.index(a) for _, a in result.keys]
    original = np.zeros((q.size, len(sk), 3))
    emphasised = np.zeros((q.size, len(sk), 3))
    original[:, rows, cols] = values[:n_keys].T
    emphasised[:, rows, cols] = values[n_keys:].T
    if motion.capture is not None:
        cap = motion.capture
        dense = np.zeros_like(original)
        have = np.zeros((len(sk), 3), dtype=bool)
        for (o, a), series in cap.rotations.items():
            i, j = sk.index(o), AXES.index(a)
            dense[:, i, j] = np.interp(q, cap.frames, series)
            have[i, j] = True
        emphasised = np.where(have, dense + emphasised - original, emphasised)
        original = np.where(have, dense, original)
    size = np.ones((q.size, len(sk)))
    if any(motion.settings_for(n).shape_rate > 0.0 for n in sk.names):
        shapes = result.shapes
        if shapes:
            names = list(shapes)
            packed = PackedCurves.from_channels([shapes[n].curve for n in names])
            sizes = np.maximum(packed.evaluate(q, motion.interpolant), MIN_SIZE)
            size[:, [sk.index(n) for n in names]] = sizes.T
    translation = _translations_at(motion, q)
    if translation is None:
        translation = np.zeros((q.size, len(sk), 3))
    return SampledMotion(q, original, emphasised, size, translation)
