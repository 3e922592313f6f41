"""engine.model.loops: when a clip loops, and the periodic extension of its channels."""

from __future__ import annotations

import numpy as np

from engine.model.curves import Channel, PackedCurves
from engine.model.loops import (
    LOOP_ROTATION_DEGREES,
    LOOP_TRANSLATION_FRACTION,
    body_height,
    keys_loop,
    loop_span,
    periodic_extension,
    pose_differences,
    poses_loop,
    wrapped_frames,
    wrapping,
)
from engine.model.motion import Motion
from engine.model.skeleton import Segment, Skeleton, SkeletonObject


def _skeleton() -> Skeleton:
    return Skeleton.build([
        SkeletonObject("hips", None, (0.0, 1.0, 0.0), Segment(0.5, bone_axis=(0.0, 1.0, 0.0)), "ZXY"),
        SkeletonObject("thigh", "hips", (0.1, 0.0, 0.0), Segment(0.5, bone_axis=(0.0, -1.0, 0.0)), "ZXY"),
    ])


def test_the_tolerances_are_one_degree_and_one_hundredth_of_the_body_height() -> None:
    assert (LOOP_ROTATION_DEGREES, LOOP_TRANSLATION_FRACTION) == (1.0, 0.01)


def test_a_rotation_within_one_degree_geodesic_is_a_loop_and_past_it_is_not() -> None:
    sk = _skeleton()
    first = np.zeros((2, 3))
    last = np.zeros((2, 3))
    last[1] = [0.6, 0.6, 0.0]  # about 0.85 degrees geodesic: each axis alone under 1 degree
    angle, _distance = pose_differences(sk, first, last)
    assert 0.8 < angle < 0.9 and poses_loop(sk, first, last)
    last[1] = [0.8, 0.8, 0.0]  # about 1.13 degrees
    assert not poses_loop(sk, first, last)
    # The same rotation written another way is the same pose: geodesic, not per axis.
    assert poses_loop(sk, np.zeros((2, 3)), np.array([[0.0, 0.0, 0.0], [180.0, 180.0, 180.0]]))


def test_the_roots_travel_is_free_and_other_translations_are_compared_to_the_body_height() -> None:
    sk = _skeleton()
    height = body_height(sk)
    pose = np.zeros((2, 3))
    start, end = np.zeros((2, 3)), np.zeros((2, 3))
    end[0] = [3.0, 0.2, -1.0]  # the root walked on (and climbed): still a loop of poses
    assert poses_loop(sk, pose, pose, start, end)
    end[1] = [0.02 * height, 0.0, 0.0]  # the thigh's own translation moved 2 % of the body height
    assert not poses_loop(sk, pose, pose, start, end)
    end[1] = [0.005 * height, 0.0, 0.0]
    assert poses_loop(sk, pose, pose, start, end)


def test_a_keyframed_motion_loops_when_its_pose_at_its_last_frame_is_its_first() -> None:
    sk = _skeleton()
    swing = Channel.make([0.0, 6.0, 12.0], [0.0, 30.0, 0.5])
    motion = Motion(sk, {("thigh", "x"): swing})
    assert keys_loop(motion)
    assert not keys_loop(motion.with_channel("thigh", "x", Channel.make([0.0, 6.0, 12.0], [0.0, 30.0, 2.0])))
    assert not keys_loop(Motion(sk, {("thigh", "x"): Channel.make([3.0], [10.0])}))  # one frame


def test_the_loop_span_is_the_frame_range_of_a_looping_motion() -> None:
    sk = _skeleton()
    motion = Motion(sk, {("thigh", "x"): Channel.make([2.0, 8.0], [0.0, 0.0])})
    assert loop_span(motion) is None
    assert loop_span(motion.with_loop(True)) == (2.0, 8.0)
    assert loop_span(Motion(sk, {("thigh", "x"): Channel.make([2.0], [0.0])}, loop=True)) is None


def test_a_channel_wraps_when_keyed_on_both_ends_of_the_loop() -> None:
    curves = PackedCurves.from_channels([
        Channel.make([0.0, 5.0, 10.0], [0.0, 1.0, 0.0]),
        Channel.make([1.0, 10.0], [0.0, 0.0]),
        Channel.make([0.0], [0.0]),
        Channel.make([0.0, 10.0], [0.0, 1.0]),
    ])
    assert wrapping(curves, (0.0, 10.0)).tolist() == [True, False, False, True]


def test_the_periodic_extension_repeats_the_keys_shifted_by_the_change_over_a_period() -> None:
    curves = PackedCurves.from_channels([
        Channel.make([0.0, 2.0, 5.0, 10.0], [10.0, 20.0, 40.0, 370.0]),  # winds a whole turn
        Channel.make([1.0, 4.0], [3.0, 4.0]),  # does not wrap: as it is
    ])
    extended, pad = periodic_extension(curves, (0.0, 10.0), 2)
    assert pad.tolist() == [2, 0]
    first = extended.channel(0)
    # Keys 2 and 3 of the period (5, 40) and (10, 370) are keys 0 .. n-1 repeated: key n
    # is key 0 one period on, so the key before key 0 is key n-1 one period back.
    assert first.times.tolist() == [-8.0, -5.0, 0.0, 2.0, 5.0, 10.0, 12.0, 15.0]
    assert first.values.tolist() == [-340.0, -320.0, 10.0, 20.0, 40.0, 370.0, 380.0, 400.0]
    second = extended.channel(1)
    assert second.times.tolist() == [1.0, 4.0] and second.values.tolist() == [3.0, 4.0]


def test_a_two_key_loop_extends_by_whole_periods() -> None:
    curves = PackedCurves.from_channels([Channel.make([0.0, 1.0], [5.0, 5.0])])
    extended, pad = periodic_extension(curves, (0.0, 1.0), 2)
    assert pad.tolist() == [2]
    assert extended.times.tolist() == [-2.0, -1.0, 0.0, 1.0, 2.0, 3.0]
    assert extended.values.tolist() == [5.0] * 6


def test_frames_outside_the_period_wrap_into_it_and_frames_inside_stay() -> None:
    frames = np.array([-1.0, 0.0, 4.5, 10.0, 12.5, 25.0])
    assert wrapped_frames(frames, (0.0, 10.0)).tolist() == [9.0, 0.0, 4.5, 10.0, 2.5, 5.0]
    inside = np.array([0.0, 10.0])
    assert wrapped_frames(inside, (0.0, 10.0)) is inside
