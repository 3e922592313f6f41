"""The heading follows the path (engine.method.heading): on a capture, the root's heading
stays within HEADING_BOUND of the capture's, on every sampling path; off, or without a
capture, the paper's emphasis."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import engine.method.sampling as sampling_module
from engine.capture.euler import matrices_from_euler
from engine.demos import load_demo
from engine.formats.bvh import load_bvh
from engine.method.emphasis import emphasize, emphasize_after, sample
from engine.method.heading import (
    HEADING_BOUND,
    HEADING_KNEE,
    _headings,
    _quaternions,
    bound_root_heading,
    bounded_deviation,
    capture_up,
    heading_deviation,
)
from engine.model.curves import Channel
from engine.model.motion import Capture, Motion
from engine.model.settings import EmphasisSettings
from engine.model.skeleton import Segment, Skeleton, SkeletonObject, axis_rotation

PYMO = Path(__file__).resolve().parents[3] / ".." / "shared" / "data" / "pymo-walk.bvh"

_LEG = Segment(0.5, bone_axis=(0.0, -1.0, 0.0))
_TREE = [
    SkeletonObject("hips", None, (0.0, 1.0, 0.0), Segment(0.2, bone_axis=(0.0, 1.0, 0.0)), "ZYX"),
    SkeletonObject("thigh_l", "hips", (0.1, 0.0, 0.0), _LEG, "ZXY"),
    SkeletonObject("shin_l", "thigh_l", (0.0, -0.5, 0.0), _LEG, "ZXY"),
    SkeletonObject("foot_l", "shin_l", (0.0, -0.5, 0.0), Segment(0.1, bone_axis=(0.0, 0.0, 1.0)), "ZXY"),
    SkeletonObject("thigh_r", "hips", (-0.1, 0.0, 0.0), _LEG, "ZXY"),
    SkeletonObject("shin_r", "thigh_r", (0.0, -0.5, 0.0), _LEG, "ZXY"),
    SkeletonObject("foot_r", "shin_r", (0.0, -0.5, 0.0), Segment(0.1, bone_axis=(0.0, 0.0, 1.0)), "ZXY"),
]


def _turn(settings: EmphasisSettings | None = None, capture: bool = True) -> Motion:
    """A 180 degree turn about the up axis (+Y) from frame 12 to 36 with a sway of the hips:
    its start gets a strong anticipation (the other way), its stop a reaction."""
    sk = Skeleton.build(_TREE)
    keys = {
        ("hips", "y"): Channel.make([0.0, 12.0, 36.0, 48.0], [0.0, 0.0, 180.0, 180.0]),
        ("hips", "x"): Channel.make([0.0, 20.0, 48.0], [0.0, 12.0, 0.0]),
        ("thigh_l", "x"): Channel.make([0.0, 24.0, 48.0], [0.0, -30.0, 0.0]),
    }
    settings = settings or EmphasisSettings(t_rate=1.0, a_rate=1.0)
    motion = Motion(sk, keys, 24.0, settings)
    if not capture:
        return motion
    frames = np.arange(49.0)
    dense = {key: channel.evaluate(frames) + 0.3 * np.sin(frames / 3.0) for key, channel in keys.items()}
    return Motion(sk, keys, 24.0, settings, capture=Capture(frames, dense))


def _without_bound(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sampling_module, "bound_root_heading", lambda *args: None)


def _sampled(motion: Motion) -> tuple[np.ndarray, np.ndarray]:
    s = sample(emphasize(motion), motion.baked_frames())
    return s.original, s.emphasised


def test_a_strong_anticipation_of_a_turn_never_faces_more_than_the_bound_away() -> None:
    motion = _turn()
    free = motion.with_settings(motion.settings.updated(bound_heading=False))
    assert heading_deviation(free, *_sampled(free)) > 60.0  # the paper's emphasis swings far
    deviation = heading_deviation(motion, *_sampled(motion))
    assert HEADING_KNEE < deviation < HEADING_BOUND


def test_switched_off_it_is_the_papers_emphasis(monkeypatch: pytest.MonkeyPatch) -> None:
    motion = _turn()
    free = motion.with_settings(motion.settings.updated(bound_heading=False))
    got = _sampled(free)
    _without_bound(monkeypatch)
    want = _sampled(free)
    np.testing.assert_array_equal(got[1], want[1])


def test_the_roots_own_switch_decides() -> None:
    motion = _turn()
    free_root = motion.with_override("hips", motion.settings.updated(bound_heading=False))
    assert heading_deviation(free_root, *_sampled(free_root)) > 60.0
    # Only the root's settings matter: switched off on a leg, the root stays bounded.
    leg_off = motion.with_override("thigh_l", motion.settings.updated(bound_heading=False))
    assert heading_deviation(leg_off, *_sampled(leg_off)) < HEADING_BOUND


def test_a_higher_root_rate_asks_for_more_within_the_bound() -> None:
    low = _turn(EmphasisSettings(t_rate=1.0, a_rate=0.3))
    high = low.with_override("hips", low.settings.updated(a_rate=1.0))
    low_dev, high_dev = heading_deviation(low, *_sampled(low)), heading_deviation(high, *_sampled(high))
    assert low_dev < high_dev < HEADING_BOUND


def test_rates_zero_reproduce_the_capture_exactly() -> None:
    motion = _turn(EmphasisSettings(t_rate=0.0, a_rate=0.0))
    original, emphasised = _sampled(motion)
    np.testing.assert_array_equal(emphasised, original)


def test_motion_without_a_capture_is_unchanged(monkeypatch: pytest.MonkeyPatch) -> None:
    motion = _turn(capture=False)
    got = _sampled(motion)
    assert heading_deviation(motion, *got) > 60.0
    _without_bound(monkeypatch)
    want = _sampled(motion)
    np.testing.assert_array_equal(got[1], want[1])
    demo = load_demo("jump")
    monkeypatch.undo()
    with_rule = _sampled(demo)[1]
    _without_bound(monkeypatch)
    np.testing.assert_array_equal(with_rule, _sampled(demo)[1])


def _swing(angles: np.ndarray, heading: np.ndarray) -> np.ndarray:
    """The root's rotation with its heading about +Y taken off."""
    return np.asarray(axis_rotation("y", -heading) @ matrices_from_euler(angles, "ZYX"))


