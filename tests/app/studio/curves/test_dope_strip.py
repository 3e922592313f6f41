"""The dope-sheet strip with real mouse events (issue 26): ticks, clicks, a tick drag."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QPointF, Qt
from PySide6.QtWidgets import QApplication

from engine.model.curves import Channel
from tests.app.ui_events import drag, mouse_press, mouse_release, plot_pixel

WAIST, CHEST = ("waist", "x"), ("chest", "x")
SHIFT = Qt.KeyboardModifier.ShiftModifier


def _click(strip, frame: float, modifiers=Qt.KeyboardModifier.NoModifier) -> None:  # type: ignore[no-untyped-def]
    pos = plot_pixel(strip.plot, frame, 0.0)
    mouse_press(strip.plot.viewport(), pos, modifiers=modifiers)
    mouse_release(strip.plot.viewport(), pos, modifiers=modifiers)


def _strip_window(window):  # type: ignore[no-untyped-def]
    window.document.set_selection(["waist", "chest"])
    window.curve_editor.frame_all()
    QApplication.processEvents()
    return window.curve_editor.dope_strip


def test_one_tick_per_key_frame_and_the_selection_highlighted(window) -> None:  # type: ignore[no-untyped-def]
    strip = _strip_window(window)
    editor = window.curve_editor
    motion = window.document.motion
    frames = sorted({float(t) for key in editor.shown_channels() for t in motion.rotations[key].times})
    assert strip.ticks.times.tolist() == frames
    assert not strip.ticks.selected.any()
    editor.set_key_selection({(WAIST, 1)})
    assert strip.ticks.selected.tolist() == [t == motion.rotations[WAIST].times[1] for t in frames]
    brushes = strip.marks.data["brush"]
    assert sum(b is not brushes[0] for b in brushes) == 1 or brushes[0] is not brushes[1]


def test_clicking_a_tick_selects_the_keys_of_its_frame(window) -> None:  # type: ignore[no-untyped-def]
    strip = _strip_window(window)
    editor = window.curve_editor
    motion = window.document.motion
    frame = float(motion.rotations[WAIST].times[1])
    _click(strip, frame)
    shown = editor.shown_channels()
    expected = {(key, int(i)) for key in shown
                for i in np.flatnonzero(motion.rotations[key].times == frame)}
    assert editor.selected_keys == expected and len(expected) >= 1
    last = float(motion.rotations[WAIST].times[-1])
    _click(strip, last, SHIFT)
    assert (WAIST, len(motion.rotations[WAIST]) - 1) in editor.selected_keys
    assert expected <= editor.selected_keys
    _click(strip, frame + 0.5 * (last - frame))  # empty strip: clears (unless a tick is there)
    if strip.tick_at(frame + 0.5 * (last - frame)) is None:
        assert editor.selected_keys == set()
    assert window.document.undo_stack.count() == 0


def test_dragging_a_tick_moves_its_keys_in_time_as_one_undo_step(window) -> None:  # type: ignore[no-untyped-def]
    strip = _strip_window(window)
    editor = window.curve_editor
    before = window.document.motion
    frame = float(before.rotations[WAIST].times[1])
    start = plot_pixel(strip.plot, frame, 0.0)
    end = plot_pixel(strip.plot, frame + 3.0, 0.0)
    drag(strip.plot.viewport(), start, QPointF(end.x(), start.y()))
    after = window.document.motion
    moved = [(key, i) for key, i in editor.selected_keys]
    assert moved, "the tick's keys were selected"
    for key, i in moved:
        assert after.rotations[key].times[i] == before.rotations[key].times[i] + 3.0
        assert after.rotations[key].values[i] == before.rotations[key].values[i]
    assert window.document.undo_stack.count() == 1
    assert strip.ticks.times.tolist().count(frame + 3.0) == 1
    window.document.undo_stack.undo()
    assert window.document.motion is before


def test_p_on_the_strip_then_a_drag_sets_the_preview_range(window) -> None:  # type: ignore[no-untyped-def]
    from PySide6.QtTest import QTest

    from engine.edits.navigation import PreviewRange

    strip = _strip_window(window)
    before = window.document.motion
    strip.plot.setFocus()
    QTest.keyClick(strip.plot, Qt.Key.Key_P)
    assert window.curve_editor.navigation.boxing
    start, end = plot_pixel(strip.plot, 4.2, 0.0), plot_pixel(strip.plot, 19.6, 0.0)
    drag(strip.plot.viewport(), start, QPointF(end.x(), start.y()))
    assert window.playhead.preview == PreviewRange(4.0, 20.0)
    assert window.document.motion is before and window.document.undo_stack.count() == 0
    assert not window.curve_editor.navigation.boxing


def test_a_rate_change_keeps_the_ticks_a_key_edit_recomputes_them(window, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """The strip reads the document's MotionChange: a rate slider leaves every key alone."""
    from app.studio.curves import dope_strip

    _strip_window(window)
    calls: list[int] = []
    real = dope_strip.ticks
    monkeypatch.setattr(dope_strip, "ticks", lambda *args: calls.append(1) or real(*args))
    document = window.document
    document.apply(document.motion.with_settings(document.motion.settings.updated(a_rate=0.9)), "a_rate")
    assert calls == []
    channel = document.motion.rotations[WAIST]
    values = channel.values.copy()
    values[1] += 5.0
    document.apply(document.motion.with_channel("waist", "x", Channel.make(channel.times, values)), "key")
    assert calls == [], "a key moved in value: the same key times, the same ticks"
    times = channel.times.copy()
    times[1] += 3.0
    document.apply(document.motion.with_channel("waist", "x", Channel.make(times, values)), "key time")
    assert calls == [1]
    assert window.curve_editor.dope_strip.ticks.times.tolist().count(times[1]) == 1
