"""Curve editor: keys dragged, selected, inserted and deleted with synthesised mouse events."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QPointF, Qt
from PySide6.QtWidgets import QApplication

from app.studio.curves.curve_editor import AXIS_COLOURS, KEY_BRUSH, SELECTED_BRUSH, SITE_SYMBOLS, KeyHandles
from engine.method.explain import size_samples
from tests.app.ui_events import (
    drag,
    key_pixel,
    mouse_double_click,
    mouse_press,
    mouse_release,
    pixel_to_data,
    plot_pixel,
)

WAIST = ("waist", "x")




def _emphasised_y(window) -> np.ndarray:  # type: ignore[no-untyped-def]
    return np.array(window.curve_editor.drawn_emphasised(WAIST)[1])


def _channel_points(scatter, key) -> list:  # type: ignore[no-untyped-def]
    """The points of one channel in a shared scatter item (their data is ``(key, index)``)."""
    return [p for p in scatter.points() if p.data()[0] == key]


def test_shows_dashed_original_under_solid_emphasis_in_axis_colours(editor_window) -> None:  # type: ignore[no-untyped-def]
    editor = editor_window.curve_editor
    originals, emphasised = editor.original_curves, editor.emphasised_curves
    original_pen = originals.pen(WAIST)
    emphasised_pen = emphasised.pen(WAIST)
    # Dashed: the unemphasised polyline is broken into runs; the emphasised one is whole.
    dashes = np.asarray(originals.connect)
    assert dashes.shape == originals.curve_data(WAIST)[0].shape
    assert 0.4 < dashes.mean() < 0.6 and np.any(np.diff(dashes.astype(int)) != 0)
    assert emphasised.connect is None
    assert emphasised_pen.style() == Qt.PenStyle.SolidLine
    assert emphasised_pen.widthF() > original_pen.widthF()
    assert original_pen.color().getRgb()[:3] == AXIS_COLOURS["x"]
    for key in emphasised.keys():
        assert emphasised.pen(key).color().getRgb()[:3] == AXIS_COLOURS[key[1]]
    assert emphasised.keys() == originals.keys() == list(editor.items)
    assert emphasised.zValue() > originals.zValue()
    # The original curve passes through the keys.
    channel = editor_window.document.motion.rotations[WAIST]
    x, y = originals.curve_data(WAIST)
    assert np.interp(channel.times[1], x, y) == pytest.approx(channel.values[1], abs=0.05)
    # The emphasised curve dips below the turn key (-10) to the turn's -12.5.
    assert _emphasised_y(editor_window).min() == pytest.approx(-12.5, abs=0.05)


def test_sites_have_their_own_symbols_labels_and_equation_tooltips(editor_window) -> None:  # type: ignore[no-untyped-def]
    editor = editor_window.curve_editor
    items = editor.items[WAIST]
    spots = _channel_points(editor.site_markers, WAIST)
    assert [p.symbol() for p in spots] == [SITE_SYMBOLS[k] for k in ("anticipation", "turn", "reaction")]
    tip = editor.site_markers.opts["tip"]  # what pyqtgraph calls on hover
    tips = [tip(x=p.pos().x(), y=p.pos().y(), data=p.data()) for p in spots]
    assert "T_p = t_i + (t_{i+1} - t_i)/2 * t_rate = 0 + 16/2 * 0.5 = 4" in tips[0]
    assert "Theta_t" in tips[1] and "= -12.5" in tips[1]
    assert [label.toPlainText() for label in items.labels] == ["anticipation", "turn", "reaction"]


def test_dragging_a_key_moves_the_engine_key_and_the_overlay_live(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    plot = window.curve_editor.plot
    viewport = plot.viewport()
    before_motion = window.document.motion
    before_overlay = _emphasised_y(window)
    start = key_pixel(window, 1)
    target = plot_pixel(plot, 20.0, -20.0)
    seen: dict[str, object] = {}

    def during() -> None:
        seen["overlay"] = _emphasised_y(window)
        seen["steps"] = window.document.undo_stack.count()

    drag(viewport, start, target, during=during)
    channel = window.document.motion.rotations[WAIST]
    start_data, end_data = pixel_to_data(plot, start), pixel_to_data(plot, target)
    assert channel.times[1] == 20.0  # 4 frames later, snapped to a whole frame
    assert channel.values[1] == pytest.approx(-10.0 + (end_data[1] - start_data[1]), abs=1e-9)
    assert channel.values[1] == pytest.approx(-20.0, abs=0.5)
    assert not np.array_equal(seen["overlay"], before_overlay), "the overlay follows the drag live"
    assert seen["steps"] == 0, "no undo step before the release"
    assert not np.array_equal(_emphasised_y(window), before_overlay)
    assert window.document.undo_stack.count() == 1
    # The turn site moved with the key.
    turn = next(s for s in window.document.result().sites if s.object == "waist" and s.kind == "turn")
    assert turn.time == 20.0
    window.document.undo_stack.undo()
    assert window.document.motion == before_motion
    times = window.document.motion.rotations[WAIST].times
    assert np.array_equal(times, before_motion.rotations[WAIST].times)
    values = window.document.motion.rotations[WAIST].values
    assert np.array_equal(values, before_motion.rotations[WAIST].values)
    assert np.array_equal(_emphasised_y(window), before_overlay)
    window.document.undo_stack.redo()
    assert window.document.motion.rotations[WAIST] == channel


def test_a_key_never_passes_its_neighbours(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    plot = window.curve_editor.plot
    drag(plot.viewport(), key_pixel(window, 1), plot_pixel(plot, 60.0, -10.0))
    assert window.document.motion.rotations[WAIST].times.tolist() == [0.0, 31.0, 32.0]
    window.curve_editor.drag_keys_to(0.0, 0.0)  # no drag open: ignored
    window.curve_editor.begin_key_drag((WAIST, 1))
    window.curve_editor.drag_keys_to(-100.0, 0.0)
    window.curve_editor.end_key_drag()
    assert window.document.motion.rotations[WAIST].times.tolist() == [0.0, 1.0, 32.0]
    assert window.document.undo_stack.count() == 2


def test_ctrl_frees_the_time_and_shift_locks_one_axis(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    plot = window.curve_editor.plot
    start = key_pixel(window, 1)
    end = QPointF(start.x() + 37.0, start.y() + 5.0)
    drag(plot.viewport(), start, end, modifiers=Qt.KeyboardModifier.ControlModifier)
    channel = window.document.motion.rotations[WAIST]
    expected_dt = pixel_to_data(plot, end)[0] - pixel_to_data(plot, start)[0]
    assert channel.times[1] == pytest.approx(16.0 + expected_dt, abs=1e-9)
    assert channel.times[1] != round(channel.times[1])
    window.document.undo_stack.undo()
    # Shift: mostly sideways, so the angle stays.
    drag(plot.viewport(), key_pixel(window, 1), QPointF(start.x() + 60.0, start.y() + 12.0),
         modifiers=Qt.KeyboardModifier.ShiftModifier)
    channel = window.document.motion.rotations[WAIST]
    assert channel.values[1] == -10.0 and channel.times[1] > 16.0


def test_click_shift_click_and_box_selection_then_drag_moves_all(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    viewport = editor.plot.viewport()
    mouse_press(viewport, key_pixel(window, 0))
    mouse_release(viewport, key_pixel(window, 0))
    assert editor.selected_keys == {(WAIST, 0)}
    shift = Qt.KeyboardModifier.ShiftModifier
    mouse_press(viewport, key_pixel(window, 1), modifiers=shift)
    mouse_release(viewport, key_pixel(window, 1), modifiers=shift)
    assert editor.selected_keys == {(WAIST, 0), (WAIST, 1)}
    # A click on the empty background clears the selection.
    empty = plot_pixel(editor.plot, 8.0, -9.0)
    mouse_press(viewport, empty)
    mouse_release(viewport, empty)
    assert editor.selected_keys == set()
    # Shift-drag on the background box-selects keys 1 and 2.
    drag(viewport, plot_pixel(editor.plot, 10.0, -14.0), plot_pixel(editor.plot, 33.0, 2.0), modifiers=shift)
    assert editor.selected_keys == {(WAIST, 1), (WAIST, 2)}
    drag(viewport, key_pixel(window, 1), plot_pixel(editor.plot, 14.0, -10.0))
    channel = window.document.motion.rotations[WAIST]
    assert channel.times.tolist() == [0.0, 14.0, 30.0]
    assert window.document.undo_stack.count() == 1


def test_delete_removes_the_selected_keys_as_one_step(editor_window, qtbot) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    before = window.document.motion
    editor.set_key_selection({(WAIST, 1), (WAIST, 2)})
    editor.plot.setFocus()
    qtbot.keyClick(editor.plot, Qt.Key.Key_Delete)
    assert window.document.motion.rotations[WAIST].times.tolist() == [0.0]
    assert window.document.undo_stack.count() == 1
    window.document.undo_stack.undo()
    assert window.document.motion == before
    # Deleting every key keeps one: a channel needs a key.
    editor.set_key_selection({(WAIST, 0), (WAIST, 1), (WAIST, 2)})
    assert editor.delete_selected() == 2
    assert len(window.document.motion.rotations[WAIST]) == 1


def test_double_click_on_a_curve_inserts_a_key(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    channel = window.document.motion.rotations[WAIST]
    on_curve = float(channel.evaluate([8.0])[0])
    mouse_double_click(editor.plot.viewport(), plot_pixel(editor.plot, 8.0, on_curve))
    new = window.document.motion.rotations[WAIST]
    assert new.times.tolist() == [0.0, 8.0, 16.0, 32.0]
    assert new.values[1] == pytest.approx(on_curve)
    assert window.document.undo_stack.count() == 1
    # Far from any curve: nothing happens.
    mouse_double_click(editor.plot.viewport(), plot_pixel(editor.plot, 24.0, 40.0))
    assert window.document.undo_stack.count() == 1


def test_playhead_drag_scrubs_and_frame_all(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    editor.playhead_line.setValue(12.4)
    assert window.current_frame() == 12.0
    window.playhead.set_frame(20.0)
    assert editor.playhead_line.value() == 20.0
    assert window.size_plot.playhead_line.value() == 20.0
    editor.view_box.setRange(xRange=(100, 200), yRange=(100, 200), padding=0)
    editor.plot.setFocus()
    from PySide6.QtTest import QTest

    QTest.keyClick(editor.plot, Qt.Key.Key_F)
    (x0, x1), (y0, y1) = editor.view_box.viewRange()
    assert x0 < 0.0 and x1 > 32.0 and y0 < -12.5 and y1 > 2.5


def test_only_selected_objects_are_shown(window) -> None:  # type: ignore[no-untyped-def]
    editor = window.curve_editor
    assert set(editor.items) == set(window.document.motion.rotations)  # small demo: all
    window.document.set_selection(["upper_arm_r"])
    assert set(editor.items) == {("upper_arm_r", "x"), ("upper_arm_r", "z")}
    window.tree.items["chest"].setSelected(True)
    assert ("chest", "x") in editor.items


def _marker_table(editor, key=WAIST) -> list[tuple[float, float, str, int]]:  # type: ignore[no-untyped-def]
    points = _channel_points(editor.site_markers, key)
    assert [p.data() for p in points] == [(key, i) for i in range(len(points))]
    return [(round(p.pos().x(), 9), round(p.pos().y(), 9), p.symbol(), int(p.data()[1])) for p in points]


def _engine_table(window, key=WAIST) -> list[tuple[float, float, str, int]]:  # type: ignore[no-untyped-def]
    sites = window.document.result().site_arrays(*key)
    kinds = [SITE_SYMBOLS[("anticipation", "turn", "reaction")[k]] for k in sites.kind.tolist()]
    return [(round(float(t), 9), round(float(a), 9), s, i)
            for i, (t, a, s) in enumerate(zip(sites.time, sites.angle, kinds, strict=True))]


def test_site_markers_follow_rate_changes_and_effect_switches(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    document = window.document
    editor = window.curve_editor
    assert list(editor.items) == [WAIST]
    assert _marker_table(editor) == _engine_table(window)
    before = _marker_table(editor)
    laid_out = editor.site_markers.data
    # Same sites, moved (the in-place path): t_rate moves the times, a_rate the angles.
    faster = document.motion.settings.updated(t_rate=0.8, a_rate=0.9)
    document.apply(document.motion.with_settings(faster), "rates")
    QApplication.processEvents()
    moved = _marker_table(editor)
    assert moved == _engine_table(window)
    assert [m[:2] for m in moved] != [b[:2] for b in before]
    assert editor.site_markers.data is laid_out, "moved in place, not restyled"
    assert editor.site_markers.dataBounds(0) == (min(m[0] for m in moved), max(m[0] for m in moved))
    # A different set of sites (the turn switched off): restyled from scratch.
    document.apply(document.motion.with_settings(document.motion.settings.updated(turn=False)), "turn off")
    QApplication.processEvents()
    assert _marker_table(editor) == _engine_table(window)
    assert [m[2] for m in _marker_table(editor)] == [SITE_SYMBOLS["anticipation"], SITE_SYMBOLS["reaction"]]
    assert editor.site_markers.data is not laid_out


def test_one_scatter_item_holds_every_shown_channels_keys_and_sites(window) -> None:  # type: ignore[no-untyped-def]
    editor = window.curve_editor
    motion = window.document.motion
    assert len(editor.items) > 2  # the small demo: every channel shown
    plot_items = editor.plot.getPlotItem().items
    assert sum(isinstance(item, KeyHandles) for item in plot_items) == 1
    # Every channel's sites in one item; the second holds only the controlled sites' marks
    # (switched off: muted; scaled: a ring), app.studio.curves.site_controls_ui.
    assert sum(type(item).__name__ == "SiteMarkers" for item in plot_items) == 2
    assert sum(type(item).__name__ == "ScatterPlotItem" for item in plot_items) == 0
    for key in editor.items:
        handles = _channel_points(editor.key_handles, key)
        channel = motion.rotations[key]
        assert [p.data() for p in handles] == [(key, i) for i in range(len(channel))]
        assert [p.pos().x() for p in handles] == channel.times.tolist()
        assert [p.pos().y() for p in handles] == channel.values.tolist()
        assert all(p.pen().color().getRgb()[:3] == AXIS_COLOURS[key[1]] for p in handles)
        assert _marker_table(editor, key) == _engine_table(window, key)
        sites = _channel_points(editor.site_markers, key)
        assert all(p.brush().color().getRgb()[:3] == AXIS_COLOURS[key[1]] for p in sites)
        # Sites above the curves, handles above the sites.
        assert editor.emphasised_curves.zValue() < editor.site_markers.zValue() < editor.key_handles.zValue()
    # Hover tooltips name the channel and the key.
    first = _channel_points(editor.key_handles, WAIST)[1]
    tip = editor.key_handles.opts["tip"](x=first.pos().x(), y=first.pos().y(), data=first.data())
    assert tip.startswith("waist.x key 1: frame 16, -10°")


def _isolated_key(editor, besides) -> tuple[tuple[str, str], int, QPointF]:  # type: ignore[no-untyped-def]
    """A key of a channel other than ``besides`` at least 15 px from every other shown key,
    and its pixel."""
    pixels = {(k, i): plot_pixel(editor.plot, float(t), float(v))
              for k, items in editor.items.items()
              for i, (t, v) in enumerate(zip(items.original.times, items.original.values, strict=True))}
    for (k, i), here in pixels.items():
        if k != besides and all(max(abs(here.x() - p.x()), abs(here.y() - p.y())) >= 15.0
                                for ref, p in pixels.items() if ref != (k, i)):
            return k, i, here
    raise AssertionError("no isolated key")


def _selected(points) -> list[bool]:  # type: ignore[no-untyped-def]
    colours = {p.brush().color().getRgb() for p in points}
    assert colours <= {SELECTED_BRUSH.color().getRgb(), KEY_BRUSH.color().getRgb()}
    return [p.brush().color() == SELECTED_BRUSH.color() for p in points]


def test_selection_and_drags_restyle_only_the_keys_they_touch(window, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    editor = window.curve_editor
    handles = editor.key_handles
    restyled: list[int] = []  # how many handles each update looked up in the symbol atlas
    update_spots = handles.updateSpots

    def counting(dataSet=None):  # type: ignore[no-untyped-def]  # noqa: N803 (pyqtgraph's name)
        data = handles.data if dataSet is None else dataSet
        restyled.append(int(np.count_nonzero(data["sourceRect"]["w"] == 0)))
        update_spots(dataSet)

    monkeypatch.setattr(handles, "updateSpots", counting)
    assert not any(_selected(handles.points()))
    editor.set_key_selection({(WAIST, 1)})
    assert _selected(_channel_points(handles, WAIST)) == [False, True, False]
    assert sum(restyled) == 1
    # Dragging a waist key moves its handle in place; no handle is restyled.
    editor.begin_key_drag((WAIST, 1))
    editor.drag_keys_to(3.0, -2.0)
    editor.end_key_drag()
    waist = _channel_points(handles, WAIST)
    assert (waist[1].pos().x(), waist[1].pos().y()) == (19.0, -12.0)
    assert _selected(waist) == [False, True, False]
    # Nor by a rate change.
    settings = window.document.motion.settings.updated(a_rate=0.9)
    window.document.apply(window.document.motion.with_settings(settings), "rate")
    assert sum(restyled) == 1
    # A click on another channel's key selects that key alone (the point maps to its
    # channel): the two handles whose selection changed are restyled.
    other, index, pixel = _isolated_key(editor, WAIST)
    viewport = editor.plot.viewport()
    mouse_press(viewport, pixel)
    mouse_release(viewport, pixel)
    assert editor.selected_keys == {(other, index)}
    count = len(editor.items[other].original)
    assert _selected(_channel_points(handles, other)) == [i == index for i in range(count)]
    assert not any(_selected(_channel_points(handles, WAIST)))
    assert sum(restyled) == 3
    # An insert changes the key count: rebuilt (each distinct style looked up once, not every
    # handle), with the new key selected.
    mark = len(restyled)
    on_curve = QPointF(8.0, float(window.document.motion.rotations[WAIST].evaluate([8.0])[0]))
    assert editor.insert_key_near(on_curve, editor.view_box.mapViewToScene(on_curve))
    styles = {(id(p), id(b)) for p, b in zip(handles.data["pen"], handles.data["brush"], strict=True)}
    assert restyled[mark] == len(styles) < len(handles.data) and sum(restyled[mark + 1:]) == 2
    waist = _channel_points(handles, WAIST)
    assert [p.data() for p in waist] == [(WAIST, i) for i in range(4)]
    assert _selected(waist) == [False, True, False, False]


def _plot_image(editor) -> np.ndarray:  # type: ignore[no-untyped-def]
    QApplication.processEvents()
    image = editor.plot.grab().toImage()
    raw = np.frombuffer(image.constBits(), dtype=np.uint8).reshape(image.height(), image.bytesPerLine())
    return raw.copy()


def test_the_static_layer_is_redrawn_when_its_curves_or_the_view_change(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    invalidated = []
    reset = editor.plot.resetCachedContent
    editor.plot.resetCachedContent = lambda: (invalidated.append(1), reset())  # type: ignore[method-assign]
    # A rate change leaves the static layer (axes, grid, unemphasised curves) alone.
    document = window.document
    document.apply(document.motion.with_settings(document.motion.settings.updated(a_rate=0.9)), "rate")
    QApplication.processEvents()
    assert not invalidated
    # A key edit redraws it, and the picture is the one a fresh editor draws.
    channel = document.motion.rotations[WAIST]
    edited = document.motion.with_channel(*WAIST, channel.with_inserted(8.0, 12.0))
    document.apply(edited, "insert")
    QApplication.processEvents()
    assert invalidated
    after_edit = _plot_image(editor)
    reset()  # a from-scratch background
    editor.plot.viewport().update()
    assert np.array_equal(_plot_image(editor), after_edit), "no stale static layer"
    # Panning the view redraws it too.
    invalidated.clear()
    (x0, x1), _ = editor.view_box.viewRange()
    editor.view_box.setXRange(x0 + 2, x1 + 2, padding=0)
    QApplication.processEvents()
    assert invalidated


def test_a_shape_rate_change_redraws_the_sizes_not_the_curve_editor(window) -> None:  # type: ignore[no-untyped-def]
    document, editor, sizes = window.document, window.curve_editor, window.size_plot
    document.apply(document.motion.with_settings(document.motion.settings.updated(shape_rate=0.02)), "rate")
    name = next(iter(document.result().shapes))
    document.set_selection([name])
    for _ in range(3):
        QApplication.processEvents()
    changes: list[object] = []
    editor.site_markers.sigPlotChanged.connect(changes.append)
    marks = sizes.key_marks[name]
    symbols = list(marks.data["symbol"])
    document.apply(document.motion.with_settings(document.motion.settings.updated(shape_rate=0.05)), "rate")
    QApplication.processEvents()
    assert changes == []  # the sites did not move: the editor's markers are not touched
    assert all(items.settings == document.motion.settings  # tooltips explain with the new rate
               for items in editor.items.values())
    result = document.result()
    key_times = result.shapes[name].curve.times
    np.testing.assert_array_equal(marks.data["x"], key_times)
    np.testing.assert_array_equal(marks.data["y"], size_samples(result, name, key_times))
    assert list(marks.data["symbol"]) == symbols  # moved in place, not rebuilt
    x, y = sizes.curves[name].getData()
    np.testing.assert_array_equal(y, size_samples(result, name, x))
