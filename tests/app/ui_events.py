"""Synthesised mouse events sent to widgets the way Qt delivers them (as pyqtgraph's own
ui tests do), and conversions between plot data and viewport pixels."""

from __future__ import annotations

import pyqtgraph as pg
from PySide6.QtCore import QEvent, QPoint, QPointF, Qt
from PySide6.QtWidgets import QApplication, QWidget


def _send(widget: QWidget, kind: QEvent.Type, pos: QPointF, button: Qt.MouseButton,
          buttons: Qt.MouseButton, modifiers: Qt.KeyboardModifier) -> None:
    from PySide6.QtGui import QMouseEvent

    global_pos = QPointF(widget.mapToGlobal(pos.toPoint()))
    event = QMouseEvent(kind, pos, global_pos, button, buttons, modifiers)
    QApplication.sendEvent(widget, event)


def mouse_press(widget: QWidget, pos: QPointF, button: Qt.MouseButton = Qt.MouseButton.LeftButton,
                modifiers: Qt.KeyboardModifier = Qt.KeyboardModifier.NoModifier) -> None:
    _send(widget, QEvent.Type.MouseButtonPress, pos, button, button, modifiers)


def mouse_move(widget: QWidget, pos: QPointF, buttons: Qt.MouseButton = Qt.MouseButton.LeftButton,
               modifiers: Qt.KeyboardModifier = Qt.KeyboardModifier.NoModifier) -> None:
    _send(widget, QEvent.Type.MouseMove, pos, Qt.MouseButton.NoButton, buttons, modifiers)


def mouse_release(widget: QWidget, pos: QPointF, button: Qt.MouseButton = Qt.MouseButton.LeftButton,
                  modifiers: Qt.KeyboardModifier = Qt.KeyboardModifier.NoModifier) -> None:
    _send(widget, QEvent.Type.MouseButtonRelease, pos, button, Qt.MouseButton.NoButton, modifiers)


def mouse_double_click(widget: QWidget, pos: QPointF,
                       modifiers: Qt.KeyboardModifier = Qt.KeyboardModifier.NoModifier) -> None:
    left = Qt.MouseButton.LeftButton
    mouse_press(widget, pos, left, modifiers)
    mouse_release(widget, pos, left, modifiers)
    _send(widget, QEvent.Type.MouseButtonDblClick, pos, left, left, modifiers)
    mouse_release(widget, pos, left, modifiers)


def drag(widget: QWidget, start: QPointF, end: QPointF, steps: int = 8,
         modifiers: Qt.KeyboardModifier = Qt.KeyboardModifier.NoModifier,
         during=None) -> None:  # type: ignore[no-untyped-def]
    """Press at ``start``, move in ``steps`` to ``end``, release; ``during()`` runs before the release."""
    mouse_press(widget, start, modifiers=modifiers)
    for i in range(1, steps + 1):
        f = i / steps
        here = QPointF(start.x() + (end.x() - start.x()) * f, start.y() + (end.y() - start.y()) * f)
        mouse_move(widget, here, modifiers=modifiers)
    if during is not None:
        during()
    mouse_release(widget, end, modifiers=modifiers)


def key_pixel(window, index: int, key: tuple[str, str] = ("waist", "x")) -> QPointF:  # type: ignore[no-untyped-def]
    """The curve editor's pixel showing key ``index`` of channel ``key`` of the window's motion."""
    channel = window.document.motion.rotations[key]
    return plot_pixel(window.curve_editor.plot, float(channel.times[index]), float(channel.values[index]))


def plot_pixel(plot: pg.PlotWidget, x: float, y: float) -> QPointF:
    """The whole pixel of the plot's viewport showing data point ``(x, y)``."""
    scene = plot.getViewBox().mapViewToScene(QPointF(x, y))
    point: QPoint = plot.mapFromScene(scene)
    return QPointF(point)


def pixel_to_data(plot: pg.PlotWidget, pixel: QPointF) -> tuple[float, float]:
    """The data coordinates under a viewport pixel (inverse of :func:`plot_pixel`)."""
    scene = plot.mapToScene(pixel.toPoint())
    view = plot.getViewBox().mapSceneToView(scene)
    return float(view.x()), float(view.y())
