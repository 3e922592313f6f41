"""The curve editor's cheap paths during gestures (issue 10): a key drag draws the dragged
channels in live items over an untouched static layer and handle pixmap; labels follow their
sites while a gesture is open. After the gesture, everything equals a full redraw."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import QImage
from PySide6.QtWidgets import QApplication

from tests.app.ui_events import mouse_move, mouse_press, mouse_release, plot_pixel

WAIST = ("waist", "x")


def _waist_only(window):  # type: ignore[no-untyped-def]
    window.document.set_selection(["waist"])
    window.curve_editor.frame_all()
    QApplication.processEvents()
    return window.curve_editor


def _picture(editor) -> QImage:  # type: ignore[no-untyped-def]
    QApplication.processEvents()
    return editor.plot.viewport().grab().toImage()


def _full_redraw(editor) -> QImage:  # type: ignore[no-untyped-def]
    """The editor's picture when every item is rebuilt from the document."""
    editor.rebuild()
    editor.plot.invalidate_static()
    return _picture(editor)


def _labels(editor) -> list[tuple[str, float, float, tuple[float, float]]]:  # type: ignore[no-untyped-def]
    return [(label.toPlainText(), label.pos().x(), label.pos().y(), tuple(label.anchor))
            for label in editor.shown_site_labels()]


def _begin_drag(editor, index: int = 1, key=WAIST) -> tuple[QPointF, object]:  # type: ignore[no-untyped-def]
    """Press on key ``index`` of channel ``key`` and drag it 10 px up (the drag begins);
    returns the press point and the plot's viewport."""
    channel = editor.document.motion.rotations[key]
    start = plot_pixel(editor.plot, float(channel.times[index]), float(channel.values[index]))
    viewport = editor.plot.viewport()
    mouse_press(viewport, start)
    mouse_move(viewport, QPointF(start.x(), start.y() - 10.0))
    QApplication.processEvents()
    return start, viewport


