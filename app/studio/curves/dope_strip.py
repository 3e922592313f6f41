"""The dope-sheet strip under the curves (issue 26): one tick per key frame of the shown channels.

Its time axis is the curve editor's (linked); selected ticks (a selected key at that frame)
are yellow. A click on a tick selects every shown key of that frame (Shift adds them, Ctrl
removes them); a click on empty strip clears the selection. Dragging a tick moves the
selected keys in time together (the tick's keys are selected first when none of them is),
whole frames, never past a neighbour: one undo step (the curve editor's own key drag, in
time only, so the curves follow as fast as when a key is dragged). P with the strip focused
(Blender's timeline key), or Ctrl+P with no key selected, makes the next drag on the strip
(or box in the curves) the preview range. Middle-drag and the wheel pan and zoom time as in
the curves.

The rules are :mod:`engine.edits.dope_sheet`; this module maps the mouse onto them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QEvent, QObject, Qt, Signal
from PySide6.QtGui import QKeyEvent
from PySide6.QtWidgets import QVBoxLayout, QWidget

from app.studio.curves.pg_scatter import CachedBoundsScatter, replace_points
from app.studio.curves.playhead_line import PlayheadLine
from engine.edits import selection as sel
from engine.edits.dope_sheet import Ticks, grabbed_key, keys_at, tick_near, ticks
from engine.incremental.change import MotionChange
from engine.model.motion import Motion

if TYPE_CHECKING:
    from app.studio.curves.curve_editor import CurveEditor

#: The strip's height in pixels.
STRIP_PIXELS = 18
#: A click within this many pixels of a tick hits it.
TICK_PIXELS = 6.0
TICK_BRUSH = pg.mkBrush(200, 200, 210)
SELECTED_TICK_BRUSH = pg.mkBrush(255, 220, 40)


class _Ticks(CachedBoundsScatter):
    """The tick marks; clicks on them go to the view box (a scatter item takes them)."""

    def mouseClickEvent(self, ev: Any) -> None:  # noqa: N802 (pyqtgraph override)
        ev.ignore()


class StripViewBox(pg.ViewBox):
    """The strip's view box: left clicks and drags become signals (frames in view
    coordinates); middle-drag pans and the wheel zooms time (pyqtgraph's own).

    Signals
    -------
    clicked(frame, modifiers)
    drag_started(frame, modifiers)
    drag_moved(frame)
    drag_finished()
    """

    clicked = Signal(float, object)
    drag_started = Signal(float, object)
    drag_moved = Signal(float)
    drag_finished = Signal()

    def __init__(self) -> None:
        super().__init__(enableMenu=False)
        self.setMouseEnabled(x=True, y=False)

    def mouseClickEvent(self, ev: Any) -> None:  # noqa: N802 (pyqtgraph override)
        if ev.button() != Qt.MouseButton.LeftButton:
            super().mouseClickEvent(ev)
            return
        ev.accept()
        self.clicked.emit(float(self.mapSceneToView(ev.scenePos()).x()), ev.modifiers())

    def mouseDragEvent(self, ev: Any, axis: int | None = None) -> None:  # noqa: N802 (pyqtgraph override)
        if ev.button() != Qt.MouseButton.LeftButton:
            super().mouseDragEvent(ev, axis)
            return
        ev.accept()
        if ev.isStart():
            self.drag_started.emit(float(self.mapSceneToView(ev.buttonDownScenePos()).x()), ev.modifiers())
        self.drag_moved.emit(float(self.mapSceneToView(ev.scenePos()).x()))
        if ev.isFinish():
            self.drag_finished.emit()


class DopeStrip(QWidget):
    """The strip (see the module docstring); ``ticks`` is what it shows."""

    def __init__(self, editor: CurveEditor, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.editor = editor
        self.document = editor.document
        self.view_box = StripViewBox()
        self.plot = pg.PlotWidget(viewBox=self.view_box, background=(30, 30, 36))
        self.plot.setObjectName("dope_strip")
        self.plot.hideButtons()
        self.plot.getAxis("bottom").hide()
        left = self.plot.getAxis("left")
        left.setTicks([[(0.0, "keys")], []])
        self.plot.setYRange(-1.0, 1.0, padding=0)
        self.plot.getPlotItem().layout.setContentsMargins(0, 0, 0, 0)
        self.plot.setXLink(editor.plot)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.plot)
        self.setFixedHeight(STRIP_PIXELS)
        self.marks = _Ticks(size=10, symbol="d", pen=pg.mkPen(20, 20, 24), pxMode=True)
        self.plot.addItem(self.marks)
        self.playhead_line = PlayheadLine(self.plot, editor.playhead, movable=False)
        self.ticks = Ticks(np.zeros(0), np.zeros(0, dtype=bool), np.zeros(0, dtype=np.int64))
        self._drawn_selected = np.zeros(0, dtype=bool)  # per drawn tick, whether it has the selected style
        self._grouping: tuple[sel.Selection, dict[tuple[str, str], list[int]]] | None = None
        self._shown: list[tuple[str, str]] = []  # the channels the ticks were last computed for
        self._dragging = False  # a tick drag is moving keys (through the editor's key drag)
        self._ranging = False  # this drag sets the preview range (P, Ctrl+P)
        self._last_frame = 0.0
        self.plot.setFocusPolicy(Qt.FocusPolicy.StrongFocus)
        self.plot.installEventFilter(self)
        self._press_frame = 0.0
        self.view_box.clicked.connect(self._on_click)
        self.view_box.drag_started.connect(self._on_drag_start)
        self.view_box.drag_moved.connect(self._on_drag_move)
        self.view_box.drag_finished.connect(self._on_drag_end)
        self._drawn: Motion | None = None  # the motion the ticks were last computed from
        self.document.changed.connect(self._on_changed)
        self.document.selection_changed.connect(self.refresh)
        editor.keys_selected.connect(self.refresh)
        editor.view_box.sigResized.connect(lambda *_args: self._align())
        editor.view_box.sigRangeChanged.connect(lambda *_args: self._align())
        self.refresh()

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:  # noqa: N802 (Qt override)
        """P on the strip: the next drag (here or in the curves) sets the preview range."""
        if (watched is self.plot and event.type() == QEvent.Type.KeyPress and isinstance(event, QKeyEvent)
                and event.key() == Qt.Key.Key_P and event.modifiers() == Qt.KeyboardModifier.NoModifier):
            self.editor.navigation.ask_for_box()
            return True
        return super().eventFilter(watched, event)

    def _align(self) -> None:
        """The strip's left axis as wide as the curve editor's, so the frames line up."""
        width = int(self.editor.plot.getAxis("left").width())
        axis = self.plot.getAxis("left")
        if int(axis.width()) != width:
            axis.setWidth(width)

    def _on_changed(self) -> None:
        """An edit: the ticks again unless its MotionChange leaves every rotation channel alone
        (a rate slider, a setting: the same keys, so the same ticks) or every shown channel's
        key times (a key moved in value)."""
        change = self.document.change_from(self._drawn)
        if change is not None and (not change.edited or self._same_times(change)):
            self._drawn = self.document.motion
            return
        self.refresh()

    def _same_times(self, change: MotionChange) -> bool:
        """Whether the ticks drawn still hold after ``change`` (an edit of the motion they were
        drawn from): the same shown channels and selection, and every edited shown channel's
        key times as they were."""
        before, after = change.before, self.document.motion
        if before is None or self._grouping is None or self._grouping[0] is not self.editor.selected_keys:
            return False
        shown = self.editor.shown_channels()
        if shown != self._shown:
            return False
        chosen = set(shown)
        return all(key in before.rotations and key in after.rotations
                   and np.array_equal(before.rotations[key].times, after.rotations[key].times)
                   for key in change.edited_keys() if key in chosen)

    def refresh(self) -> None:
        """Show the ticks of the curve editor's shown channels and its key selection."""
        self._align()
        self._drawn = self.document.motion
        selected = self.editor.selected_keys
        if self._grouping is None or self._grouping[0] is not selected:
            # Grouped once per selection (a new frozenset whenever it changes; a drag keeps it).
            self._grouping = (selected, sel.by_channel(selected))
        self._shown = self.editor.shown_channels()
        now = ticks(self.document.motion, self._shown, self._grouping[1])
        last = self.ticks
        if np.array_equal(now.times, last.times) and np.array_equal(now.selected, last.selected) \
                and len(self.marks.data) == now.times.size:
            self.ticks = now
            return  # a key moved in value, say: the same ticks (no repaint)
        self.ticks = now
        brushes = np.empty(now.times.size, dtype=object)
        brushes.fill(TICK_BRUSH)
        brushes[now.selected] = SELECTED_TICK_BRUSH
        y = np.zeros(now.times.size)
        if len(self.marks.data) and now.times.size:
            # Keys moved in time (a tick drag, G): the ticks are laid out again from drawn ticks
            # of the same style (pg_scatter.replace_points); setData restyles every tick.
            drawn = self._drawn_selected
            template = {flag: int(np.argmax(drawn == flag)) for flag in (False, True)
                        if (drawn == flag).any()}
            like = np.where(now.selected, template.get(True, -1), template.get(False, -1))
            symbols = np.empty(now.times.size, dtype=object)  # the item's default symbol, as setData
            replace_points(self.marks, now.times, y, like, None, symbols, brushes)
        else:
            self.marks.setData(x=now.times, y=y, brush=brushes)
        self._drawn_selected = now.selected.copy()

    def tick_at(self, frame: float) -> float | None:
        """The tick within :data:`TICK_PIXELS` of ``frame`` (view coordinates), or None."""
        pixel = float(self.view_box.viewPixelSize()[0])
        return tick_near(self.ticks.times, frame, TICK_PIXELS * max(pixel, 1e-9))

    def _select_frame(self, frame: float, modifiers: Qt.KeyboardModifier) -> None:
        editor = self.editor
        hits = keys_at(self.document.motion, editor.editable_channels(), frame)
        mode: sel.BoxMode = ("remove" if modifiers & Qt.KeyboardModifier.ControlModifier
                             else "add" if modifiers & Qt.KeyboardModifier.ShiftModifier else "replace")
        editor.set_key_selection(sel.combine(editor.selected_keys, hits, mode))

    def _on_click(self, frame: float, modifiers: Qt.KeyboardModifier) -> None:
        tick = self.tick_at(frame)
        if tick is None:
            if not modifiers & (Qt.KeyboardModifier.ShiftModifier | Qt.KeyboardModifier.ControlModifier):
                self.editor.set_key_selection(set())
            return
        self._select_frame(tick, modifiers)

    def _on_drag_start(self, frame: float, modifiers: Qt.KeyboardModifier) -> None:
        self._press_frame = frame
        if self.editor.navigation.boxing:  # P or Ctrl+P: this drag is the preview range
            self._ranging = True
            return
        tick = self.tick_at(frame)
        if tick is None:
            return
        editor = self.editor
        at_tick = keys_at(self.document.motion, editor.editable_channels(), tick)
        if not at_tick & editor.selected_keys:
            self._select_frame(tick, modifiers)
        if not editor.selected_keys:
            return
        # The curve editor's own key drag (engine.edits.drag, its live drawing), in time only.
        editor.begin_key_drag(grabbed_key(self.document.motion, editor.selected_keys, tick))
        self._dragging = editor.dragging()
        self._press_frame = frame

    def _on_drag_move(self, frame: float) -> None:
        self._last_frame = frame
        if self._dragging:
            self.editor.drag_keys_to(frame - self._press_frame, 0.0)

    def _on_drag_end(self) -> None:
        if self._ranging:
            self._ranging = False
            self.editor.navigation.set_range_between(self._press_frame, self._last_frame)
        if self._dragging:
            self._dragging = False
            self.editor.end_key_drag()


__all__ = ["DopeStrip", "StripViewBox"]