def _heading_about_y(angles: np.ndarray) -> np.ndarray:
    return _headings(_quaternions(np.ascontiguousarray(angles.T), "ZYX"), 1, 1.0)


def test_only_the_heading_changes_the_other_root_axes_keep_the_papers_emphasis() -> None:
    motion = _turn()
    free = motion.with_settings(motion.settings.updated(bound_heading=False))
    bounded, unbounded = _sampled(motion)[1][:, 0], _sampled(free)[1][:, 0]
    np.testing.assert_allclose(_swing(bounded, _heading_about_y(bounded)),
                               _swing(unbounded, _heading_about_y(unbounded)), atol=1e-9)
    assert np.abs(bounded - unbounded).max() > 10.0


def test_no_pop_the_bounded_heading_moves_no_faster_than_the_free_one() -> None:
    motion = _turn()
    frames = np.arange(0.0, 48.0, 0.125)
    free = motion.with_settings(motion.settings.updated(bound_heading=False))

    def steps(m: Motion) -> np.ndarray:
        s = sample(emphasize(m), frames)
        h = _heading_about_y(s.emphasised[:, 0]) - _heading_about_y(s.original[:, 0])
        return np.abs(np.diff((h + 180.0) % 360.0 - 180.0))

    assert steps(motion).max() <= steps(free).max() + 1e-9


