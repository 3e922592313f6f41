"""A cyclic capture's curves beyond its frames, with real input events (app.studio.curves.
extrapolation_lines): Shift+E > Make Cyclic on every channel of a capture draws each shown
channel on to the view's edges, its values the engine's sampled figure there; a pan redraws
them; Ctrl+Z hides them again."""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QPoint, QPointF, Qt
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication, QMenu

from engine.method.emphasis import sample
from engine.model.skeleton import AXES
from tests.app.capture_motion import captured_jump
from tests.app.studio.curves.test_extrapolation_menu import _click
from tests.app.ui_events import mouse_move, mouse_press, mouse_release, plot_pixel


def test_make_cyclic_on_a_capture_draws_it_on_beyond_its_frames(window) -> None:  # type: ignore[no-untyped-def]
    pg.setConfigOption("mouseRateLimit", -1)
    document, editor = window.document, window.curve_editor
    document.replace(captured_jump(contacts=False), None, "captured")
    document.set_selection([])
    QApplication.processEvents()
    lines = editor.extrapolation_lines
    assert editor.items and set(editor.items) == set(document.motion.rotations)  # every channel shown
    assert not lines.originals.isVisible()
    before = document.motion
    editor.plot.setFocus()
    QTest.keyClick(editor.plot, Qt.Key.Key_E, Qt.KeyboardModifier.ShiftModifier)
    QApplication.processEvents()
    popup = QApplication.activePopupWidget()
    assert isinstance(popup, QMenu)
    _click(popup, "Make Cyclic")
    assert all(c.extrapolation == (2, 2) for c in document.motion.rotations.values())
    cap = document.motion.capture
    assert cap is not None
    f0, f1 = float(cap.frames[0]), float(cap.frames[-1])
    editor.view_box.setXRange(f0 - 30.0, f1 + 50.0, padding=0)
    QApplication.processEvents()
    assert lines.originals.isVisible() and lines.emphasised.isVisible()
    assert all(shade.isVisible() for shade in lines.shades)  # under the shade, as beyond keys
    assert lines.shades[1].getRegion()[0] == f1 and lines.shades[0].getRegion()[1] == f0
    frames = lines.frames()
    assert frames[0] <= f0 - 29.0 and frames[-1] >= f1 + 49.0
    assert not ((frames > f0) & (frames < f1)).any()
    figure = sample(document.result(), frames)
    names = document.motion.skeleton.names
    for key in list(editor.items)[:6]:
        j, a = names.index(key[0]), AXES.index(key[1])
        x, drawn = lines.originals.curve_data(key)
        np.testing.assert_array_equal(x, frames)
        np.testing.assert_allclose(drawn, figure.original[:, j, a], atol=1e-9)
        if key[0] != names[0]:
            np.testing.assert_allclose(lines.emphasised.curve_data(key)[1], figure.emphasised[:, j, a],
                                       atol=1e-9)
    # N (the normalized view, curves in -1..1 of its own) hides them; N again shows them.
    QTest.keyClick(editor.plot, Qt.Key.Key_N)
    QApplication.processEvents()
    assert editor.normalize.on and not lines.originals.isVisible()
    QTest.keyClick(editor.plot, Qt.Key.Key_N)
    QApplication.processEvents()
    assert not editor.normalize.on
    editor.view_box.setXRange(f0 - 30.0, f1 + 50.0, padding=0)
    QApplication.processEvents()
    assert lines.originals.isVisible()
    # A middle-button pan to the right shows more of the time before the capture: redrawn.
    start = editor.view_box.viewRange()[0][0]
    centre = editor.plot.viewport().rect().center()
    widget = editor.plot.viewport()
    QTest.mousePress(widget, Qt.MouseButton.MiddleButton, pos=centre)
    for dx in (20, 60, 120):
        QTest.mouseMove(widget, centre + QPoint(dx, 0))
    QTest.mouseRelease(widget, Qt.MouseButton.MiddleButton, pos=centre + QPoint(120, 0))
    QApplication.processEvents()
    assert editor.view_box.viewRange()[0][0] < start - 1.0
    assert lines.frames()[0] <= editor.view_box.viewRange()[0][0] + 0.5
    window.activateWindow()
    QTest.keyClick(editor.plot, Qt.Key.Key_Z, Qt.KeyboardModifier.ControlModifier)
    QApplication.processEvents()
    assert document.motion is before
    assert not lines.originals.isVisible() and not any(shade.isVisible() for shade in lines.shades)


