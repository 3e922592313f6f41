"""Picking a bone in the viewport (issue 26): a click on a figure selects its object.

A left click (press and release within :data:`CLICK_PIXELS`, so an orbit drag never picks)
on either figure selects the object whose bone, as drawn by the viewport's camera, passes
nearest the pointer (within :data:`engine.edits.picking.PICK_PIXELS`); Shift-click adds it
to the selection (or takes it out again). A click on empty space leaves the selection as it
is. The skeleton tree, the curve editor and the Emphasis panel follow the document's
selection. The unemphasised figure is picked in the left panel, the emphasised one in the
right one (in the overlay, the emphasised figure); with the Cartoon Animation Filter's third
panel shown, clicks do not pick.

The nearest-segment math is :mod:`engine.edits.picking`; this module hands it the camera's
matrix, the panels and the posed bones.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from PySide6.QtCore import QPointF

from app.render.figure_renderer import FigureRenderer
from app.render.poses import poses_at
from engine.edits.picking import Panel, pick_object, picked_selection

if TYPE_CHECKING:
    from app.studio.viewport.viewport import Viewport

#: A press and release closer than this (pixels) is a click, not a drag.
CLICK_PIXELS = 4.0


class BonePicker:
    """Picks the objects of ``viewport``'s figures (see the module docstring)."""

    def __init__(self, viewport: Viewport) -> None:
        self.viewport = viewport

    def panels(self) -> tuple[list[Panel], list[tuple[np.ndarray, np.ndarray]]] | None:
        """The panels (in device pixels, y down) and each one's ``(joints, far_ends)``, or None
        (three panels shown, or no size yet)."""
        view = self.viewport
        if view.caf_shown:
            return None
        ratio = view.gl_window.devicePixelRatio()
        width = max(2, round(view.gl_window.width() * ratio))
        height = max(1, round(view.gl_window.height() * ratio))
        rects = FigureRenderer.panel_rects(width, height, view.overlay)
        result = view.document.result()
        left, right = poses_at(result, [view.playhead.frame])
        figures = [right] if view.overlay else [left, right]
        camera = view.camera()
        panels: list[Panel] = []
        bones: list[tuple[np.ndarray, np.ndarray]] = []
        for (x, y, w, h), pose in zip(rects, figures, strict=True):
            panels.append(Panel(float(x), float(height - (y + h)), float(w), float(h),
                                camera.view_projection(w / h)))
            bones.append((pose.joint[0], pose.far_end[0]))
        return panels, bones

    def object_at(self, pos: QPointF) -> str | None:
        """The object drawn nearest ``pos`` (widget coordinates), or None."""
        found = self.panels()
        if found is None:
            return None
        ratio = self.viewport.gl_window.devicePixelRatio()
        names = list(self.viewport.document.motion.skeleton.names)
        return pick_object(found[0], found[1], names, (pos.x() * ratio, pos.y() * ratio))

    def click(self, pos: QPointF, extend: bool) -> str | None:
        """Select the object under ``pos`` (Shift: ``extend``); returns it, or None (nothing there)."""
        name = self.object_at(pos)
        if name is not None:
            document = self.viewport.document
            document.set_selection(picked_selection(document.selected, name, extend))
        return name
