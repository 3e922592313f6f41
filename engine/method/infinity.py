"""Pre and post infinity in the sampled motion (issue 26; the rule: docs/method.md, "Pre and post
infinity"; the modes: :mod:`engine.model.extrapolation`).

The emphasis works on the keyed range: its control points lie among each channel's keys. The
sampled curves honour each channel's extrapolation: the original curve is the channel's keys
extended by its modes, the emphasised curve is the emphasised keys (the channel's keys with the
control points) extended by the same modes beyond their own first and last key, so a cyclic
channel repeats its emphasised cycle, anticipation and follow-through included. Translation
channels (a walking root) are extended by their own modes. Sizes (shape emphasis) hold their
end values. A motion with a clip loop is sampled by the loop's wrap, its extrapolation unused.

A motion with a dense capture has data only over the capture's frames
(:class:`CaptureCycle`, docs/method.md §15 "Captures beyond their frames"): on a side where
every rotation channel repeats (cycle or cycle with offset: Make Cyclic on the figure), a frame
beyond the capture is sampled as the frame whole periods away inside it (the capture layer,
the heading bound and planting included), plus, per channel whose mode there is cycle with
offset (rotations and translations: a walk's root walks on), the periods times its change over
the capture; on a side where some channel does not repeat, the capture holds its end frame
(its other modes unused there).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from engine.model.curves import Channel, Interpolant, PackedCurves
from engine.model.extrapolation import CYCLE, CYCLE_OFFSET, NO_EXTRAPOLATION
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


@dataclass(frozen=True)
class CaptureCycle:
    """How a capture motion goes on beyond its frames (the module docstring): the capture's
    span ``[f0, f1]``, per side (before, after) whether it repeats, and per side the columns
    (object, axis) of the rotation and translation channels repeating with offset there.
    Plain data, derived from the motion alone."""

    span: tuple[float, float]
    repeats: tuple[bool, bool]
    rotation_offsets: tuple[tuple[IntArray, IntArray], tuple[IntArray, IntArray]]
    translation_offsets: tuple[tuple[IntArray, IntArray], tuple[IntArray, IntArray]]

    def frames(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``(mapped, periods)``: the frames ``q`` with those beyond a repeating side moved
        whole periods into the span (before it into ``[f0, f1)``, after it into ``(f0, f1]``:
        Blender's Cycles rule) and the signed number of periods each moved (0 inside)."""
        f0, f1 = self.span
        period = f1 - f0
        n = np.zeros(q.shape)
        if self.repeats[0]:
            before = q < f0
            n[before] = np.floor((q[before] - f0) / period)
        if self.repeats[1]:
            after = q > f1
            n[after] = np.ceil((q[after] - f1) / period)
        mapped = q - n * period
        np.clip(mapped, f0, f1, out=mapped, where=n != 0)
        return mapped, n

    def has_offsets(self) -> bool:
        """Whether some channel repeats with offset on a repeating side."""
        return any(cols[0].size for cols in (*self.rotation_offsets, *self.translation_offsets))

    def add_offsets(self, periods: FloatArray, ends: tuple[FloatArray, FloatArray, FloatArray],
                    angles: tuple[FloatArray, FloatArray], translation: FloatArray) -> None:
        """Add each offset channel's ``periods * (value(f1) - value(f0))`` in place to the
        sampled ``angles`` (original, emphasised: ``(F, N, 3)``) and ``translation``;
        ``ends`` the original angles, emphasised angles and translations at ``[f0, f1]``
        (``(2, N, 3)`` each)."""
        for side, rows in ((0, periods < 0.0), (1, periods > 0.0)):
            if not rows.any():
                continue
            n = periods[rows][:, None]
            objects, axes = self.rotation_offsets[side]
            if objects.size:
                for target, at in zip(angles, ends[:2], strict=True):
                    change = at[1, objects, axes] - at[0, objects, axes]
                    block = target[:, objects, axes]
                    block[rows] += n * change
                    target[:, objects, axes] = block
            objects, axes = self.translation_offsets[side]
            if objects.size:
                change = ends[2][1, objects, axes] - ends[2][0, objects, axes]
                block = translation[:, objects, axes]
                block[rows] += n * change
                translation[:, objects, axes] = block


def capture_cycle(motion: Motion) -> CaptureCycle | None:
    """The :class:`CaptureCycle` of a motion with a capture and no clip loop, None when no
    side repeats (or there is no capture, or its frames span no time)."""
    capture = motion.capture
    if capture is None or motion.loop or capture.frames.size < 2:
        return None
    span = (float(capture.frames[0]), float(capture.frames[-1]))
    if not span[1] > span[0] or not motion.rotations:
        return None
    modes = [c.extrapolation for c in motion.rotations.values()]
    repeats = tuple(all(m[side] in (CYCLE, CYCLE_OFFSET) for m in modes) for side in (0, 1))
    if not any(repeats):
        return None

    def offsets(channels: Mapping[ChannelKey, Channel], side: int) -> tuple[IntArray, IntArray]:
        keys = [k for k, c in channels.items() if repeats[side] and c.extrapolation[side] == CYCLE_OFFSET]
        return _columns(motion, keys)

    return CaptureCycle(span, (bool(repeats[0]), bool(repeats[1])),
                        (offsets(motion.rotations, 0), offsets(motion.rotations, 1)),
                        (offsets(motion.translations, 0), offsets(motion.translations, 1)))


__all__ = ["CaptureCycle", "InfinityPlan", "capture_cycle", "extrapolate_sampled", "extrapolate_translations",
           "infinity_plan"]
