from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from PIL import Image

from app.render import plot
from app.render.export import ExportCancelledError, ExportError
from app.render.plot import curve_figure, export_plot, plotted_axes
from engine.method.emphasis import EmphasisResult, emphasize


def test_png_plot_is_written(arch: EmphasisResult, tmp_path: Path) -> None:
    out = export_plot(arch, tmp_path / "chest.png", "chest", "x")
    assert out.stat().st_size > 10_000
    with Image.open(out) as image:
        assert image.size[0] > 600 and image.size[1] > 300
    assert list(tmp_path.iterdir()) == [out]


def test_svg_plot_parses_and_names_the_principles(arch: EmphasisResult, tmp_path: Path) -> None:
    out = export_plot(arch, tmp_path / "arm.svg", "upper_arm_l")
    root = ET.parse(out).getroot()
    assert root.tag.endswith("svg")
    text = out.read_text(encoding="utf-8")
    for word in ("anticipation", "turn", "reaction"):
        assert word in text


def test_the_figure_has_a_panel_per_axis_and_one_for_the_size(arch: EmphasisResult,
                                                             punch: EmphasisResult) -> None:
    assert plotted_axes(arch, "upper_arm_l") == ["x", "z"]
    assert len(curve_figure(arch, "upper_arm_l").axes) == 2
    assert len(curve_figure(arch, "upper_arm_l", "z").axes) == 1
    # forearm_l of the punch has shape emphasis: angle panel + size panel.
    fig = curve_figure(punch, "forearm_l", "x")
    assert len(fig.axes) == 2
    labels = {t.get_text() for t in fig.axes[1].texts}
    assert any(s.startswith("stretch") for s in labels) and any(s.startswith("squash") for s in labels)


def test_bad_objects_and_axes_are_clear_errors(arch: EmphasisResult, tmp_path: Path) -> None:
    with pytest.raises(ExportError, match="no object 'elbow'.*chest"):
        plotted_axes(arch, "elbow")
    with pytest.raises(ExportError, match="no keys on axis y; keyed axes: x, z"):
        plotted_axes(arch, "upper_arm_l", "y")
    with pytest.raises(ExportError, match="unknown output type"):
        export_plot(arch, tmp_path / "plot.pdf", "chest")
    assert list(tmp_path.iterdir()) == []


def test_few_control_points_are_each_labelled(arch: EmphasisResult) -> None:
    fig = curve_figure(arch, "chest", "x")
    (ax,) = fig.axes
    sites = arch.channel("chest", "x").sites
    assert 0 < len(sites) <= plot.MAX_LABELLED_SITES
    labels = [t.get_text() for t in ax.texts if t.get_text()]  # turn arrows are text-less
    assert sorted(labels) == sorted(s.kind for s in sites)
    assert ax.get_legend().get_title().get_text() == ""


