"""Normalize (N in the curves, View > Normalize curves): every shown curve in -1..1, the
editable items hidden while it is on, and back."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication

from app.studio.curves.normalize_view import normalized


def test_n_shows_every_curve_in_minus_one_to_one_and_back(window) -> None:  # type: ignore[no-untyped-def]
    window.document.set_selection(["waist", "upper_arm_r"])
    editor = window.curve_editor
    QApplication.processEvents()
    shown = editor.shown_channels()
    assert len(shown) >= 2
    before = editor.view_box.viewRange()[1]
    editor.plot.setFocus()
    QTest.keyClick(editor.plot, Qt.Key.Key_N)
    view = editor.normalize
    assert view.on and window.normalize_action.isChecked()
    assert not editor.emphasised_curves.isVisible() and not editor.key_handles.isVisible()
    assert set(view.emphasised.keys()) == set(shown)
    for key in shown:
        both = np.concatenate([view.originals.values_of(key), view.emphasised.values_of(key)])
        assert both.min() == -1.0 and both.max() == 1.0
    assert editor.view_box.viewRange()[1][1] < 1.5
    # An edit while normalized is shown normalized too.
    key = shown[0]
    channel = window.document.motion.rotations[key]
    half_before = view.scales[key][1]
    moved = channel.with_key(0, float(channel.times[0]), float(channel.values[0]) + 500.0)
    window.document.apply(window.document.motion.with_channel(*key, moved), "test edit")
    both = np.concatenate([view.originals.values_of(key), view.emphasised.values_of(key)])
    assert view.scales[key][1] > half_before and both.min() == -1.0 and both.max() == 1.0
    window.normalize_action.trigger()
    assert not view.on and editor.emphasised_curves.isVisible() and editor.key_handles.isVisible()
    assert editor.view_box.viewRange()[1] != [-1.1, 1.1] and before is not None


def test_a_flat_curve_is_not_divided_by_zero() -> None:
    assert normalized(np.full(4, 3.0), np.full(4, 3.0)) == (3.0, 1.0)
    assert normalized(np.array([0.0, 2.0]), np.array([-2.0, 1.0])) == (0.0, 2.0)
