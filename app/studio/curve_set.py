"""One plot item drawing many curves sampled on one shared time grid.

The curve editor shows up to dozens of curves, each resampled to about one point per
pixel whenever the view or the data changes. As one pyqtgraph ``PlotDataItem`` per
curve, every slider step paid pyqtgraph's per-item bookkeeping (bounds, downsampling,
view clipping, path rebuilds) for each curve; the samples here are already clipped to
the view and sized to its pixels, so one item holds them all: values are stored as
given, paths are built lazily once per change, and the bounds are one ``nanmin`` /
``nanmax`` over the stored rows.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QRectF
from PySide6.QtGui import QPainter, QPainterPath, QPen
from PySide6.QtWidgets import QStyleOptionGraphicsItem, QWidget


class CurveSet(pg.GraphicsObject):
    """Curves ``key -> values`` over one shared grid ``x``, each with its own pen.

    ``connect`` (optional, one flag per grid sample) says which samples join the next:
    gaps in it draw every curve dashed. Callers set the layout (:meth:`set_curves`),
    then the grid (:meth:`set_grid`), then values of the grid's length
    (:meth:`set_values`); a curve whose values do not match the grid is not drawn.
    Arrays passed in are kept, not copied: do not modify them afterwards.
    """

    def __init__(self) -> None:
        super().__init__()
        self._keys: list[Hashable] = []
        self._pens: dict[Hashable, QPen] = {}
        self._values: dict[Hashable, np.ndarray] = {}
        self._paths: dict[Hashable, QPainterPath] = {}
        self.x = np.zeros(0)
        self.connect: np.ndarray | None = None
        self._bounds: QRectF | None = None

    # -- data -----------------------------------------------------------------------------
    def set_curves(self, keys: Sequence[Hashable], pens: Sequence[QPen]) -> None:
        """Show exactly ``keys`` (drawn in this order), with ``pens``; drops all values."""
        self._keys = list(keys)
        self._pens = dict(zip(self._keys, pens, strict=True))
        self._values = {}
        self._changed(all_paths=True)

    def set_grid(self, x: np.ndarray, connect: np.ndarray | None = None) -> None:
        """Use sample times ``x`` (increasing) and joins ``connect`` for every curve."""
        self.x = x
        self.connect = connect
        self._changed(all_paths=True)

    def set_values(self, values: dict[Hashable, np.ndarray]) -> None:
        """Give the curves in ``values`` new samples (one per grid time)."""
        for key, row in values.items():
            if key not in self._pens:
                raise KeyError(f"{key!r} is not one of this item's curves")
            self._values[key] = row
            self._paths.pop(key, None)
        self._changed(all_paths=False)

    def keys(self) -> list[Hashable]:
        return list(self._keys)

    def curve_data(self, key: Hashable) -> tuple[np.ndarray, np.ndarray]:
        """``(x, values)`` of curve ``key`` as drawn."""
        return self.x, self._values[key]

    def pen(self, key: Hashable) -> QPen:
        return self._pens[key]

    def _changed(self, all_paths: bool) -> None:
        if all_paths:
            self._paths = {}
        self._bounds = None
        self.prepareGeometryChange()
        self.informViewBoundsChanged()
        self.update()

    def _drawn(self) -> list[tuple[Hashable, np.ndarray]]:
        n = self.x.size
        return [(key, self._values[key]) for key in self._keys
                if key in self._values and self._values[key].shape == (n,)]

    # -- QGraphicsItem / pyqtgraph ------------------------------------------------------------
    def dataBounds(self, ax: int, frac: float = 1.0, orthoRange: object = None) -> tuple[float, float] | None:  # noqa: N802, N803 (pyqtgraph's API)
        """The data range along ``ax`` (0: time, 1: value), for the ViewBox's auto range."""
        rect = self._data_rect()
        if rect is None:
            return None
        return (rect.left(), rect.right()) if ax == 0 else (rect.top(), rect.bottom())

    def _data_rect(self) -> QRectF | None:
        drawn = self._drawn()
        if not drawn or self.x.size == 0:
            return None
        rows = np.stack([row for _key, row in drawn])
        finite = rows[np.isfinite(rows)]
        if finite.size == 0:
            return None
        lo, hi = float(finite.min()), float(finite.max())
        return QRectF(float(self.x[0]), lo, float(self.x[-1] - self.x[0]), hi - lo)

    def boundingRect(self) -> QRectF:  # noqa: N802 (Qt override)
        if self._bounds is None:
            rect = self._data_rect()
            if rect is None:
                self._bounds = QRectF()
            else:
                # Room for the pen: a few pixels, in data units at the current zoom.
                px, py = self.pixelVectors()
                pad_x = 3.0 * (abs(px.x()) if px is not None else 0.0)
                pad_y = 3.0 * (abs(py.y()) if py is not None else 0.0)
                self._bounds = rect.adjusted(-pad_x, -pad_y, pad_x, pad_y)
        return self._bounds

    def viewTransformChanged(self) -> None:  # noqa: N802 (pyqtgraph override)
        self._bounds = None  # the pen padding is in pixels
        self.prepareGeometryChange()

    def paint(self, painter: QPainter, option: QStyleOptionGraphicsItem,
              widget: QWidget | None = None) -> None:
        connect = "all" if self.connect is None else self.connect
        for key, row in self._drawn():
            path = self._paths.get(key)
            if path is None:
                path = self._paths[key] = pg.arrayToQPath(self.x, row, connect=connect, finiteCheck=False)
            painter.setPen(self._pens[key])
            painter.drawPath(path)


__all__ = ["CurveSet"]
