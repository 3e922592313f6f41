"""The capture offset layer has one home (engine.method.sampling): the curve editor adds
capture_offset to the keyed curves and draws what sample() gives the figure."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from engine.demos import load_demo
from engine.formats.bvh import load_bvh
from engine.method.emphasis import emphasize, sample
from engine.method.sampling import capture_baseline, capture_offset
from engine.model.curves import Channel


def test_the_offset_on_the_keys_is_the_sampled_capture(cmu_bvh: Path) -> None:
    motion = load_bvh(cmu_bvh, "every:8")
    key = ("LeftArm", "x") if ("LeftArm", "x") in motion.rotations else motion.channel_keys()[5]
    frames = np.arange(10.0, 200.0, 0.5)
    offset = capture_offset(motion, key, frames)
    assert offset is not None
    sampled = sample(emphasize(motion), frames)
    i = motion.skeleton.index(key[0])
    a = "xyz".index(key[1])
    keys = motion.rotations[key].evaluate(frames, motion.interpolant)
    np.testing.assert_allclose(keys + offset, sampled.original[:, i, a], rtol=0.0, atol=1e-9)


def test_an_edited_channel_is_measured_from_its_baseline(cmu_bvh: Path) -> None:
    motion = load_bvh(cmu_bvh, "every:8")
    key = motion.channel_keys()[5]
    channel = motion.rotations[key]
    edited = motion.with_channel(*key, Channel.make(channel.times, channel.values + 3.0))
    assert capture_baseline(edited, key) is capture_baseline(motion, key)
    frames = np.arange(10.0, 60.0)
    before, after = capture_offset(motion, key, frames), capture_offset(edited, key, frames)
    assert before is not None and after is not None
    np.testing.assert_array_equal(before, after)  # B is the baseline, not the edited keys


def test_no_capture_no_offset() -> None:
    motion = load_demo("punch")
    assert capture_offset(motion, motion.channel_keys()[0], np.arange(3.0)) is None
    assert capture_baseline(motion, motion.channel_keys()[0]) is None
