"""Playback poses from batches (issue 10): the same poses as one frame at a time."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from app.render.poses import poses_at
from app.studio.viewport.pose_prefetch import PosePrefetch
from engine.demos import load_demo
from engine.formats.bvh import load_bvh
from engine.method.emphasis import emphasize, emphasize_after


def _parts(pose):  # type: ignore[no-untyped-def]
    return [pose.rotation, pose.joint, pose.far_end, pose.size] + ([] if pose.cross is None else [pose.cross])


def _assert_same(a, b, atol: float = 0.0) -> None:  # type: ignore[no-untyped-def]
    for pose_a, pose_b in zip(a, b, strict=True):
        for x, y in zip(_parts(pose_a), _parts(pose_b), strict=True):
            assert x.shape == y.shape
            assert np.allclose(x, y, rtol=0.0, atol=atol) if atol else np.array_equal(x, y)


def test_playing_frames_come_from_one_batch_and_equal_single_frames() -> None:
    motion = load_demo("arch-and-spread")
    motion = motion.with_settings(motion.settings.updated(shape_rate=0.02))
    result = emphasize(motion)
    prefetch = PosePrefetch(ahead=8)
    lo, hi = motion.frame_range()
    for frame in np.arange(lo, lo + 8):
        _assert_same(prefetch.poses(result, float(frame), playing=True), poses_at(result, [frame]))
    assert prefetch.batches == 1
    # Past the batch, a new result (an edit), a fraction or paused: sampled afresh / alone.
    prefetch.poses(result, lo + 8, playing=True)
    assert prefetch.batches == 2
    edited = emphasize_after(motion.with_settings(motion.settings.updated(a_rate=0.9)), result)
    _assert_same(prefetch.poses(edited, lo + 9, playing=True), poses_at(edited, [lo + 9]))
    assert prefetch.batches == 3
    _assert_same(prefetch.poses(edited, lo + 9.5, playing=True), poses_at(edited, [lo + 9.5]))
    _assert_same(prefetch.poses(edited, lo + 10, playing=False), poses_at(edited, [lo + 10]))
    assert prefetch.batches == 3
    # The last frames: the batch stops at the motion's end.
    _assert_same(prefetch.poses(edited, hi, playing=True), poses_at(edited, [hi]))


def test_planted_capture_frames_match_within_ik_rounding(cmu_bvh: Path) -> None:
    motion = load_bvh(cmu_bvh, "every:8")
    motion = motion.with_settings(motion.settings.updated(shape_rate=0.01))
    result = emphasize(motion)
    prefetch = PosePrefetch()
    for frame in range(980, 1000):
        # Batched IK products may round differently from one frame's (see test_emphasis_sample).
        _assert_same(prefetch.poses(result, float(frame), playing=True), poses_at(result, [frame]), atol=1e-9)
    assert prefetch.batches == 1


def test_playing_past_the_keys_takes_whole_batches_of_extrapolated_poses() -> None:
    """Past the motion's last key (a cyclic channel, the playback range three keyed ranges):
    batches of ``ahead`` frames up to the playback's last frame, the same poses as one frame
    at a time (the extrapolated curves)."""
    motion = load_demo("arch-and-spread")
    for key, channel in motion.rotations.items():
        motion = motion.with_channel(*key, channel.with_extrapolation(("cycle", "cycle_offset")))
    result = emphasize(motion)
    lo, hi = motion.frame_range()
    last = lo + 3.0 * (hi - lo)
    prefetch = PosePrefetch(ahead=8)
    frames = np.arange(hi + 1.0, hi + 17.0)
    for frame in frames:
        _assert_same(prefetch.poses(result, float(frame), playing=True, last=last), poses_at(result, [frame]))
    assert prefetch.batches == 2  # without ``last`` each frame past the keys was a batch of one
    _assert_same(prefetch.poses(result, last, playing=True, last=last), poses_at(result, [last]))
