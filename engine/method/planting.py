"""Planted limbs in sampled motion: the emphasis must not slide a planted foot.

:func:`plant_sampled` runs at the end of :func:`engine.method.emphasis.sample`, so the
viewport, bakes, renders and exports all see the same planted limbs. For every
effector the motion plants (:meth:`engine.model.motion.Motion.plant_intervals`: the
capture's contacts that are switched on, and the user's holds), at every sampled
frame where its weight (:func:`engine.model.planting.plant_weights`, 1 from a frame before
each interval to a frame after it) is above 0, the
limb's two long segments are re-aimed by two-joint IK so that its end joint (ankle)
lies on the unemphasised one and its end object (foot) keeps the unemphasised world
orientation, blended by the weight (:func:`engine.capture.ik.plant_limbs`). A planted
limb is not stretched or squashed (its sizes blend to 1 with the same weight), so the
size emphasis cannot push the foot through the floor either.

**Blend lengths on capture** (:func:`plant_blends`). A fixed blend squeezes a large
correction into a pop. Each end of each (widened) plant interval gets its own blend:
at the end frame the limb is planted fully and compared with the unplanted emphasised
pose; the correction ``A`` is the largest angle between the planted and unplanted
local rotations of the chain's three objects (hip, knee, ankle). The smoothstep weight
moves at most 1.5 / T per second over a blend of T seconds, so the speed the blend
adds is at most ``1.5 A / T``; the blend is

    ``T = clip(1.5 A / (0.25 v), Planting.blend_seconds, 1 s)``

with ``v`` the capture's 99th-percentile angular speed (degrees per second, every frame
after the calibration frames) of that chain's three objects
(:data:`~engine.model.planting.BLEND_SPEED_FRACTION` 0.25,
:data:`~engine.model.planting.BLEND_SPEED_PERCENTILE` 99,
:data:`~engine.model.planting.MAX_BLEND_SECONDS` 1): the added speed stays below a
quarter of the speeds the capture itself gives that limb. In frames it is at least
:data:`~engine.model.planting.MIN_BLEND_FRAMES`, rounded up to a quarter frame, and
never reaches past the limb's neighbouring plant (which holds the limb anyway); where
two blends overlap the weight is the larger. Keyframed motion keeps the fixed
``Planting.blend_seconds``. The knee's bend side (:func:`capture_limbs`) also comes
from the whole capture (see ``engine.capture.ik``).
"""

from __future__ import annotations

import math
import operator
import threading
import weakref
from collections import OrderedDict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from engine.capture.contacts import LimbChain, LimbChainError, limb_chain
from engine.capture.euler import rotation_angles_between, rotation_steps
from engine.capture.ik import PlantTargets, plant_limbs, plant_targets
from engine.method.limb_windows import bend_sides_by_windows, dense_window
from engine.model.motion import Capture, Motion
from engine.model.planting import (
    BLEND_SPEED_PERCENTILE,
    MAX_BLEND_SECONDS,
    MIN_BLEND_FRAMES,
    Interval,
    blend_frames,
    blend_seconds_for,
    plant_weights,
)
from engine.model.skeleton import Skeleton, forward_kinematics
from engine.types import FloatArray, IntArray

#: Calls with at most this many frames (a viewport's frame) remember their results.
MEMO_FRAMES = 4
#: How many results are remembered (per kind: plant targets, planted rows).
MEMO_SIZE = 16
_Key = tuple[object, ...]
_Chains = tuple[tuple[LimbChain, tuple[int, ...]], ...]