def test_a_key_drag_draws_the_dragged_channel_live_and_ends_as_a_full_redraw(window, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    editor = _waist_only(window)
    _full_redraw(editor)  # dashes for the laid-out width (the grid's first dash mask predates the layout)
    document = window.document
    start, viewport = _begin_drag(editor)
    mouse_move(viewport, QPointF(start.x(), start.y() - 20.0))
    assert editor.dragging() and editor.live_channels == [WAIST]
    # The dragged curve and its handles are drawn by the live items, hidden in the others.
    assert editor.original_curves.hidden() == {WAIST}
    handles = editor.key_handles
    waist = np.array([data[0] == WAIST for data in handles.data["data"]])
    assert not handles.data["visible"][waist].any() and handles.data["visible"][~waist].all()
    invalidated: list[int] = []
    monkeypatch.setattr(editor.plot, "invalidate_static", lambda: invalidated.append(1))
    for dy in (30.0, 40.0, 50.0):
        mouse_move(viewport, QPointF(start.x(), start.y() - dy))
        QApplication.processEvents()
        moved = document.motion.rotations[WAIST]
        live = editor.live_handles.data
        assert live["x"].tolist() == moved.times.tolist() and live["y"].tolist() == moved.values.tolist()
        grid, values = editor.live_originals.curve_data(WAIST)
        assert np.array_equal(values, moved.evaluate(grid, document.motion.interpolant))
    assert invalidated == [], "the static layer is not redrawn while keys are dragged"
    monkeypatch.undo()
    mouse_release(viewport, QPointF(start.x(), start.y() - 50.0))
    assert not editor.dragging() and editor.live_channels == []
    assert editor.original_curves.hidden() == set() and handles.data["visible"].all()
    assert len(editor.live_handles.data) == 0 and editor.live_originals.keys() == []
    assert document.undo_stack.count() == 1
    after_drag = _picture(editor)
    assert after_drag == _full_redraw(editor)


def test_escape_mid_drag_puts_the_channel_back(window) -> None:  # type: ignore[no-untyped-def]
    editor = _waist_only(window)
    _full_redraw(editor)
    channel = window.document.motion.rotations[WAIST]
    editor.begin_key_drag((WAIST, 1))
    editor.drag_keys_to(2.0, -3.0)
    assert editor.live_channels == [WAIST]
    editor._drag = None
    window.document.cancel_gesture()
    assert editor.live_channels == [] and editor.original_curves.hidden() == set()
    assert window.document.motion.rotations[WAIST] is channel
    assert _picture(editor) == _full_redraw(editor)


def test_labels_follow_their_sites_in_a_slider_gesture_then_are_placed_afresh(window, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    editor = _waist_only(window)
    assert [text for text, *_ in _labels(editor)] == ["anticipation", "turn", "reaction"]
    slider = window.emphasis_panel.rows["a_rate"].slider
    layouts: list[int] = []
    layout = editor.layout_labels
    monkeypatch.setattr(editor, "layout_labels", lambda: (layouts.append(1), layout())[1])
    slider.setSliderDown(True)
    for value in (slider.value() + 40, slider.value() + 90):
        slider.setValue(value)
        QApplication.processEvents()
        sites = editor.items[WAIST].shown_sites
        assert [(text, x, y) for text, x, y, _anchor in _labels(editor)] == [
            (site.kind, site.time, site.angle) for site in (sites.record(i) for i in range(len(sites)))]
    assert layouts == [], "no placement from scratch mid-gesture"
    slider.setSliderDown(False)
    QApplication.processEvents()
    assert layouts, "placed afresh when the gesture ends"
    after = _labels(editor)
    monkeypatch.undo()
    editor.layout_labels()
    assert after == _labels(editor)


def test_key_handles_skip_hover_hit_tests_mid_drag(window, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    import pyqtgraph as pg

    editor = _waist_only(window)
    channel = window.document.motion.rotations[WAIST]
    start = plot_pixel(editor.plot, float(channel.times[1]), float(channel.values[1]))
    viewport = editor.plot.viewport()
    hovers: list[object] = []
    hover = pg.ScatterPlotItem.hoverEvent
    monkeypatch.setattr(pg.ScatterPlotItem, "hoverEvent",
                        lambda self, ev: (hovers.append(self), hover(self, ev))[1])
    mouse_move(viewport, QPointF(start.x() + 1.0, start.y()), buttons=Qt.MouseButton.NoButton)
    assert editor.key_handles in hovers  # hovering without a drag: tooltips
    mouse_press(viewport, start)
    mouse_move(viewport, QPointF(start.x(), start.y() - 10.0))
    assert editor.dragging()
    hovers.clear()
    for dy in (20.0, 30.0):
        mouse_move(viewport, QPointF(start.x(), start.y() - dy))
    assert editor.key_handles not in hovers
    mouse_release(viewport, QPointF(start.x(), start.y() - 30.0))


def test_the_scene_skips_its_hover_scan_mid_drag_and_scans_again_on_release(window, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    editor = _waist_only(window)
    channel = window.document.motion.rotations[WAIST]
    start = plot_pixel(editor.plot, float(channel.times[1]), float(channel.values[1]))
    viewport = editor.plot.viewport()
    scene = editor.plot.scene()
    scans: list[bool] = []
    near = scene.itemsNearEvent
    monkeypatch.setattr(scene, "itemsNearEvent",
                        lambda *a, **k: (scans.append(editor.dragging()), near(*a, **k))[1])
    mouse_move(viewport, QPointF(start.x() + 1.0, start.y()), buttons=Qt.MouseButton.NoButton)
    assert scans == [False]  # hovering: the scene finds the items under the mouse
    mouse_press(viewport, start)
    mouse_move(viewport, QPointF(start.x(), start.y() - 10.0))
    assert editor.dragging()
    scans.clear()
    for dy in (20.0, 30.0):
        mouse_move(viewport, QPointF(start.x(), start.y() - dy))
    assert scans == []  # mid-drag: no scan
    mouse_release(viewport, QPointF(start.x(), start.y() - 30.0))
    assert not editor.dragging() and scans == [False]  # the release brings the hover state up to date


def test_a_key_drag_draws_the_dragged_emphasis_live_over_cached_others(window, monkeypatch) -> None:  # type: ignore[no-untyped-def]

    editor = window.curve_editor
    window.document.set_selection(["waist", "upper_arm_l"])
    editor.frame_all()
    _full_redraw(editor)
    document = window.document
    others = [key for key in editor.items if key != WAIST]
    assert others, "other channels are shown beside the dragged one"
    other_values = {key: editor.emphasised_curves.values_of(key) for key in others}
    start, viewport = _begin_drag(editor)
    mouse_move(viewport, QPointF(start.x(), start.y() - 20.0))
    assert editor.dragging() and editor.live_channels == [WAIST]
    still = (editor.emphasised_curves, editor.site_markers, editor.key_handles, editor.site_labels)
    assert editor.emphasised_curves.hidden() == {WAIST}
    static = [item for item, _clip in editor.plot.static_items()]
    assert all(item in static for item in still), "what the drag does not change is in the static layer"
    assert not any(item in static for item in (editor.live_emphasised, editor.live_sites, editor.live_labels))
    markers = editor.site_markers.data
    waist = np.array([data[0] == WAIST for data in markers["data"]])
    assert waist.any() and not markers["visible"][waist].any() and markers["visible"][~waist].all()
    changed: list[object] = []
    monkeypatch.setattr(editor.emphasised_curves, "set_values", lambda values: changed.append(values))
    monkeypatch.setattr(editor.site_markers, "setData", lambda *a, **k: changed.append(k))
    for dy in (30.0, 40.0):
        mouse_move(viewport, QPointF(start.x(), start.y() - dy))
        QApplication.processEvents()
        result = document.result()
        grid, values = editor.drawn_emphasised(WAIST)
        index = list(result.keys).index(WAIST)
        expected = result.emphasised.channel(index).evaluate(grid, document.motion.interpolant)
        assert np.array_equal(values, expected)
        sites = result.site_arrays(*WAIST)
        assert editor.live_sites.data["x"].tolist() == sites.time.tolist()
        assert editor.live_sites.data["y"].tolist() == sites.angle.tolist()
    assert changed == [], "the other channels' curves and markers stay as they were"
    assert all(editor.emphasised_curves.values_of(key) is other_values[key] for key in others)
    monkeypatch.undo()
    mouse_release(viewport, QPointF(start.x(), start.y() - 40.0))
    assert editor.live_channels == [] and editor.emphasised_curves.hidden() == set()
    assert not any(item in [i for i, _clip in editor.plot.static_items()] for item in still)
    assert len(editor.live_sites.data) == 0 and editor.live_emphasised.keys() == []
    assert editor.site_markers.data["visible"].all()
    assert _picture(editor) == _full_redraw(editor)


def test_a_new_width_redraws_the_dashes_for_it(window) -> None:  # type: ignore[no-untyped-def]
    editor = _waist_only(window)
    _full_redraw(editor)
    before = editor._dashes.copy()
    window.resize(window.width() - 300, window.height())
    for _ in range(5):
        QApplication.processEvents()
    assert not np.array_equal(editor._dashes, before), "the dashes follow the width"
    assert _picture(editor) == _full_redraw(editor)


def _many_keys(motion, key, count: int):  # type: ignore[no-untyped-def]
    from engine.model.curves import Channel

    lo, hi = motion.frame_range()
    times = np.linspace(lo, hi, count)
    return motion.with_channel(*key, Channel.make(times, 20.0 * np.sin(times / 3.0)))


def _drag_middle_key_checking_resamples(window, key, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """Drag the middle key of ``key``: each step resamples only part of the grid, and what is
    drawn equals the whole curves evaluated afresh (capture layer included), bit for bit."""
    from engine.model.curves import PackedCurves

    editor, document = window.curve_editor, window.document
    channel = document.motion.rotations[key]
    middle = len(channel) // 2
    start = plot_pixel(editor.plot, float(channel.times[middle]), float(channel.values[middle]))
    viewport = editor.plot.viewport()
    mouse_press(viewport, start)
    mouse_move(viewport, QPointF(start.x(), start.y() - 10.0))
    QApplication.processEvents()
    assert editor.live_channels == [key]
    sizes: list[int] = []
    packed_evaluate = PackedCurves.evaluate

    def spy(self, query, method="pchip", *args):  # type: ignore[no-untyped-def]
        sizes.append(np.size(query))
        return packed_evaluate(self, query, method, *args)

    monkeypatch.setattr(PackedCurves, "evaluate", spy)

    def evaluate(channel, query, method):  # type: ignore[no-untyped-def]
        return packed_evaluate(PackedCurves.from_channels([channel]), query, method)[0]

    for dy in (20.0, 30.0, 40.0):
        mouse_move(viewport, QPointF(start.x(), start.y() - dy))
        QApplication.processEvents()
        motion, result = document.motion, document.result()
        grid = editor._grid
        offset = editor.capture_layer.offset(motion, key, grid, editor._grid_id)
        layer = 0.0 if offset is None else offset
        original = evaluate(motion.rotations[key], grid, motion.interpolant) + layer
        emphasised = evaluate(result.emphasised.channel(list(result.keys).index(key)), grid,
                              motion.interpolant) + layer
        assert np.array_equal(editor.live_originals.curve_data(key)[1], original)
        assert np.array_equal(editor.drawn_emphasised(key)[1], emphasised)
    assert sizes and max(sizes) < grid.size // 2, "only the part around the dragged key is resampled"
    monkeypatch.undo()
    mouse_release(viewport, QPointF(start.x(), start.y() - 40.0))


def test_a_drag_resamples_only_around_the_dragged_key(window, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    window.document.replace(_many_keys(window.document.motion, WAIST, 60), None, "many keys")
    editor = _waist_only(window)
    _drag_middle_key_checking_resamples(window, WAIST, monkeypatch)
    assert _picture(editor) == _full_redraw(editor)


def test_a_drag_on_a_capture_resamples_only_around_the_dragged_key(window, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    from tests.app.capture_motion import captured_jump

    chest = ("chest", "x")
    window.document.replace(_many_keys(captured_jump(), chest, 40), None, "captured")
    window.document.set_selection(["chest"])
    window.curve_editor.frame_all()
    QApplication.processEvents()
    assert window.curve_editor.capture_layer.offset(window.document.motion, chest, window.curve_editor._grid,
                                                    window.curve_editor._grid_id) is not None
    _drag_middle_key_checking_resamples(window, chest, monkeypatch)


def test_in_a_key_drag_only_the_dragged_channels_labels_move(window, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    editor = window.curve_editor
    window.document.set_selection(["waist", "chest"])
    editor.frame_all()
    _full_redraw(editor)
    by_channel: dict[object, list[object]] = {}
    for label, items, _index, _kind in editor._label_sites:
        by_channel.setdefault(items.key, []).append(label)
    assert WAIST in by_channel and len(by_channel) > 1, "labels on the dragged channel and another"
    looked_up: list[object] = []  # the channels whose label places are worked out
    at = editor.capture_layer.at
    monkeypatch.setattr(editor.capture_layer, "at", lambda key, *a: (looked_up.append(key), at(key, *a))[1])
    start, viewport = _begin_drag(editor)
    looked_up.clear()  # the drag has begun
    for dy in (20.0, 30.0, 40.0):
        mouse_move(viewport, QPointF(start.x(), start.y() - dy))
        QApplication.processEvents()
    assert editor.dragging() and looked_up and set(looked_up) == {WAIST}

    live = set(editor.live_labels.labels)
    assert live == set(by_channel[WAIST]), "the dragged channel's labels are drawn by the live layer"
    assert editor.site_labels in [item for item, _clip in editor.plot.static_items()]
    sites = editor.items[WAIST].shown_sites
    for label, items, index, _kind in editor._label_sites:
        if items.key == WAIST:
            assert (label.pos().x(), label.pos().y()) == (float(sites.time[index]), float(sites.angle[index]))
    monkeypatch.undo()
    mouse_release(viewport, QPointF(start.x(), start.y() - 40.0))
    assert editor.live_labels.labels == []
    assert editor.site_labels not in [item for item, _clip in editor.plot.static_items()]
    assert _picture(editor) == _full_redraw(editor)


def test_mid_drag_the_picture_is_what_a_fresh_static_layer_gives(window, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    # The other channels sit in the static layer for the drag: every step's picture equals
    # the one drawn after the layer is redrawn from the items as they are now, and the
    # layer is not redrawn per step.
    editor = window.curve_editor
    window.document.set_selection(["waist", "chest", "upper_arm_l"])
    editor.frame_all()
    _full_redraw(editor)
    start, viewport = _begin_drag(editor)
    assert editor.live_channels == [WAIST]
    redrawn: list[int] = []
    reset = editor.plot.resetCachedContent
    monkeypatch.setattr(editor.plot, "resetCachedContent", lambda: (redrawn.append(1), reset())[1])
    for dy in (20.0, 35.0, 50.0):
        mouse_move(viewport, QPointF(start.x(), start.y() - dy))
        picture = _picture(editor)
        assert redrawn == [], "the static layer is not redrawn per step"
        reset()
        assert picture == _picture(editor), "the static layer was up to date"
    monkeypatch.undo()
    mouse_release(viewport, QPointF(start.x(), start.y() - 50.0))
    assert _picture(editor) == _full_redraw(editor)
