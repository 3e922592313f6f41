"""The size plot during a gesture (issue 10): its size axis only grows to keep the sizes in
view (no refit per step); when the gesture ends it is fitted as a fresh plot would be."""

from __future__ import annotations

import numpy as np
from PySide6.QtWidgets import QApplication


def _y_range(window) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    QApplication.processEvents()
    lo, hi = window.size_plot.plot.getPlotItem().getViewBox().viewRange()[1]
    return float(lo), float(hi)


def _sizes(window) -> np.ndarray:  # type: ignore[no-untyped-def]
    plot = window.size_plot
    return np.concatenate([np.concatenate([curve.getData()[1], plot.key_marks[name].data["y"]])
                           for name, curve in plot.curves.items()])


def test_the_size_axis_grows_mid_gesture_and_is_fitted_when_it_ends(window) -> None:  # type: ignore[no-untyped-def]
    document = window.document
    document.set_selection(["waist", "chest"])
    document.apply(document.motion.with_settings(document.motion.settings.updated(shape_rate=0.01)), "shape")
    assert window.size_plot.curves
    fitted = _y_range(window)
    slider = window.emphasis_panel.rows["shape_rate"].slider
    slider.setSliderDown(True)
    ranges = []
    span = slider.maximum() - slider.minimum()
    for value in (slider.maximum(), slider.minimum() + span // 20):
        slider.setValue(value)
        lo, hi = _y_range(window)
        sizes = _sizes(window)
        assert lo <= sizes.min() and sizes.max() <= hi  # every size in view
        ranges.append((lo, hi))
    # The larger rate widened the axis; the smaller one shrinks the sizes, and
    # mid-gesture the axis keeps its reach.
    assert ranges[0][0] <= fitted[0] and ranges[0][1] >= fitted[1] and ranges[0] != fitted
    assert ranges[1] == ranges[0]
    slider.setSliderDown(False)
    after = _y_range(window)
    assert after != ranges[1]
    # As a plot opened on the motion now would fit it.
    window.size_plot.refresh()
    assert _y_range(window) == after
    view_box = window.size_plot.plot.getPlotItem().getViewBox()
    view_box.autoRange()
    assert np.allclose(_y_range(window), after)


def test_the_size_keys_are_one_scatter_and_an_edit_shows_as_a_fresh_drawing(window) -> None:  # type: ignore[no-untyped-def]
    from engine.method.explain import size_samples

    document = window.document
    document.set_selection(["chest", "head"])
    document.apply(document.motion.with_settings(document.motion.settings.updated(shape_rate=0.01)), "shape")
    plot = window.size_plot
    QApplication.processEvents()
    plot.plot.viewport().grab()
    # One item for every shown object's size keys (a shape-rate step moves them all), each
    # object's points one after the other.
    assert list(plot.key_marks) == ["chest", "head"]
    assert all(rows.scatter is plot.marks for rows in plot.key_marks.values())
    assert len(plot.marks.data) == sum(len(rows.data) for rows in plot.key_marks.values())
    channel = document.motion.rotations[("chest", "x")]
    before = plot.key_marks["chest"].data["y"].copy()
    head = plot.key_marks["head"].data["y"].copy()
    document.begin_gesture()
    document.preview(document.motion.with_channel("chest", "x", channel.with_key(
        1, float(channel.times[1]), float(channel.values[1]) + 25.0)))
    QApplication.processEvents()
    assert not np.array_equal(plot.key_marks["chest"].data["y"], before)
    np.testing.assert_array_equal(plot.key_marks["head"].data["y"], head)
    result = document.result()
    for name, rows in plot.key_marks.items():
        np.testing.assert_array_equal(rows.data["y"], size_samples(result, name, rows.data["x"]))
    picture = plot.plot.viewport().grab().toImage()
    plot.size_curves.set_grid(plot.size_curves.x.copy())  # every polyline built afresh
    plot.marks.invalidate()
    assert plot.plot.viewport().grab().toImage() == picture
    document.end_gesture("key")


def test_a_key_edit_resamples_the_size_curve_only_where_it_changed(window, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    from engine.method.explain import size_samples
    from engine.model.curves import Channel, PackedCurves

    document = window.document
    motion = document.motion
    lo, hi = motion.frame_range()
    times = np.linspace(lo, hi, 60)
    motion = motion.with_channel("chest", "x", Channel.make(times, 20.0 * np.sin(times / 3.0)))
    document.replace(motion.with_settings(motion.settings.updated(shape_rate=0.01)), None, "many keys")
    document.set_selection(["chest"])
    QApplication.processEvents()
    plot = window.size_plot
    grid = plot.curves["chest"].getData()[0]
    # The size curves' evaluations (Channel.evaluate, or packed with others) and their query sizes.
    calls: list[tuple[object, int]] = []
    packed_from: dict[int, list[Channel]] = {}
    evaluate, pack, packed_evaluate = Channel.evaluate, PackedCurves.from_channels, PackedCurves.evaluate

    def packing(channels):  # type: ignore[no-untyped-def]
        packed = pack(channels)
        packed_from[id(packed)] = list(channels)
        return packed

    def spy() -> None:
        monkeypatch.setattr(Channel, "evaluate", lambda self, query, method="pchip": (
            calls.append((self, np.size(query))), evaluate(self, query, method))[1])
        monkeypatch.setattr(PackedCurves, "from_channels", staticmethod(packing))
        monkeypatch.setattr(PackedCurves, "evaluate", lambda self, query, method="pchip", **kw: (
            [calls.append((c, np.size(query))) for c in packed_from.get(id(self), [])],
            packed_evaluate(self, query, method, **kw))[1])

    spy()
    sizes: list[int] = []
    document.begin_gesture()
    for step in (1.0, 2.0, 3.0):
        channel = document.motion.rotations[("chest", "x")]
        moved = channel.with_key(30, float(times[30]), float(channel.values[30] + step))
        document.preview(document.motion.with_channel("chest", "x", moved))
        QApplication.processEvents()
        x, y = plot.curves["chest"].getData()
        curve = document.result().shapes["chest"].curve
        sizes += [size for channel, size in calls if channel is curve]
        calls.clear()
        monkeypatch.undo()
        expected = size_samples(document.result(), "chest", x)
        spy()
        assert np.array_equal(y, expected)
    document.end_gesture("drag")
    assert sizes and max(sizes) < grid.size // 4, "the size curve is resampled around the edited key"


def test_parts_of_several_objects_sizes_drawn_as_each_objects_own_samples(window) -> None:  # type: ignore[no-untyped-def]
    """A step that moves a key of three objects at different frames (each size curve changed in
    its own part, the parts evaluated together): every curve is its object's size samples, bit
    for bit, at every step."""
    from engine.method.explain import size_samples
    from engine.model.curves import Channel

    document = window.document
    motion = document.motion
    lo, hi = motion.frame_range()
    times = np.linspace(lo, hi, 60)
    names = ["chest", "upper_arm_l", "forearm_l"]
    for j, (name, axis) in enumerate((("chest", "x"), ("upper_arm_l", "z"), ("forearm_l", "z"))):
        values = (10.0 + 5 * j) * np.sin(times / (2.0 + j))
        motion = motion.with_channel(name, axis, Channel.make(times, values))
    document.replace(motion.with_settings(motion.settings.updated(shape_rate=0.01)), None, "many keys")
    document.set_selection(names)
    QApplication.processEvents()
    plot = window.size_plot
    document.begin_gesture()
    for step in (1.0, 2.0, 3.0):
        moved = document.motion
        edited = (("chest", "x"), ("upper_arm_l", "z"), ("forearm_l", "z"))
        for index, key in zip((12, 30, 47), edited, strict=True):
            channel = moved.rotations[key]
            moved = moved.with_channel(*key, channel.with_key(index, float(times[index]),
                                                              float(channel.values[index] + step)))
        document.preview(moved)
        QApplication.processEvents()
        for name in names:
            x, y = plot.curves[name].getData()
            assert np.array_equal(y, size_samples(document.result(), name, x)), (name, step)
    document.end_gesture("drag")
