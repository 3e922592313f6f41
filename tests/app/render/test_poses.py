from __future__ import annotations

import numpy as np

from app.render.poses import MAX_FRAMING_SAMPLES, framing_frames, motion_points, pose_frame, poses_at
from engine.emphasis import EmphasisResult, sample
from engine.skeleton import forward_kinematics


def test_poses_at_matches_the_engine_for_every_frame(punch: EmphasisResult) -> None:
    frames = [0.0, 8.0, 12.5]
    left, right = poses_at(punch, frames)
    s = sample(punch, frames)
    sk = punch.motion.skeleton
    expected_right = forward_kinematics(sk, s.emphasised, s.translation, s.size)
    np.testing.assert_array_equal(right.far_end, expected_right.far_end)
    np.testing.assert_array_equal(left.joint, forward_kinematics(sk, s.original, s.translation).joint)
    assert np.all(left.size == 1.0)
    assert right.size[1, sk.index("forearm_l")] > 1.1  # stretched at frame 8
    one = pose_frame(right, 1)
    assert one.joint.shape == (1, len(sk), 3)
    np.testing.assert_array_equal(one.size[0], right.size[1])


def test_framing_samples_are_bounded_and_keep_the_ends(arch: EmphasisResult) -> None:
    frames = framing_frames(arch)
    np.testing.assert_array_equal(frames, arch.motion.whole_frames())
    assert len(frames) <= MAX_FRAMING_SAMPLES
    points = motion_points(arch)
    assert points.shape == (4 * len(frames) * len(arch.motion.skeleton), 3)