class PlantMemo:
    """What planting remembers from one sample to the next, kept by its caller (the work record
    of an emphasis result, :class:`engine.incremental.work.ResultWork`, handed from one edit's
    result to the next; planting itself keeps nothing): per kind, the last few values keyed
    by the exact bytes (or the immutable objects) they are computed from, so equal inputs
    give the same values bit for bit either way. Not thread-safe (one caller at a time).

    ``targets``: key -> (skeleton, chains, plant targets); ``planted``: key -> (skeleton,
    chains, angles at the written rows, sizes there); ``weights``: key -> (weak references to
    the key's objects, chains, weights, their rows); ``planted_chains``: the widened intervals,
    effectors and chains per skeleton, planting and capture; ``limbs``: the capture
    statistics per capture and chains; ``blends``: end blends by the bytes of their inputs;
    ``span_tables``: per interval set. Weak references or identity checks throughout: a memo
    never keeps a closed document's capture alive.
    """

    __slots__ = ("blends", "limbs", "planted", "planted_chains", "span_tables", "targets", "weights")

    def __init__(self) -> None:
        self.targets: OrderedDict[_Key, tuple[object, object, PlantTargets]] = OrderedDict()
        self.planted: OrderedDict[_Key, tuple[object, object, FloatArray, FloatArray]] = OrderedDict()
        self.weights: OrderedDict[_Key, tuple[tuple[weakref.ref[object] | None, ...], _Chains, FloatArray,
                                              tuple[IntArray, IntArray]]] = OrderedDict()
        self.planted_chains: OrderedDict[_Key, tuple[tuple[weakref.ref[object] | None, ...],
                                                     _Planted]] = OrderedDict()
        self.limbs: OrderedDict[_Key, tuple[weakref.ref[object], object, CaptureLimbs]] = OrderedDict()
        self.blends: OrderedDict[_Key, FloatArray] = OrderedDict()
        self.span_tables: OrderedDict[int, tuple[object, tuple[_SpanTables, ...]]] = OrderedDict()


@lru_cache(maxsize=64)
def _chains(skeleton: Skeleton, effectors: tuple[str, ...]) -> _Chains:
    """The distinct limb chains of ``effectors``, each with the effectors it serves.

    Effectors on one limb (a toe and its foot) share its chain; a limb whose objects
    overlap an earlier one's (one chain inside another) is left out: two IK solutions
    cannot both own a joint. An effector with no chain is left out too (a hold on an
    object without two long segments above it; the motion file and the studio refuse
    such holds, so only a hand-built motion reaches here with one).
    """
    found: dict[tuple[int, int, int], tuple[LimbChain, list[int]]] = {}
    owned: set[int] = set()
    for k, name in enumerate(effectors):
        try:
            chain = limb_chain(skeleton, name)
        except (LimbChainError, KeyError):
            continue
        key = (chain.upper, chain.lower, chain.end)
        if key in found:
            found[key][1].append(k)
            continue
        if owned & set(key):
            continue
        owned |= set(key)
        found[key] = (chain, [k])
    return tuple((chain, tuple(ks)) for chain, ks in found.values())


@lru_cache(maxsize=64)
def _rows(skeleton: Skeleton,
          chains: tuple[tuple[LimbChain, tuple[int, ...]], ...]) -> tuple[IntArray, IntArray]:
    """``(inputs, outputs)``: the objects whose angles, sizes and translations the planting
    of ``chains`` reads (every object from the root down to each chain's end, and all
    below it), and those it writes (each chain's three objects and all below its end)."""
    parent = skeleton.parent_index
    inputs: set[int] = set()
    outputs: set[int] = set()
    for chain, _effectors in chains:
        below = {chain.end}
        for i, p in enumerate(parent):
            if p in below:
                below.add(i)
        outputs |= below | {chain.upper, chain.lower}
        inputs |= below
        i = chain.end
        while i >= 0:
            inputs.add(i)
            i = parent[i]
    return (np.array(sorted(inputs), dtype=np.intp), np.array(sorted(outputs), dtype=np.intp))


def _remember(memo: OrderedDict[_Key, object], key: _Key, value: object, size: int = MEMO_SIZE) -> None:
    memo[key] = value
    while len(memo) > size:
        memo.popitem(last=False)


_Planted = tuple[dict[str, tuple[tuple[float, float], ...]], tuple[str, ...], _Chains]


