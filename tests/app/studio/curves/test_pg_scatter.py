"""app/studio/curves/pg_scatter.py reaches into pyqtgraph's ScatterPlotItem: each helper gives the
same item state as pyqtgraph's public setters, so a pyqtgraph that changes its internals
fails here, not in the editor (pyproject.toml pins the tested range)."""

from __future__ import annotations

import importlib.metadata

import numpy as np
import pyqtgraph as pg
import pytest
from PySide6.QtCore import QPointF
from PySide6.QtWidgets import QApplication

from app.studio.curves.pg_scatter import (
    CachedBoundsScatter,
    move_points,
    points_at,
    replace_points,
    restyle_points,
    set_styled_points,
    show_points,
    styled_like,
)

pytestmark = pytest.mark.gui


def _scatter(qtbot) -> tuple[pg.PlotWidget, pg.ScatterPlotItem]:  # type: ignore[no-untyped-def]
    plot = pg.PlotWidget()
    qtbot.addWidget(plot)
    scatter = pg.ScatterPlotItem(x=[0.0, 1.0, 2.0], y=[0.0, 1.0, 0.0], size=10, brush="r",
                                 data=np.arange(3))
    plot.addItem(scatter)
    return plot, scatter


def test_the_installed_pyqtgraph_is_in_the_tested_range() -> None:
    major, minor = (int(p) for p in importlib.metadata.version("pyqtgraph").split(".")[:2])
    assert (0, 13) <= (major, minor) <= (0, 14)


def test_move_points_matches_set_data(qtbot) -> None:  # type: ignore[no-untyped-def]
    plot_a, moved = _scatter(qtbot)
    plot_b, reference = _scatter(qtbot)
    move_points(moved, np.array([5.0, 6.0, 7.0]), np.array([1.0, 2.0, 3.0]))
    reference.setData(x=[5.0, 6.0, 7.0], y=[1.0, 2.0, 3.0], size=10, brush="r", data=np.arange(3))
    np.testing.assert_array_equal(moved.getData()[0], reference.getData()[0])
    np.testing.assert_array_equal(moved.getData()[1], reference.getData()[1])
    assert moved.dataBounds(0) == reference.dataBounds(0) == (5.0, 7.0)  # the cached bounds are dropped
    assert list(moved.data["data"]) == [0, 1, 2]  # point data kept


def test_show_and_restyle_points_match_the_public_setters(qtbot) -> None:  # type: ignore[no-untyped-def]
    plot_a, shown = _scatter(qtbot)
    show_points(shown, np.array([True, False, True]))
    plot_b, reference = _scatter(qtbot)
    reference.setPointsVisible(np.array([True, False, True]))
    np.testing.assert_array_equal(shown.data["visible"], reference.data["visible"])
    before = shown.data["brush"][0]
    restyle_points(shown, np.array([1], dtype=np.intp), np.array([pg.mkBrush("b")], dtype=object))
    assert shown.data["brush"][1].color() == pg.mkBrush("b").color()
    assert shown.data["brush"][0] is before  # the others are not restyled


def test_points_at_finds_the_point_under_a_position(qtbot) -> None:  # type: ignore[no-untyped-def]
    plot, scatter = _scatter(qtbot)
    plot.resize(400, 300)
    plot.show()
    qtbot.waitExposed(plot)
    plot.setRange(xRange=(-1.0, 3.0), yRange=(-1.0, 2.0), padding=0)
    qtbot.wait(50)
    assert points_at(scatter, QPointF(1.0, 1.0)).tolist() == [1]
    assert points_at(scatter, QPointF(1.5, -0.5)).tolist() == []


def test_cached_bounds_follow_every_change_pyqtgraph_would_see(qtbot) -> None:  # type: ignore[no-untyped-def]
    plot = pg.PlotWidget()
    qtbot.addWidget(plot)
    cached = CachedBoundsScatter(x=[0.0, 1.0, 2.0], y=[0.0, 1.0, 0.0], size=10, brush="r")
    plain = pg.ScatterPlotItem(x=[0.0, 1.0, 2.0], y=[0.0, 1.0, 0.0], size=10, brush="r")
    for item in (cached, plain):
        plot.addItem(item)
    plot.resize(400, 300)
    plot.show()
    qtbot.waitExposed(plot)

    def same() -> bool:
        return cached.boundingRect() == plain.boundingRect() and not cached.boundingRect().isEmpty()

    assert same()
    calls: list[int] = []
    pixel_vectors = cached.pixelVectors
    cached.pixelVectors = lambda *a: (calls.append(1), pixel_vectors(*a))[1]  # type: ignore[method-assign]
    cached.boundingRect()
    cached.boundingRect()
    assert calls == [], "asked again without a change: remembered"
    for change in (
        lambda item: move_points(item, np.array([4.0, 5.0, 9.0]), np.array([1.0, -2.0, 3.0])),  # moved
        lambda item: item.setData(x=[1.0, 2.0], y=[3.0, 4.0], size=10, brush="r"),  # new points
        lambda item: item.setSize(30),  # a larger symbol: more padding
        lambda item: None,  # (the view changes below)
    ):
        change(cached)
        change(plain)
        assert same()
    plot.getViewBox().setRange(xRange=(-10.0, 30.0), yRange=(-5.0, 5.0), padding=0)  # zoomed: new pixel size
    QApplication.processEvents()
    assert same()
    plot.resize(800, 200)
    QApplication.processEvents()
    assert same()


