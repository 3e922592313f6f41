"""sample_translations is sample()'s translations alone, bit for bit: keyed roots, a capture's
dense translations (whole frames and between them), an edited capture, a looping clip."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from engine.demos import demo_names, load_demo
from engine.formats.bvh import load_bvh
from engine.method.emphasis import EmphasisResult, emphasize, sample
from engine.method.sampling import sample_translations
from engine.model.curves import Channel
from engine.model.motion import Motion


def _frames(motion: Motion) -> list[np.ndarray]:
    lo, hi = motion.frame_range()
    return [np.linspace(lo - 3.0, hi + 3.0, 257), np.array([lo]), np.array([0.5 * (lo + hi) + 0.3]),
            np.arange(np.ceil(lo), np.floor(hi) + 1.0), np.array([hi, lo, hi + 40.0]), np.zeros(0)]


def _same(result: EmphasisResult, frames: np.ndarray) -> None:
    expected = sample(result, frames).translation
    got = sample_translations(result, frames)
    assert got.shape == expected.shape
    assert got.tobytes() == expected.tobytes()


@pytest.mark.parametrize("name", demo_names())
def test_a_demo_s_translations_are_sample_s(name: str) -> None:
    motion = load_demo(name)
    for frames in _frames(motion):
        _same(emphasize(motion), frames)


def test_a_capture_s_translations_are_sample_s(cmu_bvh: Path) -> None:
    motion = load_bvh(cmu_bvh, "every:8")
    assert motion.capture is not None and motion.capture.translations
    result = emphasize(motion)
    for frames in _frames(motion):
        _same(result, frames)
    # Edited (a rotation channel off its baseline) and re-emphasised: the translations stay sample's.
    key = motion.channel_keys()[3]
    channel = motion.rotations[key]
    edited = motion.with_channel(*key, Channel.make(channel.times, channel.values + 4.0))
    _same(emphasize(edited), np.arange(5.0, 400.0, 0.75))


def test_a_loop_s_translations_are_sample_s() -> None:
    motion = load_demo("jump")  # a keyed root translation
    assert motion.translations
    looped = motion.with_loop(True)
    lo, hi = looped.frame_range()
    _same(emphasize(looped), np.linspace(lo - 2.5 * (hi - lo), hi + 1.7 * (hi - lo), 301))


def test_the_translations_are_a_fresh_array() -> None:
    result = emphasize(load_demo(demo_names()[0]))
    a = sample_translations(result, [1.0, 2.0])
    a[...] = 7.0
    assert not np.array_equal(sample_translations(result, [1.0, 2.0]), a)


@pytest.mark.parametrize("mode", ["linear", "cycle_offset"])
def test_extrapolated_translations_are_sample_s(mode: str) -> None:
    """A root walking on past its keys (pre and post infinity, engine.method.infinity)."""
    motion = load_demo(demo_names()[0])
    lo, hi = motion.frame_range()
    walking = Channel.make([lo, 0.5 * (lo + hi), hi], [0.0, 0.4, 1.0], extrapolation=(mode, mode))
    root = motion.skeleton.names[0]
    motion = replace(motion, translations={**motion.translations, (root, "x"): walking})
    result = emphasize(motion)
    far = np.linspace(lo - 2.0 * (hi - lo), hi + 2.0 * (hi - lo), 101)
    assert not np.array_equal(sample(result, far).translation[0], sample(result, far).translation[-1])
    _same(result, far)
