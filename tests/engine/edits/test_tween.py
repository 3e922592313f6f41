"""engine.edits.tween: tween, blend to neighbour, push/pull from the line, ease, on hand-computed keys."""

from __future__ import annotations

import numpy as np
import pytest

from engine.edits.tween import neighbours, tween_keys
from engine.errors import EditError
from engine.model.curves import Channel
from engine.model.motion import Motion

W = ("waist", "x")
# Keys 0/0, 10/5, 20/8, 30/4, 40/20; the middle three selected: P = (0, 0), N = (40, 20).
MIDDLE = {(W, 1), (W, 2), (W, 3)}


@pytest.fixture
def keyed(motion: Motion) -> Motion:
    channel = Channel.make([0, 10, 20, 30, 40], [0, 5, 8, 4, 20], modes=[0, 2, 0, 3, 0])
    return motion.with_channel("waist", "x", channel)


def values(result_motion: Motion) -> list[float]:
    return [float(v) for v in result_motion.rotations[W].values]


def test_neighbours_are_the_nearest_unselected_keys() -> None:
    prev, nxt = neighbours(np.array([False, True, True, False, True, False]))
    assert prev.tolist() == [-1, 0, 0, 0, 3, 3]
    assert nxt.tolist() == [3, 3, 3, 5, 5, -1]
    prev, nxt = neighbours(np.array([True]))
    assert prev.tolist() == [-1] and nxt.tolist() == [-1]


@pytest.mark.parametrize(("amount", "expected"), [(-1.0, 0.0), (0.0, 10.0), (1.0, 20.0), (0.5, 15.0)])
def test_tween_puts_every_key_at_a_fraction_between_the_neighbours(keyed: Motion, amount: float,
                                                                   expected: float) -> None:
    done = tween_keys(keyed, MIDDLE, "tween", amount)
    assert values(done.motion) == [0.0, expected, expected, expected, 20.0]
    assert done.selection == MIDDLE and done.count == 3 and done.note == ""
    assert values(keyed) == [0.0, 5.0, 8.0, 4.0, 20.0]  # input untouched
    # Times, modes and handles stay.
    assert done.motion.rotations[W].times.tolist() == [0, 10, 20, 30, 40]
    assert done.motion.rotations[W].mode_codes().tolist() == [0, 2, 0, 3, 0]


def test_blend_moves_towards_the_previous_or_the_next_key(keyed: Motion) -> None:
    assert values(tween_keys(keyed, MIDDLE, "blend", -0.5).motion) == [0, 2.5, 4, 2, 20]
    assert values(tween_keys(keyed, MIDDLE, "blend", 0.5).motion) == [0, 12.5, 14, 12, 20]
    assert values(tween_keys(keyed, MIDDLE, "blend", 1.0).motion) == [0, 20, 20, 20, 20]
    unchanged = tween_keys(keyed, MIDDLE, "blend", 0.0)
    assert unchanged.motion is keyed and unchanged.count == 0


def test_push_scales_away_from_the_straight_line_between_the_neighbours(keyed: Motion) -> None:
    # L(t) = 0.5 t: 5, 10, 15 at the selected keys.
    assert values(tween_keys(keyed, MIDDLE, "push", -1.0).motion) == [0, 5, 10, 15, 20]
    assert values(tween_keys(keyed, MIDDLE, "push", -0.5).motion) == [0, 5, 9, 9.5, 20]
    assert values(tween_keys(keyed, MIDDLE, "push", 1.0).motion) == [0, 5, 6, -7, 20]
    assert tween_keys(keyed, MIDDLE, "push", 0.0).motion is keyed


def test_ease_biases_towards_one_neighbour_along_a_cubic(keyed: Motion) -> None:
    # x = 0.25, 0.5, 0.75; ease out of P: x^3; into N: 1 - (1 - x)^3; times (20 - 0).
    eased_out = values(tween_keys(keyed, MIDDLE, "ease", -1.0).motion)
    assert eased_out == pytest.approx([0, 0.3125, 2.5, 8.4375, 20])
    eased_in = values(tween_keys(keyed, MIDDLE, "ease", 1.0).motion)
    assert eased_in == pytest.approx([0, 11.5625, 17.5, 19.6875, 20])
    half = values(tween_keys(keyed, MIDDLE, "ease", 0.5).motion)
    assert half[1] == pytest.approx(5 + 0.5 * (11.5625 - 5))


def test_separate_runs_have_their_own_neighbours(keyed: Motion) -> None:
    done = tween_keys(keyed, {(W, 1), (W, 3)}, "tween", 0.0)
    assert values(done.motion) == [0, 4, 8, 14, 20]  # (0 + 8) / 2 and (8 + 20) / 2


def test_edges_use_the_one_neighbour_or_are_left_alone(keyed: Motion) -> None:
    first_two = {(W, 0), (W, 1)}  # no previous key; the next is 20/8
    assert values(tween_keys(keyed, first_two, "tween", -1.0).motion)[:2] == [8, 8]
    assert values(tween_keys(keyed, first_two, "push", -1.0).motion)[:2] == [8, 8]
    left = tween_keys(keyed, first_two, "blend", -1.0)
    assert left.motion is keyed and "2 keys" in left.note
    assert tween_keys(keyed, first_two, "ease", 1.0).motion is keyed
    everything = {(W, i) for i in range(5)}
    assert values(tween_keys(keyed, everything, "push", -1.0).motion) == [7.4] * 5  # the mean
    alone = tween_keys(keyed, everything, "tween", 0.0)
    assert alone.motion is keyed and "5 keys" in alone.note


@pytest.mark.parametrize(("tool", "amount"), [("tween", 1.5), ("blend", float("nan")), ("shove", 0.0)])
def test_bad_input_is_one_clear_error(keyed: Motion, tool: str, amount: float) -> None:
    with pytest.raises(EditError):
        tween_keys(keyed, MIDDLE, tool, amount)  # type: ignore[arg-type]
    with pytest.raises(EditError, match="no keys"):
        tween_keys(keyed, set(), "tween", 0.0)


def test_other_channels_are_shared(keyed: Motion) -> None:
    done = tween_keys(keyed, MIDDLE, "tween", 0.0)
    assert done.motion.rotations[("arm", "x")] is keyed.rotations[("arm", "x")]
