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

from engine.model.curves import PackedCurves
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
class _Plan:
    """The extrapolated channels of one result: their columns (object, axis) and their
    original and emphasised curves carrying their modes; the translations likewise."""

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


def _plan(result: _Result) -> _Plan | None:
    """The :class:`_Plan` of ``result``, None when no channel extrapolates (kept on it)."""
    memo = result.__dict__
    if "_infinity_plan" in memo:
        plan: _Plan | None = memo["_infinity_plan"]
        return plan
    motion = result.motion
    plan = None
    rows = [(i, key) for i, key in enumerate(result.keys)
            if key in motion.rotations and motion.rotations[key].extrapolation != NO_EXTRAPOLATION]
    moved = [key for key, c in motion.translations.items() if c.extrapolation != NO_EXTRAPOLATION]
    if rows or moved:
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
        plan = _Plan(objects, axes, original, emphasised, moved_objects, moved_axes, translations)
    memo["_infinity_plan"] = plan
    return plan


def extrapolate_sampled(result: _Result, q: FloatArray, original: FloatArray, emphasised: FloatArray,
                        translation: FloatArray) -> None:
    """Write the extrapolated channels of ``result`` at frames ``q`` into the sampled arrays
    (in place: ``(F, N, 3)`` angles and translations), as the module docstring says.

    The caller leaves out motions with a capture or a clip loop (their own rules apply)."""
    plan = _plan(result)
    if plan is None or q.size == 0:
        return
    method = result.motion.interpolant
    if plan.objects.size:
        original[:, plan.objects, plan.axes] = plan.original.evaluate(q, method, frames_first=True)
        emphasised[:, plan.objects, plan.axes] = plan.emphasised.evaluate(q, method, frames_first=True)
    if plan.translations is not None:
        translation[:, plan.moved_objects, plan.moved_axes] = plan.translations.evaluate(
            q, method, frames_first=True)


__all__ = ["extrapolate_sampled"]
