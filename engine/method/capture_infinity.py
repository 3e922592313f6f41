"""The keyed curves of a cyclic capture beyond its frames, as the curve editor draws them (issue 26;
the rule: :class:`engine.method.infinity.CaptureCycle`, docs/method.md §15, "Captures beyond their
frames").

On a motion with a capture, a channel's curves are drawn as the figure shows them: the keys I
(or the emphasised curve E through them) on the capture's offset layer, ``I + capture - B`` and
``E + capture - B`` (:func:`engine.method.sampling.capture_offset`). Where every rotation channel
repeats on a side (Make Cyclic on the figure), a frame beyond the capture is the frame whole
periods away inside it, plus, for a channel whose mode there is cycle with offset, the periods
times its change over the capture: :func:`capture_cycle_curves` evaluates exactly that, per
channel, and :func:`cycle_ranges` names the parts of a view that lie beyond a repeating side.
The studio draws them (``app.studio.curves.extrapolation_lines``); it computes nothing itself.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from engine.method.infinity import CaptureCycle, capture_cycle
from engine.method.sampling import capture_offset
from engine.model.curves import PackedCurves
from engine.model.extrapolation import CYCLE_OFFSET
from engine.model.motion import ChannelKey, Motion
from engine.types import FloatArray


@dataclass(frozen=True)
class CycledCurves:
    """Curves of some channels at some frames: ``original`` and ``emphasised`` are
    ``(channels, frames)`` degrees, in the order the channels were asked for."""

    frames: FloatArray
    original: FloatArray
    emphasised: FloatArray


def cycle_ranges(cycle: CaptureCycle, view: tuple[float, float]) -> tuple[tuple[float, float] | None,
                                                                         tuple[float, float] | None]:
    """The parts of the frames ``view`` (``(x0, x1)``, ``x0 < x1``) before and after the capture
    on a side that repeats (None for a side that does not, or that the view does not reach)."""
    (f0, f1), (x0, x1) = cycle.span, view
    before = (x0, min(x1, f0)) if cycle.repeats[0] and x0 < f0 else None
    after = (max(x0, f1), x1) if cycle.repeats[1] and x1 > f1 else None
    return before, after


def cycle_frames(cycle: CaptureCycle, frames: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``(at, periods)``: the ``(F,)`` frames moved whole periods into the capture on its
    repeating sides (:meth:`~engine.method.infinity.CaptureCycle.frames`), followed by the
    capture's first and last frame (``at`` has ``F + 2`` times: what
    :func:`capture_cycle_curves` evaluates), and the signed periods each frame moved."""
    q = np.asarray(frames, dtype=np.float64).reshape(-1)
    mapped, periods = cycle.frames(q)
    return np.concatenate([mapped, np.asarray(cycle.span, dtype=np.float64)]), periods


def capture_layers(motion: Motion, keys: Sequence[ChannelKey], at: FloatArray) -> FloatArray:
    """``(channels, A)`` offset layers ``capture - B`` of rotation channels ``keys`` at times ``at``
    (:func:`engine.method.sampling.capture_offset`; 0 for a channel the capture lacks). They depend
    on the capture and the channels' baselines only: a caller may keep them while those and
    ``at`` stay (a key drag changes neither)."""
    out = np.zeros((len(keys), np.asarray(at).size))
    for row, key in enumerate(keys):
        layer = capture_offset(motion, key, at)
        if layer is not None:
            out[row] = layer
    return out


def capture_cycle_curves(motion: Motion, emphasised: PackedCurves, index: Sequence[int],
                         keys: Sequence[ChannelKey], frames: FloatArray,
                         cycle: CaptureCycle | None = None,
                         layers: FloatArray | None = None) -> CycledCurves | None:
    """The drawn curves of rotation channels ``keys`` at ``frames`` on a cyclic capture.

    Parameters
    ----------
    motion
        A motion with a capture (not modified).
    emphasised
        The emphasised keys of an emphasis result of ``motion`` (``result.emphasised``).
    index
        Per key, its channel's row in ``emphasised`` (``result.keys.index(key)``).
    keys
        Rotation channels of ``motion`` (the caller's obligation).
    frames
        ``(F,)`` finite frame times, any order.
    cycle
        ``capture_cycle(motion)`` when the caller has it (computed otherwise).
    layers
        ``capture_layers(motion, keys, cycle_frames(cycle, frames)[0])`` when the caller kept
        them (computed otherwise; the caller's obligation that they are those).

    Returns
    -------
    CycledCurves or None
        Fresh arrays; None when the motion's capture repeats on no side
        (:func:`~engine.method.infinity.capture_cycle` is None). A frame inside the capture, or
        beyond a side that does not repeat, is the curve there as drawn inside (the keys on
        the offset layer, which holds the capture's end frame).
    """
    cycle = capture_cycle(motion) if cycle is None else cycle
    if cycle is None:
        return None
    q = np.asarray(frames, dtype=np.float64).reshape(-1)
    at, periods = cycle_frames(cycle, q)
    if layers is None:
        layers = capture_layers(motion, keys, at)
    channels = [motion.rotations[key] for key in keys]
    drawn = []
    for channel, i in zip(channels, index, strict=True):
        e = emphasised.channel(i)
        drawn.append(e if e.extrapolation == channel.extrapolation  # as the editor draws it inside
                     else e.with_extrapolation(channel.extrapolation))
    # Every curve, unemphasised then emphasised, in one packed evaluation; on the offset layer.
    values = PackedCurves.from_channels([*channels, *drawn]).evaluate(at, motion.interpolant)
    values = values.reshape(2, len(keys), at.size) + layers
    lines = values[:, :, :-2].copy()
    change = values[:, :, -1] - values[:, :, -2]  # per period, over the capture
    for side, rows in ((0, periods < 0.0), (1, periods > 0.0)):
        if not (cycle.repeats[side] and rows.any()):
            continue
        offset = np.array([c.extrapolation[side] == CYCLE_OFFSET for c in channels])
        if offset.any():
            block = lines[:, offset, :]
            block[:, :, rows] += periods[rows] * change[:, offset, None]
            lines[:, offset, :] = block
    return CycledCurves(q, lines[0], lines[1])


__all__ = ["CycledCurves", "capture_cycle_curves", "capture_layers", "cycle_frames", "cycle_ranges"]
