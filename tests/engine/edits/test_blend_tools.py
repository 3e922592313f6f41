"""engine.edits.blend_tools: Blender's Blend Offset, Blend to Ease, Blend to Default, Match Slope,
Shear, Scale Average and Time Offset on hand-computed keys; ranges and overshoot."""

from __future__ import annotations

import pytest

from engine.edits.blend_tools import BLEND_TOOLS, SPECS, blend_keys, runs
from engine.errors import EditError
from engine.model.curves import Channel
from engine.model.motion import Motion

W = ("waist", "x")
# Keys 0/0, 10/5, 20/8, 30/4, 40/20 (linear); the middle three selected: L = (0, 0), R = (40, 20).
MIDDLE = {(W, 1), (W, 2), (W, 3)}


@pytest.fixture
def keyed(motion: Motion) -> Motion:
    channel = Channel.make([0, 10, 20, 30, 40], [0, 5, 8, 4, 20], modes=[2, 2, 2, 2, 2])
    return motion.with_channel("waist", "x", channel)


def values(result_motion: Motion) -> list[float]:
    return [float(v) for v in result_motion.rotations[W].values]


def moved(motion: Motion, *args: object, **kwargs: object) -> list[float]:
    """The channel's values after :func:`blend_keys` (same arguments)."""
    return values(blend_keys(motion, *args, **kwargs).motion)  # type: ignore[arg-type]


def test_runs_are_consecutive_indices() -> None:
    assert runs([4, 1, 2, 7, 8, 9]) == [(1, 2), (4, 4), (7, 9)]
    assert runs([]) == []


def test_blend_to_default_and_scale_average(keyed: Motion) -> None:
    assert moved(keyed, MIDDLE, "blend_default", 0.5) == [0, 2.5, 4, 2, 20]
    assert moved(keyed, MIDDLE, "blend_default", 1.0) == [0, 0, 0, 0, 20]
    mean = 17.0 / 3.0
    assert moved(keyed, MIDDLE, "scale_average", 0.0) == pytest.approx([0, mean, mean, mean, 20])
    assert moved(keyed, MIDDLE, "scale_average", 2.0) == pytest.approx(
        [0, 10 - mean, 16 - mean, 8 - mean, 20])
    same = blend_keys(keyed, MIDDLE, "scale_average", 1.0)
    assert same.motion is keyed and same.count == 0
    assert values(keyed) == [0, 5, 8, 4, 20]  # the input untouched


def test_blend_offset_moves_the_run_as_a_block(keyed: Motion) -> None:
    done = blend_keys(keyed, MIDDLE, "blend_offset", 0.5)  # towards R: 20 - 4 = 16, half
    assert values(done.motion) == [0, 13, 16, 12, 20] and done.count == 3 and done.selection == MIDDLE
    assert moved(keyed, MIDDLE, "blend_offset", -1.0) == [0, 0, 3, -1, 20]  # 0 - 5
    # Blender's E: past the right key.
    assert moved(keyed, MIDDLE, "blend_offset", 1.5, overshoot=True) == [0, 29, 32, 28, 20]
    with pytest.raises(EditError, match="E allows an overshoot"):
        blend_keys(keyed, MIDDLE, "blend_offset", 1.5)
    # A run at the channel's start: its left key is its own first key, no offset that way.
    assert blend_keys(keyed, {(W, 0), (W, 1)}, "blend_offset", -1.0).motion is keyed


def test_blend_to_ease_follows_blenders_c_curves(keyed: Motion) -> None:
    # Ease out (f > 0): s(x) = 2u^3 / (u^3 + (2 - u)^3) - 1, u = x + 1, at x = 1/4, 1/2, 3/4.
    out = [2 * u**3 / (u**3 + (2 - u) ** 3) - 1 for u in (1.25, 1.5, 1.75)]
    assert moved(keyed, MIDDLE, "blend_ease", 1.0) == pytest.approx(
        [0, 20 * out[0], 20 * out[1], 20 * out[2], 20])
    assert out == pytest.approx([0.6447368421, 0.9285714286, 0.9941860465])
    # Ease in (f < 0), half way: v0 + 0.5 (20 s(x) - v0), s(x) = 2x^3 / (x^3 + (2 - x)^3).
    ease_in = [2 * x**3 / (x**3 + (2 - x) ** 3) for x in (0.25, 0.5, 0.75)]
    assert ease_in == pytest.approx([1 - out[2], 1 - out[1], 1 - out[0]])
    assert moved(keyed, MIDDLE, "blend_ease", -0.5) == pytest.approx(
        [0, *(v + 0.5 * (20 * e - v) for v, e in zip((5, 8, 4), ease_in, strict=True)), 20])
    with pytest.raises(EditError, match="between -100% and 100%"):  # no overshoot, even with E
        blend_keys(keyed, MIDDLE, "blend_ease", 1.2, overshoot=True)


