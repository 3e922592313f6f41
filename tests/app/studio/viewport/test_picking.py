"""Clicking a bone in the viewport selects its object (issue 26), with real mouse events."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QPointF, Qt
from PySide6.QtWidgets import QApplication

from engine.edits.picking import project, segment_distances
from tests.app.ui_events import drag, mouse_press, mouse_release

SHIFT = Qt.KeyboardModifier.ShiftModifier


def _clear_point(viewport, panel_index: int) -> tuple[str, QPointF, tuple[int, int]]:  # type: ignore[no-untyped-def]
    """An object whose bone's middle, in panel ``panel_index``, is far from every other bone:
    its name, the widget point and the device pixel."""
    panels, bones = viewport.picker.panels()
    panel, (joints, far_ends) = panels[panel_index], bones[panel_index]
    a, _w, _f = project(panel, joints)
    b, _w, _f = project(panel, far_ends)
    names = viewport.document.motion.skeleton.names
    ratio = viewport.gl_window.devicePixelRatio()
    for i, name in enumerate(names):
        if np.linalg.norm(b[i] - a[i]) < 20.0:
            continue
        middle = (a[i] + b[i]) / 2.0
        distance, _t = segment_distances(tuple(middle), np.delete(a, i, 0), np.delete(b, i, 0))
        if distance.min() > 25.0:
            return name, QPointF(middle[0] / ratio, middle[1] / ratio), (int(middle[0]), int(middle[1]))
    raise AssertionError("no bone stands clear")


def _click(viewport, pos: QPointF, modifiers=Qt.KeyboardModifier.NoModifier) -> None:  # type: ignore[no-untyped-def]
    mouse_press(viewport, pos, modifiers=modifiers)
    mouse_release(viewport, pos, modifiers=modifiers)
    QApplication.processEvents()


def test_clicking_a_bone_selects_its_object_in_either_figure(window, viewport) -> None:  # type: ignore[no-untyped-def]
    name, pos, pixel = _clear_point(viewport, 0)
    # The pick's projection is the drawing's: the figure is drawn at that pixel.
    pixels = viewport.grab_pixels()
    background = pixels[3, pixels.shape[1] // 4]
    assert not np.array_equal(pixels[pixel[1], pixel[0]], background)
    _click(viewport, pos)
    assert window.document.selected == (name,)
    assert window.tree.items[name].isSelected()
    assert all(key[0] == name for key in window.curve_editor.shown_channels())
    other, pos2, _pixel = _clear_point(viewport, 1)
    window.document.set_selection([])
    _click(viewport, pos2)
    assert window.document.selected == (other,)
    assert window.document.undo_stack.count() == 0


def test_shift_click_extends_and_a_drag_or_empty_click_does_not_pick(window, viewport) -> None:  # type: ignore[no-untyped-def]
    name, pos, _pixel = _clear_point(viewport, 0)
    window.document.set_selection(["head"] if name != "head" else ["waist"])
    first = window.document.selected
    _click(viewport, pos, SHIFT)
    assert set(window.document.selected) == {*first, name}
    _click(viewport, pos, SHIFT)  # again: taken out
    assert window.document.selected == first
    _click(viewport, QPointF(3.0, 3.0))  # the top-left corner: nothing there
    assert window.document.selected == first
    camera = viewport.camera()
    drag(viewport, pos, QPointF(pos.x() + 60.0, pos.y()))  # an orbit, not a pick
    assert window.document.selected == first and viewport.camera() != camera
