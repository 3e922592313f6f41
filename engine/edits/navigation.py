"""Key navigation and the preview (playback) range: jumping to the next or previous key of
the shown channels, and the frame span playback loops within.

Pure functions on a :class:`~engine.model.motion.Motion` and small frozen records; the
studio maps Up / Down (and Ctrl+Up / Ctrl+Down), Ctrl+P and Alt+P onto them.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from engine.edits.selection import SAME_FRAME, KeyRef
from engine.errors import EditError
from engine.model.motion import ChannelKey, Motion


def key_times(motion: Motion, channels: Iterable[ChannelKey]) -> np.ndarray:
    """The distinct key times of ``channels`` (sorted; times closer than
    :data:`~engine.edits.selection.SAME_FRAME` count once). Channels the motion lacks are
    skipped. A new array; empty when there are no keys."""
    parts = [motion.rotations[key].times for key in channels if key in motion.rotations]
    if not parts:
        return np.zeros(0)
    times = np.sort(np.concatenate(parts))
    keep = np.ones(times.size, dtype=bool)
    keep[1:] = np.diff(times) > SAME_FRAME
    return times[keep]


def jump_target(times: np.ndarray, frame: float, direction: int) -> float | None:
    """The key time after ``frame`` (``direction`` > 0) or before it (< 0) among ``times``
    (sorted, as :func:`key_times` returns), or None when there is none that way.

    A key closer than :data:`~engine.edits.selection.SAME_FRAME` to ``frame`` is the current
    one, not a target.
    """
    if direction == 0:
        raise ValueError("direction must be positive or negative")
    if direction > 0:
        i = int(np.searchsorted(times, frame + SAME_FRAME, side="right"))
        return float(times[i]) if i < times.size else None
    i = int(np.searchsorted(times, frame - SAME_FRAME, side="left")) - 1
    return float(times[i]) if i >= 0 else None


@dataclass(frozen=True)
class PreviewRange:
    """Playback's frame span ``[first, last]`` (whole frames, ``first <= last``).

    Raises
    ------
    engine.errors.EditError
        When made with non-finite ends or ``first > last``.
    """

    first: float
    last: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.first) and math.isfinite(self.last)):
            raise EditError(f"preview range ends must be finite, got {self.first!r}..{self.last!r}")
        if self.first > self.last:
            raise EditError(f"preview range must start before it ends, got {self.first:g}..{self.last:g}")

    def contains(self, frame: float) -> bool:
        """Whether ``frame`` lies within the range (ends included)."""
        return self.first <= frame <= self.last

    def label(self) -> str:
        """``"10-40"``: how the transport bar names it."""
        return f"{self.first:g}-{self.last:g}"


def range_from_span(start: float, end: float, frame_range: tuple[float, float]) -> PreviewRange | None:
    """The preview range a box or a drag from ``start`` to ``end`` (frames, either order)
    asks for: rounded out to whole frames and clipped to ``frame_range`` (the motion's).
    None when it would hold a single frame or lie outside the motion."""
    lo, hi = sorted((float(start), float(end)))
    first = max(math.floor(lo + 1e-9), math.ceil(frame_range[0] - 1e-9))
    last = min(math.ceil(hi - 1e-9), math.floor(frame_range[1] + 1e-9))
    if not last > first:
        return None
    return PreviewRange(float(first), float(last))


def range_of_keys(motion: Motion, selected: Iterable[KeyRef]) -> PreviewRange | None:
    """The preview range spanning the selected keys (Ctrl+P with keys selected); None when
    fewer than two distinct frames are selected. ``selected`` are valid references into
    ``motion`` (the caller's obligation)."""
    times = [float(motion.rotations[key].times[i]) for key, i in selected]
    if not times:
        return None
    return range_from_span(min(times), max(times), motion.frame_range())


def playback_span(frame_range: tuple[float, float], preview: PreviewRange | None) -> tuple[float, float]:
    """The frames playback runs over: the preview range within the motion's, else the motion's."""
    if preview is None:
        return frame_range
    first = min(max(preview.first, frame_range[0]), frame_range[1])
    last = min(max(preview.last, first), frame_range[1])
    return (first, last)
