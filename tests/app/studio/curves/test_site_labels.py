"""The principle labels as records painted by one item (app/studio/curves/site_labels.py): drawn
where their anchors put them, not drawn when hidden, a tooltip each on hover, and no
scene item per label."""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
import pytest
from PySide6.QtCore import QPointF
from PySide6.QtWidgets import QApplication

from app.studio.curves.site_labels import SiteLabelLayer

pytestmark = pytest.mark.gui


@pytest.fixture
def plot(qtbot):  # type: ignore[no-untyped-def]
    widget = pg.PlotWidget(background=(0, 0, 0))
    qtbot.addWidget(widget)
    widget.resize(500, 300)
    for axis in ("left", "bottom"):  # only the labels are bright
        widget.hideAxis(axis)
    widget.setXRange(0.0, 10.0, padding=0)
    widget.setYRange(0.0, 10.0, padding=0)
    widget.show()
    qtbot.waitExposed(widget)
    return widget


def _lit(plot) -> np.ndarray:  # type: ignore[no-untyped-def]
    QApplication.processEvents()
    image = plot.viewport().grab().toImage()
    image = image.convertToFormat(image.Format.Format_RGB32)
    array = np.frombuffer(image.constBits(), dtype=np.uint8).reshape(image.height(), image.width(), 4)
    return np.argwhere(array[:, :, :3].max(axis=2) > 120)  # (row, column) of bright pixels


def test_labels_are_drawn_where_their_anchors_put_them_and_not_when_hidden(plot) -> None:  # type: ignore[no-untyped-def]
    layer = SiteLabelLayer()
    plot.addItem(layer, ignoreBounds=True)
    label = layer.new_label()
    label.setText("turn")
    label.setPos(5.0, 5.0)
    assert len(_lit(plot)) == 0, "a new label is hidden"
    label.setAnchor((0.5, 1.25))  # centred above its point, as the editor places a peak's
    label.show()
    lit = _lit(plot)
    assert len(lit)
    at = plot.getViewBox().mapViewToDevice(QPointF(5.0, 5.0))
    rows, columns = lit[:, 0], lit[:, 1]
    assert rows.max() < at.y() and at.y() - rows.min() < 40  # above the point, close to it
    assert abs((columns.min() + columns.max()) / 2.0 - at.x()) < 4  # centred on it
    label.setAnchor((0.5, -0.25))  # below a trough
    lit = _lit(plot)
    assert lit[:, 0].min() > at.y()
    label.hide()
    assert len(_lit(plot)) == 0
    assert not label.isVisible()


def test_each_label_has_its_tooltip_on_hover_and_no_scene_item_of_its_own(plot) -> None:  # type: ignore[no-untyped-def]
    layer = SiteLabelLayer()
    plot.addItem(layer, ignoreBounds=True)
    items_before = len(plot.scene().items())
    labels = []
    for i, (text, tip) in enumerate((("anticipation", "Anticipation: ..."), ("turn", "Turn: ..."))):
        label = layer.new_label()
        label.setText(text)
        label.setToolTip(tip)
        label.setAnchor((0.5, 0.5))
        label.setPos(2.0 + 6.0 * i, 5.0)
        label.show()
        labels.append(label)
    _lit(plot)
    assert len(plot.scene().items()) == items_before
    for label in labels:
        scene = plot.getViewBox().mapViewToScene(label.pos())
        assert layer.label_at(scene) is label
    assert layer.label_at(plot.getViewBox().mapViewToScene(QPointF(5.0, 9.0))) is None


def test_hovering_a_principle_label_in_the_editor_gives_its_name(window) -> None:  # type: ignore[no-untyped-def]
    from PySide6.QtCore import Qt

    from engine.method.explain import PRINCIPLE_NAMES
    from tests.app.ui_events import mouse_move

    pg.setConfigOption("mouseRateLimit", -1)
    editor = window.curve_editor
    window.document.set_selection(["waist"])
    QApplication.processEvents()
    assert editor.site_labels._boxes, "the editor's labels are drawn by the layer"
    box, label = editor.site_labels._boxes[0]
    viewport = editor.plot.viewport()
    mouse_move(viewport, QPointF(box.center()), buttons=Qt.MouseButton.NoButton)
    QApplication.processEvents()
    assert editor.site_labels.toolTip() == PRINCIPLE_NAMES[label.toPlainText()]
    mouse_move(viewport, QPointF(box.center().x(), box.center().y() + 80.0), buttons=Qt.MouseButton.NoButton)
    QApplication.processEvents()
    assert editor.site_labels.toolTip() == ""