def test_replace_points_matches_set_data(qtbot) -> None:  # type: ignore[no-untyped-def]
    plot = pg.PlotWidget()
    qtbot.addWidget(plot)
    red, blue = pg.mkBrush("r"), pg.mkBrush("b")
    replaced = pg.ScatterPlotItem(x=[0.0, 1.0, 2.0], y=[0.0, 1.0, 0.0], size=10,
                                  brush=np.array([red, blue, red], dtype=object))
    reference = pg.ScatterPlotItem(size=10)
    for item in (replaced, reference):
        plot.addItem(item)
    x, y = np.array([3.0, 4.0, 5.0, 6.0]), np.array([1.0, 2.0, 3.0, 4.0])
    replace_points(replaced, x, y, np.array([1, 0, 0, 1], dtype=np.intp))
    reference.setData(x=x, y=y, size=10, brush=np.array([blue, red, red, blue], dtype=object))
    np.testing.assert_array_equal(replaced.getData()[0], reference.getData()[0])
    np.testing.assert_array_equal(replaced.getData()[1], reference.getData()[1])
    assert [b is blue for b in replaced.data["brush"]] == [True, False, False, True]
    kept = replaced.data["sourceRect"].copy()
    replaced.data["sourceRect"] = 0
    replaced.updateSpots()  # looked up afresh in its own atlas: the copied rects were its styles'
    np.testing.assert_array_equal(replaced.data["sourceRect"], kept)
    assert replaced.data["visible"].all() and not replaced.data["hovered"].any()
    assert replaced.dataBounds(0) == reference.dataBounds(0) == (3.0, 6.0)  # the cached bounds are dropped


def test_replace_points_styles_the_points_without_a_drawn_style(qtbot) -> None:  # type: ignore[no-untyped-def]
    plot = pg.PlotWidget()
    qtbot.addWidget(plot)
    red, blue = pg.mkBrush("r"), pg.mkBrush("b")
    scatter = pg.ScatterPlotItem(x=[0.0, 1.0], y=[0.0, 1.0], size=10,
                                 symbol=np.array(["o", "o"], dtype=object),
                                 brush=np.array([red, red], dtype=object), data=np.array([7, 8]))
    plot.addItem(scatter)
    symbols = np.array(["o", "s", "o"], dtype=object)
    brushes = np.array([red, blue, blue], dtype=object)
    like = styled_like(scatter, symbols, brushes)
    assert like.tolist() == [0, -1, -1]
    replace_points(scatter, [4.0, 5.0, 6.0], [1.0, 2.0, 3.0], like, np.array([1, 2, 3]), symbols, brushes)
    assert scatter.data["symbol"].tolist() == ["o", "s", "o"]
    assert [b is blue for b in scatter.data["brush"]] == [False, True, True]
    assert scatter.data["data"].tolist() == [1, 2, 3] and scatter.getData()[0].tolist() == [4.0, 5.0, 6.0]
    kept = scatter.data["sourceRect"].copy()
    assert (kept["w"] > 0).all(), "the new styles were looked up in the atlas"
    scatter.data["sourceRect"] = 0
    scatter.updateSpots()
    np.testing.assert_array_equal(scatter.data["sourceRect"], kept)
    with pytest.raises(ValueError):
        replace_points(scatter, [0.0], [0.0], np.array([-1]))


