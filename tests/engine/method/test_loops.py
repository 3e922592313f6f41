"""Emphasis of a looping clip: keys classified with their neighbours across the seam, control
points that wrap, and an emphasised clip that still loops (value and slope at the seam)."""

from __future__ import annotations

import numpy as np
import pytest

from engine.demos import load_demo
from engine.method.emphasis import emphasize, emphasize_after, sample
from engine.model.curves import Channel
from engine.model.motion import Capture, Motion
from engine.model.settings import EmphasisSettings
from engine.model.skeleton import Segment, Skeleton, SkeletonObject

STEP = 1e-5  # frames: the one-sided differences that measure the slope at the seam


def _skeleton() -> Skeleton:
    return Skeleton.build([
        SkeletonObject("hips", None, (0.0, 1.0, 0.0), Segment(0.5, bone_axis=(0.0, 1.0, 0.0)), "XYZ"),
        SkeletonObject("thigh", "hips", (0.1, 0.0, 0.0), Segment(0.5, bone_axis=(0.0, -1.0, 0.0)), "XYZ"),
        SkeletonObject("shin", "thigh", (0.0, -0.5, 0.0), Segment(0.5, bone_axis=(0.0, -1.0, 0.0)), "XYZ"),
    ])


def _motion(values: list[float], times: list[float] | None = None, loop: bool = True,
            settings: EmphasisSettings | None = None) -> Motion:
    times = times or [6.0 * i for i in range(len(values))]
    channel = Channel.make(times, values)
    return Motion(_skeleton(), {("thigh", "x"): channel, ("shin", "x"): channel}, 24.0,
                  settings or EmphasisSettings(t_rate=0.5, a_rate=0.6, shape_rate=0.02), loop=loop)


def _sites(motion: Motion) -> list[tuple[str, int, float, float]]:
    return [(s.kind, s.key, s.time, s.angle) for s in emphasize(motion).channel("thigh", "x").sites]


def _seam(motion: Motion, what: str = "emphasised") -> tuple[float, float, float, float]:
    """Value and one-sided slope (per frame) of the thigh's sampled curve at the two ends."""
    lo, hi = motion.frame_range()
    frames = np.array([lo, lo + STEP, hi - STEP, hi])
    curve = getattr(sample(emphasize(motion), frames), what)[:, 1, 0]
    return curve[0], (curve[1] - curve[0]) / STEP, curve[3], (curve[3] - curve[2]) / STEP


def test_a_loop_has_no_start_at_its_first_key_and_no_stop_at_its_last() -> None:
    swing = [0.0, 30.0, 0.0, -30.0, 0.0]  # a cycle: up, down through 0, back up to 0
    assert [k for k, *_ in _sites(_motion(swing, loop=False))] == ["anticipation", "turn", "turn", "reaction"]
    # Looping, key 0 comes from -30 on its left (key 3, one period back) and goes on to 30:
    # a pass-through, like key 2; so is key 4.
    assert _sites(_motion(swing)) == [("turn", 1, 6.0, 39.0), ("turn", 3, 18.0, -39.0)]


def test_the_first_and_last_keys_are_classified_with_their_neighbours_across_the_seam() -> None:
    # Key 0 (and key 4, the same key a period on) has key 3 (20) and key 1 (20) around it:
    # a reversal, turned by equation 6 with those neighbours: 0 + (0 - 20) / 2 * 0.6 = -6.
    sites = _sites(_motion([0.0, 20.0, 30.0, 20.0, 0.0]))
    assert ("turn", 0, 0.0, -6.0) in sites and ("turn", 4, 24.0, -6.0) in sites
    # A clip that holds across its seam stops before it and starts after it: the reaction
    # of the stop at key 4 (coming from 30) and the anticipation of the start at key 1.
    # Equations 3-4 and 1-2 read key 3 and key 2, so t = 24 - 6 / 2 * 0.5, 30 + ... .
    sites = _sites(_motion([0.0, 0.0, 30.0, 30.0, 0.0]))
    kinds = {(kind, key) for kind, key, _t, _a in sites}
    assert ("reaction", 4) in kinds and ("anticipation", 1) in kinds
    assert ("anticipation", 0) not in kinds and ("reaction", 0) not in kinds


