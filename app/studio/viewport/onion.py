"""Onion skin in the viewport (issue 12): each panel's figure at N frames before and after
the current one, drawn faintly (warm before, cool after) by
:meth:`app.render.figure_renderer.FigureRenderer.set_onion`. Off by default; only when it
is on are the extra poses computed and drawn."""

from __future__ import annotations

import numpy as np

from app.render.figure_renderer import FigureRenderer
from app.render.poses import poses_at
from engine.method.emphasis import EmphasisResult

#: Frames shown before and after the current one.
ONION_FRAMES = 3
#: Frames between two onion-skin figures.
ONION_STEP = 2.0


def onion_frames(frame: float, count: int, first: float, last: float,
                 step: float = ONION_STEP) -> tuple[np.ndarray, int]:
    """The frames to show (before ones first, nearest last; then after ones, nearest first)
    within ``first..last``, and how many are before ``frame``."""
    offsets = step * np.arange(1, count + 1, dtype=np.float64)
    before = (frame - offsets[::-1])
    after = frame + offsets
    before = before[before >= first]
    after = after[after <= last]
    return np.concatenate([before, after]), int(before.size)


def update_onion(renderer: FigureRenderer, result: EmphasisResult | None, frame: float,
                 count: int) -> None:
    """Give ``renderer`` the onion-skin poses around ``frame`` (``count`` 0 or no result: off)."""
    if count <= 0 or result is None:
        renderer.set_onion(None, None)
        return
    lo, hi = result.motion.frame_range()
    frames, before = onion_frames(frame, count, lo, hi)
    if frames.size == 0:
        renderer.set_onion(None, None)
        return
    left, right = poses_at(result, frames)
    renderer.set_onion(left, right, before)
