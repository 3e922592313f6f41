"""The dope-sheet strip: ticks, clicks and tick drags."""

from __future__ import annotations

import numpy as np
import pytest

from engine.edits.dope_sheet import keys_at, tick_drag, tick_near, ticks
from engine.model.motion import Motion


def test_ticks_count_and_highlight(motion: Motion) -> None:
    channels = motion.channel_keys()
    out = ticks(motion, channels, {(("arm", "x"), 2)})
    np.testing.assert_array_equal(out.times, [0, 4, 8, 16, 24, 32])
    np.testing.assert_array_equal(out.counts, [2, 1, 1, 3, 1, 1])
    np.testing.assert_array_equal(out.selected, [False, False, False, True, False, False])
    empty = ticks(motion, [], set())
    assert empty.times.size == 0 and empty.selected.size == 0


def test_click_selects_the_frame(motion: Motion) -> None:
    channels = motion.channel_keys()
    assert keys_at(motion, channels, 16.0) == {(("waist", "x"), 1), (("arm", "x"), 2), (("arm", "z"), 1)}
    assert keys_at(motion, [("waist", "x")], 16.0) == {(("waist", "x"), 1)}
    assert keys_at(motion, channels, 15.0) == frozenset()
    times = ticks(motion, channels, set()).times
    assert tick_near(times, 15.4, 1.0) == 16.0
    assert tick_near(times, 12.0, 1.0) is None
    assert tick_near(np.zeros(0), 1.0, 1.0) is None


def test_tick_drag_moves_time_only_and_stops_at_neighbours(motion: Motion) -> None:
    selected = keys_at(motion, motion.channel_keys(), 16.0)
    session = tick_drag(motion, selected, 16.0)
    moved = session.moved(2.4, 0.0)
    assert moved.rotations[("waist", "x")].times.tolist() == [0, 18, 32]
    assert moved.rotations[("arm", "x")].times.tolist() == [0, 8, 18, 24]
    assert moved.rotations[("arm", "x")].values.tolist() == motion.rotations[("arm", "x")].values.tolist()
    far = session.moved(50.0, 0.0)  # arm.x's next key is at 24: stops a frame before it
    assert far.rotations[("arm", "x")].times.tolist() == [0, 8, 23, 24]
    assert motion.rotations[("waist", "x")].times.tolist() == [0, 16, 32]  # input unchanged
    with pytest.raises(ValueError):
        tick_drag(motion, set(), 16.0)


def test_ticks_take_the_selection_grouped_by_channel(motion: Motion) -> None:
    from engine.edits.selection import by_channel

    channels = motion.channel_keys()
    for selected in (set(), {(channels[0], 1)}, {(key, i) for key in channels[:2] for i in (0, 2)}):
        plain, grouped = ticks(motion, channels, selected), ticks(motion, channels, by_channel(selected))
        assert plain.selected.tolist() == grouped.selected.tolist()
        assert plain.times.tolist() == grouped.times.tolist()
        assert plain.counts.tolist() == grouped.counts.tolist()
    assert ticks(motion, channels, {channels[0]: []}).selected.sum() == 0