def test_a_keyed_cycle_with_offset_is_drawn_as_the_engine_samples_it(editor_window) -> None:  # type: ignore[no-untyped-def]
    """The keyed case (the editor's own curves over the view): beyond the last key and before
    the first, the drawn unemphasised and emphasised curves are the engine's sampled figure."""
    window = editor_window
    document, editor = window.document, window.curve_editor
    waist = ("waist", "x")
    editor.set_key_selection({(waist, 1)})
    editor.plot.setFocus()
    QTest.keyClick(editor.plot, Qt.Key.Key_E, Qt.KeyboardModifier.ShiftModifier)
    QApplication.processEvents()
    popup = QApplication.activePopupWidget()
    assert isinstance(popup, QMenu)
    _click(popup, "Make Cyclic with Offset")
    assert document.motion.rotations[waist].extrapolation == (3, 3)
    editor.view_box.setXRange(-50.0, 90.0, padding=0)
    QApplication.processEvents()
    grid = editor.original_curves.curve_data(waist)[0]
    first, last = document.motion.frame_range()
    beyond = (grid < first) | (grid > last)
    assert grid[0] < -45.0 and grid[-1] > 85.0 and beyond.sum() > grid.size // 2
    figure = sample(document.result(), grid)
    j, a = document.motion.skeleton.names.index("waist"), AXES.index("x")
    np.testing.assert_allclose(editor.original_curves.curve_data(waist)[1][beyond],
                               figure.original[beyond, j, a], atol=1e-9)
    np.testing.assert_allclose(editor.emphasised_curves.curve_data(waist)[1][beyond],
                               figure.emphasised[beyond, j, a], atol=1e-9)
    assert not editor.extrapolation_lines.originals.isVisible()  # no capture: the editor's own curves


def test_a_key_drag_without_a_cyclic_capture_computes_nothing_beyond(  # type: ignore[no-untyped-def]
        editor_window, monkeypatch) -> None:
    """The lines' hook on every drag step: no capture, no engine call at all; a capture that
    repeats on no side, its cycle looked up (None) and no curve evaluated."""
    import app.studio.curves.extrapolation_lines as lines_module

    pg.setConfigOption("mouseRateLimit", -1)
    window = editor_window
    editor, document = window.curve_editor, window.document
    cycles: list[object] = []
    curves: list[object] = []
    real_cycle = lines_module.capture_cycle
    monkeypatch.setattr(lines_module, "capture_cycle", lambda m: (cycles.append(m), real_cycle(m))[1])
    monkeypatch.setattr(lines_module, "capture_cycle_curves", lambda *a, **k: curves.append(a))

    def drag_middle_key() -> None:
        key = next(iter(editor.items))
        channel = document.motion.rotations[key]
        middle = len(channel) // 2
        start = plot_pixel(editor.plot, float(channel.times[middle]), float(channel.values[middle]))
        viewport = editor.plot.viewport()
        steps = document.undo_stack.count()
        mouse_press(viewport, start)
        for dy in (8.0, 14.0, 20.0, 26.0):
            mouse_move(viewport, QPointF(start.x(), start.y() - dy))
        mouse_release(viewport, QPointF(start.x(), start.y() - 26.0))
        QApplication.processEvents()
        assert document.undo_stack.count() == steps + 1  # the drag happened

    drag_middle_key()
    assert cycles == [] and curves == []
    document.replace(captured_jump(contacts=False), None, "captured")
    document.set_selection(["chest"] if "chest" in document.motion.skeleton.names else [])
    QApplication.processEvents()
    cycles.clear()
    drag_middle_key()
    assert cycles and all(real_cycle(m) is None for m in cycles) and curves == []
