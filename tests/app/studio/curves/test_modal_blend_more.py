"""The Blend menu's Butterworth smooth and Ease (Blender) in the modal tween, and E with Shift
held, with real input events (app.studio.curves.modal_tween; the rules
engine.edits.butterworth_blend, engine.edits.ease_blend): the Butterworth-smoothed keys are
computed once a gesture and the slider blends 0 .. 100 % towards them; Ease (Blender) places the
keys on Blender's sigmoid, Tab puts its sharpness on the slider and back; each confirmed gesture
is one undo step and Escape puts the keys back exactly."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QPointF, Qt
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication

from engine.edits.blend_tools import blend_keys
from engine.model.curves import Channel
from tests.app.studio.curves.test_modal_blend import _menu_entry
from tests.app.ui_events import mouse_move

WAIST = ("waist", "x")
NONE = Qt.MouseButton.NoButton
ALT, SHIFT = Qt.KeyboardModifier.AltModifier, Qt.KeyboardModifier.ShiftModifier


@pytest.fixture
def keyed(editor_window):  # type: ignore[no-untyped-def]
    """The waist's x keyed at every frame 0 .. 32 (a sine with a frame-to-frame jitter,
    linear), keys 4 .. 28 selected."""
    window = editor_window
    document, editor = window.document, window.curve_editor
    t = np.arange(0, 33, dtype=np.float64)
    v = 10.0 * np.sin(t / 5.0) + np.where(t % 2 == 0, 2.0, -2.0)
    document.apply(document.motion.with_channel("waist", "x", Channel.make(t, v, modes=[2] * t.size)),
                   "test keys")
    editor.set_key_selection({(WAIST, i) for i in range(4, 29)})
    editor.plot.setFocus()
    QApplication.processEvents()
    return window


def _values(window) -> np.ndarray:  # type: ignore[no-untyped-def]
    return np.array(window.document.motion.rotations[WAIST].values, dtype=np.float64)


def _at(window, x: float,  # type: ignore[no-untyped-def]
        mods: Qt.KeyboardModifier = Qt.KeyboardModifier.NoModifier) -> None:
    viewport = window.curve_editor.plot.viewport()
    mouse_move(viewport, QPointF(x, viewport.height() / 2), buttons=NONE, modifiers=mods)


def test_butterworth_smooth_blends_to_the_filtered_keys_computed_once(  # type: ignore[no-untyped-def]
        keyed, monkeypatch) -> None:
    import app.studio.curves.modal_tween as modal_module
    from engine.edits.blend_tools import smoothed_target

    window = keyed
    document, plot, modal = window.document, window.curve_editor.plot, window.curve_editor.modal_tween
    base, keys = document.motion, window.curve_editor.selected_keys
    computed: list[str] = []
    monkeypatch.setattr(modal_module, "smoothed_target",
                        lambda m, k, tool: (computed.append(tool), smoothed_target(m, k, tool))[1])
    steps = document.undo_stack.count()
    _at(window, 100.0)
    _menu_entry(window, "Butterworth smooth")
    assert modal.active and modal.tool == "butterworth_smooth" and document.motion is base  # 0 %
    for x in (130.0, 200.0, 250.0):  # 150 px over 0 .. 100 %: 50 %
        _at(window, x)
    assert computed == ["butterworth_smooth"]  # the filtered keys once a gesture, not once a step
    half = blend_keys(base, keys, "butterworth_smooth", 0.5).motion.rotations[WAIST].values
    assert _values(window) == pytest.approx(half)
    assert "Butterworth smooth: +50 %" in window.statusBar().currentMessage()
    QTest.keyClick(plot, Qt.Key.Key_E)  # Blender's Butterworth slider takes no overshoot
    _at(window, 600.0)
    full = blend_keys(base, keys, "butterworth_smooth", 1.0).motion.rotations[WAIST].values
    assert _values(window) == pytest.approx(full)
    old = base.rotations[WAIST].values
    jitter = np.abs(np.diff(full[8:25], 2)).max()
    assert jitter < 0.5 * np.abs(np.diff(old[8:25], 2)).max()  # the jitter is gone
    assert full[4] == old[4] and full[28] == old[28]  # blend in / out 1: the run's ends stay
    QTest.keyClick(plot, Qt.Key.Key_Return)
    assert not modal.active and document.undo_stack.count() == steps + 1
    assert document.undo_stack.undoText() == "Butterworth smooth +100 %, cutoff 3 Hz (25 keys)"
    document.undo_stack.undo()
    assert np.array_equal(_values(window), old)


def test_tab_puts_the_butterworth_cutoff_on_the_slider(keyed) -> None:  # type: ignore[no-untyped-def]
    """Blender's modal Butterworth Smooth slides the cutoff (0 .. half the fps, Hz): Tab here."""
    from engine.edits.butterworth_blend import butterworth_target

    window = keyed
    document, plot, modal = window.document, window.curve_editor.plot, window.curve_editor.modal_tween
    base, keys, fps = document.motion, window.curve_editor.selected_keys, document.motion.fps
    steps = document.undo_stack.count()
    _at(window, 100.0)
    _menu_entry(window, "Butterworth smooth")
    _at(window, 400.0)  # +100 %
    assert "+100 %, cutoff 3 Hz (Tab: the cutoff)" in window.statusBar().currentMessage()
    QTest.keyClick(plot, Qt.Key.Key_Tab)
    assert modal.active and plot.hasFocus()
    _at(window, 430.0)  # 30 px over 0 .. fps / 2
    cutoff = 3.0 + 30.0 * (fps / 2.0) / 300.0
    assert modal.cutoff == pytest.approx(cutoff)
    want = butterworth_target(base, keys, cutoff=cutoff).rotations[WAIST].values
    assert _values(window) == pytest.approx(want)
    status = window.statusBar().currentMessage()
    assert f"cutoff {round(cutoff, 2):g} Hz [Tab: cutoff on the slider]" in status
    QTest.keyPress(plot, Qt.Key.Key_Control)  # Blender's steps: a twentieth of the fps
    _at(window, 431.0, Qt.KeyboardModifier.ControlModifier)
    stepped = round((cutoff + (fps / 2.0) / 300.0) / (fps / 20.0)) * (fps / 20.0)
    assert modal.cutoff == pytest.approx(stepped)
    QTest.keyRelease(plot, Qt.Key.Key_Control)
    _at(window, -2000.0)  # clamped at 0 Hz: the filter passes only the first sample's value
    assert modal.cutoff == 0.0
    flat = butterworth_target(base, keys, cutoff=0.0).rotations[WAIST].values
    assert _values(window) == pytest.approx(flat)
    _at(window, -1980.0)  # +20 px
    QTest.keyClick(plot, Qt.Key.Key_Tab)  # the blend back on the slider, the cutoff kept
    _at(window, -2055.0)  # -75 px: 75 %
    last = modal.cutoff
    smooth = butterworth_target(base, keys, cutoff=last).rotations[WAIST].values
    old = base.rotations[WAIST].values
    assert _values(window) == pytest.approx(old + 0.75 * (smooth - old))
    QTest.keyClick(plot, Qt.Key.Key_Return)
    assert document.undo_stack.count() == steps + 1
    label = f"Butterworth smooth +75 %, cutoff {round(last, 2):g} Hz (25 keys)"
    assert document.undo_stack.undoText() == label


