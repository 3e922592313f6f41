"""joint_positions gives forward_kinematics's joints and far ends bit for bit (the capture's
analysis at import uses it instead of the whole pose)."""

from __future__ import annotations

import numpy as np
import pytest

from engine.formats.bvh import bvh_skeleton, parse_bvh
from engine.model.skeleton import forward_kinematics, joint_positions
from tests.engine.bvh_samples import bvh_text, random_values, small_figure


@pytest.mark.parametrize("frames", [1, 5, 40, 700])  # the few-frames and the blocked many-frames paths
@pytest.mark.parametrize("translated", [False, True])
def test_joint_positions_are_forward_kinematics_bit_for_bit(frames: int, translated: bool) -> None:
    roots = small_figure()
    skeleton = bvh_skeleton(parse_bvh(bvh_text(roots, random_values(roots, 2))))
    rng = np.random.default_rng(frames)
    angles = rng.uniform(-180.0, 180.0, (frames, len(skeleton), 3))
    translation = rng.normal(size=(frames, len(skeleton), 3)) if translated else None
    before = angles.copy()
    pose = forward_kinematics(skeleton, angles, translation)
    got = joint_positions(skeleton, angles, translation)
    assert np.array_equal(angles, before)  # not modified
    for mine, theirs in ((got.joint, pose.joint), (got.far_end, pose.far_end)):
        assert mine.shape == theirs.shape == (frames, len(skeleton), 3)
        assert np.array_equal(mine.view(np.int64), theirs.view(np.int64))
