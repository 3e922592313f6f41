"""Multi-channel gestures' cheap paths (issue 26): G on every shown key of several channels
draws exactly the curves a per-channel evaluation gives (the originals and the emphasised
curves each in one packed evaluation), the dope strip lays its ticks out again without
restyling them, and the Bézier handles' grouping of the selection never outlives it."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import QImage
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication

from app.studio.curves.dope_strip import SELECTED_TICK_BRUSH, TICK_BRUSH
from engine.edits.interpolation import set_interpolation
from engine.model.curves import Channel
from tests.app.ui_events import mouse_move, plot_pixel

NONE = Qt.MouseButton.NoButton
WAIST = ("waist", "x")


def _two_objects(window):  # type: ignore[no-untyped-def]
    window.document.set_selection(["waist", "chest", "upper_arm_l", "forearm_l"])
    window.curve_editor.frame_all()
    QApplication.processEvents()
    return window.curve_editor


def _picture(editor) -> QImage:  # type: ignore[no-untyped-def]
    QApplication.processEvents()
    return editor.plot.viewport().grab().toImage()


def _full_redraw(editor) -> QImage:  # type: ignore[no-untyped-def]
    editor.rebuild()
    editor.plot.invalidate_static()
    return _picture(editor)


def _key(editor, key: Qt.Key) -> None:  # type: ignore[no-untyped-def]
    editor.plot.setFocus()
    QTest.keyClick(editor.plot, key)


def _drawn_as_evaluated(editor) -> None:  # type: ignore[no-untyped-def]
    """Every shown channel's original and emphasised curve, as drawn now, equals its own
    evaluation on the grid (plus the capture layer), bit for bit."""
    document = editor.document
    motion, result = document.motion, document.result()
    grid = editor._grid
    live = set(editor.live_channels)
    for key in editor.shown_channels():
        offset = editor.capture_layer.offset(motion, key, grid, editor._grid_id)
        layer = 0.0 if offset is None else offset
        originals = editor.live_originals if key in live else editor.original_curves
        expected = motion.rotations[key].evaluate(grid, motion.interpolant) + layer
        assert np.array_equal(originals.curve_data(key)[1], expected), key
        emphasised = result.emphasised.channel(list(result.keys).index(key))
        expected = emphasised.evaluate(grid, motion.interpolant) + layer
        assert np.array_equal(editor.drawn_emphasised(key)[1], expected), key


def _ticks_drawn(strip) -> None:  # type: ignore[no-untyped-def]
    """The strip's marks are its ticks: one per tick time, selected ones in the selected style."""
    data = strip.marks.data
    assert data["x"].tolist() == strip.ticks.times.tolist()
    assert [b is SELECTED_TICK_BRUSH for b in data["brush"]] == strip.ticks.selected.tolist()
    assert all(b is SELECTED_TICK_BRUSH or b is TICK_BRUSH for b in data["brush"])
    assert (data["sourceRect"]["w"] > 0).all(), "every mark has its symbol"


def test_g_on_every_key_of_several_channels_draws_each_curve_as_evaluated(window) -> None:  # type: ignore[no-untyped-def]
    editor = _two_objects(window)
    _full_redraw(editor)
    shown = editor.shown_channels()
    assert len(shown) >= 4
    before = window.document.motion
    evaluated: list[int] = []
    real = Channel.evaluate
    viewport = editor.plot.viewport()
    start = plot_pixel(editor.plot, 14.0, 0.0)
    mouse_move(viewport, start, buttons=NONE)
    editor.select_all()
    _key(editor, Qt.Key.Key_G)
    assert editor.transform.active
    try:
        Channel.evaluate = lambda self, q, method="pchip": (evaluated.append(1), real(self, q, method))[1]  # type: ignore[method-assign]
        for dx, dy in ((12.0, -20.0), (30.0, -35.0), (5.0, 25.0)):
            evaluated.clear()
            mouse_move(viewport, QPointF(start.x() + dx, start.y() + dy), buttons=NONE)
            QApplication.processEvents()
            assert window.document.motion is not before
            assert evaluated == [], "no curve evaluated on its own: the changed ones in packed passes"
            Channel.evaluate = real  # type: ignore[method-assign]
            _drawn_as_evaluated(editor)
            _ticks_drawn(editor.dope_strip)
            Channel.evaluate = lambda self, q, method="pchip": (evaluated.append(1), real(self, q, method))[1]  # type: ignore[method-assign]
    finally:
        Channel.evaluate = real  # type: ignore[method-assign]
    _key(editor, Qt.Key.Key_Escape)
    assert window.document.motion is before and window.document.undo_stack.count() == 0
    _drawn_as_evaluated(editor)
    _ticks_drawn(editor.dope_strip)
    assert _picture(editor) == _full_redraw(editor)


def test_the_strip_follows_ticks_that_split_merge_and_change_style(window) -> None:  # type: ignore[no-untyped-def]
    editor = _two_objects(window)
    strip = editor.dope_strip
    document = window.document
    _ticks_drawn(strip)
    assert strip.ticks.times.tolist() == [0.0, 16.0, 32.0]
    # A waist key off the shared frame: one tick more, laid out from the drawn ticks.
    waist = document.motion.rotations[WAIST]
    times = waist.times.copy()
    times[1] = 10.0
    document.apply(document.motion.with_channel("waist", "x", Channel.make(times, waist.values)), "split")
    QApplication.processEvents()
    assert strip.ticks.times.tolist() == [0.0, 10.0, 16.0, 32.0]
    _ticks_drawn(strip)
    editor.set_key_selection({(WAIST, 1)})  # a selected tick: the first of its style (setData)
    _ticks_drawn(strip)
    document.undo_stack.undo()  # merged again; the selected tick moves to 16
    QApplication.processEvents()
    assert strip.ticks.times.tolist() == [0.0, 16.0, 32.0]
    _ticks_drawn(strip)
    document.undo_stack.redo()
    QApplication.processEvents()
    _ticks_drawn(strip)
    editor.set_key_selection(set())
    _ticks_drawn(strip)
    assert not strip.ticks.selected.any()