def _planted_chains(motion: Motion, memo: PlantMemo) -> _Planted:
    """The widened plant intervals per effector, the effectors in skeleton order, and their
    chains; remembered per skeleton, planting and capture (all immutable)."""
    parts: tuple[object, ...] = (motion.skeleton, motion.planting, motion.capture)
    key = tuple(map(id, parts))
    known = memo.planted_chains.get(key)
    if known is not None and all(map(operator.is_, (None if r is None else r() for r in known[0]), parts)):
        return known[1]
    value = _planted_chains_afresh(motion)
    refs = tuple(None if part is None else weakref.ref(part) for part in parts)
    _remember(memo.planted_chains, key, (refs, value))  # type: ignore[arg-type]
    return value


def _planted_chains_afresh(motion: Motion) -> _Planted:
    intervals = motion.plant_intervals()
    if not intervals:
        return {}, (), ()
    effectors = tuple(name for name in motion.skeleton.names if name in intervals)
    # Widened by a frame on each side: the foot's velocity on a plant's first and last
    # frames (central differences) is then that of a planted foot, not of the blend.
    widened = {name: tuple((a - 1.0, b + 1.0) for a, b in intervals[name]) for name in effectors}
    return widened, effectors, _chains(motion.skeleton, effectors)


def _chains_and_weights(motion: Motion, frames: FloatArray, blends: Blends | None,
                        memo: PlantMemo) -> tuple[_Chains, FloatArray]:
    """The limb chains ``motion`` plants and their weights ``(F, len(chains))`` at ``frames``
    (no chains: an empty array); ``blends`` per effector ``(intervals, 2)`` frames, or one
    blend for all (:func:`blend_frames`)."""
    intervals, effectors, chains = _planted_chains(motion, memo)
    if not chains:
        return (), np.zeros((frames.size, 0))
    blend = blend_frames(motion.planting, motion.fps)
    per_effector = [plant_weights(intervals[name], frames, blend if blends is None else blends[k])
                    for k, name in enumerate(effectors)]
    weights = np.stack([np.max([per_effector[k] for k in ks], axis=0) for _, ks in chains], axis=1)
    weights.setflags(write=False)  # remembered and shared
    return chains, weights


#: Per effector (skeleton order), the blend in and out of each widened interval, frames.
Blends = tuple[FloatArray, ...]
#: Samples unplanted ``(original, emphasised, size, translation)`` at the given frames.
Sampler = Callable[[FloatArray], tuple[FloatArray, FloatArray, FloatArray, FloatArray]]


@dataclass(frozen=True)
class CaptureLimbs:
    """What planting takes from a whole capture, per limb chain: ``sides`` ``(K, 3)`` the
    usual bend side in the lower object's frame (:func:`engine.capture.ik.bend_sides`),
    ``speed`` ``(K,)`` the :data:`~engine.model.planting.BLEND_SPEED_PERCENTILE` angular
    speed, degrees per second, of the chain's three objects."""

    sides: FloatArray
    speed: FloatArray


#: Capture statistics a :func:`start_capture_limbs` thread computed, handed over to the first
#: :func:`capture_limbs` that asks for them (its caller's memo keeps them from then on):
#: key -> (weak reference to the capture, skeleton, statistics). Planting keeps nothing else.
_HANDOFF: dict[_Key, tuple[weakref.ref[object], object, CaptureLimbs]] = {}
#: The statistics those threads are computing: key -> the lock each thread holds meanwhile.
_COMPUTING: dict[_Key, threading.Lock] = {}
#: Guards :data:`_HANDOFF` and :data:`_COMPUTING`.
_HANDOFF_LOCK = threading.Lock()
#: How many end blends are remembered (a few clips' worth).
BLEND_MEMO_SIZE = 4096
#: Blends are whole fractions 1 / BLEND_QUANTUM of a frame.
BLEND_QUANTUM = 4.0


