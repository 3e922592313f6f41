"""bench_scale's inputs: the long take repeats the clip's frames, the wide rig doubles its joints
(each copy moving as its original)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from benchmarks.bench_scale import first_frame_line, long_take, wide_rig
from engine.formats.bvh import read_bvh


def test_the_long_take_repeats_the_frames(cmu_bvh: Path, tmp_path: Path) -> None:
    take, skip = long_take(tmp_path, 3, cmu_bvh)
    assert skip == first_frame_line(take) == first_frame_line(cmu_bvh)
    clip, long = read_bvh(cmu_bvh), read_bvh(take)
    assert long.values.shape[0] == 3 * clip.values.shape[0]
    np.testing.assert_array_equal(long.values[2 * clip.values.shape[0]:], clip.values)


def test_the_wide_rig_has_every_joint_twice_and_the_copies_move_as_the_originals(
        cmu_bvh: Path, tmp_path: Path) -> None:
    clip, wide = read_bvh(cmu_bvh), read_bvh(wide_rig(tmp_path, cmu_bvh))
    names = [j.name for j in clip.joints]
    wide_names = [j.name for j in wide.joints]
    assert wide_names == names + [f"{n}_b" for n in names[1:]]
    root = len(clip.joints[0].channels)
    assert wide.values.shape == (clip.values.shape[0], 2 * clip.values.shape[1] - root)
    np.testing.assert_array_equal(wide.values[:, : clip.values.shape[1]], clip.values)
    np.testing.assert_array_equal(wide.values[:, clip.values.shape[1]:], clip.values[:, root:])
