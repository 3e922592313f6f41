"""The size plot under the curve editor: shape emphasis (equation 7) of the shown objects.

Above the dashed line at 1 the object is stretched, below it squashed. Size keys
carry a hover tooltip with equation 7 and its numbers (:mod:`engine.method.explain`).
Its time axis is linked to the curve editor's, and it shows the same playhead.
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QVBoxLayout, QWidget

from app.studio.curves.curve_editor import sample_grid
from app.studio.curves.pg_scatter import CachedBoundsScatter, move_points
from app.studio.curves.playhead_line import PlayheadLine
from app.studio.curves.size_curves import CurveRow, MarkRows, SizeCurves, mark_layout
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
        # Every shown object's size curve in one item and its size keys in one scatter
        # (app.studio.curves.size_curves): a shape-rate step changes them all.
        self.size_curves = SizeCurves()
        self.plot.addItem(self.size_curves)
        self.marks = CachedBoundsScatter(size=8, hoverable=True,
                                         tip=lambda x, y, data: self.key_tooltip(data[0], data[1]))
        self.plot.addItem(self.marks)
        self._mark_spans: dict[str, tuple[int, int]] = {}  # each object's points of the scatter
        #: Each shown object's curve and size keys as drawn (``getData()``, ``.data``).
        self.curves: dict[str, CurveRow] = {}
        self._shown: dict[str, tuple[object, ...]] = {}
        self._values: dict[str, np.ndarray] = {}  # each shown object's sizes on the grid, as drawn
        self.key_marks: dict[str, MarkRows] = {}
        self._drawn_motion: Motion | None = None  # the motion refresh() last drew (Document.change_from)
        self._grid: np.ndarray | None = None  # the time grid the curves are drawn on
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
                del self.curves[name]
                self._shown.pop(name, None)
                self._values.pop(name, None)
        if list(self.curves) != shown:
            # Thin lines beyond two curves: wide polylines are slow to paint.
            width = 2.0 if len(shown) <= 2 else 1.0
            colours = [OBJECT_COLOURS[i % len(OBJECT_COLOURS)] for i in range(len(shown))]
            self.size_curves.set_curves(shown, [pg.mkPen(c, width=width) for c in colours])
            self.curves = {name: CurveRow(self.size_curves, name) for name in shown}
        grid = sample_grid(*self.document.motion.frame_range())
        if self._grid is None or self._grid.shape != grid.shape or not np.array_equal(self._grid, grid):
            self._grid = grid
            self.size_curves.set_grid(grid)
        grid = self._grid
        # The objects whose sizes the document's record of the edit says it left alone.
        change = self.document.change_from(self._drawn_motion)
        self._drawn_motion = self.document.motion
        untouched = frozenset() if change is None else change.unshaped_objects()
        redraw: list[str] = []
        before: dict[str, object] = {}
        for name in shown:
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
        marks = key_sizes(result, redraw)
        self._values.update(zip(redraw, rows, strict=True))
        self.size_curves.set_values(dict(zip(redraw, rows, strict=True)))
        self._show_marks(result, shown, dict(zip(redraw, marks, strict=True)))
        # Fit the size axis now rather than while painting, and pass the new view to its
        # items (the labels re-place themselves): a change found during the paint would
        # repaint the plot a second time. During a gesture the axis only grows to keep
        # the sizes in view (no refit, no new ticks, per step); it is fitted when the
        # gesture ends (_refit).
        if self.document.in_gesture() and redraw:
            self._grow_to(view_box, rows, marks)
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

    def _show_marks(self, result: EmphasisResult, shown: list[str], sizes: dict[str, np.ndarray]) -> None:
        """The size keys of ``shown`` in the one scatter, given the new ``sizes`` of those that
        changed: moved in place while every shown object keeps its key count and place (a
        shape-rate step, a key drag, G, S, R: no restyling), else laid out again."""
        counts = [(name, result.shapes[name].curve.times.size) for name in shown]
        layout = mark_layout(counts)
        if layout == self._mark_spans and len(self.marks.data) == sum(c for _n, c in counts):
            if not sizes:
                return
            x, y = self.marks.data["x"].copy(), self.marks.data["y"].copy()
            for name, row in sizes.items():
                start, stop = layout[name]
                x[start:stop] = result.shapes[name].curve.times
                y[start:stop] = row
            move_points(self.marks, x, y)
            return
        for name in shown:
            if name not in sizes:  # laid out again: every object's keys as drawn now
                sizes[name] = key_sizes(result, [name])[0]
        self._mark_spans = layout
        self.key_marks = {name: MarkRows(self.marks, span) for name, span in layout.items()}
        if not shown:
            self.marks.setData(x=np.zeros(0), y=np.zeros(0))
            return
        brushes = [pg.mkBrush(*OBJECT_COLOURS[i % len(OBJECT_COLOURS)]) for i in range(len(shown))]
        data = np.empty(sum(c for _n, c in counts), dtype=object)
        data[:] = [(name, i) for name, count in counts for i in range(count)]
        self.marks.setData(x=np.concatenate([result.shapes[n].curve.times for n in shown]),
                           y=np.concatenate([sizes[n] for n in shown]),
                           brush=[brushes[j] for j, (_n, count) in enumerate(counts) for _ in range(count)],
                           data=data)

    def _size_rows(self, result: EmphasisResult, names: list[str], before: dict[str, object],
                   grid: np.ndarray) -> list[np.ndarray]:
        """The sizes of ``names`` on ``grid`` (size_samples' values). An object whose size keys
        changed only in part (a key drag) is evaluated only where its curve can have changed
        (:func:`~engine.model.curve_spans.changed_span`; the same values, bit for bit); the
        others all in one evaluation (one pass over their keys)."""
        rows: dict[str, np.ndarray] = {}
        parts: list[tuple[str, int, int]] = []  # (object, lo, hi): only grid[lo:hi] may differ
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
                parts.append((name, lo, hi))
        if parts:
            # Every changed part in one evaluation over the grid times they span (pointwise: the
            # same values as each part alone).
            first, last = min(lo for _n, lo, _hi in parts), max(hi for _n, _lo, hi in parts)
            packed = PackedCurves.from_channels([result.shapes[n].curve for n, _lo, _hi in parts])
            evaluated = (packed.evaluate(grid[first:last], result.motion.interpolant) if last > first
                         else np.zeros((len(parts), 0)))
            for (name, lo, hi), part in zip(parts, evaluated, strict=True):
                values = self._values[name].copy()
                values[lo:hi] = np.maximum(part[lo - first:hi - first], MIN_SIZE)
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