def test_many_control_points_are_markers_without_labels(arch: EmphasisResult,
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(plot, "MAX_LABELLED_SITES", 2)
    fig = curve_figure(arch, "chest", "x")
    (ax,) = fig.axes
    assert len(ax.texts) == 0  # no per-site labels or arrows
    legend = ax.get_legend()
    assert legend.get_title().get_text() == "3 control points: labels omitted (a figure labels at most 2)"
    entries = [t.get_text() for t in legend.get_texts()]
    assert entries == ["unemphasised", "emphasised", "key", "anticipation (1)", "turn (1)", "reaction (1)"]
    # One marker series per principle, the turns' moves one collection: no artist per site.
    sites = arch.site_arrays("chest", "x")
    for name, (marker, _color) in plot.SITE_STYLE.items():
        (series,) = [line for line in ax.lines if line.get_label().startswith(name)]
        assert series.get_marker() == marker
        chosen = [i for i in range(len(sites)) if sites.record(i).kind == name]
        assert list(series.get_xdata()) == [sites.time[i] for i in chosen]
        assert list(series.get_ydata()) == [sites.angle[i] for i in chosen]
    (moves,) = ax.collections  # the turn's move: from its key's angle to the turned angle
    (segment,) = moves.get_segments()
    turn = next(sites.record(i) for i in range(len(sites)) if sites.record(i).kind == "turn")
    key_angle = float(arch.channel("chest", "x").original.values[turn.key])
    assert segment.tolist() == [[turn.time, key_angle], [turn.time, turn.angle]]


def test_a_figure_labels_its_sparsest_panels_within_the_budget(punch: EmphasisResult,
                                                               monkeypatch: pytest.MonkeyPatch) -> None:
    assert plot.labelled_panels([3, 40, 10]) == [True, False, True]
    assert plot.labelled_panels([10, 15, 25]) == [True, True, False]
    assert plot.labelled_panels([0, 0, 30]) == [True, True, True]
    assert plot.labelled_panels([31]) == [False]
    assert plot.labelled_panels([121, 203, 473]) == [False, False, False]  # the CMU LeftUpLeg
    # forearm_l of the punch: 2 turns on x, 2 size changes; a budget of 2 labels the angle panel.
    monkeypatch.setattr(plot, "MAX_LABELLED_SITES", 2)
    angle, size = curve_figure(punch, "forearm_l", "x").axes
    # At the demo's angle rates 0 the turns leave the curve as it is: not labelled as emphasis.
    assert [t.get_text() for t in angle.texts if t.get_text()] == []
    turning = emphasize(punch.motion.with_settings(punch.motion.settings.updated(a_rate=0.5)))
    angle, size = curve_figure(turning, "forearm_l", "x").axes
    assert sorted(t.get_text() for t in angle.texts if t.get_text()) == ["turn", "turn"]
    assert len(size.texts) == 0
    assert size.get_legend().get_title().get_text() == (
        "2 stretch and squash keys: labels omitted (a figure labels at most 2)")
    (keys,) = [line for line in size.lines if line.get_label() == "size key"]
    assert len(keys.get_xdata()) == len(punch.shapes["forearm_l"].keys)


def test_a_long_capture_plots_without_a_label_per_site_and_a_fixed_legend_above_each_panel(
        cmu_bvh: Path, tmp_path: Path) -> None:
    # What made this plot slow (~55 s) was a text label per control point and the legend's
    # "best" placement search; both are checked as such, not by a timing that a loaded
    # machine would break (its time is a benchmark's business).
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from engine.formats.io import load_motion
    from engine.method.emphasis import emphasize

    result = emphasize(load_motion(cmu_bvh, "auto"))  # per-channel keys: hundreds of sites
    counts = [len(result.site_arrays("LeftUpLeg", a)) for a in "xyz"]
    assert min(counts) > plot.MAX_LABELLED_SITES  # 121, 203 and 473 control points
    out = export_plot(result, tmp_path / "walk.svg", "LeftUpLeg")
    fig = curve_figure(result, "LeftUpLeg")
    FigureCanvasAgg(fig).draw()
    for ax, count in zip(fig.axes, counts, strict=True):
        assert len(ax.texts) == 0 and len(ax.lines) <= 6 and len(ax.collections) <= 1
        legend = ax.get_legend()
        assert legend.get_title().get_text().startswith(f"{count} control points: labels omitted")
        # Above the panel, clear of the curves (and no "best" search).
        assert legend.get_window_extent().y0 >= ax.get_window_extent().y1 - 1
    assert "labels omitted" in out.read_text(encoding="utf-8")


def test_plot_progress_goes_panel_by_panel_and_cancel_leaves_no_file(punch: EmphasisResult,
                                                                     tmp_path: Path) -> None:
    seen: list[tuple[int, int]] = []
    export_plot(punch, tmp_path / "arm.png", "forearm_l", "x", progress=lambda d, t: seen.append((d, t)))
    assert seen == [(1, 3), (2, 3), (3, 3)]  # angle panel, size panel, written

    def cancel(done: int, total: int) -> None:
        raise ExportCancelledError

    with pytest.raises(ExportCancelledError):
        export_plot(punch, tmp_path / "cancelled.png", "forearm_l", "x", progress=cancel)
    assert [p.name for p in tmp_path.iterdir()] == ["arm.png"]
