"""Picking a bone in the viewport: the segment nearest the clicked pixel, given the camera.

The viewport draws each object as a box along its segment, from its joint to its far end
(:class:`engine.model.skeleton.Pose`). A click picks the object whose segment, projected
by the panel's view-projection matrix, passes nearest the clicked pixel, within
:data:`PICK_PIXELS`; a segment behind the camera is never picked. Ties (crossing segments)
go to the one nearer the camera at the closest point.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: A click picks a segment passing within this many pixels of it.
PICK_PIXELS = 12.0
#: Segments whose projected distances differ by less than this (pixels) tie; the nearer wins.
TIE_PIXELS = 1.0


@dataclass(frozen=True)
class Panel:
    """Where a figure is drawn in the widget: ``(x, y, width, height)`` in pixels, y down
    from the widget's top, with the 4x4 ``view_projection`` (row-major, world to clip)."""

    x: float
    y: float
    width: float
    height: float
    view_projection: np.ndarray

    def contains(self, px: float, py: float) -> bool:
        """Whether pixel ``(px, py)`` lies in the panel."""
        return self.x <= px < self.x + self.width and self.y <= py < self.y + self.height


def project(panel: Panel, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``points`` ``(N, 3)`` world positions as panel pixels: ``(xy (N, 2), depth (N,), in_front (N,))``,
    y down from the widget's top; ``depth`` is the clip w (distance along the view)."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    homo = np.concatenate([pts, np.ones((pts.shape[0], 1))], axis=1) @ np.asarray(panel.view_projection).T
    w = homo[:, 3]
    in_front = w > 1e-9
    safe = np.where(in_front, w, 1.0)
    ndc_x, ndc_y = homo[:, 0] / safe, homo[:, 1] / safe
    xy = np.stack([panel.x + (ndc_x + 1.0) * 0.5 * panel.width,
                   panel.y + (1.0 - ndc_y) * 0.5 * panel.height], axis=1)
    return xy, w, in_front


def segment_distances(pixel: tuple[float, float], a: np.ndarray,
                      b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance from ``pixel`` to each 2-D segment ``a[i]``-``b[i]`` and the parameter ``t``
    (0 at ``a``, 1 at ``b``) of the closest point."""
    p = np.asarray(pixel, dtype=np.float64)
    d = b - a
    length2 = np.einsum("ij,ij->i", d, d)
    t = np.where(length2 > 0.0, np.einsum("ij,ij->i", p - a, d) / np.where(length2 > 0.0, length2, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    closest = a + d * t[:, None]
    return np.linalg.norm(closest - p, axis=1), t


def pick_segment(panel: Panel, starts: np.ndarray, ends: np.ndarray, pixel: tuple[float, float],
                 max_pixels: float = PICK_PIXELS) -> int | None:
    """The index of the segment ``starts[i]``-``ends[i]`` (``(N, 3)`` world positions) drawn
    nearest ``pixel`` in ``panel``, or None (the pixel outside the panel, or no segment
    within ``max_pixels``). A segment with an end behind the camera, or of zero length, is skipped."""
    if not panel.contains(*pixel) or len(starts) == 0:
        return None
    a, wa, fa = project(panel, starts)
    b, wb, fb = project(panel, ends)
    distance, t = segment_distances(pixel, a, b)
    # Behind the camera, or an object without a segment (a root at its joint): never picked.
    solid = np.linalg.norm(np.asarray(ends, float) - np.asarray(starts, float), axis=1) > 1e-12
    distance = np.where(fa & fb & solid, distance, np.inf)
    best = float(np.min(distance))
    if not best <= max_pixels:
        return None
    depth = wa + (wb - wa) * t
    close = np.flatnonzero(distance <= best + TIE_PIXELS)
    return int(close[np.argmin(depth[close])])


def pick_object(panels: Sequence[Panel], poses: Sequence[tuple[np.ndarray, np.ndarray]], names: Sequence[str],
                pixel: tuple[float, float], max_pixels: float = PICK_PIXELS) -> str | None:
    """The object picked at ``pixel``: ``panels[i]`` shows the figure whose segments are
    ``poses[i]`` = ``(joints, far_ends)``, ``(N, 3)`` each, one row per object of ``names``
    (skeleton order). None when no panel holds the pixel or no segment is near enough."""
    for panel, (joints, far_ends) in zip(panels, poses, strict=True):
        if panel.contains(*pixel):
            index = pick_segment(panel, joints, far_ends, pixel, max_pixels)
            return None if index is None else names[index]
    return None


def picked_selection(current: Sequence[str], picked: str, extend: bool) -> tuple[str, ...]:
    """The object selection after a click picked ``picked``: that object alone, or with
    ``extend`` (Shift) added to ``current``, or taken out of it when it was already in it
    (Blender's Shift-click)."""
    if not extend:
        return (picked,)
    if picked in current:
        return tuple(n for n in current if n != picked)
    return (*current, picked)
