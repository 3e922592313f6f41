"""The window's layout at a projector's, the default and a full-HD size (issue 25, deliver 1):
the curves keep their share through Channels and lesson mode, every dock keeps its minimum,
Reset layout restores the first layout exactly, and no text is elided."""

from __future__ import annotations

from pathlib import Path

import pytest
from PySide6.QtCore import QPointF, Qt
from PySide6.QtWidgets import (
    QAbstractButton,
    QAbstractSpinBox,
    QApplication,
    QComboBox,
    QLabel,
    QWidget,
)

from app.studio.layout import curves_share
from app.studio.main_window import MIN_SAVED_DOCK
from tests.app.ui_events import drag, mouse_press, mouse_release

pytestmark = [pytest.mark.gui]

SIZES = ((1280, 720), (1500, 950), (1920, 1080))


def _settle(window, qtbot) -> None:  # type: ignore[no-untyped-def]
    for _ in range(5):
        QApplication.processEvents()
    qtbot.wait(50)
    QApplication.processEvents()


def _geometries(window) -> dict[str, tuple[int, int, int, int]]:  # type: ignore[no-untyped-def]
    widgets = {"tree": window.tree_dock, "emphasis": window.panel_dock, "curves": window.curves_dock,
               "viewport": window.viewport, "plot": window.curve_editor.plot, "sizes": window.size_plot,
               "transport": window.transport}
    return {name: w.geometry().getRect() for name, w in widgets.items() if w.isVisible()}


def _plot_keeps_its_share(window) -> None:  # type: ignore[no-untyped-def]
    height = window.height()
    assert window.curve_editor.plot.height() >= round(curves_share(height) * height) - 1


def _docks_keep_their_minimum(window) -> None:  # type: ignore[no-untyped-def]
    for dock in (window.tree_dock, window.panel_dock, window.curves_dock):
        assert dock.isVisible()
        hint = dock.minimumSizeHint()
        assert dock.width() >= max(hint.width(), MIN_SAVED_DOCK), dock.objectName()
        assert dock.height() >= max(hint.height(), MIN_SAVED_DOCK), dock.objectName()
    assert window.viewport.width() >= MIN_SAVED_DOCK and window.viewport.height() >= MIN_SAVED_DOCK


def _elided(widget: QWidget) -> list[str]:
    """Text of the shown labels, buttons, combo and spin boxes under ``widget`` narrower than it needs."""
    found = []
    for child in widget.findChildren(QWidget):
        if not child.isVisibleTo(widget) or child.width() == 0:
            continue
        if isinstance(child, QLabel) and child.wordWrap():
            # A wrapped label must be tall enough for its wrapped lines.
            if child.height() < child.heightForWidth(child.width()):
                found.append(child.text())
        elif isinstance(child, (QLabel, QAbstractButton, QComboBox, QAbstractSpinBox)):
            if child.width() < child.sizeHint().width():
                text = child.text() if hasattr(child, "text") else child.objectName()
                found.append(f"{type(child).__name__} {text!r} {child.width()} < {child.sizeHint().width()}")
    return found


def _nothing_elided(window) -> None:  # type: ignore[no-untyped-def]
    assert _elided(window.emphasis_panel) == []
    tree = window.tree
    for column in range(tree.columnCount()):
        assert tree.header().sectionSize(column) >= tree.sizeHintForColumn(column), column
    label = window.status_label
    assert label.isVisible() and label.width() >= label.sizeHint().width()


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_the_curves_keep_their_share_and_reset_layout_restores_the_first_layout(  # type: ignore[no-untyped-def]
        make_window, qtbot, cmu_bvh: Path, size: tuple[int, int]) -> None:
    window = make_window()
    assert window.open_path(cmu_bvh, wait=True)
    window.reset_layout()
    _settle(window, qtbot)
    first = _geometries(window)  # the default layout (1500x950)
    assert window.size().toTuple() == (1500, 950)
    window.resize(*size)
    _settle(window, qtbot)
    _plot_keeps_its_share(window)
    _docks_keep_their_minimum(window)
    _nothing_elided(window)
    # The steps: a capture open, Channels pressed, lesson mode on and off.
    window.document.set_selection(["LeftUpLeg"])
    button = window.curve_editor.inspector.channels_button
    centre = button.rect().center().toPointF()
    mouse_press(button, centre)
    mouse_release(button, centre)
    assert window.curve_editor.channel_list.isVisible()
    _settle(window, qtbot)
    _plot_keeps_its_share(window)
    _docks_keep_their_minimum(window)
    qtbot.keyClick(window, Qt.Key.Key_F9)
    assert window.lesson_mode.on
    _settle(window, qtbot)
    qtbot.keyClick(window, Qt.Key.Key_F9)
    assert not window.lesson_mode.on
    _settle(window, qtbot)
    assert window.size().toTuple() == size
    _plot_keeps_its_share(window)
    _docks_keep_their_minimum(window)
    _nothing_elided(window)
    # A dock dropped in the curves' area is tabbed with them, not stacked over them.
    window.addDockWidget(Qt.DockWidgetArea.BottomDockWidgetArea, window.panel_dock)
    _settle(window, qtbot)
    assert window.panel_dock in window.tabifiedDockWidgets(window.curves_dock)
    _plot_keeps_its_share(window)
    window.reset_layout_action.trigger()
    _settle(window, qtbot)
    assert not window.curve_editor.channel_list.isVisible()
    assert _geometries(window) == first


def test_the_splitter_never_collapses_the_curves(make_window, qtbot) -> None:  # type: ignore[no-untyped-def]
    window = make_window()
    window.resize(1500, 950)
    _settle(window, qtbot)
    handle = window.curves_splitter.handle(1)
    start = handle.rect().center().toPointF()
    drag(handle, start, QPointF(start.x(), start.y() - 600))  # the handle dragged to the top
    _settle(window, qtbot)
    _plot_keeps_its_share(window)
