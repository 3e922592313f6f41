"""The viewport's motion trails: View > Motion trails (Ctrl+T) and the length."""

from __future__ import annotations

import numpy as np
import pytest

from app.render.trails import EMPHASISED_COLOR
from tests.app.studio.viewport.test_viewport import grab

pytestmark = [pytest.mark.gui, pytest.mark.gl]



def _emphasised_colour(pixels: np.ndarray) -> np.ndarray:
    want = np.array([round(255 * c) for c in EMPHASISED_COLOR[:3]], dtype=np.int16)
    return np.abs(pixels[..., :3].astype(np.int16) - want).max(axis=2) <= 40


def test_the_view_menu_toggles_trails_and_sets_their_length(window, viewport) -> None:  # type: ignore[no-untyped-def]
    menu = window.trail_menu
    assert menu.title() == "Motion &trails"
    assert menu.menuAction() in window.menuBar().actions()[2].menu().actions()  # under View
    viewport.playhead.set_frame(24.0)
    before = grab(viewport)
    menu.set_length(6.0)
    assert viewport.trails.enabled and menu.toggle.isChecked()
    short = grab(viewport)
    changed = np.any(short != before, axis=2)
    half = short.shape[1] // 2
    assert 100 < changed.sum() < 0.05 * changed.size
    # The emphasised path (coloured) only in the right panel.
    assert _emphasised_colour(short[:, half:])[changed[:, half:]].sum() > 20
    assert _emphasised_colour(short[:, :half])[changed[:, :half]].sum() == 0
    menu.set_length(24.0)
    assert viewport.trails.length == 24.0 and menu.length_actions[24.0].isChecked()
    longer = grab(viewport)
    assert np.any(longer != before, axis=2).sum() > changed.sum()  # a longer trail covers more
    menu.toggle.trigger()
    assert not viewport.trails.enabled
    assert np.array_equal(grab(viewport), before)