def test_butterworth_smooth_escape_restores_exactly(keyed) -> None:  # type: ignore[no-untyped-def]
    window = keyed
    document, plot = window.document, window.curve_editor.plot
    base, steps = document.motion, document.undo_stack.count()
    _at(window, 100.0)
    _menu_entry(window, "Butterworth smooth")
    _at(window, 280.0)
    assert not np.array_equal(_values(window), base.rotations[WAIST].values)
    QTest.keyClick(plot, Qt.Key.Key_Escape)
    assert not window.curve_editor.modal_tween.active
    assert document.motion is base and document.undo_stack.count() == steps


def test_ease_blender_places_the_keys_and_tab_takes_the_sharpness(keyed) -> None:  # type: ignore[no-untyped-def]
    window = keyed
    document, plot, modal = window.document, window.curve_editor.plot, window.curve_editor.modal_tween
    base, keys = document.motion, window.curve_editor.selected_keys
    steps = document.undo_stack.count()
    _at(window, 300.0)
    _menu_entry(window, "Ease (Blender)")
    assert modal.active and modal.tool == "ease_blender"
    # At 0 the keys already lie on Blender's symmetric S between keys 3 and 29.
    s_curve = blend_keys(base, keys, "ease_blender", 0.0).motion.rotations[WAIST].values
    assert _values(window) == pytest.approx(s_curve)
    _at(window, 330.0)  # 30 px over -100 .. +100 %: +20 %
    bent = blend_keys(base, keys, "ease_blender", 0.2).motion.rotations[WAIST].values
    assert _values(window) == pytest.approx(bent)
    assert "Ease (Blender): +20 %, sharpness 2 (Tab: the sharpness)" in window.statusBar().currentMessage()
    QTest.keyClick(plot, Qt.Key.Key_Tab)  # the slider is the sharpness now, from 2
    assert modal.active and window.curve_editor.plot.hasFocus()
    _at(window, 375.0)  # 45 px over 0.001 .. 10: +1.49985
    sharpness = 2.0 + 45.0 * (10.0 - 0.001) / 300.0
    sharp = blend_keys(base, keys, "ease_blender", 0.2, sharpness=sharpness).motion.rotations[WAIST].values
    assert modal.sharpness == pytest.approx(sharpness)
    assert _values(window) == pytest.approx(sharp)
    assert "sharpness 3.5 [Tab: sharpness on the slider]" in window.statusBar().currentMessage()
    QTest.keyClick(plot, Qt.Key.Key_Tab)  # back to the factor, the sharpness kept
    _at(window, 390.0)  # +15 px: +30 %
    last = blend_keys(base, keys, "ease_blender", 0.3, sharpness=modal.sharpness).motion.rotations[WAIST]
    assert _values(window) == pytest.approx(last.values)
    QTest.keyClick(plot, Qt.Key.Key_Return)
    assert not modal.active and document.undo_stack.count() == steps + 1
    assert document.undo_stack.undoText() == "Ease (Blender) +30 %, sharpness 3.5 (25 keys)"