def test_one_frame_and_spliced_plans_equal_the_batched_sample() -> None:
    motion = _turn()
    result = emphasize(motion)
    frames = np.concatenate([np.arange(49.0), [3.5, 17.25, 30.125, -4.0, 60.0]])
    many = sample(result, frames)
    for i, frame in enumerate(frames):
        one = sample(result, [frame])
        np.testing.assert_array_equal(one.emphasised[0], many.emphasised[i], err_msg=f"frame {frame}")
    # A key drag on the root (spliced plans, emphasize_after) equals a fresh emphasize.
    channel = motion.rotations[("hips", "y")]
    for step in range(3):
        values = channel.values.copy()
        values[2] += 5.0 * (step + 1)
        edited = motion.with_channel("hips", "y", Channel.make(channel.times, values))
        result = emphasize_after(edited, result)
        got = sample(result, [20.0])
        want = sample(emphasize(edited), [20.0])
        np.testing.assert_array_equal(got.emphasised, want.emphasised)
        np.testing.assert_array_equal(sample(result, frames).emphasised,
                                      sample(emphasize(edited), frames).emphasised)


def test_bounded_deviation_is_odd_increasing_smooth_and_below_the_bound() -> None:
    d = np.linspace(-180.0, 180.0, 36001)
    g = bounded_deviation(d)
    np.testing.assert_array_equal(g, -bounded_deviation(-d))
    assert np.all(np.diff(g) > 0.0) and np.abs(g).max() < HEADING_BOUND
    inside = np.abs(d) <= HEADING_KNEE
    np.testing.assert_array_equal(g[inside], d[inside])
    slope = np.diff(g) / np.diff(d)
    assert np.abs(np.diff(slope)).max() < 1e-3  # no kink at the knee (C1)


def test_the_up_axis_comes_from_the_capture() -> None:
    motion = _turn()
    assert capture_up(motion) == (1, 1.0)
    # Legs along -Z (a Z-up rig): the heading is about Z.
    down_z = [SkeletonObject(o.name, o.parent, (o.offset[0], o.offset[2], o.offset[1]),
                             Segment(o.segment.length, bone_axis=(0.0, 0.0, -1.0)), o.rotation_order)
              for o in _TREE]
    sk = Skeleton.build(down_z)
    frames = np.arange(10.0)
    z_up = Motion(sk, {}, 24.0, capture=Capture(frames, {("hips", "z"): frames}))
    assert capture_up(z_up) == (2, 1.0)
    # A writer that turns the world in the root: a Y-up rest pose rotated 90 degrees about x.
    lying = Motion(Skeleton.build(_TREE), {}, 24.0,
                   capture=Capture(frames, {("hips", "x"): np.full(10, 90.0)}))
    assert capture_up(lying) == (2, 1.0)


def test_in_place_on_the_roots_only() -> None:
    motion = _turn()
    s = sample(emphasize(motion.with_settings(motion.settings.updated(bound_heading=False))), np.arange(49.0))
    emphasised = s.emphasised.copy()
    bound_root_heading(motion, s.original, emphasised)
    np.testing.assert_array_equal(emphasised[:, 1:], s.emphasised[:, 1:])
    assert not np.array_equal(emphasised[:, 0], s.emphasised[:, 0])


@pytest.mark.skipif(not PYMO.exists(), reason="../shared/data/pymo-walk.bvh is not present")
def test_pymo_walk_stays_within_the_bound() -> None:
    """The issue's file. Its heading swung 95 degrees from the capture's when three key poses
    covered the whole walk; with a key pose on every step the paper's emphasis swings it
    about 22 degrees. Bounded, it stays within the bound and never beyond the free swing."""
    motion = load_bvh(PYMO)
    bounded = heading_deviation(motion, *_sampled(motion))
    free = motion.with_settings(motion.settings.updated(bound_heading=False))
    assert bounded < HEADING_BOUND
    assert bounded <= heading_deviation(free, *_sampled(free)) + 1e-9