def test_shear_from_the_left_and_from_the_right(keyed: Motion) -> None:
    # v0 + f (v_R - v_L) x: 0.5 * 20 * (1/4, 1/2, 3/4) from the left, (3/4, 1/2, 1/4) from the right.
    assert moved(keyed, MIDDLE, "shear", 0.5) == [0, 7.5, 13, 11.5, 20]
    assert moved(keyed, MIDDLE, "shear", 0.5, direction="right") == [0, 12.5, 13, 6.5, 20]
    assert moved(keyed, MIDDLE, "shear", -1.0) == [0, 0, -2, -11, 20]


def test_time_offset_takes_the_value_frames_away_cycling_with_the_change(keyed: Motion) -> None:
    assert moved(keyed, MIDDLE, "time_offset", 10.0) == [0, 8, 4, 20, 20]
    # 25 -> 6, 35 -> 12, 45 -> one period on: c(5) + 20 = 22.5 (linear keys).
    assert moved(keyed, MIDDLE, "time_offset", 15.0, overshoot=True) == pytest.approx([0, 6, 12, 22.5, 20])
    # Backwards past the first key: 10 - 15 = -5 -> c(35) - 20 = -8.
    assert moved(keyed, {(W, 1)}, "time_offset", -15.0, overshoot=True) == pytest.approx([0, -8, 8, 4, 20])
    assert SPECS["time_offset"].percent is False


def test_time_offset_over_channels_keyed_apart_is_each_channels_own(keyed: Motion) -> None:
    """Every channel is evaluated in one packed evaluation at the union of the times they need:
    the same values as each channel's own curve at its own times."""
    arm = ("arm", "x")  # keys 0/0, 8/20, 16/20, 24/5: other times than the waist's
    chosen = {(W, 1), (W, 3), (arm, 1), (arm, 2), (("arm", "z"), 0), (("arm", "z"), 1)}
    done = blend_keys(keyed, chosen, "time_offset", 7.5).motion
    for key, indices in ((W, [1, 3]), (arm, [1, 2]), (("arm", "z"), [0, 1])):
        channel = keyed.rotations[key]
        t0, tn = float(channel.times[0]), float(channel.times[-1])
        q = channel.times[indices] + 7.5
        turns = (q - t0) // (tn - t0)
        expected = channel.evaluate(t0 + (q - t0) % (tn - t0), keyed.interpolant) + turns * float(
            channel.values[-1] - channel.values[0])
        assert done.rotations[key].values[indices].tolist() == pytest.approx(expected.tolist(), abs=1e-12)
    assert done.rotations[arm].values[[0, 3]].tolist() == [0.0, 5.0]  # unselected keys stay


def test_match_slope_blends_to_the_line_beyond_a_neighbour(keyed: Motion) -> None:
    # Key 1, f = 1: the line through R = (20, 8) and (30, 4): 8 + (10 - 20)(-0.4) = 12.
    assert moved(keyed, {(W, 1)}, "match_slope", 1.0) == pytest.approx([0, 12, 8, 4, 20])
    # Key 2, f = -0.5: the line through L = (10, 5) and (0, 0) gives 10 at 20: 8 + 0.5 (10 - 8).
    assert moved(keyed, {(W, 2)}, "match_slope", -0.5) == pytest.approx([0, 5, 9, 4, 20])
    # Key 1 has no key beyond its left neighbour: left alone, and the note says so.
    done = blend_keys(keyed, {(W, 1)}, "match_slope", -1.0)
    assert done.motion is keyed and "1 key without the neighbours" in done.note


def test_bad_input_is_one_clear_error(keyed: Motion) -> None:
    with pytest.raises(EditError, match="unknown blend tool"):
        blend_keys(keyed, MIDDLE, "wobble", 0.5)  # type: ignore[arg-type]
    with pytest.raises(EditError, match="finite"):
        blend_keys(keyed, MIDDLE, "shear", float("nan"))
    with pytest.raises(EditError, match="no keys selected"):
        blend_keys(keyed, set(), "shear", 0.5)
    with pytest.raises(EditError, match="between -10 frames and 10 frames"):
        blend_keys(keyed, MIDDLE, "time_offset", 12.0)
    assert [spec.name for spec in BLEND_TOOLS][:3] == ["blend_offset", "blend_ease", "blend_default"]


def test_gaussian_smooth_blends_towards_the_smoothed_keys(keyed: Motion) -> None:
    from engine.edits.blend_tools import GAUSSIAN_SIGMA, smoothed_target
    from engine.edits.filters import smooth_gaussian

    full = smooth_gaussian(keyed, MIDDLE, GAUSSIAN_SIGMA).motion
    assert moved(keyed, MIDDLE, "gaussian_smooth", 1.0) == pytest.approx(values(full), abs=1e-12)
    half = [v + 0.5 * (s - v) for v, s in zip(values(keyed), values(full), strict=True)]
    target = smoothed_target(keyed, MIDDLE)
    assert moved(keyed, MIDDLE, "gaussian_smooth", 0.5, target=target) == pytest.approx(half, abs=1e-12)
    assert blend_keys(keyed, MIDDLE, "gaussian_smooth", 0.0).motion is keyed
    assert values(full) != values(keyed)  # the smoothing moves the keys
    with pytest.raises(EditError, match="between 0% and 100%"):  # no overshoot, as Blender
        blend_keys(keyed, MIDDLE, "gaussian_smooth", 1.5, overshoot=True)
