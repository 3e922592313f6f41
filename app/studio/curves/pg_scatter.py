"""The one place the studio reaches into pyqtgraph's ScatterPlotItem internals.

A capture-sized channel has thousands of key handles and site markers; pyqtgraph's
public setters (``setData``, ``setBrush``, ``setPointsVisible``) restyle every point
and look every symbol up in the atlas again, which a slider step cannot afford. These
helpers change only what moved, by writing the item's point record array
(``data["x"]``, ``["y"]``, ``["visible"]``, ``["brush"]``, ``["sourceRect"]``), its
cached ``bounds``, and by its hit test ``_maskAt``. They follow pyqtgraph's own code for
the versions pyproject.toml admits (``pyqtgraph>=0.13.7,<0.15``, tested on 0.13.7 and
0.14.0); tests/app/studio/curves/test_pg_scatter.py pins their behaviour against the public setters.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pyqtgraph as pg
from PySide6.QtCore import QPointF, QRectF
from PySide6.QtGui import QPainter
from PySide6.QtWidgets import QStyleOptionGraphicsItem, QWidget


class CachedBoundsScatter(pg.ScatterPlotItem):
    """A ``ScatterPlotItem`` that remembers its bounding rect.

    Qt asks an item for its bounding rect several times per repaint (culling, the style
    option, the pixmap cache), and pyqtgraph's computes it afresh each time (the pixel
    padding through ``pixelVectors``, a dozen Python calls): with a few scatter items that
    is a large part of a drag step's repaint. The rect is the one pyqtgraph computes,
    forgotten whenever pyqtgraph's inputs to it can change: a geometry change (new points,
    moved points), a change of the view's transform (zoom, pan, resize), new data bounds
    or a new largest symbol.
    """

    def __init__(self, *args: object, **kwargs: object) -> None:
        self._rect: tuple[object, QRectF] | None = None
        super().__init__(*args, **kwargs)

    def _rect_key(self) -> object:
        return (self.bounds[0], self.bounds[1], self._maxSpotPxWidth)

    def boundingRect(self) -> QRectF:  # noqa: N802 (Qt override)
        cached = self._rect
        if cached is not None and cached[0] == self._rect_key():
            return QRectF(cached[1])
        rect: QRectF = super().boundingRect()  # pyqtgraph is untyped: its QRectF, said here
        # The data bounds are computed (and cached by pyqtgraph) by the call above.
        self._rect = (self._rect_key(), QRectF(rect))
        return rect

    def prepareGeometryChange(self) -> None:  # noqa: N802 (Qt override)
        self._rect = None
        super().prepareGeometryChange()

    def viewTransformChanged(self) -> None:  # noqa: N802 (pyqtgraph override)
        self._rect = None
        super().viewTransformChanged()

    def paint(self, painter: QPainter, option: QStyleOptionGraphicsItem,
              widget: QWidget | None = None) -> None:
        """pyqtgraph's paint of pixel-sized symbols from its atlas, the same pixels with less
        Python per repaint (the editor paints several of these items on every drag step).

        pyqtgraph culls the points outside the view (``_maskAt(viewRect())``), maps the others
        through the painter's transform, clipped to +-2**30, and draws them in one
        ``drawPixmapFragments`` from its symbol atlas; here only the visible points in view
        are mapped, with the same arithmetic. Anything else (data-sized symbols, no atlas, an
        export, a composition mode, a new device pixel ratio) is pyqtgraph's own paint.
        """
        opts = self.opts
        view = self.viewRect()
        if (opts["pxMode"] is not True or not opts["useCache"] or self._exportOpts is not False
                or opts.get("compositionMode", None) is not None or view is None
                or getattr(self, "_pixmapFragments", None) is None):  # a pyqtgraph without them
            super().paint(painter, option, widget)
            return
        dpr = self.fragmentAtlas.devicePixelRatio()
        if widget is not None and widget.devicePixelRatioF() != dpr:
            super().paint(painter, option, widget)  # it renders the atlas again
            return
        data = self.data
        if not len(data):
            return
        at = np.flatnonzero(self._maskAt(view))  # pyqtgraph's culling, as it computes it
        if not at.size:
            return
        t = painter.transform()
        x, y = data["x"][at], data["y"][at]
        # transformCoordinates' arithmetic: (scale/rotate terms summed) + translation.
        px = np.clip(t.m11() * x + t.m21() * y + t.m31(), -2.0**30, 2.0**30)
        py = np.clip(t.m12() * x + t.m22() * y + t.m32(), -2.0**30, 2.0**30)
        painter.resetTransform()
        fragments_array = self._pixmapFragments
        fragments_array.resize(at.size)
        fragments = fragments_array.ndarray()
        fragments[:, 0] = px
        fragments[:, 1] = py
        fragments[:, 2:6] = np.frombuffer(data["sourceRect"][at], dtype=int).reshape((-1, 4))
        fragments[:, 6:10] = [1 / dpr, 1 / dpr, 0.0, 1.0]
        # (the pointer-and-count overload pyqtgraph calls, which the stubs do not list)
        painter.drawPixmapFragments(*fragments_array.drawargs(), self.fragmentAtlas.pixmap)  # type: ignore[call-arg]


def move_points(scatter: pg.ScatterPlotItem, x: npt.ArrayLike, y: npt.ArrayLike) -> None:
    """Give ``scatter``'s points new positions, keeping their symbols and data (same count).

    What ``ScatterPlotItem.setData`` does after storing positions, without restyling.
    """
    scatter.data["x"] = x
    scatter.data["y"] = y
    scatter.prepareGeometryChange()
    scatter.informViewBoundsChanged()
    scatter.bounds = [None, None]
    scatter.invalidate()
    scatter.sigPlotChanged.emit(scatter)


def replace_points(scatter: pg.ScatterPlotItem, x: npt.ArrayLike, y: npt.ArrayLike,
                   like: npt.NDArray[np.intp], data: npt.ArrayLike | None = None,
                   symbols: npt.NDArray[np.object_] | None = None,
                   brushes: npt.NDArray[np.object_] | None = None) -> None:
    """Make ``scatter``'s points the ``len(like)`` visible points at ``x``, ``y``, point ``i``
    styled (symbol, size, pen, brush) as the current point ``like[i]``, with point data
    ``data`` (None: ``like[i]``'s too).

    What ``setData`` with those styles gives (``clear`` then ``addPoints``), without restyling:
    the records are copied with their symbol-atlas rects, which depend on the style alone.
    With ``symbols`` and ``brushes`` (every point's, as :func:`styled_like` was given), a point
    whose ``like`` is -1 (no current point has its style) gets them and is the only one looked
    up in the atlas.
    """
    like = np.asarray(like, dtype=np.intp)
    missing = like < 0
    scatter.data["item"][...] = None  # SpotItems point into the old records
    records = scatter.data[np.where(missing, 0, like)]  # a copy
    records["x"] = x
    records["y"] = y
    records["visible"] = True
    records["hovered"] = False
    if data is not None:
        records["data"] = data
    if missing.any():
        if symbols is None or brushes is None:
            raise ValueError("points without a style to copy need symbols and brushes")
        records["symbol"][missing] = symbols[missing]
        records["brush"][missing] = brushes[missing]
        records["sourceRect"][missing] = 0
    scatter.data = records
    scatter.prepareGeometryChange()
    scatter.informViewBoundsChanged()
    scatter.bounds = [None, None]
    scatter.invalidate()
    if missing.any():
        scatter.updateSpots()  # the atlas rects of the new styles alone (sourceRect 0)
    scatter.sigPlotChanged.emit(scatter)


def styled_like(scatter: pg.ScatterPlotItem, symbols: npt.NDArray[np.object_],
                brushes: npt.NDArray[np.object_]) -> npt.NDArray[np.intp]:
    """For each wanted (symbol, brush) pair, the index of a current point of ``scatter`` with
    that symbol and that brush object, -1 where none has it (for :func:`replace_points`). Only
    symbols and brushes are compared: the caller's points share size and pen."""
    current = scatter.data
    first: dict[tuple[object, int], int] = {}
    for i, (symbol, brush) in enumerate(zip(current["symbol"].tolist(), current["brush"].tolist(),
                                            strict=True)):
        first.setdefault((symbol, id(brush)), i)
    return np.fromiter((first.get((symbol, id(brush)), -1)
                        for symbol, brush in zip(symbols.tolist(), brushes.tolist(), strict=True)),
                       dtype=np.intp, count=len(symbols))


def show_points(scatter: pg.ScatterPlotItem, visible: npt.ArrayLike) -> None:
    """Show only the points where ``visible`` is true, without restyling any
    (``setPointsVisible`` looks every symbol up in the atlas again)."""
    scatter.data["visible"] = visible
    scatter.invalidate()


def restyle_points(scatter: pg.ScatterPlotItem, index: npt.NDArray[np.intp], brushes: npt.ArrayLike) -> None:
    """Give the points at ``index`` new brushes; only their symbols are looked up again
    in the atlas (``setBrush`` would restyle every point)."""
    if index.size == 0:
        return
    scatter.data["brush"][index] = brushes
    scatter.data["sourceRect"][index] = 0
    scatter.updateSpots()


def points_at(scatter: pg.ScatterPlotItem, pos: QPointF) -> npt.NDArray[np.intp]:
    """Indices of the points whose symbols cover ``pos`` (item coordinates), in drawing
    order (pyqtgraph's own hit test, without building SpotItems)."""
    return np.flatnonzero(scatter._maskAt(pos))


def _codes(objects: npt.NDArray[np.object_]) -> npt.NDArray[np.int64]:
    """Each object's ``id`` (its identity, what pyqtgraph's atlas keys a shared style by)."""
    return np.fromiter(map(id, objects.tolist()), dtype=np.int64, count=len(objects))


def set_styled_points(scatter: pg.ScatterPlotItem, x: npt.ArrayLike, y: npt.ArrayLike,
                      data: npt.ArrayLike, pens: npt.NDArray[np.object_] | None = None,
                      brushes: npt.NDArray[np.object_] | None = None,
                      symbols: npt.NDArray[np.object_] | None = None) -> None:
    """``scatter.setData(x=x, y=y, data=data, pen=pens, brush=brushes, symbol=symbols)`` (the
    ones given) for points whose styles are a few shared objects, without pyqtgraph's
    per-point restyling: ``setData`` on one point of each distinct (pen, brush, symbol)
    (compared by identity), then every point laid out from those (:func:`replace_points`).
    The same records ``setData`` gives: a style's atlas rect depends on the style alone."""
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    count = len(x)
    styles = [a for a in (pens, brushes, symbols) if a is not None]
    if count == 0 or not styles:
        scatter.setData(x=x, y=y, data=data, **{name: a for name, a in
                                               (("pen", pens), ("brush", brushes), ("symbol", symbols))
                                               if a is not None})
        return
    if symbols is not None:
        # Symbols are names (equal strings are the same style) or QPainterPaths (by identity).
        names = {s: i for i, s in enumerate(dict.fromkeys(s for s in symbols.tolist() if isinstance(s, str)))}
        sym_codes = np.fromiter((names[s] if isinstance(s, str) else id(s) for s in symbols.tolist()),
                                dtype=np.int64, count=count)
    columns = [_codes(a) if a is not symbols else sym_codes for a in styles]
    _unique, first, inverse = np.unique(np.stack(columns, axis=1), axis=0, return_index=True,
                                        return_inverse=True)
    picked = {name: a[first] for name, a in (("pen", pens), ("brush", brushes), ("symbol", symbols))
              if a is not None}
    scatter.setData(x=x[first], y=y[first], **picked)
    replace_points(scatter, x, y, np.asarray(inverse, dtype=np.intp).reshape(-1), data)
