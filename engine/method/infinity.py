"""Pre and post infinity in the sampled motion (issue 26; the rule: docs/method.md, "Pre and post
infinity"; the modes: :mod:`engine.model.extrapolation`).

The emphasis works on the keyed range: its control points lie among each channel's keys. The
sampled curves honour each channel's extrapolation: the original curve is the channel's keys
extended by its modes, the emphasised curve is the emphasised keys (the channel's keys with the
control points) extended by the same modes beyond their own first and last key, so a cyclic
channel repeats its emphasised cycle, anticipation and follow-through included. Translation
channels (a walking root) are extended by their own modes. Sizes (shape emphasis) hold their
end values. A motion with a dense capture or a clip loop is sampled by those rules instead
(the capture layer, the loop's wrap), its extrapolation unused.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from engine.model.curves import Interpolant, PackedCurves
from engine.model.extrapolation import NO_EXTRAPOLATION
from engine.model.motion import ChannelKey, Motion
from engine.model.skeleton import AXES
from engine.types import FloatArray, IntArray


class _Result(Protocol):
    """What this module reads of an emphasis result."""

    @property
    def motion(self) -> Motion: ...

    @property
    def keys(self) -> list[ChannelKey]: ...

    @property
    def original(self) -> PackedCurves: ...

    @property
    def emphasised(self) -> PackedCurves: ...


@dataclass(frozen=True)
class InfinityPlan:
    """The extrapolated channels of one result: their columns (object, axis) and their
    original and emphasised curves carrying their modes; the translations likewise. Plain
    data, derived from the result alone (the sampler's memo keeps it, never the result)."""

    objects: IntArray
    axes: IntArray
    original: PackedCurves
    emphasised: PackedCurves
    moved_objects: IntArray
    moved_axes: IntArray
    translations: PackedCurves | None


def _columns(motion: Motion, keys: Sequence[ChannelKey]) -> tuple[IntArray, IntArray]:
    index = {name: i for i, name in enumerate(motion.skeleton.names)}
    return (np.array([index[o] for o, _a in keys], dtype=np.intp),
            np.array([AXES.index(a) for _o, a in keys], dtype=np.intp))


def infinity_plan(result: _Result) -> InfinityPlan | None:
    """The :class:`InfinityPlan` of ``result``, None when no channel extrapolates. Computed
    afresh each call: the caller keeps it (:class:`engine.method.sampling.PlanMemo`)."""
    motion = result.motion
    rows = [(i, key) for i, key in enumerate(result.keys)
            if key in motion.rotations and motion.rotations[key].extrapolation != NO_EXTRAPOLATION]
    moved = [key for key, c in motion.translations.items() if c.extrapolation != NO_EXTRAPOLATION]
    if not (rows or moved):
        return None
    keys = [key for _i, key in rows]
    objects, axes = _columns(motion, keys)
    ext = [motion.rotations[key].extrapolation for key in keys]
    pairs = [(i, e) for (i, _k), e in zip(rows, ext, strict=True)]
    original = PackedCurves.from_channels(
        [result.original.channel(i).with_extrapolation(e) for i, e in pairs])
    emphasised = PackedCurves.from_channels(
        [result.emphasised.channel(i).with_extrapolation(e) for i, e in pairs])
    moved_objects, moved_axes = _columns(motion, moved)
    translations = PackedCurves.from_channels([motion.translations[k] for k in moved]) if moved else None
    return InfinityPlan(objects, axes, original, emphasised, moved_objects, moved_axes, translations)


def extrapolate_translations(plan: InfinityPlan | None, method: Interpolant, q: FloatArray,
                             translation: FloatArray) -> None:
    """Write the extrapolated translation channels of ``plan`` at frames ``q`` into
    ``translation`` (``(F, N, 3)``, in place); nothing when ``plan`` is None."""
    if plan is None or q.size == 0 or plan.translations is None:
        return
    translation[:, plan.moved_objects, plan.moved_axes] = plan.translations.evaluate(
        q, method, frames_first=True)


def extrapolate_sampled(plan: InfinityPlan | None, method: Interpolant, q: FloatArray, original: FloatArray,
                        emphasised: FloatArray, translation: FloatArray) -> None:
    """Write the extrapolated channels of ``plan`` (:func:`infinity_plan` of the result sampled)
    at frames ``q`` into the sampled arrays (in place: ``(F, N, 3)`` angles and translations),
    as the module docstring says; nothing when ``plan`` is None.

    The caller leaves out motions with a capture or a clip loop (their own rules apply)."""
    if plan is None or q.size == 0:
        return
    if plan.objects.size:
        original[:, plan.objects, plan.axes] = plan.original.evaluate(q, method, frames_first=True)
        emphasised[:, plan.objects, plan.axes] = plan.emphasised.evaluate(q, method, frames_first=True)
    extrapolate_translations(plan, method, q, translation)


__all__ = ["InfinityPlan", "extrapolate_sampled", "extrapolate_translations", "infinity_plan"]
