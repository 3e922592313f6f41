"""bench_scale's inputs: the long take repeats the clip's frames, the wide rig doubles its joints
(each copy moving as its original); its gesture rounds combine by medians."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.bench_scale import first_frame_line, long_take, median_gestures, wide_rig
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


def test_the_gesture_rounds_give_each_figure_the_median_of_its_rounds() -> None:
    def figures(drag: float, cpu: float, fps: float) -> dict[str, Any]:
        return {"steps": {"key_drag": {"ms": drag, "cpu_ms": cpu, "samples": 30}, "_counts": {"keys": 288}},
                "playback_fps": fps, "status_fps": fps - 1.0}

    rounds = [figures(17.0, 15.0, 70.0), figures(11.0, 10.0, 95.0), figures(12.0, 11.0, 90.0)]
    got = median_gestures(rounds)
    assert got["steps"]["key_drag"]["ms"] == 12.0 and got["steps"]["key_drag"]["cpu_ms"] == 11.0
    assert got["steps"]["key_drag"]["rounds"] == "17.0, 11.0, 12.0 ms"
    assert got["playback_fps"] == 90.0 and got["status_fps"] == 89.0
    assert got["playback_rounds"] == "70.0, 95.0, 90.0 frames/s"
    assert got["steps"]["_counts"] == {"keys": 288}
    assert rounds[0]["steps"]["key_drag"]["ms"] == 17.0  # not modified
