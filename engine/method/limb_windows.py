"""A whole capture's limb statistics in windows of frames: memory bounded by the window.

:func:`engine.method.planting.capture_limbs` needs each limb's usual bend side over every
frame of a capture (:func:`engine.capture.ik.bend_sides`: a sum over the frames of the
forward kinematics) and its joints' angular speed. Forward kinematics of all frames at once
holds ``(F, N, 3, 3)`` rotations, positions and their intermediates: on a six-minute take
(44,032 frames, 31 joints) about half a gigabyte for a sum of a few numbers. Here the frames
go :data:`WINDOW` at a time, the sum carried from one window to the next in the same order
(``numpy``'s sum along the frames adds them one after the other), so the sides are exactly
those of the whole-capture call; the speeds read only their three objects' angles.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from engine.capture.contacts import LimbChain
from engine.capture.ik import TINY_NORM, limb_bend_axes
from engine.model.motion import Capture
from engine.model.skeleton import Skeleton, forward_kinematics
from engine.types import FloatArray

#: Frames of forward kinematics at a time (about 12 MB of intermediates for 31 joints).
WINDOW = 2048


def dense_window(capture: Capture, skeleton: Skeleton, start: int, stop: int,
                 objects: Sequence[int] | None = None) -> tuple[FloatArray, FloatArray]:
    """``(F, M, 3)`` angles and translations of the capture's frames ``start:stop`` for the
    skeleton's ``objects`` (default every object, in skeleton order); 0 where the capture has
    no series. The capture is not modified."""
    rows = list(range(len(skeleton))) if objects is None else list(objects)
    where = {i: r for r, i in enumerate(rows)}
    angles = np.zeros((stop - start, len(rows), 3))
    translation = np.zeros((stop - start, len(rows), 3))
    for series, out in ((capture.rotations, angles), (capture.translations, translation)):
        for (name, axis), values in series.items():
            if name in skeleton.names and skeleton.index(name) in where:
                out[:, where[skeleton.index(name)], "xyz".index(axis)] = values[start:stop]
    return angles, translation


def bend_sides_by_windows(chains: Sequence[LimbChain], skeleton: Skeleton, capture: Capture,
                          start: int, window: int = WINDOW) -> FloatArray:
    """:func:`engine.capture.ik.bend_sides` of the forward kinematics of the capture's frames
    from ``start`` on, computed ``window`` frames at a time (the same numbers).

    Parameters
    ----------
    chains
        The limbs (not empty).
    skeleton, capture
        The motion's skeleton and capture (not modified).
    start
        The first frame used (after the calibration frames); fewer than two frames left
        read as in the whole call.
    window
        Frames a step (> 0).
    """
    stop = capture.frames.size
    total: FloatArray | None = None
    for a in range(start, max(stop, start + 1), window):
        b = min(a + window, stop)
        angles, translation = dense_window(capture, skeleton, a, b)
        part = limb_bend_axes(chains, forward_kinematics(skeleton, angles, translation))
        # The carried sum first, then this window's frames: the order of the whole sum.
        total = part.sum(axis=0) if total is None else np.concatenate([total[None], part]).sum(axis=0)
    assert total is not None
    norm = np.sqrt((total * total).sum(axis=-1, keepdims=True))
    bent = norm > 1e-9 * max(stop - start, 1)
    out: FloatArray = np.where(bent, total / np.maximum(norm, TINY_NORM), 0.0)
    return out