def test_set_styled_points_matches_set_data(qtbot) -> None:  # type: ignore[no-untyped-def]
    plot = pg.PlotWidget()
    qtbot.addWidget(plot)
    red, blue = pg.mkBrush("r"), pg.mkBrush("b")
    thin, wide = pg.mkPen("w", width=1.0), pg.mkPen("y", width=3.0)
    styled = pg.ScatterPlotItem(x=[9.0], y=[9.0], size=11, brush=red)  # old points, replaced
    reference = pg.ScatterPlotItem(size=11)
    for item in (styled, reference):
        plot.addItem(item)
    x, y = np.arange(6.0), np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    pens = np.array([thin, thin, wide, wide, thin, wide], dtype=object)
    brushes = np.array([red, blue, red, red, red, blue], dtype=object)
    symbols = np.array(["o", "s", "o", "t", "o", "s"], dtype=object)
    data = np.array([10, 11, 12, 13, 14, 15])
    set_styled_points(styled, x, y, data, pens=pens, brushes=brushes, symbols=symbols)
    reference.setData(x=x, y=y, data=data, pen=pens, brush=brushes, symbol=symbols)
    for field in ("x", "y", "data", "size", "symbol", "visible", "hovered"):
        assert styled.data[field].tolist() == reference.data[field].tolist(), field
    for field in ("pen", "brush"):  # the very objects given, as setData keeps them
        assert all(a is b for a, b in zip(styled.data[field], reference.data[field], strict=True))
    kept = styled.data["sourceRect"].copy()
    assert (kept["w"] > 0).all()
    styled.data["sourceRect"] = 0
    styled.updateSpots()  # looked up afresh: every point has its own style's atlas rect
    np.testing.assert_array_equal(styled.data["sourceRect"], kept)
    assert styled.dataBounds(0) == reference.dataBounds(0) == (0.0, 5.0)
    assert styled._maxSpotPxWidth == reference._maxSpotPxWidth
    set_styled_points(styled, np.zeros(0), np.zeros(0), np.zeros(0), brushes=np.zeros(0, dtype=object))
    assert len(styled.data) == 0


def _plot_of(qtbot, scatter: pg.ScatterPlotItem) -> pg.PlotWidget:  # type: ignore[no-untyped-def]
    plot = pg.PlotWidget()
    qtbot.addWidget(plot)
    plot.resize(420, 300)
    plot.addItem(scatter)
    plot.show()
    qtbot.waitExposed(plot)
    for _ in range(3):
        QApplication.processEvents()
    return plot


def _painted(plot: pg.PlotWidget, view: tuple[float, float, float, float]):  # type: ignore[no-untyped-def]
    plot.setRange(xRange=view[:2], yRange=view[2:], padding=0.0)
    for _ in range(3):
        QApplication.processEvents()
    return plot.viewport().grab().toImage()


def test_the_cached_scatters_paint_draws_pyqtgraphs_pixels(qtbot) -> None:  # type: ignore[no-untyped-def]
    """CachedBoundsScatter's own paint (pixel-sized symbols from the atlas) gives exactly the
    picture of pyqtgraph's: mixed symbols, sizes and brushes, hidden points, points beyond the
    view, a moved and a restyled point, and data-sized symbols (pyqtgraph's paint itself)."""
    rng = np.random.default_rng(3)
    n = 300
    x, y = rng.uniform(-2.0, 12.0, n), rng.uniform(-3.0, 8.0, n)
    symbols = np.array(["o", "s", "t", "d", "+"], dtype=object)[rng.integers(0, 5, n)]
    brushes = [pg.mkBrush(c) for c in ("r", "g", "b")]
    brush = np.array([brushes[i] for i in rng.integers(0, 3, n)], dtype=object)
    sizes = rng.integers(5, 16, n).astype(float)
    visible = rng.random(n) < 0.8

    def made(kind, px_mode=True):  # type: ignore[no-untyped-def]
        item = kind(x=x, y=y, symbol=symbols, brush=brush, size=sizes, pen=pg.mkPen("w"), pxMode=px_mode)
        item.setPointsVisible(visible)
        return item

    ours, theirs = made(CachedBoundsScatter), made(pg.ScatterPlotItem)
    plots = (_plot_of(qtbot, ours), _plot_of(qtbot, theirs))
    views = ((0.0, 10.0, 0.0, 5.0), (-5.0, 15.0, -4.0, 9.0), (3.0, 3.5, 1.0, 1.2))
    for view in views:
        mine, reference = (_painted(plot, view) for plot in plots)
        assert mine == reference, view
    for item in (ours, theirs):
        move_points(item, x + 0.37, y - 0.21)
        restyle_points(item, np.array([0, 5], dtype=np.intp), np.array(brushes[:2], dtype=object))
    for view in views:
        mine, reference = (_painted(plot, view) for plot in plots)
        assert mine == reference, view
    plots = (_plot_of(qtbot, made(CachedBoundsScatter, px_mode=False)),
             _plot_of(qtbot, made(pg.ScatterPlotItem, px_mode=False)))
    mine, reference = (_painted(plot, views[0]) for plot in plots)
    assert mine == reference