def test_the_handles_follow_a_new_selection_and_a_new_motion(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    document, editor = window.document, window.curve_editor
    handles = editor.bezier_handles
    keys = {(WAIST, i) for i in range(3)}
    document.apply(set_interpolation(document.motion, keys, "bezier").motion, "Bézier")
    editor.set_key_selection({(WAIST, 1)})
    assert handles.shown == [((WAIST, 1), "left"), ((WAIST, 1), "right")]
    editor.set_key_selection({(WAIST, 0), (WAIST, 1)})  # a new selection: grouped afresh
    assert handles.shown == [((WAIST, 0), "left"), ((WAIST, 0), "right"),
                             ((WAIST, 1), "left"), ((WAIST, 1), "right")]
    selection = document.selected_keys
    document.apply(set_interpolation(document.motion, keys, "pchip").motion, "pchip")
    assert document.selected_keys is selection and handles.shown == [], "the same selection, a new motion"
    assert len(handles.ends.data) == 0 and handles.lines.getData()[0].size == 0
    document.undo_stack.undo()
    QApplication.processEvents()
    assert len(handles.shown) == 4 and len(handles.ends.data) == 4


def _markers(editor) -> tuple[list[object], ...]:  # type: ignore[no-untyped-def]
    data = editor.site_markers.data
    return (data["x"].tolist(), data["y"].tolist(), data["symbol"].tolist(), [id(b) for b in data["brush"]],
            data["data"].tolist(), data["visible"].tolist(), (data["sourceRect"]["w"] > 0).tolist())


def test_new_sites_from_a_setting_are_the_markers_a_rebuild_draws(window) -> None:  # type: ignore[no-untyped-def]
    editor = _two_objects(window)
    document = window.document
    calls: list[int] = []
    real = editor.site_markers.setData
    editor.site_markers.setData = lambda *a, **k: (calls.append(1), real(*a, **k))[1]  # type: ignore[method-assign]
    for changes in ({"a_rate": 0.0}, {"a_rate": 0.9}, {"anticipation": False}, {"t_rate": 0.05},
                    {"anticipation": True, "t_rate": 0.8, "a_rate": 0.4}):
        settings = document.motion.settings.updated(**changes)
        document.apply(document.motion.with_settings(settings), "settings")
        QApplication.processEvents()
        drawn = _markers(editor)
        editor.rebuild()
        assert drawn == _markers(editor), changes
    assert len(calls) == 5, "laid out from drawn markers: setData on the rebuilds alone"


def test_a_tick_drag_samples_each_channels_changed_part_in_one_packed_pass(window, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """Every shown channel has a key at the dragged tick: each step evaluates the parts of the
    grid the dragged keys change, all channels together, and draws the curves as evaluated."""
    from engine.model.curves import PackedCurves
    from tests.app.ui_events import mouse_press, mouse_release

    document = window.document
    motion = document.motion
    lo, hi = motion.frame_range()
    times = np.linspace(lo, hi, 17)  # a key every 2 frames
    for i, key in enumerate(motion.channel_keys()):
        motion = motion.with_channel(*key, Channel.make(times, (10.0 + i) * np.sin(times / (3.0 + i))))
    document.replace(motion, None, "many keys")
    editor = _two_objects(window)
    strip = editor.dope_strip
    tick = float(times[8])
    start = plot_pixel(strip.plot, tick, 0.0)
    mouse_press(strip.plot.viewport(), start)
    mouse_move(strip.plot.viewport(), QPointF(start.x() + 12.0, start.y()))
    QApplication.processEvents()
    assert editor.dragging() and len(editor.live_channels) == len(editor.shown_channels()) >= 4
    sizes: list[tuple[int, int]] = []
    real = PackedCurves.evaluate

    def spy(self, query, method="pchip", *args):  # type: ignore[no-untyped-def]
        sizes.append((self.count, int(np.size(query))))
        return real(self, query, method, *args)

    monkeypatch.setattr(PackedCurves, "evaluate", spy)
    frame = abs(plot_pixel(strip.plot, tick + 1.0, 0.0).x() - start.x())
    for frames in (1, -1, 1, -1):
        sizes.clear()
        mouse_move(strip.plot.viewport(), QPointF(start.x() + frame * frames, start.y()))
        QApplication.processEvents()
        drawn = [(count, size) for count, size in sizes if count == 2 * len(editor.shown_channels())]
        assert len(drawn) == 1 and drawn[0][1] < editor._grid.size // 2, sizes
        monkeypatch.setattr(PackedCurves, "evaluate", real)
        _drawn_as_evaluated(editor)
        monkeypatch.setattr(PackedCurves, "evaluate", spy)
    monkeypatch.undo()
    mouse_release(strip.plot.viewport(), QPointF(start.x() + frame, start.y()))
    assert document.undo_stack.count() == 1
    _drawn_as_evaluated(editor)
    assert _picture(editor) == _full_redraw(editor)
