"""The size plot's drawing (app.studio.curves.size_curves): one item for every size curve,
drawn as polylines of the grid samples in view, bounds and polylines never stale after an
edit; one scatter for every object's size keys; a shape-rate step repaints no other plot."""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QEvent, QObject
from PySide6.QtWidgets import QApplication

from app.studio.curves.size_curves import SizeCurves, mark_layout, visible_span
from engine.method.explain import key_sizes, size_samples


def test_visible_span_takes_the_samples_in_view_and_one_beyond_each_side() -> None:
    x = np.arange(10.0)
    assert visible_span(x, 2.5, 5.5) == (2, 7)  # samples 3..5 inside, 2 and 6 beyond the edges
    assert visible_span(x, 3.0, 5.0) == (2, 7)  # on a sample: the segment leaving the view too
    assert visible_span(x, -4.0, 20.0) == (0, 10)
    assert visible_span(x, 20.0, 30.0) == (9, 10)  # nothing inside: no polyline (one sample)
    assert visible_span(x, -9.0, -1.0) == (0, 1)


def test_mark_layout_puts_the_objects_one_after_another() -> None:
    assert mark_layout([("a", 3), ("b", 0), ("c", 2)]) == {"a": (0, 3), "b": (3, 3), "c": (3, 5)}
    assert mark_layout([]) == {}


def _polyline(item: SizeCurves, name: str) -> tuple[tuple[int, int], np.ndarray]:
    span, polygon = item._polylines[name]  # what the last paint drew
    return span, np.array([[p.x(), p.y()] for p in polygon])


def test_size_curves_bounds_and_polylines_follow_every_change(qtbot) -> None:  # type: ignore[no-untyped-def]
    widget = pg.PlotWidget()
    qtbot.addWidget(widget)
    widget.resize(400, 200)
    widget.show()
    qtbot.waitExposed(widget)
    item = SizeCurves()
    widget.addItem(item)
    x = np.linspace(0.0, 100.0, 201)
    item.set_curves(["a", "b"], [pg.mkPen("r"), pg.mkPen("g")])
    item.set_grid(x)
    a, b = 1.0 + 0.1 * np.sin(x / 9.0), 1.0 - 0.2 * np.cos(x / 5.0)
    item.set_values({"a": a, "b": b})
    assert item.dataBounds(1) == (min(a.min(), b.min()), max(a.max(), b.max()))
    assert item.dataBounds(0) == (0.0, 100.0)
    widget.setXRange(0.0, 100.0, padding=0.0)
    widget.grab()
    span, points = _polyline(item, "a")
    assert span == (0, 201)
    np.testing.assert_array_equal(points, np.column_stack([x, a]))
    # New values for one curve: its polyline and the bounds are built again, the other kept.
    kept = item._polylines["b"][1]
    a2 = 1.5 + 0.3 * np.sin(x / 4.0)
    item.set_values({"a": a2})
    assert item.dataBounds(1) == (min(a2.min(), b.min()), max(a2.max(), b.max()))
    widget.grab()
    np.testing.assert_array_equal(_polyline(item, "a")[1], np.column_stack([x, a2]))
    assert item._polylines["b"][1] is kept
    # Zoomed in: the samples in view and one beyond each side, built again.
    widget.setXRange(20.2, 40.2, padding=0.0)
    widget.grab()
    lo, hi = visible_span(x, *widget.getViewBox().viewRange()[0])
    span, points = _polyline(item, "b")
    assert span == (lo, hi) and x[lo] < 20.2 and x[hi - 1] > 40.2 and hi - lo < x.size // 4
    np.testing.assert_array_equal(points, np.column_stack([x[lo:hi], b[lo:hi]]))
    # Another grid: values of the old length are not drawn until they are given again.
    item.set_grid(np.linspace(0.0, 100.0, 101))
    assert item.dataBounds(1) is None
    widget.grab()
    assert item._polylines == {}
    item.set_curves(["b"], [pg.mkPen("g")])
    assert item.names() == ["b"] and item.values_of("a") is None


class _Paints(QObject):
    """Counts the paint events of the widgets it filters."""

    def __init__(self) -> None:
        super().__init__()
        self.count = 0

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:  # noqa: N802 (Qt override)
        if event.type() == QEvent.Type.Paint:
            self.count += 1
        return False


def test_a_shape_rate_step_redraws_the_sizes_and_no_other_plot(window) -> None:  # type: ignore[no-untyped-def]
    document, sizes, editor = window.document, window.size_plot, window.curve_editor
    document.apply(document.motion.with_settings(document.motion.settings.updated(shape_rate=0.02)), "rate")
    names = list(document.result().shapes)[:3]
    document.set_selection(names)
    slider = window.emphasis_panel.rows["shape_rate"].slider
    slider.setSliderDown(True)
    slider.setValue(slider.value() + 40)
    for _ in range(3):
        QApplication.processEvents()
    editor_paints, scale_paints, size_paints = _Paints(), _Paints(), _Paints()
    editor.plot.viewport().installEventFilter(editor_paints)
    window.findChild(QObject, "site_scale_box").installEventFilter(scale_paints)
    sizes.plot.viewport().installEventFilter(size_paints)
    scene_changes: list[object] = []
    editor.plot.scene().changed.connect(scene_changes.append)
    symbols = {name: list(rows.data["symbol"]) for name, rows in sizes.key_marks.items()}
    for step in (1, 2):
        slider.setValue(slider.value() + 60 * step)
        for _ in range(3):
            QApplication.processEvents()
        result = document.result()
        for name, marks in zip(names, key_sizes(result, names), strict=True):
            x, y = sizes.curves[name].getData()
            np.testing.assert_array_equal(y, size_samples(result, name, x))
            np.testing.assert_array_equal(sizes.key_marks[name].data["y"], marks)
            assert list(sizes.key_marks[name].data["symbol"]) == symbols[name]  # moved, not rebuilt
    slider.setSliderDown(False)
    assert size_paints.count >= 2
    # The angle curves, the Bézier handles and the site row did not change: nothing there
    # was touched or repainted.
    assert scene_changes == [] and editor_paints.count == 0 and scale_paints.count == 0


def test_hovering_a_size_key_explains_its_object_s_key(window) -> None:  # type: ignore[no-untyped-def]
    from PySide6.QtCore import Qt

    from engine.method.explain import shape_key_explanation
    from tests.app.ui_events import mouse_move, plot_pixel

    pg.setConfigOption("mouseRateLimit", -1)
    document, sizes = window.document, window.size_plot
    document.apply(document.motion.with_settings(document.motion.settings.updated(shape_rate=0.03)), "rate")
    names = list(document.result().shapes)[:2]
    document.set_selection(names)
    QApplication.processEvents()
    name = names[1]  # the second object's keys: past the first one's in the scatter
    rows = sizes.key_marks[name].data
    index = len(rows) // 2
    x, y = float(rows["x"][index]), float(rows["y"][index])
    mouse_move(sizes.plot.viewport(), plot_pixel(sizes.plot, x, y), buttons=Qt.MouseButton.NoButton)
    QApplication.processEvents()
    result = document.result()
    tip = sizes.plot.getViewBox().toolTip()
    assert shape_key_explanation(result, result.shapes[name].keys[index]) in tip