def test_ease_blender_escape_restores_exactly(keyed) -> None:  # type: ignore[no-untyped-def]
    window = keyed
    document = window.document
    base, steps = document.motion, document.undo_stack.count()
    _at(window, 300.0)
    _menu_entry(window, "Ease (Blender)")
    QTest.keyClick(window.curve_editor.plot, Qt.Key.Key_Tab)
    _at(window, 340.0)
    assert document.motion is not base
    QTest.keyClick(window.curve_editor.plot, Qt.Key.Key_Escape)
    assert document.motion is base and document.undo_stack.count() == steps


def test_shift_e_toggles_the_overshoot_as_blenders_slider(keyed) -> None:  # type: ignore[no-untyped-def]
    """Blender's ED_slider_modal toggles the overshoot on any E press, Shift held or not
    (editors/util/ed_draw.cc): Shift+E does here too, and holding Shift keeps precision."""
    window = keyed
    document, plot, modal = window.document, window.curve_editor.plot, window.curve_editor.modal_tween
    window.curve_editor.set_key_selection({(WAIST, 16)})
    base = document.motion
    _at(window, 100.0)
    QTest.keyClick(plot, Qt.Key.Key_2, SHIFT | ALT)  # Blend to neighbour
    assert modal.active and modal.tool == "blend"
    _at(window, 550.0)  # +300 % raw, clamped to +100 %
    QTest.keyClick(plot, Qt.Key.Key_E, SHIFT)
    assert modal.state.overshoot and "+300 % [overshoot]" in window.statusBar().currentMessage()
    assert QApplication.activePopupWidget() is None  # not the curves' Shift+E menu
    QTest.keyClick(plot, Qt.Key.Key_E, SHIFT)
    assert not modal.state.overshoot
    QTest.keyClick(plot, Qt.Key.Key_Escape)
    assert document.motion is base
