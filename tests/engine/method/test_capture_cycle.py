"""A capture beyond its frames (engine.method.infinity.CaptureCycle; docs/method.md §15): with
every rotation channel cyclic on a side, the frames beyond the capture are its frames whole
periods away (Blender's Cycles rule at the period boundaries), a cycle-with-offset channel adds
its change per period; with some channel not cyclic the capture holds its end frame."""

from __future__ import annotations

import numpy as np

from engine.demos import load_demo
from engine.method.emphasis import emphasize, sample
from engine.method.infinity import capture_cycle
from engine.method.sampling import sample_translations
from engine.model.curves import Channel
from engine.model.motion import Motion
from engine.model.skeleton import AXES
from tests.engine.method.test_emphasis_sample import _with_capture


def _cyclic(motion: Motion, modes: tuple[str, str]) -> Motion:
    for key, channel in motion.rotations.items():
        motion = motion.with_channel(*key, channel.with_extrapolation(modes))
    return motion


def _capture() -> Motion:
    return _with_capture(load_demo("arch-and-spread"), every_channel=True)


def test_a_cyclic_capture_repeats_its_frames() -> None:
    motion = _cyclic(_capture(), ("cycle", "cycle"))
    cap = motion.capture
    assert cap is not None
    f0, f1 = float(cap.frames[0]), float(cap.frames[-1])
    period = f1 - f0
    result = emphasize(motion)
    inside = np.arange(f0, f1 + 1.0)
    base = sample(result, inside)
    for shift in (period, 2 * period, -period, -3 * period):
        moved = sample(result, inside + shift)
        # Before: [f0, f1) (f0 - P is f0); after: (f0, f1] (f1 + P is f1).
        same = slice(1, None) if shift > 0 else slice(0, -1)
        for field in ("original", "emphasised", "size", "translation"):
            np.testing.assert_array_equal(getattr(moved, field)[same], getattr(base, field)[same],
                                          err_msg=field)
        assert np.array_equal(sample(result, [f1 + period]).emphasised[0], base.emphasised[-1])
        assert np.array_equal(sample(result, [f0 - period]).emphasised[0], base.emphasised[0])
    # Inside the frames nothing changes, and one frame is the batch's.
    plain = sample(emphasize(_capture()), inside)
    np.testing.assert_array_equal(base.emphasised, plain.emphasised)
    far = np.array([f1 + 7.0, f0 - 5.0, f1 + period + 3.0])
    many = sample(result, far)
    for i, frame in enumerate(far):
        np.testing.assert_array_equal(sample(result, [frame]).emphasised[0], many.emphasised[i])
    np.testing.assert_array_equal(sample_translations(result, far), many.translation)


def test_an_offset_channel_adds_its_change_per_period() -> None:
    capture = _capture()
    key = next(iter(capture.rotations))
    motion = _cyclic(capture, ("cycle", "cycle"))
    offset = motion.rotations[key].with_extrapolation(("cycle_offset", "cycle_offset"))
    motion = motion.with_channel(*key, offset)
    cycle = capture_cycle(motion)
    assert cycle is not None and cycle.has_offsets()
    f0, f1 = cycle.span
    period = f1 - f0
    result = emphasize(motion)
    j, a = motion.skeleton.names.index(key[0]), AXES.index(key[1])
    ends = sample(result, [f0, f1])
    change = ends.emphasised[1, j, a] - ends.emphasised[0, j, a]
    inside = np.arange(f0 + 1.0, f1)
    base = sample(result, inside)
    for n in (1, 2, -1):
        moved = sample(result, inside + n * period)
        np.testing.assert_allclose(moved.emphasised[:, j, a], base.emphasised[:, j, a] + n * change,
                                   atol=1e-9)
        b = (a + 1) % 3
        np.testing.assert_array_equal(moved.emphasised[:, j, b], base.emphasised[:, j, b])


def test_a_capture_with_a_channel_not_cyclic_holds_its_ends() -> None:
    capture = _capture()
    key = next(iter(capture.rotations))
    motion = _cyclic(capture, ("cycle", "cycle"))
    held = motion.with_channel(*key, motion.rotations[key].with_extrapolation(("cycle", "constant")))
    cycle = capture_cycle(held)
    assert cycle is not None and cycle.repeats == (True, False)
    f0, f1 = cycle.span
    result = emphasize(held)
    after = sample(result, [f1 + 3.0, f1 + 40.0])
    end = sample(result, [f1])
    for row in after.emphasised:
        np.testing.assert_array_equal(row, end.emphasised[0])  # held, as before the modes
    before = sample(result, [f0 - 3.0])
    np.testing.assert_array_equal(before.emphasised[0], sample(result, [f1 - 3.0]).emphasised[0])
    assert capture_cycle(capture) is None  # constant everywhere: nothing repeats
    assert capture_cycle(_cyclic(load_demo("arch-and-spread"), ("cycle", "cycle"))) is None  # no capture


def test_the_cycle_map_follows_blender_at_the_boundaries() -> None:
    motion = _cyclic(_capture(), ("cycle_offset", "cycle"))
    cycle = capture_cycle(motion)
    assert cycle is not None
    f0, f1 = cycle.span
    p = f1 - f0
    q = np.array([f0 - p, f0 - 0.5, f0, f1, f1 + 0.5, f1 + p, f1 + 2 * p])
    mapped, n = cycle.frames(q)
    np.testing.assert_allclose(mapped, [f0, f1 - 0.5, f0, f1, f0 + 0.5, f1, f1])
    np.testing.assert_array_equal(n, [-1, -1, 0, 0, 1, 1, 2])
    assert Channel.make([0.0, 1.0], [0.0, 1.0]).extrapolation == (0, 0)
