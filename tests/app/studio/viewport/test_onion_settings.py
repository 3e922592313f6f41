"""Onion skin settings: how many figures and how far apart (frames or seconds), kept in the
studio's settings; by default in seconds, so a 120 fps capture's ghosts do not pile up."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from app.studio.viewport import onion
from app.studio.viewport.onion import (
    COUNT_KEY,
    OnionSettings,
    OnionSettingsDialog,
    load_onion_settings,
    onion_frames,
)
from tests.app.conftest import make_settings

pytestmark = [pytest.mark.gui]


def test_the_default_spacing_is_a_time_so_120_fps_spreads_its_ghosts() -> None:
    default = OnionSettings()
    assert default.unit == "seconds" and default.count == 3
    assert default.step(24.0) == pytest.approx(2.0)  # the demos: as before, every 2nd frame
    assert default.step(120.0) == pytest.approx(10.0)  # a capture: as far apart in time
    frames, before = onion_frames(600.0, default.count, 0.0, 2751.0, default.step(120.0))
    np.testing.assert_allclose(frames, [570.0, 580.0, 590.0, 610.0, 620.0, 630.0])
    assert before == 3
    assert OnionSettings(4, 3.0, "frames").step(120.0) == 3.0
    with pytest.raises(ValueError, match="count"):
        OnionSettings(0)
    with pytest.raises(ValueError, match="spacing"):
        OnionSettings(3, 0.0)


def test_the_settings_are_kept_and_read_back(make_window, settings_file: Path,  # type: ignore[no-untyped-def]
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    window = make_window()
    assert window.viewport.onion_settings == OnionSettings()
    assert "3 before and after, every 0.0833 s" in window.onion_action.text()

    def answer(dialog: OnionSettingsDialog) -> bool:
        dialog.count_box.setValue(5)
        dialog.unit_box.setCurrentIndex(dialog.unit_box.findData("frames"))
        assert dialog.spacing_box.value() == pytest.approx(2.0)  # 1/12 s at 24 fps, converted
        dialog.spacing_box.setValue(4.0)
        return True

    monkeypatch.setattr(onion, "ask_onion_settings", answer)
    assert window.onion_menu.edit()
    assert window.viewport.onion_settings == OnionSettings(5, 4.0, "frames")
    window.onion_action.setChecked(True)
    assert window.viewport.onion == 5
    assert "5 before and after, every 4 frames" in window.onion_action.text()
    window.settings.sync()
    assert load_onion_settings(make_settings(settings_file)) == OnionSettings(5, 4.0, "frames")
    # A new window reads them back.
    again = make_window(settings=make_settings(settings_file))
    assert again.viewport.onion_settings == OnionSettings(5, 4.0, "frames")


def test_unreadable_settings_fall_back_to_the_defaults(settings_file: Path) -> None:
    settings = make_settings(settings_file)
    settings.setValue(COUNT_KEY, "many")
    assert load_onion_settings(settings) == OnionSettings()