def capture_limbs(motion: Motion, chains: Sequence[LimbChain],
                  memo: PlantMemo | None = None) -> CaptureLimbs | None:
    """The bend sides and joint speeds of ``chains`` over ``motion``'s capture (None without
    one), from its dense series (every frame after the calibration frames); remembered
    per capture in ``memo`` (None: computed afresh), or taken over from the thread
    :func:`start_capture_limbs` started for them (waited for while it computes)."""
    memo = PlantMemo() if memo is None else memo
    capture = motion.capture
    if capture is None or not chains:
        return None
    sk = motion.skeleton
    key = _limbs_key(motion, chains)
    known = memo.limbs.get(key)
    if known is not None and known[0]() is capture and known[1] is sk:
        return known[2]
    limbs = _handed_over(key, capture, sk)
    if limbs is None:
        limbs = _capture_limbs_afresh(motion, capture, chains)
    _remember(memo.limbs, key, (weakref.ref(capture), sk, limbs))  # type: ignore[arg-type]
    return limbs


def _limbs_key(motion: Motion, chains: Sequence[LimbChain]) -> _Key:
    return (id(motion.skeleton), id(motion.capture), tuple((c.upper, c.lower, c.end) for c in chains))


def _handed_over(key: _Key, capture: object, skeleton: Skeleton) -> CaptureLimbs | None:
    """The statistics a :func:`start_capture_limbs` thread computed for ``key`` (waited for while
    it computes), taken out of the hand-off; None when no thread computed them."""
    with _HANDOFF_LOCK:
        computing = _COMPUTING.get(key)
    if computing is not None:
        with computing:  # that thread releases it when the statistics are in the hand-off
            pass
    with _HANDOFF_LOCK:
        known = _HANDOFF.pop(key, None)
    if known is not None and known[0]() is capture and known[1] is skeleton:
        return known[2]
    return None


def start_capture_limbs(motion: Motion) -> threading.Thread | None:
    """Start computing :func:`capture_limbs` of the chains ``motion`` plants on a daemon thread
    (None: nothing to compute, no capture or nothing planted); returns the started thread.

    What a first sample of a long capture waits for most (forward kinematics over every
    frame): started as soon as a file is read, it runs beside the rest of the opening (numpy
    lets go of the interpreter lock in its loops), and the first sample waits for it instead of
    computing it again. The result is the one :func:`capture_limbs` computes on any thread; the
    caller must not mutate ``motion``'s arrays (motions are immutable).
    """
    if motion.capture is None:
        return None
    _, _, chains = _planted_chains(motion, PlantMemo())
    if not chains:
        return None
    limbs = [chain for chain, _ in chains]
    key = _limbs_key(motion, limbs)
    computing = threading.Lock()
    computing.acquire()  # released by the thread once its statistics are in the hand-off
    with _HANDOFF_LOCK:
        if key in _COMPUTING or key in _HANDOFF:
            computing.release()
            return None
        _COMPUTING[key] = computing
    thread = threading.Thread(target=_compute_for_handoff, args=(motion, limbs, key, computing),
                              name="capture-limbs", daemon=True)
    thread.start()
    return thread


def _compute_for_handoff(motion: Motion, chains: Sequence[LimbChain], key: _Key,
                         computing: threading.Lock) -> None:
    capture = motion.capture
    try:
        if capture is not None:
            limbs = _capture_limbs_afresh(motion, capture, chains)
            with _HANDOFF_LOCK:
                # Never keep a closed document's statistics: drop those whose capture is gone.
                for dead in [k for k, v in _HANDOFF.items() if v[0]() is None]:
                    del _HANDOFF[dead]
                _HANDOFF[key] = (weakref.ref(capture), motion.skeleton, limbs)
    finally:
        with _HANDOFF_LOCK:
            if _COMPUTING.get(key) is computing:
                del _COMPUTING[key]
        computing.release()


def _capture_limbs_afresh(motion: Motion, capture: Capture, chains: Sequence[LimbChain]) -> CaptureLimbs:
    sk = motion.skeleton
    # Only the chains' objects and their ancestors move the chains' joints: forward kinematics
    # of that part of the tree alone (the same products per object, so the same bits as over
    # the whole skeleton), over the series after the calibration frames, a window of frames at
    # a time (engine.method.limb_windows: the same sides without holding every frame's
    # transforms of a six-minute take at once).
    sub, sub_chains = _chain_skeleton(sk, chains)
    f = capture.frames.size
    start = min(capture.calibration_frames, max(f - 2, 0))
    sides = bend_sides_by_windows(sub_chains, sub, capture, start)
    speed = np.zeros(len(chains))
    if f - start >= 2:
        for k, c in enumerate(sub_chains):
            objects = [c.upper, c.lower, c.end]
            angles = dense_window(capture, sub, start, f, objects)[0]
            steps = rotation_steps(angles, [sub.objects[i].rotation_order for i in objects])
            speed[k] = float(np.percentile(steps, BLEND_SPEED_PERCENTILE)) * motion.fps
    return CaptureLimbs(sides, speed)


