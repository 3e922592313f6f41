"""Jumping between keys and the preview range."""

from __future__ import annotations

import numpy as np
import pytest

from engine.edits.navigation import (
    PreviewRange,
    jump_target,
    key_times,
    playback_span,
    range_from_span,
    range_of_keys,
)
from engine.errors import EditError
from engine.model.motion import Motion


def test_key_times_merge_the_channels(motion: Motion) -> None:
    times = key_times(motion, [("waist", "x"), ("arm", "z")])
    np.testing.assert_array_equal(times, [0, 4, 16, 32])
    assert key_times(motion, []).size == 0
    assert key_times(motion, [("nobody", "x")]).size == 0


def test_jump_target_next_and_previous(motion: Motion) -> None:
    times = key_times(motion, motion.channel_keys())  # 0 4 8 16 24 32
    assert jump_target(times, 0.0, 1) == 4.0
    assert jump_target(times, 5.5, 1) == 8.0
    assert jump_target(times, 8.0, 1) == 16.0  # the key under the playhead is not a target
    assert jump_target(times, 8.0, -1) == 4.0
    assert jump_target(times, 32.0, 1) is None
    assert jump_target(times, 0.0, -1) is None
    with pytest.raises(ValueError):
        jump_target(times, 0.0, 0)


def test_preview_range_rules(motion: Motion) -> None:
    assert range_from_span(10.4, 3.2, (0, 32)) == PreviewRange(3.0, 11.0)
    assert range_from_span(-5, 100, (0, 32)) == PreviewRange(0.0, 32.0)
    assert range_from_span(5.0, 5.0, (0, 32)) is None
    assert range_from_span(40, 50, (0, 32)) is None
    assert range_of_keys(motion, {(("waist", "x"), 1), (("arm", "x"), 3)}) == PreviewRange(16.0, 24.0)
    assert range_of_keys(motion, {(("waist", "x"), 1)}) is None
    assert range_of_keys(motion, set()) is None
    with pytest.raises(EditError, match="start before"):
        PreviewRange(5.0, 2.0)
    with pytest.raises(EditError, match="finite"):
        PreviewRange(float("nan"), 2.0)
    assert PreviewRange(3.0, 11.0).label() == "3-11"
    assert PreviewRange(3.0, 11.0).contains(11.0) and not PreviewRange(3.0, 11.0).contains(12.0)


def test_playback_span() -> None:
    assert playback_span((0, 32), None) == (0, 32)
    assert playback_span((0, 32), PreviewRange(4, 12)) == (4, 12)
    assert playback_span((0, 10), PreviewRange(4, 40)) == (4, 10)