@pytest.mark.parametrize("values", [
    [0.0, 30.0, 0.0, -30.0, 0.0],
    [0.0, 20.0, 30.0, 20.0, 0.0],
    [0.0, 0.0, 30.0, 30.0, 0.0],
    [0.0, 25.0, -10.0, 5.0, 0.4],  # the last key a little off the first: still a loop
    [10.0, 100.0, 200.0, 300.0, 370.0],  # a whole turn per period (a root that winds)
])
def test_the_emphasised_loop_meets_itself_at_the_seam_in_value_and_slope(values: list[float]) -> None:
    motion = _motion(values)
    first, first_slope, last, last_slope = _seam(motion)
    # The emphasised clip ends where it starts (plus the original's own change over the
    # period), with the same slope.
    assert last - first == pytest.approx(values[-1] - values[0], abs=1e-9)
    assert last_slope == pytest.approx(first_slope, rel=1e-3, abs=1e-3)
    # The unemphasised curve too: interpolated with periodic ends.
    o_first, o_first_slope, o_last, o_last_slope = _seam(motion, "original")
    assert o_last - o_first == pytest.approx(values[-1] - values[0], abs=1e-9)
    assert o_last_slope == pytest.approx(o_first_slope, rel=1e-3, abs=1e-3)


def test_a_loop_that_is_not_emphasised_is_its_original_exactly() -> None:
    motion = _motion([0.0, 25.0, -10.0, 5.0, 0.4], settings=EmphasisSettings(t_rate=0.0, a_rate=0.0))
    s = sample(emphasize(motion), np.linspace(-3.0, 30.0, 331))
    np.testing.assert_array_equal(s.emphasised, s.original)


def test_frames_outside_the_period_play_the_loop_on() -> None:
    motion = _motion([0.0, 25.0, -10.0, 5.0, 0.0])
    result = emphasize(motion)
    inside = sample(result, [1.5, 20.0])
    outside = sample(result, [25.5, -4.0])
    np.testing.assert_array_equal(outside.emphasised, inside.emphasised)
    np.testing.assert_array_equal(outside.frames, [25.5, -4.0])


def test_a_looping_capture_keeps_its_emphasis_offset_periodic() -> None:
    frames = np.arange(49.0)
    wave = 20.0 * np.sin(2.0 * np.pi * frames / 48.0) + 0.3 * np.sin(frames)
    keys = Channel.make([0.0, 12.0, 24.0, 36.0, 48.0], wave[[0, 12, 24, 36, 48]])
    capture = Capture(frames, {("thigh", "x"): wave}, baseline={("thigh", "x"): keys})
    motion = Motion(_skeleton(), {("thigh", "x"): keys}, 24.0, EmphasisSettings(t_rate=1.0, a_rate=1.0),
                    capture=capture, loop=True)
    s = sample(emphasize(motion), np.array([0.0, STEP, 48.0 - STEP, 48.0]))
    offset = s.emphasised[:, 1, 0] - s.original[:, 1, 0]
    assert offset[3] == pytest.approx(offset[0], abs=1e-9)
    assert (offset[3] - offset[2]) / STEP == pytest.approx((offset[1] - offset[0]) / STEP, rel=1e-3, abs=1e-3)
    unlooped = sample(emphasize(motion.with_loop(False)), np.array([0.0]))
    # Played once, the first key is a start (anticipation after it); looping, it is not.
    assert {s.kind for s in emphasize(motion.with_loop(False)).channel("thigh", "x").sites if s.key == 0} == {
        "anticipation"}
    assert not [s for s in emphasize(motion).channel("thigh", "x").sites if s.key in (0, 4)]
    np.testing.assert_array_equal(unlooped.original[:, 1, 0], wave[:1])


def test_a_looped_clip_of_two_frames_works() -> None:
    motion = _motion([5.0, 5.0], [0.0, 1.0])
    result = emphasize(motion)
    assert result.sites == ()
    s = sample(result, [0.0, 0.5, 1.0, 3.0])
    np.testing.assert_array_equal(s.emphasised[:, 1, 0], [5.0, 5.0, 5.0, 5.0])
    moving = _motion([5.0, 9.0], [0.0, 1.0])  # forced to loop, though its ends differ
    s = sample(emphasize(moving), [0.0, 0.5, 1.0])
    np.testing.assert_allclose(s.emphasised[:, 1, 0], [5.0, 7.0, 9.0])


def test_beat_spacing_wraps_around_the_seam_too() -> None:
    settings = EmphasisSettings(t_rate=0.5, a_rate=0.6, spacing="beat")
    motion = _motion([0.0, 10.0, 30.0, 10.0, 0.0, -20.0, 0.0], settings=settings)
    first, first_slope, last, last_slope = _seam(motion)
    assert last == pytest.approx(first, abs=1e-9)
    assert last_slope == pytest.approx(first_slope, rel=1e-3, abs=1e-3)