def _chain_skeleton(skeleton: Skeleton, chains: Sequence[LimbChain]) -> tuple[Skeleton, list[LimbChain]]:
    """The part of ``skeleton`` that places ``chains``' joints (their objects, effectors and
    every ancestor, in skeleton order) and the chains with their indices into it."""
    keep: set[int] = set()
    for c in chains:
        for i in (c.upper, c.lower, c.end, c.effector):
            while i >= 0 and i not in keep:
                keep.add(i)
                i = skeleton.parent_index[i]
    sub = Skeleton.build(skeleton.objects[i] for i in sorted(keep))
    at = {name: i for i, name in enumerate(sub.names)}
    return sub, [replace(c, upper=at[c.upper_name], lower=at[c.lower_name], end=at[c.end_name],
                         effector=at[c.effector_name]) for c in chains]


def _end_corrections(motion: Motion, chains: _Chains, stats: CaptureLimbs, ends: FloatArray,
                     sampler: Sampler, memo: PlantMemo) -> FloatArray:
    """``(E, K)`` blend frames at the end frames ``ends`` for each chain (see :func:`plant_blends`)."""
    limbs = [chain for chain, _ in chains]
    sk = motion.skeleton
    original, emphasised, size, translation = sampler(ends)
    reads = _rows(sk, chains)[0]
    out = np.empty((ends.size, len(limbs)))
    missing = []
    keys = []
    for e in range(ends.size):
        key = (id(sk), id(chains), motion.fps, motion.planting.blend_seconds, stats.speed.tobytes(),
               stats.sides.tobytes(),
               *(x[e, reads].tobytes() for x in (original, emphasised, size, translation)))
        keys.append(key)
        known = memo.blends.get(key)
        if known is None:
            missing.append(e)
        else:
            out[e] = known
    if missing:
        rows = np.array(missing, dtype=np.intp)
        o, em, sz, tr = original[rows], emphasised[rows], size[rows], translation[rows]
        targets = plant_targets(limbs, forward_kinematics(sk, o, tr), o, stats.sides)
        planted = plant_limbs(sk, limbs, em, tr, sz, targets, np.ones((rows.size, len(limbs))))
        changed = np.any(em != o, axis=(1, 2)) | np.any(sz != 1.0, axis=1)
        correction = np.zeros((rows.size, len(limbs)))
        for k, c in enumerate(limbs):
            objects = [c.upper, c.lower, c.end]
            angle = rotation_angles_between(planted.angles[:, objects], em[:, objects],
                                            [sk.objects[i].rotation_order for i in objects])
            correction[:, k] = np.where(changed, angle.max(axis=1), 0.0)
        seconds = blend_seconds_for(correction, stats.speed, motion.planting.blend_seconds)
        # Whole quarter frames: the same blend whichever frames were solved together
        # (batched and one-frame IK agree to rounding, not bit for bit).
        quarters = np.maximum(seconds * motion.fps, MIN_BLEND_FRAMES) * BLEND_QUANTUM
        blend = np.ceil(quarters - 1e-9) / BLEND_QUANTUM
        for r, e in enumerate(missing):
            out[e] = blend[r]
            _remember(memo.blends, keys[e], blend[r].copy(), BLEND_MEMO_SIZE)  # type: ignore[arg-type]
    return out


def _longest_blend(motion: Motion) -> float:
    """Frames: no blend is longer (the reach of an end's blend; rounded up to the quantum
    like the blends themselves)."""
    longest = max(blend_frames(motion.planting, motion.fps), MAX_BLEND_SECONDS * motion.fps)
    return math.ceil(longest * BLEND_QUANTUM) / BLEND_QUANTUM


