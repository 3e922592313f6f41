"""The curve editor's principle labels ("anticipation", "turn", "reaction"), drawn by one item.

A capture-sized editor shows dozens of labels. As one pyqtgraph ``TextItem`` each, every
repaint of the plot (a key drag step, a slider step, the playhead moving) paid a Python
call per label before painting (the scene's prepare-for-paint signal), another for its
bounds and another to paint it, whether or not the label moved. Here the labels are
plain records (:class:`SiteLabel`, with the few ``TextItem`` methods the editor uses)
and one item (:class:`SiteLabelLayer`) paints the shown ones at a fixed pixel size,
placed by their anchors like ``TextItem``, and gives each its tooltip on hover.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pyqtgraph as pg
from PySide6.QtCore import QPointF, QRectF
from PySide6.QtGui import QColor, QFont, QPainter, QStaticText
from PySide6.QtWidgets import QStyleOptionGraphicsItem, QWidget

#: The labels' text colour.
LABEL_COLOUR = (235, 235, 235)
#: Room around the text (pixels), as a TextItem's document margin leaves.
MARGIN = 4.0


class SiteLabel:
    """One label of a :class:`SiteLabelLayer`: its text, tooltip, anchor and place (data
    coordinates). Every change asks the layer to repaint; a hidden label is not drawn."""

    def __init__(self, layer: SiteLabelLayer) -> None:
        self._layer = layer
        self._text = ""
        self._tip = ""
        self._anchor = (0.0, 0.0)
        self._x = self._y = 0.0
        self._shown = False

    def toPlainText(self) -> str:  # noqa: N802 (TextItem's name)
        return self._text

    def setText(self, text: str) -> None:  # noqa: N802
        if text != self._text:
            self._text = text
            self._changed()

    def toolTip(self) -> str:  # noqa: N802
        return self._tip

    def setToolTip(self, tip: str) -> None:  # noqa: N802
        self._tip = tip

    @property
    def anchor(self) -> tuple[float, float]:
        """Which point of the text sits at :meth:`pos`, as fractions of its width and height."""
        return self._anchor

    def setAnchor(self, anchor: tuple[float, float]) -> None:  # noqa: N802
        anchor = (float(anchor[0]), float(anchor[1]))
        if anchor != self._anchor:
            self._anchor = anchor
            self._changed()

    def pos(self) -> QPointF:
        return QPointF(self._x, self._y)

    def setPos(self, x: QPointF | float, y: float | None = None) -> None:  # noqa: N802
        if isinstance(x, QPointF):
            self.place(x.x(), x.y(), self._anchor)
        else:
            self.place(float(x), float(y if y is not None else 0.0), self._anchor)

    def place(self, x: float, y: float, anchor: tuple[float, float]) -> None:
        """Put the label's ``anchor`` point at ``(x, y)`` (one repaint, none when unchanged)."""
        if x != self._x or y != self._y or anchor != self._anchor:
            self._x, self._y, self._anchor = x, y, anchor
            self._changed()

    def show(self) -> None:
        if not self._shown:
            self._shown = True
            self._changed()

    def hide(self) -> None:
        if self._shown:
            self._shown = False
            self._changed()

    def isVisible(self) -> bool:  # noqa: N802
        return self._shown and self._layer.isVisible()

    def move_to(self, layer: SiteLabelLayer) -> None:
        """Be drawn by ``layer`` from now on (both layers repaint)."""
        if layer is self._layer:
            return
        self._layer.labels.remove(self)
        self._layer.changed()
        self._layer = layer
        layer.labels.append(self)
        layer.changed()

    def _changed(self) -> None:
        if self._shown or self._layer.painted_any:
            self._layer.changed()


class SiteLabelLayer(pg.GraphicsObject):
    """Paints its :class:`SiteLabel` records (see the module docstring). Add it to the plot
    with ``ignoreBounds=True``: it covers the view and never widens its range."""

    def __init__(self) -> None:
        super().__init__()
        self.labels: list[SiteLabel] = []
        #: Called after any change of a label (for owners that draw this item themselves).
        self.on_change: Callable[[], None] | None = None
        self.colour = QColor(*LABEL_COLOUR)
        self.painted_any = False  # the last paint drew a label (a hide then needs a repaint)
        self._boxes: list[tuple[QRectF, SiteLabel]] = []  # where the last paint put each, in pixels
        # Laid out once per text and font (there are three texts): drawing is then a copy.
        self._texts: dict[tuple[str, str], QStaticText] = {}
        self.setAcceptHoverEvents(True)

    def changed(self) -> None:
        """Repaint (a label changed)."""
        self.update()
        if self.on_change is not None:
            self.on_change()

    def new_label(self) -> SiteLabel:
        """A hidden label drawn by this layer."""
        label = SiteLabel(self)
        self.labels.append(label)
        return label

    def boundingRect(self) -> QRectF:  # noqa: N802 (Qt override)
        view = self.getViewBox()
        return QRectF() if view is None else QRectF(view.viewRect())

    def viewRangeChanged(self) -> None:  # noqa: N802 (pyqtgraph override)
        self.prepareGeometryChange()

    def paint(self, painter: QPainter, option: QStyleOptionGraphicsItem,
              widget: QWidget | None = None) -> None:
        t = painter.transform()  # data to pixels: an affine map (no perspective in a plot)
        m11, m12, m21, m22, dx, dy = t.m11(), t.m12(), t.m21(), t.m22(), t.dx(), t.dy()
        painter.save()
        painter.resetTransform()
        painter.setPen(self.colour)
        font = painter.font()
        font_key = font.key()
        sizes: dict[str, tuple[QStaticText, float, float]] = {}  # per text, for this paint's font
        boxes = []
        for label in self.labels:
            if not label._shown or not label._text:
                continue
            known = sizes.get(label._text)
            if known is None:
                text = self._static_text(label._text, font, font_key)
                size = text.size()
                known = sizes[label._text] = (text, size.width() + 2.0 * MARGIN, size.height() + 2.0 * MARGIN)
            text, width, height = known
            x, y = label._x, label._y
            ax, ay = label._anchor
            left = m11 * x + m21 * y + dx - ax * width
            top = m12 * x + m22 * y + dy - ay * height
            painter.drawStaticText(QPointF(left + MARGIN, top + MARGIN), text)
            boxes.append((QRectF(left, top, width, height), label))
        painter.restore()
        self._boxes = boxes
        self.painted_any = bool(boxes)

    def _static_text(self, text: str, font: QFont, font_key: str) -> QStaticText:
        key = (text, font_key)
        static = self._texts.get(key)
        if static is None:
            static = self._texts[key] = QStaticText(text)
            static.prepare(font=font)
        return static

    def label_at(self, scene_pos: QPointF) -> SiteLabel | None:
        """The shown label drawn under ``scene_pos`` (the topmost), or None."""
        view = self.getViewWidget()
        if view is None:
            return None
        at = QPointF(view.mapFromScene(scene_pos))
        for box, label in reversed(self._boxes):
            if label._shown and box.contains(at):
                return label
        return None

    def hoverEvent(self, ev: Any) -> None:  # noqa: N802 (pyqtgraph override)
        if ev.exit:
            self.setToolTip("")
            return
        label = self.label_at(ev.scenePos())
        self.setToolTip(label.toolTip() if label is not None else "")


__all__ = ["LABEL_COLOUR", "SiteLabel", "SiteLabelLayer"]
