"""The curve editor's input items: key handles, the view box and the time ruler.

They turn pyqtgraph mouse events into signals and never call into their owner (as
pyqtgraph's ``TargetItem`` does with ``sigPositionChanged`` /
``sigPositionChangeFinished``); :class:`app.studio.curves.curve_editor.CurveEditor` maps the
signals onto the rules of :mod:`engine.edits`.
"""

from __future__ import annotations

from typing import Any

import pyqtgraph as pg
from PySide6.QtCore import QPointF, QRectF, Qt, Signal

from app.studio.curves.pg_scatter import CachedBoundsScatter, points_at
from engine.method.explain import number

KeyRef = tuple[tuple[str, str], int]

#: Selection modes of a box drag by modifier: none replaces, Shift adds, Ctrl removes.
SHIFT, CTRL = Qt.KeyboardModifier.ShiftModifier, Qt.KeyboardModifier.ControlModifier


def box_mode(modifiers: Qt.KeyboardModifier) -> str:
    """The selection mode of a box drag or click with ``modifiers`` (``engine.edits.selection.combine``)."""
    if modifiers & CTRL:
        return "remove"
    if modifiers & SHIFT:
        return "add"
    return "replace"


class KeyHandles(CachedBoundsScatter):
    """The keys of every shown channel as handles (one item for all channels: each point's
    ``data`` is its ``(channel_key, key_index)``).

    Signals
    -------
    key_clicked(ref, modifiers)
        A left click on a key.
    drag_started(ref)
        A left drag began on a key (the item then owns the drag until it ends).
    drag_moved(dt, dv, free_time, lock_axis, screen_dx, screen_dy)
        The mouse moved: offset from the press in data and screen units, Ctrl and Shift.
    drag_finished()
        The button was released.
    drag_cancelled()
        A right click during the drag.
    menu_requested(ref, screen_pos)
        A right click on a key (not during a drag): its menu, at ``screen_pos`` (a QPoint).
    """

    key_clicked = Signal(object, object)
    drag_started = Signal(object)
    drag_moved = Signal(float, float, bool, bool, float, float)
    drag_finished = Signal()
    drag_cancelled = Signal()
    menu_requested = Signal(object, object)

    def __init__(self) -> None:
        super().__init__(size=11, hoverable=True, tip=self._tip, pxMode=True)
        self.setZValue(35)  # above the playhead (30): it never steals a key drag
        self._dragging = False

    @staticmethod
    def _tip(x: float, y: float, data: KeyRef) -> str:
        (obj, axis), index = data
        return (f"{obj}.{axis} key {index}: frame {number(x)}, {number(y)}°\n"
                "(drag; Ctrl: free time; Shift: one axis)")

    def ref_at(self, pos: QPointF) -> KeyRef | None:
        """The key under ``pos`` (item coordinates), the topmost one when several are."""
        if not len(self.data):
            return None
        hits = points_at(self, pos)
        if not hits.size:
            return None
        key, index = self.data["data"][hits[-1]]
        return key, int(index)

    def hoverEvent(self, ev: Any) -> None:  # noqa: N802 (pyqtgraph override)
        if self._dragging:
            return  # no tooltip hit tests mid-drag (pyqtgraph sends a hover with every move)
        super().hoverEvent(ev)

    def mouseClickEvent(self, ev: Any) -> None:  # noqa: N802 (Qt override)
        if self._dragging and ev.button() == Qt.MouseButton.RightButton:
            ev.accept()
            self._dragging = False
            self.drag_cancelled.emit()
            return
        if ev.button() == Qt.MouseButton.RightButton:
            right = self.ref_at(ev.pos())
            if right is None:
                ev.ignore()
                return
            ev.accept()
            self.menu_requested.emit(right, ev.screenPos().toPoint())
            return
        ref = self.ref_at(ev.pos()) if ev.button() == Qt.MouseButton.LeftButton else None
        if ref is None:
            ev.ignore()
            return
        ev.accept()
        self.key_clicked.emit(ref, ev.modifiers())

    def mouseDragEvent(self, ev: Any) -> None:  # noqa: N802 (Qt override)
        if ev.isStart():
            ref = self.ref_at(ev.buttonDownPos()) if ev.button() == Qt.MouseButton.LeftButton else None
            if ref is None:
                ev.ignore()
                return
            self._dragging = True
            self.drag_started.emit(ref)
        if not self._dragging:
            ev.ignore()
            return
        ev.accept()
        delta = ev.pos() - ev.buttonDownPos()
        screen = ev.scenePos() - ev.buttonDownScenePos()
        mods = ev.modifiers()
        self.drag_moved.emit(float(delta.x()), float(delta.y()), bool(mods & CTRL), bool(mods & SHIFT),
                             float(screen.x()), float(screen.y()))
        if ev.isFinish():
            self._dragging = False
            self.drag_finished.emit()


