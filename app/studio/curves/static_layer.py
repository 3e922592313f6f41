"""A pyqtgraph plot that paints its rarely changing items once, into a cached background.

Items such as the axes (which draw the grid across the whole view), reference lines and
the unemphasised curves change only when the view or the keys change. Painted as
ordinary items, each of them is painted again on every repaint that any other item
of the view asks for (a rate slider step, a key drag step). Here they are painted into
the view's cached background instead (``QGraphicsView.CacheBackground``, which
pyqtgraph's GraphicsView sets), so those repaints copy one pixmap. The items keep their
place in the scene for the mouse (Qt only skips their painting); the owner calls
:meth:`StaticLayerPlot.invalidate_static` whenever one of them changes.
"""

from __future__ import annotations

from typing import Any

import pyqtgraph as pg
from PySide6.QtCore import QRectF, Qt
from PySide6.QtGui import QPainter
from PySide6.QtWidgets import QGraphicsItem, QStyleOptionGraphicsItem


class StaticLayerPlot(pg.PlotWidget):
    """A ``PlotWidget`` with a static layer (see the module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._static: list[tuple[QGraphicsItem, QGraphicsItem | None]] = []

    def set_static_items(self, items: list[tuple[QGraphicsItem, QGraphicsItem | None]]) -> None:
        """Draw ``items`` (bottom first) in the static layer, each clipped to the scene rect
        of the second element of its pair (None: no clip)."""
        for item, _clip in self._static:
            item.setFlag(QGraphicsItem.GraphicsItemFlag.ItemHasNoContents, False)
        self._static = list(items)
        for item, _clip in self._static:
            item.setFlag(QGraphicsItem.GraphicsItemFlag.ItemHasNoContents, True)
        self.invalidate_static()

    def static_items(self) -> list[tuple[QGraphicsItem, QGraphicsItem | None]]:
        """The items of the static layer with their clips, bottom first."""
        return list(self._static)

    def invalidate_static(self) -> None:
        """Redraw the static layer at the next repaint."""
        self.resetCachedContent()
        self.viewport().update()

    def drawBackground(self, painter: QPainter, rect: QRectF) -> None:  # noqa: N802 (Qt override)
        super().drawBackground(painter, rect)
        option = QStyleOptionGraphicsItem()
        for item, clip in self._static:
            if not item.isVisible():
                continue
            painter.save()
            if clip is not None:
                painter.setClipRect(clip.sceneBoundingRect(), Qt.ClipOperation.IntersectClip)
            painter.setTransform(item.sceneTransform(), True)
            item.paint(painter, option, self.viewport())
            painter.restore()


__all__ = ["StaticLayerPlot"]
