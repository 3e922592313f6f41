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
from dataclasses import replace
from functools import lru_cache

import numpy as np
import numpy.typing as npt

from engine.capture.contacts import LimbChain, LimbChainError, limb_chain
from engine.capture.ik import PlantTargets, plant_limbs, plant_targets
from engine.model.motion import Motion
from engine.model.planting import blend_frames, plant_weights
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


def _chains_and_weights(motion: Motion, frames: FloatArray) -> tuple[_Chains, FloatArray]:
    """The limb chains ``motion`` plants and their weights ``(F, len(chains))`` at ``frames``
    (no chains: an empty array)."""
    intervals = motion.plant_intervals()
    if not intervals:
        return (), np.zeros((frames.size, 0))
    effectors = tuple(name for name in motion.skeleton.names if name in intervals)
    chains = _chains(motion.skeleton, effectors)
    if not chains:
        return (), np.zeros((frames.size, 0))
    blend = blend_frames(motion.planting, motion.fps)
    # Widened by a frame on each side: the foot's velocity on a plant's first and last
    # frames (central differences) is then that of a planted foot, not of the blend.
    per_effector = [plant_weights([(a - 1.0, b + 1.0) for a, b in intervals[name]], frames, blend)
                    for name in effectors]
    weights = np.stack([np.max([per_effector[k] for k in ks], axis=0) for _, ks in chains], axis=1)
    weights.setflags(write=False)  # remembered and shared
    return chains, weights


def plant_sampled(motion: Motion, frames: FloatArray, original: FloatArray, emphasised: FloatArray,
                  size: FloatArray, translation: FloatArray) -> None:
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
    memo = frames.size <= MEMO_FRAMES
    if memo:
        # What the chains and weights read, all immutable: the same objects give the same
        # weights (a key drag keeps them; so does a rate slider).
        parts: tuple[object, ...] = (motion.skeleton, motion.planting, motion.capture)
        setup_key = (*map(id, parts), motion.fps, frames.tobytes())
        setup = _WEIGHTS.get(setup_key)
        if setup is None or not all(map(operator.is_, (None if r is None else r() for r in setup[0]), parts)):
            chains, weights = _chains_and_weights(motion, frames)
            # Weak references: the memo must not keep a closed document's capture alive.
            refs = tuple(None if part is None else weakref.ref(part) for part in parts)
            setup = (refs, chains, weights, _rows(motion.skeleton, chains))
            _remember(_WEIGHTS, setup_key, setup)  # type: ignore[arg-type]
        chains, weights, (reads, writes) = setup[1], setup[2], setup[3]
    else:
        chains, weights = _chains_and_weights(motion, frames)
    if not chains:
        return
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
        pose_key = (id(sk), id(chains), frames.tobytes(), active.tobytes(),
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
            targets = plant_targets(limbs, forward_kinematics(sk, orig, trans), orig)
            _remember(_TARGETS, pose_key, (sk, chains, targets))  # type: ignore[arg-type]
    else:
        targets = plant_targets(limbs, forward_kinematics(sk, orig, trans), orig)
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
