"""A capture's limb statistics in windows of frames (engine/method/limb_windows.py)."""

from __future__ import annotations

import numpy as np
import pytest

from engine.capture.contacts import limb_chain
from engine.capture.ik import bend_sides
from engine.method.limb_windows import bend_sides_by_windows, dense_window
from engine.model.skeleton import forward_kinematics
from tests.app.capture_motion import captured_jump


def _whole(motion, chains, start):  # type: ignore[no-untyped-def]
    capture, sk = motion.capture, motion.skeleton
    angles, translation = dense_window(capture, sk, 0, capture.frames.size)
    return bend_sides(chains, forward_kinematics(sk, angles[start:], translation[start:]))


@pytest.mark.parametrize("window", [1, 2, 7, 1000])
@pytest.mark.parametrize("start", [0, 5])
def test_the_windows_give_the_whole_captures_sides_exactly(window: int, start: int) -> None:
    motion = captured_jump()
    chains = [limb_chain(motion.skeleton, name) for name in motion.capture.contacts]
    expected = _whole(motion, chains, start)
    got = bend_sides_by_windows(chains, motion.skeleton, motion.capture, start, window)
    assert np.array_equal(got, expected) and np.abs(got).sum() > 0  # bit for bit


def test_a_window_reads_the_capture_series() -> None:
    motion = captured_jump()
    capture, sk = motion.capture, motion.skeleton
    root = sk.names[0]
    (name, axis), values = next((k, v) for k, v in capture.rotations.items() if k[0] != root)
    angles, translation = dense_window(capture, sk, 3, 9, [sk.index(name), 0])
    assert angles.shape == (6, 2, 3) and np.array_equal(angles[:, 0, "xyz".index(axis)], values[3:9])
    assert np.array_equal(translation[:, 1, 0], capture.translations[(root, "x")][3:9])
