"""The size plot's drawing: every shown object's size curve in one item, its size keys in another.

A shape-rate slider changes every shown object's sizes at each step. As one pyqtgraph
``PlotDataItem`` and one ``ScatterPlotItem`` per object, each kept as a pixmap, a step paid
per object pyqtgraph's data bookkeeping (bounds, downsampling, view clipping), a path
rebuild, and the redrawing of two cached pixmaps the size of the plot. Here:

- :class:`SizeCurves` holds every size curve on the plot's one time grid, with one bounds
  computation per change; it draws each curve as a polyline of the grid samples in view
  (and one beyond each side), built once per change of the values or of the samples in
  view;
- the size keys of every shown object are the points of one scatter item, in object
  order (:func:`mark_layout` says where each object's are), moved in place while every
  object keeps its key count;
- :class:`CurveRow` and :class:`MarkRows` read one object's curve or keys as drawn.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QRectF
from PySide6.QtGui import QPainter, QPen, QPolygonF
from PySide6.QtWidgets import QStyleOptionGraphicsItem, QWidget


def visible_span(x: np.ndarray, left: float, right: float) -> tuple[int, int]:
    """The slice ``[lo, hi)`` of the increasing samples ``x`` that draws the polyline over
    ``[left, right]``: the samples inside, and one more on each side where there is one (the
    segments that cross the view's edges)."""
    lo = int(np.searchsorted(x, left, side="left")) - 1
    hi = int(np.searchsorted(x, right, side="right")) + 1
    return max(lo, 0), min(hi, x.size)


class SizeCurves(pg.GraphicsObject):
    """Curves ``name -> values`` over one shared grid ``x``, each with its own pen.

    Callers set the layout (:meth:`set_curves`), the grid (:meth:`set_grid`) and values of
    the grid's length (:meth:`set_values`); a curve whose values do not match the grid is not
    drawn. Arrays passed in are kept, not copied: do not modify them afterwards."""

    def __init__(self) -> None:
        super().__init__()
        self._names: list[str] = []
        self._pens: dict[str, QPen] = {}
        self._values: dict[str, np.ndarray] = {}
        #: Each curve's polyline as last drawn, with the grid slice it was built from.
        self._polylines: dict[str, tuple[tuple[int, int], QPolygonF]] = {}
        self.x = np.zeros(0)
        self._rect: QRectF | None = None  # of the drawn data (None: no data)
        self._rect_known = False
        self._bounds: QRectF | None = None

    def set_curves(self, names: Sequence[str], pens: Sequence[QPen]) -> None:
        """Show exactly ``names`` (drawn in this order) with ``pens``, keeping the values of the
        names shown before."""
        self._names = list(names)
        self._pens = dict(zip(self._names, pens, strict=True))
        self._values = {n: v for n, v in self._values.items() if n in self._pens}
        self._polylines = {n: p for n, p in self._polylines.items() if n in self._pens}
        self._changed()

    def set_grid(self, x: np.ndarray) -> None:
        """Use the increasing sample times ``x`` for every curve (values of another length are
        no longer drawn)."""
        if x is self.x:
            return
        self.x = x
        self._polylines = {}
        self._changed()

    def set_values(self, values: Mapping[str, np.ndarray]) -> None:
        """Give the curves in ``values`` new samples (one per grid time)."""
        if not values:
            return
        for name, row in values.items():
            if name not in self._pens:
                raise KeyError(f"{name!r} is not one of this item's curves")
            self._values[name] = row
            self._polylines.pop(name, None)
        self._changed()

    def names(self) -> list[str]:
        return list(self._names)

    def values_of(self, name: str) -> np.ndarray | None:
        """The samples of curve ``name`` as given, or None before any."""
        return self._values.get(name)

    def _changed(self) -> None:
        self._rect_known = False
        self._bounds = None
        self.prepareGeometryChange()
        self.informViewBoundsChanged()
        self.update()

    def _drawn(self) -> list[tuple[str, np.ndarray]]:
        n = self.x.size
        return [(name, self._values[name]) for name in self._names
                if name in self._values and self._values[name].shape == (n,)]

    def _data_rect(self) -> QRectF | None:
        """The drawn data's extent, None without data (remembered until the next change)."""
        if not self._rect_known:
            self._rect, self._rect_known = None, True
            drawn = self._drawn()
            if drawn and self.x.size:
                lo = min(float(np.min(row)) for _name, row in drawn)
                hi = max(float(np.max(row)) for _name, row in drawn)
                if np.isfinite(lo) and np.isfinite(hi):
                    self._rect = QRectF(float(self.x[0]), lo, float(self.x[-1] - self.x[0]), hi - lo)
        return self._rect

    def dataBounds(self, ax: int, frac: float = 1.0, orthoRange: object = None) -> tuple[float, float] | None:  # noqa: N802, N803 (pyqtgraph's API)
        """The data range along ``ax`` (0: time, 1: size), for the ViewBox's auto range."""
        rect = self._data_rect()
        if rect is None:
            return None
        return (rect.left(), rect.right()) if ax == 0 else (rect.top(), rect.bottom())

    def pixelPadding(self) -> float:  # noqa: N802 (pyqtgraph's API)
        """Room for the widest pen, in pixels, as pyqtgraph's curves give it (the ViewBox's
        auto range adds it)."""
        return max((pen.widthF() * 0.7072 for pen in self._pens.values()), default=0.0)

    def boundingRect(self) -> QRectF:  # noqa: N802 (Qt override)
        if self._bounds is None:
            rect = self._data_rect()
            if rect is None:
                self._bounds = QRectF()
            else:
                px, py = self.pixelVectors()
                pad_x = 3.0 * (abs(px.x()) if px is not None else 0.0)
                pad_y = 3.0 * (abs(py.y()) if py is not None else 0.0)
                self._bounds = rect.adjusted(-pad_x, -pad_y, pad_x, pad_y)
        return self._bounds

    def viewTransformChanged(self) -> None:  # noqa: N802 (pyqtgraph override)
        super().viewTransformChanged()  # forgets the view rect the polylines are cut to
        self._bounds = None  # the pen padding is in pixels
        self.prepareGeometryChange()

    def polyline_span(self) -> tuple[int, int]:
        """The grid slice a paint draws now (:func:`visible_span` of the view)."""
        view = self.viewRect()
        if view is None:
            return 0, self.x.size
        return visible_span(self.x, view.left(), view.right())

    def paint(self, painter: QPainter, option: QStyleOptionGraphicsItem,
              widget: QWidget | None = None) -> None:
        span = self.polyline_span()
        lo, hi = span
        if hi - lo < 2:
            return
        for name, row in self._drawn():
            kept = self._polylines.get(name)
            if kept is None or kept[0] != span:
                polyline = pg.functions.arrayToQPolygonF(self.x[lo:hi], row[lo:hi])
                kept = self._polylines[name] = (span, polyline)
            painter.setPen(self._pens[name])
            painter.drawPolyline(kept[1])


def mark_layout(counts: Sequence[tuple[str, int]]) -> dict[str, tuple[int, int]]:
    """Where each object's size keys are among the scatter's points: ``name -> (start, stop)``,
    the objects one after another in the order given."""
    out: dict[str, tuple[int, int]] = {}
    start = 0
    for name, count in counts:
        out[name] = (start, start + count)
        start += count
    return out


class CurveRow:
    """One object's size curve as :class:`SizeCurves` draws it (``getData()``, as a plot item's)."""

    def __init__(self, curves: SizeCurves, name: str) -> None:
        self.curves, self.name = curves, name

    def getData(self) -> tuple[np.ndarray, np.ndarray]:  # noqa: N802 (pyqtgraph's name)
        """``(times, sizes)`` as drawn (empty before the object's values are set)."""
        values = self.curves.values_of(self.name)
        if values is None or values.shape != self.curves.x.shape:
            return np.zeros(0), np.zeros(0)
        return self.curves.x, values


class MarkRows:
    """One object's size keys among the scatter's points: ``data``, the points' record rows
    (``["x"]``, ``["y"]``, ``["symbol"]``, ...), a view into the scatter's."""

    def __init__(self, scatter: pg.ScatterPlotItem, span: tuple[int, int]) -> None:
        self.scatter, self.span = scatter, span

    @property
    def data(self) -> np.ndarray:
        start, stop = self.span
        rows: np.ndarray = self.scatter.data[start:stop]
        return rows


__all__ = ["CurveRow", "MarkRows", "SizeCurves", "mark_layout", "visible_span"]
