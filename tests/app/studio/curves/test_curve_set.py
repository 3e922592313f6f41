"""app/studio/curves/curve_set.py: a dashed curve changed in part rebuilds only the pieces it
changed, and draws exactly the pixels of the whole curve drawn afresh."""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
import pytest
from PySide6.QtCore import QRectF
from PySide6.QtGui import QImage, QPainter
from PySide6.QtWidgets import QStyleOptionGraphicsItem

from app.studio.curves.curve_set import PIECE_SAMPLES, CurveSet, dash_mask
from app.studio.curves.dashed_paths import DashTemplate

pytestmark = pytest.mark.gui

COUNT = 1500


def _curves(qtbot) -> CurveSet:  # type: ignore[no-untyped-def]
    curves = CurveSet()
    curves.set_curves(["a", "b"], [pg.mkPen((230, 80, 70), width=1.0), pg.mkPen((80, 140, 255), width=1.0)])
    x = np.linspace(0.0, 300.0, COUNT)
    curves.set_grid(x, dash_mask(COUNT, 300.0, 1400.0))
    return curves


def _image(curves: CurveSet) -> QImage:
    image = QImage(700, 300, QImage.Format.Format_ARGB32_Premultiplied)
    image.fill(0)
    painter = QPainter(image)
    painter.setWindow(QRectF(0.0, -60.0, 300.0, 120.0).toRect())  # data units onto the image
    curves.paint(painter, QStyleOptionGraphicsItem())
    painter.end()
    return image


def _rows(seed: float) -> dict[str, np.ndarray]:
    x = np.linspace(0.0, 300.0, COUNT)
    return {"a": 40.0 * np.sin(x / (17.0 + seed)), "b": 30.0 * np.cos(x / (11.0 + seed))}


def test_a_dashed_curve_is_drawn_in_pieces_that_start_where_dashes_start(qtbot) -> None:  # type: ignore[no-untyped-def]
    curves = _curves(qtbot)
    pieces = curves._pieces
    assert len(pieces) >= COUNT // PIECE_SAMPLES - 1 and pieces[0][0] == 0 and pieces[-1][1] == COUNT
    assert all(a[1] == b[0] for a, b in zip(pieces, pieces[1:], strict=False))
    assert all(not curves.connect[lo - 1] for lo, _hi in pieces[1:]), "no segment spans two pieces"


def test_a_change_in_part_rebuilds_its_pieces_and_draws_the_whole_curves_pixels(qtbot, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    curves = _curves(qtbot)
    rows = _rows(0.0)
    curves.set_values(rows)
    _image(curves)
    built: list[int] = []
    real = DashTemplate.path  # every dashed path (or piece) is built by its template
    monkeypatch.setattr(DashTemplate, "path", lambda self, y: (built.append(len(y)), real(self, y))[1])
    for step, (lo, hi, lift) in enumerate(((700, 760, 9.0), (710, 730, 2.0), (100, 130, -4.0),
                                           (1400, 1500, 3.0), (0, 1500, 1.0), (200, 260, 5.0))):
        rows = {key: row.copy() for key, row in rows.items()}
        rows["a"][lo:hi] += lift
        built.clear()
        curves.set_values(rows)
        drawn = _image(curves)
        if step == 0 or step == 5:  # drawn whole before: every piece of 'a' built once
            assert sum(built) == COUNT
        elif hi - lo < COUNT // 2:
            assert built and sum(built) < COUNT // 2, "only the changed pieces of 'a' were built"
        else:
            assert built == [COUNT], "changed all over: drawn whole"
        fresh = _curves(qtbot)
        fresh.set_values(rows)
        assert drawn == _image(fresh), (lo, hi)
        assert drawn != _image(_curves(qtbot)), "the curves are in the picture"
    built.clear()
    curves.set_values({"b": rows["b"]})  # the same samples: nothing built
    _image(curves)
    assert built == []


def test_a_new_grid_draws_its_own_dashes(qtbot) -> None:  # type: ignore[no-untyped-def]
    """The dash templates belong to the grid: after a new grid (other times, other dashes) the
    curves are drawn as a fresh item on that grid draws them, never with the old dashes."""
    curves = _curves(qtbot)
    curves.set_values(_rows(0.0))
    before = _image(curves)
    for count, pixels in ((COUNT, 700.0), (COUNT - 301, 1400.0)):
        x = np.linspace(0.0, 300.0, count)
        rows = {key: row[:count] for key, row in _rows(1.0).items()}
        curves.set_grid(x, dash_mask(count, 300.0, pixels))
        curves.set_values(rows)
        fresh = CurveSet()
        fresh.set_curves(["a", "b"], [curves.pen("a"), curves.pen("b")])
        fresh.set_grid(x, dash_mask(count, 300.0, pixels))
        fresh.set_values(rows)
        drawn = _image(curves)
        assert drawn == _image(fresh) and drawn != before


def _names_drawn_as_text(curves: CurveSet) -> QImage:
    """The curves' names as drawText draws them at the item's anchor (the reference)."""
    from PySide6.QtCore import QPointF
    from PySide6.QtGui import QFontMetricsF

    image = QImage(700, 300, QImage.Format.Format_ARGB32_Premultiplied)
    image.fill(0)
    painter = QPainter(image)
    painter.setWindow(QRectF(0.0, -60.0, 300.0, 120.0).toRect())
    to_device = painter.transform()
    painter.resetTransform()
    metrics = QFontMetricsF(painter.font())
    ax, ay = CurveSet.LABEL_ANCHOR
    for key in curves.keys():
        label = curves.label(key)
        if label is None:
            continue
        x, y, text = label
        at = to_device.map(QPointF(x, y))
        painter.setPen(curves.pen(key).color())
        painter.drawText(QPointF(at.x() - ax * metrics.horizontalAdvance(text),
                                 at.y() - ay * metrics.height() + metrics.ascent()), text)
    painter.end()
    return image


def test_the_names_are_drawn_as_text_and_follow_new_names(qtbot) -> None:  # type: ignore[no-untyped-def]
    """The curves' names (laid out once per name and font, then copied) are the pixels drawText
    gives at their anchor, and a new name or place is drawn as itself, not as the old one."""
    curves = CurveSet()
    curves.set_curves(["a", "b"], [pg.mkPen((230, 80, 70)), pg.mkPen((80, 140, 255))])
    curves.set_grid(np.linspace(0.0, 300.0, 10))  # no curve values: the names alone are drawn
    for labels in ({"a": (20.3, 10.7, "waist.x"), "b": (150.0, -20.2, "chest.z")},
                   {"a": (20.3, 10.7, "waist.y"), "b": (151.5, -25.0, "chest.z")},
                   {"a": (200.0, 40.0, "waist.x"), "b": (10.0, 0.0, "a much longer name.x")}):
        curves.set_labels(labels)
        drawn = _image(curves)
        blank = QImage(drawn.size(), drawn.format())
        blank.fill(0)
        assert drawn == _names_drawn_as_text(curves) and drawn != blank
