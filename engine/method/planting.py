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
"""

from __future__ import annotations

import operator
import weakref
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np
import numpy.typing as npt

from engine.capture.contacts import LimbChain, LimbChainError, limb_chain
from engine.capture.euler import rotation_angles_between, rotation_steps
from engine.capture.ik import PlantTargets, bend_sides, plant_limbs, plant_targets
from engine.model.motion import Motion
from engine.model.planting import (
    BLEND_SPEED_PERCENTILE,
    MIN_BLEND_FRAMES,
    blend_frames,
    blend_seconds_for,
    plant_weights,
)
from engine.model.skeleton import Skeleton, forward_kinematics

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]

#: Calls with at most this many frames (a viewport's frame) remember their results.
MEMO_FRAMES = 4
#: How many results are remembered (per kind: plant targets, planted rows).
MEMO_SIZE = 16
_Key = tuple[object, ...]
#: The last plant targets computed: key -> (skeleton, chains, targets); see _memo_key.
_TARGETS: OrderedDict[_Key, tuple[object, object, PlantTargets]] = OrderedDict()
#: The last planted rows: key -> (skeleton, chains, angles at _rows()[1], sizes there).
_PLANTED: OrderedDict[_Key, tuple[object, object, FloatArray, FloatArray]] = OrderedDict()
#: The last limb chains and weights at a few frames: key -> (weak references to the objects of
#: the key, chains, weights, their _rows).
_WEIGHTS: OrderedDict[_Key, tuple[tuple[weakref.ref[object] | None, ...], _Chains, FloatArray,
                                  tuple[IntArray, IntArray]]] = OrderedDict()


_Chains = tuple[tuple[LimbChain, tuple[int, ...]], ...]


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


def _remember(memo: OrderedDict[_Key, object], key: _Key, value: object) -> None:
    memo[key] = value
    while len(memo) > MEMO_SIZE:
        memo.popitem(last=False)


def _planted_chains(motion: Motion) -> tuple[dict[str, tuple[tuple[float, float], ...]], tuple[str, ...], _Chains]:
    """The widened plant intervals per effector, the effectors in skeleton order, and their chains."""
    intervals = motion.plant_intervals()
    if not intervals:
        return {}, (), ()
    effectors = tuple(name for name in motion.skeleton.names if name in intervals)
    # Widened by a frame on each side: the foot's velocity on a plant's first and last
    # frames (central differences) is then that of a planted foot, not of the blend.
    widened = {name: tuple((a - 1.0, b + 1.0) for a, b in intervals[name]) for name in effectors}
    return widened, effectors, _chains(motion.skeleton, effectors)


def _chains_and_weights(motion: Motion, frames: FloatArray,
                        blends: Blends | None = None) -> tuple[_Chains, FloatArray]:
    """The limb chains ``motion`` plants and their weights ``(F, len(chains))`` at ``frames``
    (no chains: an empty array); ``blends`` per effector ``(intervals, 2)`` frames, or one
    blend for all (:func:`blend_frames`)."""
    intervals, effectors, chains = _planted_chains(motion)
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


#: The last capture statistics: key -> (weak reference to the capture, chains, statistics).
_LIMBS: OrderedDict[_Key, tuple[weakref.ref[object], object, CaptureLimbs]] = OrderedDict()
#: The last blends: key (the inputs' bytes at the ends) -> blends.
_BLENDS: OrderedDict[_Key, Blends] = OrderedDict()
#: The blends of the last few results: id -> (weak reference to the result, blends).
_RESULT_BLENDS: OrderedDict[int, tuple[weakref.ref[object], Blends | None]] = OrderedDict()


def capture_limbs(motion: Motion, chains: Sequence[LimbChain]) -> CaptureLimbs | None:
    """The bend sides and joint speeds of ``chains`` over ``motion``'s capture (None without
    one), from its dense series (every frame after the calibration frames); remembered
    per capture."""
    capture = motion.capture
    if capture is None or not chains:
        return None
    sk = motion.skeleton
    key = (id(sk), id(capture), tuple((c.upper, c.lower, c.end) for c in chains))
    known = _LIMBS.get(key)
    if known is not None and known[0]() is capture and known[1] is sk:
        return known[2]
    f = capture.frames.size
    angles = np.zeros((f, len(sk), 3))
    translation = np.zeros((f, len(sk), 3))
    for series, out in ((capture.rotations, angles), (capture.translations, translation)):
        for (name, axis), values in series.items():
            if name in sk.names:
                out[:, sk.index(name), "xyz".index(axis)] = values
    start = min(capture.calibration_frames, max(f - 2, 0))
    angles, translation = angles[start:], translation[start:]
    sides = bend_sides(chains, forward_kinematics(sk, angles, translation))
    speed = np.zeros(len(chains))
    if angles.shape[0] >= 2:
        for k, c in enumerate(chains):
            objects = [c.upper, c.lower, c.end]
            steps = rotation_steps(angles[:, objects], [sk.objects[i].rotation_order for i in objects])
            speed[k] = float(np.percentile(steps, BLEND_SPEED_PERCENTILE)) * motion.fps
    limbs = CaptureLimbs(sides, speed)
    _remember(_LIMBS, key, (weakref.ref(capture), sk, limbs))  # type: ignore[arg-type]
    return limbs


def plant_blends(motion: Motion, sampler: Sampler) -> Blends | None:
    """The blend of each end of each plant of a captured ``motion`` (None: one blend for all,
    :func:`blend_frames`: a keyframed motion, or nothing planted).

    At each end frame of a widened interval the limb is planted fully and compared with the
    unplanted emphasised pose; the largest angle between the two local rotations of the
    chain's three objects is the correction, and :func:`engine.model.planting.blend_seconds_for`
    gives the blend (at least ``motion.planting.blend_seconds``, in frames at least
    :data:`~engine.model.planting.MIN_BLEND_FRAMES`). A frame the emphasis leaves alone needs
    no correction. ``sampler`` gives the unplanted values at the end frames; blends are
    remembered by the exact bytes of what they are computed from.
    """
    intervals, effectors, chains = _planted_chains(motion)
    limbs = [chain for chain, _ in chains]
    stats = capture_limbs(motion, limbs)
    if stats is None:
        return None
    ends = np.unique(np.concatenate([np.asarray(intervals[name], dtype=np.float64).reshape(-1)
                                     for name in effectors]))
    original, emphasised, size, translation = sampler(ends)
    reads = _rows(motion.skeleton, chains)[0]
    key = (id(motion.skeleton), id(chains), motion.fps, motion.planting.blend_seconds, ends.tobytes(),
           stats.speed.tobytes(), stats.sides.tobytes(),
           *(x[:, reads].tobytes() for x in (original, emphasised, size, translation)))
    known = _BLENDS.get(key)
    if known is not None:
        return known
    sk = motion.skeleton
    targets = plant_targets(limbs, forward_kinematics(sk, original, translation), original, stats.sides)
    planted = plant_limbs(sk, limbs, emphasised, translation, size, targets, np.ones((ends.size, len(limbs))))
    changed = np.any(emphasised != original, axis=(1, 2)) | np.any(size != 1.0, axis=1)
    correction = np.zeros((ends.size, len(limbs)))
    for k, c in enumerate(limbs):
        objects = [c.upper, c.lower, c.end]
        angle = rotation_angles_between(planted.angles[:, objects], emphasised[:, objects],
                                        [sk.objects[i].rotation_order for i in objects])
        correction[:, k] = np.where(changed, angle.max(axis=1), 0.0)
    seconds = blend_seconds_for(correction, stats.speed, motion.planting.blend_seconds)
    frames_of = np.maximum(seconds * motion.fps, MIN_BLEND_FRAMES)
    chain_of = {k: j for j, (_, ks) in enumerate(chains) for k in ks}
    out: list[FloatArray] = []
    for k, name in enumerate(effectors):
        spans = np.asarray(intervals[name], dtype=np.float64).reshape(-1, 2)
        if k not in chain_of:  # no chain: never planted, any blend will do
            out.append(np.full(spans.shape, blend_frames(motion.planting, motion.fps)))
            continue
        rows = np.searchsorted(ends, spans)
        out.append(frames_of[rows, chain_of[k]])
    blends = tuple(out)
    _remember(_BLENDS, key, blends)  # type: ignore[arg-type]
    return blends


def _result_blends(motion: Motion, sampler: Sampler, token: object) -> Blends | None:
    """:func:`plant_blends`, remembered per ``token`` (the emphasis result sampled)."""
    known = _RESULT_BLENDS.get(id(token))
    if known is not None and known[0]() is token:
        return known[1]
    blends = plant_blends(motion, sampler)
    _RESULT_BLENDS[id(token)] = (weakref.ref(token), blends)
    while len(_RESULT_BLENDS) > MEMO_SIZE:
        _RESULT_BLENDS.popitem(last=False)
    return blends


def plant_sampled(motion: Motion, frames: FloatArray, original: FloatArray, emphasised: FloatArray,
                  size: FloatArray, translation: FloatArray, sampler: Sampler | None = None,
                  token: object = None) -> None:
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
    blends = None
    if sampler is not None and motion.capture is not None:
        blends = plant_blends(motion, sampler) if token is None else _result_blends(motion, sampler, token)
    memo = frames.size <= MEMO_FRAMES
    if memo:
        # What the chains and weights read, all immutable: the same objects give the same
        # weights (a key drag keeps them; so does a rate slider), given the same blends.
        parts: tuple[object, ...] = (motion.skeleton, motion.planting, motion.capture)
        blend_key = b"" if blends is None else b"|".join(b.tobytes() for b in blends)
        setup_key = (*map(id, parts), motion.fps, frames.tobytes(), blend_key)
        setup = _WEIGHTS.get(setup_key)
        if setup is None or not all(map(operator.is_, (None if r is None else r() for r in setup[0]), parts)):
            chains, weights = _chains_and_weights(motion, frames, blends)
            # Weak references: the memo must not keep a closed document's capture alive.
            refs = tuple(None if part is None else weakref.ref(part) for part in parts)
            setup = (refs, chains, weights, _rows(motion.skeleton, chains))
            _remember(_WEIGHTS, setup_key, setup)  # type: ignore[arg-type]
        chains, weights, (reads, writes) = setup[1], setup[2], setup[3]
    else:
        chains, weights = _chains_and_weights(motion, frames, blends)
    if not chains:
        return
    stats = capture_limbs(motion, [chain for chain, _ in chains])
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
    if memo:
        pose_key = (id(sk), id(chains), b"" if sides is None else sides.tobytes(), frames.tobytes(), active.tobytes(),
                    original[:, reads].tobytes(), translation[:, reads].tobytes())
        planted_key = (*pose_key, weights.tobytes(), emphasised[:, reads].tobytes(), size[:, reads].tobytes())
        hit = _PLANTED.get(planted_key)
        if hit is not None and hit[0] is sk and hit[1] is chains:
            emphasised[:, writes] = hit[2]
            size[:, writes] = hit[3]
            return
        known = _TARGETS.get(pose_key)
        if known is not None and known[0] is sk and known[1] is chains:
            targets = replace(known[2], angles=np.array(orig, dtype=np.float64))
        else:
            targets = plant_targets(limbs, forward_kinematics(sk, orig, trans), orig, sides)
            _remember(_TARGETS, pose_key, (sk, chains, targets))  # type: ignore[arg-type]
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
    if memo:
        _remember(_PLANTED, planted_key,  # type: ignore[arg-type]
                  (sk, chains, emphasised[:, writes].copy(), size[:, writes].copy()))