def _neighbour_caps(spans: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``(before, after)`` the longest blend in before and out after each interval: an
    interval's blend never reaches past the next interval's end (nor before the previous
    one's start), so at a frame outside every interval only the interval ending last before
    it and the one starting first after it can weigh."""
    starts, stops = np.unique(spans[:, 0]), np.unique(spans[:, 1])
    earlier = np.searchsorted(starts, spans[:, 0]) - 1
    later = np.searchsorted(stops, spans[:, 1], side="right")
    before = np.where(earlier >= 0, spans[:, 0] - starts[np.maximum(earlier, 0)], np.inf)
    after = np.where(later < stops.size, stops[np.minimum(later, stops.size - 1)] - spans[:, 1], np.inf)
    return before, after


@dataclass(frozen=True, eq=False)
class _SpanTables:
    """One effector's widened plant intervals and what :func:`plant_blends` looks up in them,
    computed once per interval set (they do not depend on the frames sampled)."""

    spans: FloatArray  # (n, 2) from, to
    before: FloatArray  # the caps of :func:`_neighbour_caps`
    after: FloatArray
    starts: FloatArray  # the starts in order, and the latest stop up to each
    reach: FloatArray
    ends: FloatArray  # the distinct stops and starts, sorted
    firsts: FloatArray


def _tables_of(spans: FloatArray) -> _SpanTables:
    before, after = _neighbour_caps(spans)
    order = np.argsort(spans[:, 0], kind="stable")
    starts, stops = spans[order, 0], spans[order, 1]
    return _SpanTables(spans, before, after, starts, np.maximum.accumulate(stops), np.unique(stops),
                       np.unique(starts))


def _span_tables(intervals: Mapping[str, tuple[Interval, ...]], effectors: Sequence[str],
                 memo: PlantMemo) -> tuple[_SpanTables, ...]:
    """:class:`_SpanTables` per effector, remembered per (immutable) interval set."""
    known = memo.span_tables.get(id(intervals))
    if known is not None and known[0] is intervals:
        return known[1]
    tables = tuple(_tables_of(np.asarray(intervals[name], dtype=np.float64).reshape(-1, 2))
                   for name in effectors)
    _remember(memo.span_tables, id(intervals), (intervals, tables))  # type: ignore[arg-type]
    return tables


def _adjacent_ends(spans: FloatArray, frames: FloatArray, longest: float) -> set[float]:
    """The interval ends (frames) whose blends can weigh at ``frames``: at each frame outside
    every interval, the last end before it and the first start after it, within ``longest``."""
    return _adjacent_ends_in(_tables_of(spans), frames, longest)


def _adjacent_ends_in(table: _SpanTables, frames: FloatArray, longest: float) -> set[float]:
    """:func:`_adjacent_ends` from an effector's precomputed tables."""
    starts, reach = table.starts, table.reach
    k = np.searchsorted(starts, frames, side="right") - 1
    inside = (k >= 0) & (reach[np.maximum(k, 0)] >= frames)
    q = frames[~inside]
    out: set[float] = set()
    if q.size == 0:
        return out
    ends, firsts = table.ends, table.firsts
    i = np.searchsorted(ends, q) - 1
    ok = (i >= 0) & (q - ends[np.maximum(i, 0)] < longest)
    out.update(ends[i[ok]].tolist())
    j = np.searchsorted(firsts, q, side="right")
    ok = (j < firsts.size) & (firsts[np.minimum(j, firsts.size - 1)] - q < longest)
    out.update(firsts[j[ok]].tolist())
    return out


def plant_blends(motion: Motion, sampler: Sampler, frames: FloatArray,
                 known: dict[float, FloatArray] | None = None,
                 memo: PlantMemo | None = None) -> Blends | None:
    """The blend, in frames, before and after each plant of a captured ``motion`` (None:
    one blend for all, :func:`blend_frames`: a keyframed motion, or nothing planted).

    At an end frame of a widened interval the limb is planted fully and compared with the
    unplanted emphasised pose; the largest angle between the two local rotations of the
    chain's three objects is the correction, and :func:`engine.model.planting.blend_seconds_for`
    gives the blend (at least ``motion.planting.blend_seconds``, in frames at least
    :data:`~engine.model.planting.MIN_BLEND_FRAMES`, rounded up to whole
    1 / :data:`BLEND_QUANTUM` frames), never reaching past the effector's neighbouring
    interval (:func:`_neighbour_caps`; it is planted there anyway). A frame the emphasis
    leaves alone needs no correction. Only the ends that can weigh at ``frames`` are
    solved (:func:`_adjacent_ends`); the others get the longest blend, capped, which gives
    the same weights at ``frames``. ``sampler`` gives the unplanted values at end frames;
    ``known`` (end frame -> blend per chain) is read and extended; end blends are also
    remembered in ``memo`` (None: nothing kept) by the exact bytes of what they come from.
    """
    memo = PlantMemo() if memo is None else memo
    intervals, effectors, chains = _planted_chains(motion, memo)
    stats = capture_limbs(motion, [chain for chain, _ in chains], memo)
    if stats is None:
        return None
    longest = _longest_blend(motion)
    chain_of = {k: j for j, (_, ks) in enumerate(chains) for k in ks}
    tables = _span_tables(intervals, effectors, memo)
    q = frames.reshape(-1)
    wanted: set[float] = set()
    for k, table in enumerate(tables):
        if k in chain_of:
            wanted |= _adjacent_ends_in(table, q, longest)
    ends: dict[float, FloatArray] = {} if known is None else known
    needed = np.array(sorted(e for e in wanted if e not in ends), dtype=np.float64)
    if needed.size:
        solved = _end_corrections(motion, chains, stats, needed, sampler, memo)
        for e, row in zip(needed.tolist(), solved, strict=True):
            ends[e] = row
    out: list[FloatArray] = []
    for k, table in enumerate(tables):
        spans = table.spans
        blend = np.full(spans.shape, longest)
        if k in chain_of:
            j = chain_of[k]
            for r, (start, stop) in enumerate(spans.tolist()):
                if start in wanted:
                    blend[r, 0] = ends[start][j]
                if stop in wanted:
                    blend[r, 1] = ends[stop][j]
        out.append(np.stack([np.minimum(blend[:, 0], table.before), np.minimum(blend[:, 1], table.after)],
                            axis=1))
    return tuple(out)


def plant_sampled(motion: Motion, frames: FloatArray, original: FloatArray, emphasised: FloatArray,
                  size: FloatArray, translation: FloatArray, sampler: Sampler | None = None,
                  known_blends: dict[float, FloatArray] | None = None,
                  memo: PlantMemo | None = None) -> None:
    """Plant the limbs of sampled ``emphasised`` angles and ``size``, in place.

    Parameters
    ----------
    motion
        The sampled motion (its planting, capture contacts, fps and skeleton).
    frames
        ``(F,)`` the sampled frames.
    original, emphasised
        ``(F, N, 3)`` unemphasised and emphasised angles; ``emphasised`` is updated.
    size
        ``(F, N)`` emphasised sizes; updated (planted limbs blend to 1).
    translation
        ``(F, N, 3)`` the translations both poses share.
    sampler
        The unplanted values at given frames (for the end blends of a capture's plants).
    known_blends
        The end blends already solved for the same result (see :func:`plant_blends`), read
        and extended; kept by the caller (the result's work record), None to keep nothing.
    memo
        What planting remembers across samples (:class:`PlantMemo`), kept by the caller (the
        result's work record, shared along an edit session); None: planted afresh.

    Notes
    -----
    The caller owns the arrays (:func:`engine.method.emphasis.sample` makes them
    fresh). Frames where no limb is planted are not touched, nor frames where the
    emphasis changes nothing (emphasised angles equal to the original, sizes 1), nor
    anything when the motion plants nothing.

    A call on a few frames (a viewport's, at most :data:`MEMO_FRAMES`) remembers its
    plant targets and its planted rows, keyed by the exact bytes of everything they are
    computed from (the frames, weights, the frames planted, and the angles, sizes and
    translations of the objects the limbs hang from or carry): a slider step that leaves
    the unemphasised pose alone reuses the targets, an edit that leaves the limbs' inputs
    alone (a key dragged on an arm) reuses the planted rows. Equal inputs give the same
    values bit for bit either way.
    """
    if frames.size == 0:
        return
    kept = PlantMemo() if memo is None else memo
    blends = None
    if sampler is not None and motion.capture is not None:
        blends = plant_blends(motion, sampler, frames, known_blends, kept)
    remember = memo is not None and frames.size <= MEMO_FRAMES
    if remember:
        # What the chains and weights read, all immutable: the same objects give the same
        # weights (a key drag keeps them; so does a rate slider), given the same blends.
        parts: tuple[object, ...] = (motion.skeleton, motion.planting, motion.capture)
        blend_key = b"" if blends is None else b"|".join(b.tobytes() for b in blends)
        setup_key = (*map(id, parts), motion.fps, frames.tobytes(), blend_key)
        setup = kept.weights.get(setup_key)
        if setup is None or not all(map(operator.is_, (None if r is None else r() for r in setup[0]), parts)):
            chains, weights = _chains_and_weights(motion, frames, blends, kept)
            # Weak references: the memo must not keep a closed document's capture alive.
            refs = tuple(None if part is None else weakref.ref(part) for part in parts)
            setup = (refs, chains, weights, _rows(motion.skeleton, chains))
            _remember(kept.weights, setup_key, setup)  # type: ignore[arg-type]
        chains, weights, (reads, writes) = setup[1], setup[2], setup[3]
    else:
        chains, weights = _chains_and_weights(motion, frames, blends, kept)
    if not chains:
        return
    stats = capture_limbs(motion, [chain for chain, _ in chains], kept)
    sides = None if stats is None else stats.sides
    # A frame the emphasis leaves alone (rates 0, calibration frames) is already planted:
    # skipping it keeps the capture exact, not merely within IK rounding of it.
    changed = np.any(emphasised != original, axis=(1, 2)) | np.any(size != 1.0, axis=1)
    active = np.flatnonzero((weights.max(axis=1) > 0.0) & changed)
    if active.size == 0:
        return
    limbs = [chain for chain, _ in chains]
    whole = active.size == frames.size
    orig = original if whole else original[active]
    trans = translation if whole else translation[active]
    sk = motion.skeleton
    if remember:
        pose_key = (id(sk), id(chains), b"" if sides is None else sides.tobytes(), frames.tobytes(),
                    active.tobytes(),
                    original[:, reads].tobytes(), translation[:, reads].tobytes())
        planted_key = (*pose_key, weights.tobytes(), emphasised[:, reads].tobytes(), size[:, reads].tobytes())
        hit = kept.planted.get(planted_key)
        if hit is not None and hit[0] is sk and hit[1] is chains:
            emphasised[:, writes] = hit[2]
            size[:, writes] = hit[3]
            return
        known = kept.targets.get(pose_key)
        if known is not None and known[0] is sk and known[1] is chains:
            targets = replace(known[2], angles=np.array(orig, dtype=np.float64))
        else:
            targets = plant_targets(limbs, forward_kinematics(sk, orig, trans), orig, sides)
            _remember(kept.targets, pose_key, (sk, chains, targets))  # type: ignore[arg-type]
    else:
        targets = plant_targets(limbs, forward_kinematics(sk, orig, trans), orig, sides)
    planted = plant_limbs(sk, limbs, emphasised if whole else emphasised[active], trans,
                          size if whole else size[active], targets, weights if whole else weights[active])
    if whole:
        emphasised[...] = planted.angles
        size[...] = planted.size
    else:
        emphasised[active] = planted.angles
        size[active] = planted.size
    if remember:
        _remember(kept.planted, planted_key,  # type: ignore[arg-type]
                  (sk, chains, emphasised[:, writes].copy(), size[:, writes].copy()))
