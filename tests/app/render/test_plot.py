from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from PIL import Image

from app.render.export import ExportError
from app.render.plot import curve_figure, export_plot, plotted_axes
from engine.emphasis import EmphasisResult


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