class EditorViewBox(pg.ViewBox):
    """The plot's view box: left-drag on empty space box-selects (Shift adds, Ctrl
    removes), middle-drag pans, right-drag zooms, the wheel zooms (Ctrl: time only,
    Shift: value only).

    Signals
    -------
    box_selected(rect, mode)
        A box drag ended: the box in view coordinates and :func:`box_mode`'s mode.
    background_clicked(modifiers)
        A left click on empty space.
    double_clicked(view_pos, scene_pos, ctrl)
        A left double-click on empty space (or a curve).
    """

    box_selected = Signal(QRectF, str)
    background_clicked = Signal(object)
    double_clicked = Signal(QPointF, QPointF, bool)

    def mouseDragEvent(self, ev: Any, axis: int | None = None) -> None:  # noqa: N802 (Qt override)
        if ev.button() == Qt.MouseButton.LeftButton and axis is None:
            ev.accept()
            self.updateScaleBox(ev.buttonDownPos(), ev.pos())
            if ev.isFinish():
                self.rbScaleBox.hide()
                rect = QRectF(ev.buttonDownPos(), ev.pos()).normalized()
                self.box_selected.emit(self.childGroup.mapRectFromParent(rect), box_mode(ev.modifiers()))
            return
        super().mouseDragEvent(ev, axis)  # middle: pan; right: zoom

    def mouseClickEvent(self, ev: Any) -> None:  # noqa: N802 (Qt override)
        if ev.button() == Qt.MouseButton.LeftButton:
            ev.accept()
            if ev.double():
                self.double_clicked.emit(self.mapSceneToView(ev.scenePos()), QPointF(ev.scenePos()),
                                         bool(ev.modifiers() & CTRL))
            else:
                self.background_clicked.emit(ev.modifiers())
            return
        super().mouseClickEvent(ev)

    def wheelEvent(self, ev: Any, axis: int | None = None) -> None:  # noqa: N802 (Qt override)
        mods = ev.modifiers()
        if axis is None and mods & CTRL:
            axis = 0
        elif axis is None and mods & SHIFT:
            axis = 1
        super().wheelEvent(ev, axis)


class TimeRuler(pg.AxisItem):
    """The time axis under the curves; a left click or drag on it scrubs.

    Signals
    -------
    scrubbed(frame)
        The frame under the mouse (not rounded), on the press and on every move.
    """

    scrubbed = Signal(float)

    def __init__(self) -> None:
        super().__init__("bottom")

    def _frame_at(self, ev: Any) -> float | None:
        view = self.linkedView()
        if view is None:
            return None
        return float(view.mapSceneToView(ev.scenePos()).x())

    def mouseClickEvent(self, ev: Any) -> None:  # noqa: N802 (Qt override)
        frame = self._frame_at(ev) if ev.button() == Qt.MouseButton.LeftButton else None
        if frame is None:
            super().mouseClickEvent(ev)
            return
        ev.accept()
        self.scrubbed.emit(frame)

    def mouseDragEvent(self, ev: Any) -> None:  # noqa: N802 (Qt override)
        frame = self._frame_at(ev) if ev.button() == Qt.MouseButton.LeftButton else None
        if frame is None:
            super().mouseDragEvent(ev)
            return
        ev.accept()
        self.scrubbed.emit(frame)
