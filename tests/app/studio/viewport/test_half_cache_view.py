"""The studio's viewport puts back the character's unemphasised half while an edit changes only
the emphasis (app.render.half_cache), and draws it again when it changes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tests.app.studio.viewport.test_viewport import grab
from tests.engine.formats.skinned_gltf import write_skinned_gltf

pytestmark = [pytest.mark.gui, pytest.mark.gl]


def test_a_rate_step_puts_the_left_half_back_and_a_new_frame_draws_it(make_window, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    window = make_window()
    assert window.open_path(write_skinned_gltf(tmp_path / "tube.glb"), wait=True)
    viewport = window.viewport
    assert viewport.mesh_shown()
    viewport.playhead.set_frame(4.0)
    before = grab(viewport)
    grab(viewport)  # the same left half drawn twice: kept
    cache = viewport.renderer._half_cache
    assert cache is not None
    hits = cache.hits
    row = window.emphasis_panel.rows["a_rate"]
    row.box.setValue(row.box.value() + 0.5)
    after = grab(viewport)
    assert cache.hits > hits, "the rate step's left half was the kept copy"
    half = after.shape[1] // 2
    assert np.array_equal(after[:, :half], before[:, :half])
    assert not np.array_equal(after[:, half:], before[:, half:])
    # Another frame: the left half drawn again, the same pixels as with nothing kept.
    viewport.playhead.set_frame(8.0)
    moved = grab(viewport)
    assert not np.array_equal(moved[:, :half], before[:, :half])
    cache.forget()
    assert np.array_equal(moved, grab(viewport))
