"""Filmstrips and videos of the Cartoon Animation Filter, alone and beside the paper's figure."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import numpy as np
import pytest

from app.render.camera import Camera
from app.render.export import export_video, render_filmstrip
from app.render.headless import motion_bounds
from app.render.methods import PANEL_NAMES, Figures, frames_source
from engine.method.caf import CafSettings
from engine.method.emphasis import EmphasisResult

FRAMES = [0.0, 6.0, 10.0]


def _camera(result: EmphasisResult, aspect: float) -> Camera:
    return Camera.framing(motion_bounds(result, FRAMES), aspect=aspect)


def test_caf_filmstrip_keeps_the_original_and_changes_the_right_figure(gl_context: object,
                                                                       punch: EmphasisResult) -> None:
    size = (400, 200)
    camera = _camera(punch, 1.0)
    paper = render_filmstrip(punch, FRAMES, size, camera, samples=0, figures=Figures(labels=False))
    caf = render_filmstrip(punch, FRAMES, size, camera, samples=0, figures=Figures("caf", labels=False))
    assert caf.shape == paper.shape
    np.testing.assert_array_equal(caf[:, :200], paper[:, :200])  # the original
    row = slice(200, 400)  # frame 6: the punch is under way
    assert np.abs(caf[row, 200:].astype(int) - paper[row, 200:].astype(int)).max() > 50


def test_compare_shows_original_paper_and_caf_panels(gl_context: object, punch: EmphasisResult) -> None:
    settings = CafSettings(strength=2.0, sigma=3.0)
    panel, height = 150, 150
    camera = _camera(punch, 1.0)
    both = render_filmstrip(punch, FRAMES, (2 * panel, height), camera, samples=0,
                            figures=Figures(labels=False))
    caf = render_filmstrip(punch, FRAMES, (2 * panel, height), camera, samples=0,
                           figures=Figures("caf", settings, labels=False))
    three = render_filmstrip(punch, FRAMES, (3 * panel + 1, height), camera, samples=0,
                             figures=Figures("compare", settings, labels=False))
    assert three.shape == (len(FRAMES) * height, 3 * panel + 1, 3)
    np.testing.assert_array_equal(three[:, : 2 * panel], both)
    np.testing.assert_array_equal(three[:, 2 * panel: 3 * panel], caf[:, panel:])
    assert np.all(three[:, -1] == three[0, -1])  # the spare column is background


@pytest.mark.parametrize("method", ["caf", "compare"])
def test_every_panel_of_the_compared_layouts_carries_its_name(gl_context: object, punch: EmphasisResult,
                                                              method: str) -> None:
    """Each panel's label (the frame number and "original", then "paper", then "CAF") is drawn in its
    top-left corner: there the labelled picture has the label's dark pixels, the plain one none."""
    panel, height = 160, 160
    width = panel * (3 if method == "compare" else 2)
    camera = _camera(punch, 1.0)
    shown = Figures(method)  # type: ignore[arg-type]
    labelled = render_filmstrip(punch, [6.0], (width, height), camera, samples=0, figures=shown)
    plain = render_filmstrip(punch, [6.0], (width, height), camera, samples=0,
                             figures=Figures(method, labels=False))  # type: ignore[arg-type]
    names = PANEL_NAMES[method]
    assert names[0] == "original" and names[-1] == "CAF" and len(names) == width // panel
    with frames_source(punch, width, height, shown, camera=camera, samples=0) as source:
        with source.current():
            rects = [source.renderer.label_rect(width, height, "6  original")]
            rects += [source.renderer.label_rect(width, height, name, i * panel)
                      for i, name in enumerate(names) if i > 0]
    for x, y, w, h in rects:
        dark = (labelled[y: y + h, x: x + w].max(axis=2) < 90).sum()
        assert dark > 0.05 * w * h, (x, dark)
        assert (plain[y: y + h, x: x + w].max(axis=2) < 90).sum() < dark / 4
        assert x + w <= width and x % panel < panel // 2  # inside its panel, at the left


def test_compare_has_no_overlay(gl_context: object, punch: EmphasisResult) -> None:
    with pytest.raises(ValueError, match="no overlay"):
        frames_source(punch, 300, 100, Figures("compare"), overlay=True)


def test_unknown_method_is_refused() -> None:
    with pytest.raises(ValueError, match="unknown method"):
        Figures("magic")  # type: ignore[arg-type]


def test_compare_gif_has_every_frame_three_panels_wide(gl_context: object, punch: EmphasisResult,
                                                       tmp_path: Path) -> None:
    out = export_video(punch, tmp_path / "c.gif", (240, 80), samples=0, figures=Figures("compare"))
    frames = imageio.mimread(out)
    assert len(frames) == punch.motion.whole_frame_count()
    assert frames[0].shape[:2] == (80, 240)
