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

from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence
from typing import TypeVar

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QPointF, QRectF
from PySide6.QtGui import QFontMetricsF, QPainter, QPainterPath, QPen, QPolygonF, QStaticText
from PySide6.QtWidgets import QStyleOptionGraphicsItem, QWidget

from app.studio.curves.dashed_paths import DashTemplate

#: Dash and gap length of the unemphasised curves, in pixels.
DASH_PIXELS = 6.0


def dash_mask(count: int, span: float, pixels: float, dash_pixels: float = DASH_PIXELS) -> np.ndarray:
    """Which of ``count`` samples over ``span`` frames (drawn ``pixels`` wide) connect to
    the next one, so the polyline shows ``dash_pixels``-long dashes with equal gaps."""
    if count < 2:
        return np.ones(count, dtype=bool)
    pixel_of = np.arange(count) * (pixels / (count - 1))
    dashed: np.ndarray = (pixel_of // dash_pixels) % 2 == 0
    return dashed


#: Dashed curves are built and drawn in pieces of about this many samples, split where a dash
#: ends (so the pieces draw exactly the dashes of the whole): a drag that changes part of a
#: curve rebuilds only the pieces it changed.
PIECE_SAMPLES = 192

#: A caller's curve key (a channel, usually): any hashable, so a dict of channel keys is taken as is.
AnyKey = TypeVar("AnyKey", bound=Hashable)


class CurveSet(pg.GraphicsObject):
    """Curves ``key -> values`` over one shared grid ``x``, each with its own pen.

    ``connect`` (optional, one flag per grid sample) says which samples join the next:
    gaps in it draw every curve dashed. Callers set the layout (:meth:`set_curves`),
    then the grid (:meth:`set_grid`), then values of the grid's length
    (:meth:`set_values`); a curve whose values do not match the grid is not drawn.
    Arrays passed in are kept, not copied: do not modify them afterwards.

    Curves may carry a name (:meth:`set_labels`), drawn at a point of the curve in the
    curve's colour at a fixed pixel size. ``on_change`` (if set) is called after every
    change, for owners that draw this item themselves (the editor's static layer).
    """

    #: Where a name sits relative to its point, as fractions of the text's width and
    #: height (left of the text a little right of the point, vertically centred).
    LABEL_ANCHOR = (-0.12, 0.5)

    def __init__(self) -> None:
        super().__init__()
        self.on_change: Callable[[], None] | None = None
        self._labels: dict[Hashable, tuple[float, float, str]] = {}
        # Each name's layout per font: (text, advance, height, ascent), see _paint_labels.
        self._texts: dict[tuple[str, str], tuple[QStaticText, float, float, float]] = {}
        self._keys: list[Hashable] = []
        self._hidden: set[Hashable] = set()  # kept but not drawn (see set_hidden)
        self._pens: dict[Hashable, QPen] = {}
        self._values: dict[Hashable, np.ndarray] = {}
        # A curve's drawing: one polyline or path, or (dashed curves changed in part) one path
        # per piece of the grid, None where it is to be built.
        self._paths: dict[Hashable, QPainterPath | QPolygonF | list[QPainterPath | None]] = {}
        self.x = np.zeros(0)
        self.connect: np.ndarray | None = None
        self._pieces: list[tuple[int, int]] = []  # [lo, hi) of each piece (dashed curves)
        self._piece_starts = np.zeros(1, dtype=np.intp)
        self._templates: dict[int | None, DashTemplate] = {}  # per piece of the grid (see _template)
        self._bounds: QRectF | None = None
        self._rect: QRectF | None = None  # of the drawn data (None: no data)
        self._rect_known = False  # _rect computed since the last change

    # -- data -----------------------------------------------------------------------------
    def set_curves(self, keys: Sequence[Hashable], pens: Sequence[QPen]) -> None:
        """Show exactly ``keys`` (drawn in this order), with ``pens``; drops all values."""
        self._keys = list(keys)
        self._pens = dict(zip(self._keys, pens, strict=True))
        self._values = {}
        self._labels = {}
        self._hidden = set()
        self._changed(all_paths=True)

    def set_hidden(self, keys: Iterable[Hashable]) -> None:
        """Draw every curve but ``keys`` (and not their names); their values stay and may
        still be set. ``set_hidden(())`` draws them all again. (The curve editor hides the
        dragged curves in its static layer while another item draws them live.)"""
        hidden = set(keys)
        if hidden != self._hidden:
            self._hidden = hidden
            self._changed(all_paths=False)

    def hidden(self) -> set[Hashable]:
        return set(self._hidden)

    def set_grid(self, x: np.ndarray, connect: np.ndarray | None = None) -> None:
        """Use sample times ``x`` (increasing) and joins ``connect`` for every curve."""
        self.x = x
        self.connect = connect
        self._pieces = self._pieces_of(x.size, connect)
        self._templates = {}
        self._piece_starts = np.array([lo for lo, _hi in self._pieces], dtype=np.intp)
        self._changed(all_paths=True)

    @staticmethod
    def _pieces_of(count: int, connect: np.ndarray | None) -> list[tuple[int, int]]:
        """The pieces ``[lo, hi)`` of a dashed grid: each starts where a dash starts (sample
        ``lo`` does not join ``lo - 1``), so no drawn segment spans two pieces."""
        if connect is None or count < 2 * PIECE_SAMPLES:
            return [(0, count)]
        starts = np.flatnonzero(~connect[:-1].astype(bool)) + 1  # samples not joined to the one before
        if not starts.size:
            return [(0, count)]
        wanted = np.arange(PIECE_SAMPLES, count - PIECE_SAMPLES // 2, PIECE_SAMPLES)
        chosen = np.unique(starts[np.clip(np.searchsorted(starts, wanted), 0, starts.size - 1)])
        bounds = [0, *[int(b) for b in chosen if 0 < b < count], count]
        return list(zip(bounds[:-1], bounds[1:], strict=True))

    def set_values(self, values: Mapping[AnyKey, np.ndarray]) -> None:
        """Give the curves in ``values`` new samples (one per grid time)."""
        for key, row in values.items():
            if key not in self._pens:
                raise KeyError(f"{key!r} is not one of this item's curves")
            old = self._values.get(key)
            self._values[key] = row
            pieces = self._changed_pieces(old, row)
            if pieces is None:
                self._paths.pop(key, None)
            elif pieces:
                # A dashed curve changed in a few pieces: only those are built again.
                cached = self._paths.get(key)
                paths: list[QPainterPath | None] = (list(cached) if isinstance(cached, list)
                                                    else [None] * len(self._pieces))
                for piece in pieces:
                    paths[piece] = None
                self._paths[key] = paths
        self._changed(all_paths=False)

    def _changed_pieces(self, old: np.ndarray | None, row: np.ndarray) -> range | None:
        """The pieces of a dashed curve whose samples differ between ``old`` and ``row`` (empty:
        none), or None when it is to be drawn whole (a solid curve, no samples before, or a
        change over more than half of its pieces)."""
        n = self.x.size
        if (self.connect is None or len(self._pieces) < 2 or old is None or old.shape != (n,)
                or row.shape != (n,)):
            return None
        changed = np.flatnonzero(old != row)
        if not changed.size:
            return range(0)
        first = int(np.searchsorted(self._piece_starts, changed[0], side="right")) - 1
        last = int(np.searchsorted(self._piece_starts, changed[-1], side="right")) - 1
        if last - first + 1 > len(self._pieces) // 2:
            return None
        return range(first, last + 1)

    def set_labels(self, labels: Mapping[AnyKey, tuple[float, float, str]]) -> None:
        """Name curves: ``key -> (x, y, text)`` in data coordinates (replaces the names given
        before for those keys)."""
        for key, label in labels.items():
            self._labels[key] = label
        self._changed(all_paths=False)

    def label(self, key: Hashable) -> tuple[float, float, str] | None:
        """The name of curve ``key`` as ``(x, y, text)``, or None."""
        return self._labels.get(key)

    def keys(self) -> list[Hashable]:
        return list(self._keys)

    def curve_data(self, key: Hashable) -> tuple[np.ndarray, np.ndarray]:
        """``(x, values)`` of curve ``key`` as drawn."""
        return self.x, self._values[key]

    def values_of(self, key: Hashable) -> np.ndarray | None:
        """The samples of curve ``key`` as given, or None before any."""
        return self._values.get(key)

    def pen(self, key: Hashable) -> QPen:
        return self._pens[key]

    def _template(self, piece: int | None) -> DashTemplate:
        """The dashed path elements of the grid's piece ``piece`` (None: the whole grid), made
        once per grid (app.studio.curves.dashed_paths: pyqtgraph's ``arrayToQPath`` paths,
        built without the gaps' samples)."""
        template = self._templates.get(piece)
        if template is None:
            assert self.connect is not None
            lo, hi = (0, self.x.size) if piece is None else self._pieces[piece]
            template = self._templates[piece] = DashTemplate(self.x[lo:hi], self.connect[lo:hi])
        return template

    def _changed(self, all_paths: bool) -> None:
        if all_paths:
            self._paths = {}
        self._bounds = None
        self._rect_known = False
        self.prepareGeometryChange()
        self.informViewBoundsChanged()
        self.update()
        if self.on_change is not None:
            self.on_change()

    def _drawn(self) -> list[tuple[Hashable, np.ndarray]]:
        n = self.x.size
        return [(key, self._values[key]) for key in self._keys
                if key in self._values and self._values[key].shape == (n,) and key not in self._hidden]

    # -- QGraphicsItem / pyqtgraph ------------------------------------------------------------
    def dataBounds(self, ax: int, frac: float = 1.0, orthoRange: object = None) -> tuple[float, float] | None:  # noqa: N802, N803 (pyqtgraph's API)
        """The data range along ``ax`` (0: time, 1: value), for the ViewBox's auto range."""
        rect = self._data_rect()
        if rect is None:
            return None
        return (rect.left(), rect.right()) if ax == 0 else (rect.top(), rect.bottom())

    def _data_rect(self) -> QRectF | None:
        """The drawn data's extent, None without data (remembered until the next change)."""
        if not self._rect_known:
            self._rect, self._rect_known = None, True
            drawn = self._drawn()
            if drawn and self.x.size:
                rows = np.stack([row for _key, row in drawn])
                finite = rows[np.isfinite(rows)]
                if finite.size:
                    lo, hi = float(finite.min()), float(finite.max())
                    self._rect = QRectF(float(self.x[0]), lo, float(self.x[-1] - self.x[0]), hi - lo)
        return self._rect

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
        for key, row in self._drawn():
            shape = self._paths.get(key)
            if isinstance(shape, list):
                painter.setPen(self._pens[key])
                assert self.connect is not None
                for piece, (lo, hi) in enumerate(self._pieces):
                    path = shape[piece]
                    if path is None:
                        path = shape[piece] = self._template(piece).path(row[lo:hi])
                    painter.drawPath(path)
                continue
            if shape is None:
                # A polyline where every sample joins the next (cheaper to build and draw).
                shape = self._paths[key] = (
                    pg.functions.arrayToQPolygonF(self.x, row) if self.connect is None
                    else self._template(None).path(row))
            painter.setPen(self._pens[key])
            if isinstance(shape, QPolygonF):
                painter.drawPolyline(shape)
            else:
                painter.drawPath(shape)
        if self._labels:
            self._paint_labels(painter)

    def _paint_labels(self, painter: QPainter) -> None:
        """The names, in pixels: mapped through the painter's transform, then drawn untransformed."""
        to_device = painter.transform()
        painter.save()
        painter.resetTransform()
        font = painter.font()
        font_key = font.key()
        metrics: QFontMetricsF | None = None
        ax, ay = self.LABEL_ANCHOR
        for key in self._keys:
            label = self._labels.get(key)
            if label is None or key in self._hidden:
                continue
            x, y, text = label
            at = to_device.map(QPointF(x, y))
            # Laid out once per name and font (the names are drawn on every repaint of a drag):
            # the text, its advance, height and ascent, then drawn by copying its layout.
            laid = self._texts.get((text, font_key))
            if laid is None:
                metrics = metrics or QFontMetricsF(font)
                static = QStaticText(text)
                static.prepare(font=font)
                laid = (static, metrics.horizontalAdvance(text), metrics.height(), metrics.ascent())
                self._texts[(text, font_key)] = laid
            static, width, height, ascent = laid
            painter.setPen(self._pens[key].color())
            baseline = at.y() - ay * height + ascent  # where drawText would put it
            painter.drawStaticText(QPointF(at.x() - ax * width, baseline - ascent), static)  # its top-left
        painter.restore()


__all__ = ["DASH_PIXELS", "CurveSet", "dash_mask"]
