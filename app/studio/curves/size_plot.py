"""The size plot under the curve editor: shape emphasis (equation 7) of the shown objects.

Above the dashed line at 1 the object is stretched, below it squashed. Size keys
carry a hover tooltip with equation 7 and its numbers (:mod:`engine.method.explain`).
Its time axis is linked to the curve editor's, and it shows the same playhead.
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QGraphicsItem, QVBoxLayout, QWidget

from app.studio.curves.curve_editor import sample_grid
from app.studio.curves.pg_scatter import CachedBoundsScatter, move_points
from app.studio.curves.playhead_line import PlayheadLine
from app.studio.curves.static_layer import StaticLayerPlot
from app.studio.document import Document
from app.studio.panels.transport import Playhead
from engine.method.emphasis import MIN_SIZE, EmphasisResult
from engine.method.explain import key_sizes, shape_key_explanation
from engine.model.curve_spans import changed_span
from engine.model.curves import PackedCurves
from engine.model.motion import Motion

#: Colours for objects' size curves, cycled in skeleton order of the shown objects.
OBJECT_COLOURS = [(240, 170, 60), (190, 120, 240), (90, 210, 210), (240, 110, 170), (170, 210, 80),
                  (250, 240, 120)]


#: With no object selected, the sizes of all objects are shown when there are at most this many.
MAX_UNSELECTED_OBJECTS = 15


class SizePlot(QWidget):
    """Size curves of the selected objects (all objects with shape emphasis when none is selected)."""

    def __init__(self, document: Document, playhead: Playhead, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.document = document
        self.playhead = playhead
        self.plot = StaticLayerPlot(background=(24, 24, 28))
        self.plot.setLabel("left", "size")
        for side in ("bottom", "left"):
            self.plot.getAxis(side).enableAutoSIPrefix(False)  # never "x0.001" on a one-frame motion
        self.plot.showGrid(x=True, y=True, alpha=0.18)
        self.plot.getPlotItem().setMenuEnabled(False)
        self.plot.setMouseEnabled(x=True, y=False)
        # Time follows the curve editor (linked); only the size axis fits the data.
        self.plot.enableAutoRange(axis="x", enable=False)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.plot)
        dashed = pg.mkPen(150, 150, 150, style=Qt.PenStyle.DashLine)
        self.unit_line = pg.InfiniteLine(pos=1.0, angle=0, pen=dashed)
        self.plot.addItem(self.unit_line)
        self.stretch_label = pg.TextItem("stretch ↑", color=(170, 170, 170), anchor=(0, 1))
        self.squash_label = pg.TextItem("squash ↓", color=(170, 170, 170), anchor=(0, 0))
        for label in (self.stretch_label, self.squash_label):
            self.plot.addItem(label, ignoreBounds=True)
        self.playhead_line = PlayheadLine(self.plot, playhead)
        # The axes (which draw the grid over the view) and the line at 1 change only with the
        # view: painted once into the static layer, not on every repaint of a size curve.
        plot_item = self.plot.getPlotItem()
        view_box = plot_item.getViewBox()
        self.plot.set_static_items([(self.unit_line, view_box), (plot_item.getAxis("left"), None),
                                    (plot_item.getAxis("bottom"), None)])
        view_box.sigRangeChanged.connect(lambda *_args: self.plot.invalidate_static())
        view_box.sigResized.connect(lambda *_args: self.plot.invalidate_static())
        self.empty_note = pg.TextItem("", color=(150, 150, 150), anchor=(0.5, 0.5))
        self.plot.addItem(self.empty_note, ignoreBounds=True)
        self.curves: dict[str, pg.PlotDataItem] = {}
        self._shown: dict[str, tuple[object, ...]] = {}
        self._values: dict[str, np.ndarray] = {}  # each shown object's sizes on the grid, as drawn
        self.key_marks: dict[str, pg.ScatterPlotItem] = {}
        self._drawn_motion: Motion | None = None  # the motion refresh() last drew (Document.change_from)
        document.changed.connect(self.refresh)
        document.selection_changed.connect(self.refresh)
        document.gesture_ended.connect(self._refit)
        self.refresh()

    def shown_objects(self) -> list[str]:
        """Selected objects that have shape emphasis; with none selected, all of them when there
        are at most :data:`MAX_UNSELECTED_OBJECTS`.

        None when no object has a shape rate (every size is 1; nothing to compute)."""
        motion = self.document.motion
        if all(motion.settings_for(n).shape_rate <= 0.0 for n in motion.skeleton.names):
            return []
        shapes = self.document.result().shapes
        names = [n for n in motion.skeleton.names if n in shapes]
        if self.document.selected:
            chosen = set(self.document.selected)
            return [n for n in names if n in chosen]
        return names if len(names) <= MAX_UNSELECTED_OBJECTS else []

    def refresh(self) -> None:
        """Redraw the size curves from the document's emphasis result."""
        result = self.document.result()
        view_box = self.plot.getPlotItem().getViewBox()
        if self.document.in_gesture() and view_box.state["autoRange"][1] is not False:
            # Before any curve changes (pyqtgraph fits once more when the fit is switched off).
            view_box.enableAutoRange(axis="y", enable=False)
        shown = self.shown_objects()
        for name in list(self.curves):
            if name not in shown:
                self.plot.removeItem(self.curves.pop(name))
                self.plot.removeItem(self.key_marks.pop(name))
                self._shown.pop(name, None)
                self._values.pop(name, None)
        grid = sample_grid(*self.document.motion.frame_range())
        # The objects whose sizes the document's record of the edit says it left alone.
        change = self.document.change_from(self._drawn_motion)
        self._drawn_motion = self.document.motion
        untouched = frozenset() if change is None else change.unshaped_objects()
        redraw: list[str] = []
        before: dict[str, object] = {}
        for i, name in enumerate(shown):
            colour = OBJECT_COLOURS[i % len(OBJECT_COLOURS)]
            if name not in self.curves:
                # Thin lines beyond two curves: wide polylines are slow to paint.
                width = 2.0 if len(shown) <= 2 else 1.0
                self.curves[name] = pg.PlotDataItem(pen=pg.mkPen(colour, width=width), name=name,
                                                    clipToView=True, autoDownsample=True,
                                                    skipFiniteCheck=True)
                # A pixmap too: a key drag changes one object's sizes, the other curves are copied.
                self.curves[name].curve.setCacheMode(QGraphicsItem.CacheMode.DeviceCoordinateCache)
                self.key_marks[name] = CachedBoundsScatter(
                    size=8, brush=pg.mkBrush(*colour), hoverable=True,
                    tip=lambda x, y, data, name=name: self.key_tooltip(name, data))
                # Kept as a pixmap: the marks of objects whose sizes did not change are copied,
                # not painted again, when the plot repaints (a key drag changes one object's).
                self.key_marks[name].setCacheMode(QGraphicsItem.CacheMode.DeviceCoordinateCache)
                self.plot.addItem(self.curves[name])
                self.plot.addItem(self.key_marks[name])
            same_grid = name in self._shown and self._shown[name][2:] == (grid.size, grid[0], grid[-1])
            if name in untouched and same_grid:
                continue
            shape = result.shapes[name]
            settings = result.motion.settings_for(name)
            shown_as = (shape.curve, settings.shape_rate, grid.size, grid[0], grid[-1])
            if self._shown.get(name) == shown_as:
                continue  # a time or angle rate changed: the sizes did not (only what changed redraws)
            before[name] = self._shown.get(name)
            self._shown[name] = shown_as
            redraw.append(name)
        rows = self._size_rows(result, redraw, before, grid)
        for name, values, sizes in zip(redraw, rows, key_sizes(result, redraw), strict=True):
            self._values[name] = values
            self.curves[name].setData(grid, values)
            key_times = result.shapes[name].curve.times
            marks = self.key_marks[name]
            if len(marks.data) == key_times.size:
                move_points(marks, key_times, sizes)  # same keys, moved (a drag, G, S, R): no restyling
            else:
                marks.setData(x=key_times, y=sizes, data=np.arange(key_times.size))
        # Fit the size axis now rather than while painting, and pass the new view to its
        # items (the labels re-place themselves): a change found during the paint would
        # repaint the plot a second time. During a gesture the axis only grows to keep
        # the sizes in view (no refit, no new ticks, per step); it is fitted when the
        # gesture ends (_refit).
        if self.document.in_gesture() and redraw:
            self._grow_to(view_box, rows, [self.key_marks[name].data["y"] for name in redraw])
        elif not self.document.in_gesture():
            view_box.enableAutoRange(axis="y", enable=True)
            view_box.updateAutoRange()
        view_box.updateMatrix()
        lo, hi = self.document.motion.frame_range()
        self.stretch_label.setPos(lo, 1.0)
        self.squash_label.setPos(lo, 1.0)
        if shown:
            if self.empty_note.toPlainText():
                self.empty_note.setText("")
        else:
            motion = self.document.motion
            no_rate = all(motion.settings_for(n).shape_rate <= 0.0 for n in motion.skeleton.names)
            self.empty_note.setText("shape rate 0: no stretch or squash" if no_rate
                                    else "select objects to see their sizes")
            self.empty_note.setPos((lo + hi) / 2.0, 1.25)

    def _size_rows(self, result: EmphasisResult, names: list[str], before: dict[str, object],
                   grid: np.ndarray) -> list[np.ndarray]:
        """The sizes of ``names`` on ``grid`` (size_samples' values). An object whose size keys
        changed only in part (a key drag) is evaluated only where its curve can have changed
        (:func:`~engine.model.curve_spans.changed_span`; the same values, bit for bit); the
        others all in one evaluation (one pass over their keys)."""
        rows: dict[str, np.ndarray] = {}
        for name in names:
            shown, drawn = before.get(name), self._values.get(name)
            if not (isinstance(shown, tuple) and drawn is not None and shown[1:] == self._shown[name][1:]):
                continue  # no earlier curve on this grid at this rate
            curve = result.shapes[name].curve
            span = changed_span(shown[0], curve)
            if span is None:
                rows[name] = drawn
                continue
            lo = int(np.searchsorted(grid, span[0], side="left"))
            hi = int(np.searchsorted(grid, span[1], side="right"))
            if hi - lo < grid.size // 2:
                values = drawn.copy()
                values[lo:hi] = np.maximum(curve.evaluate(grid[lo:hi], result.motion.interpolant), MIN_SIZE)
                rows[name] = values
        whole = [name for name in names if name not in rows]
        if whole:
            packed = PackedCurves.from_channels([result.shapes[n].curve for n in whole])
            evaluated = packed.evaluate(grid, result.motion.interpolant)
            np.maximum(evaluated, MIN_SIZE, out=evaluated)
            rows.update(zip(whole, evaluated, strict=True))
        return [rows[name] for name in names]

    @staticmethod
    def _grow_to(view_box: pg.ViewBox, rows: list[np.ndarray], marks: list[np.ndarray]) -> None:
        """Mid-gesture: stop fitting the size axis; widen it only when ``rows`` or ``marks``
        (the changed sizes) leave the view."""
        values = np.concatenate([*rows, *marks])
        values = values[np.isfinite(values)]
        if values.size == 0:
            return
        (lo, hi) = view_box.viewRange()[1]
        low, high = float(values.min()), float(values.max())
        if low < lo or high > hi:
            view_box.setYRange(min(lo, low), max(hi, high))

    def _refit(self) -> None:
        """A gesture ended: fit the size axis to the sizes again."""
        view_box = self.plot.getPlotItem().getViewBox()
        if view_box.state["autoRange"][1] is False:
            view_box.enableAutoRange(axis="y", enable=True)
            view_box.updateAutoRange()
            view_box.updateMatrix()

    def key_tooltip(self, name: str, index: int) -> str:
        """Equation 7 with its numbers for size key ``index`` of object ``name`` (on hover)."""
        result = self.document.result()
        return shape_key_explanation(result, result.shapes[name].keys[int(index)])