def test_a_channel_not_keyed_on_both_ends_is_emphasised_as_in_a_clip_that_plays_once() -> None:
    sk = _skeleton()
    full = Channel.make([0.0, 12.0, 24.0], [0.0, 30.0, 0.0])
    partial = Channel.make([6.0, 12.0], [0.0, 20.0])
    looped = Motion(sk, {("thigh", "x"): full, ("shin", "x"): partial}, loop=True)
    once = looped.with_loop(False)
    assert emphasize(looped).channel("shin", "x") == emphasize(once).channel("shin", "x")
    assert emphasize(looped).channel("thigh", "x") != emphasize(once).channel("thigh", "x")


def test_switching_the_loop_re_emphasises_every_channel() -> None:
    motion = _motion([0.0, 30.0, 0.0, -30.0, 0.0], loop=False)
    before = emphasize(motion)
    looped = motion.with_loop(True)
    after = emphasize_after(looped, before)
    assert [s.kind for s in after.sites] == [s.kind for s in emphasize(looped).sites]
    assert [s.kind for s in emphasize_after(motion, after).sites] == [s.kind for s in before.sites]


def test_the_papers_demos_do_not_loop() -> None:
    for name in ("arch-and-spread", "punch"):
        assert not load_demo(name).loop


def test_classify_keys_wraps_when_asked() -> None:
    from engine.method.emphasis import classify_keys

    swing = [0.0, 30.0, 0.0, -30.0, 0.0]
    assert classify_keys(swing) == ["start", "reversal", "pass", "reversal", "stop"]
    assert classify_keys(swing, wrap=True) == ["pass", "reversal", "pass", "reversal", "pass"]
    # Holding across the seam: it stops before it (key 0 and key 4, the same key) and starts after.
    assert classify_keys([0.0, 0.0, 30.0, 30.0, 0.0], wrap=True) == ["stop", "start", "stop", "start", "stop"]


def test_the_equations_of_a_seam_site_read_the_neighbours_across_the_seam() -> None:
    from engine.method.explain import site_equations
    from engine.method.lesson import build_lesson

    motion = _motion([0.0, 20.0, 30.0, 20.0, 0.0])
    result = emphasize(motion)
    channel = result.channel("thigh", "x")
    last_turn = next(s for s in channel.sites if s.key == 4)
    _time, angle = site_equations(channel.original, last_turn, motion.settings_for("thigh"), wrap=True)
    assert angle.endswith("= -6")  # 0 + (0 - (20 + 20)/2)/2 * 0.6: keys 3 and 1 (one period on)
    lesson = build_lesson(result, "thigh", "x")
    assert lesson.classes[0] == lesson.classes[-1] == "reversal"
    assert [s.key for s in lesson.sites] == [0, 2, 4]


def test_a_site_control_on_a_loop_acts_on_its_key() -> None:
    from engine.model.site_controls import SiteControl

    motion = _motion([0.0, 30.0, 0.0, -30.0, 0.0])
    off = motion.with_site_controls("thigh", (SiteControl("x", "turn", 6.0, on=False),))
    emphasised = emphasize(off).channel("thigh", "x").emphasised
    assert emphasised.values.tolist() == [0.0, 30.0, 0.0, -39.0, 0.0]


def test_shape_emphasis_wraps_at_the_seam() -> None:
    from engine.method.explain import shape_key_explanation

    motion = _motion([0.0, 30.0, 0.0, -30.0, 0.0])
    looped, once = emphasize(motion).shapes["shin"], emphasize(motion.with_loop(False)).shapes["shin"]
    assert once.curve.values[0] == once.curve.values[-1] == 1.0  # the paper's: a start and a stop
    # Looping, the seam is one key sized by equation 7 over the interval before key n (30
    # degrees in 6 frames), at both ends; the other keys as before.
    assert looped.curve.values[0] == looped.curve.values[-1] != 1.0
    assert abs(looped.curve.values[-1] - 1.0) == pytest.approx(30.0 / 6.0 * 0.02)
    np.testing.assert_array_equal(looped.curve.values[1:-1], once.curve.values[1:-1])
    assert looped.checks[0] == looped.checks[-1] and looped.axes[0] == looped.axes[-1]
    result = emphasize(motion)
    assert "seam" in shape_key_explanation(result, result.shapes["shin"].keys[0])
    # The sampled size meets itself at the seam too.
    s = sample(result, np.array([0.0, 24.0]))
    assert s.size[0, 2] == s.size[1, 2] != 1.0
