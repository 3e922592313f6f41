"""The drawn curves of a cyclic capture beyond its frames (engine.method.capture_infinity): equal to
what the figure is sampled at (engine.method.emphasis.sample) on both sides of the capture, the
periods' offset included for a cycle-with-offset channel; nothing when no side repeats."""

from __future__ import annotations

import numpy as np

from engine.method.capture_infinity import capture_cycle_curves, cycle_ranges
from engine.method.emphasis import emphasize, sample
from engine.method.infinity import capture_cycle
from engine.model.skeleton import AXES
from tests.engine.method.test_capture_cycle import _capture, _cyclic


def test_the_drawn_curves_are_the_sampled_figure_beyond_the_capture() -> None:
    motion = _cyclic(_capture(), ("cycle", "cycle"))
    keys = list(motion.rotations)[:4]
    offset = keys[1]
    motion = motion.with_channel(*offset,
                                 motion.rotations[offset].with_extrapolation(("cycle_offset", "cycle")))
    result = emphasize(motion)
    cycle = capture_cycle(motion)
    assert cycle is not None
    f0, f1 = cycle.span
    period = f1 - f0
    frames = np.array([f0 - 2.5 * period, f0 - 0.25, f0 + 3.0, f1 + 0.5, f1 + period, f1 + 1.7 * period])
    rows = [result.keys.index(k) for k in keys]
    curves = capture_cycle_curves(motion, result.emphasised, rows, keys, frames)
    assert curves is not None
    figure = sample(result, frames)
    for row, (obj, axis) in enumerate(keys):
        j, a = motion.skeleton.names.index(obj), AXES.index(axis)
        np.testing.assert_allclose(curves.original[row], figure.original[:, j, a], atol=1e-9)
        if obj != motion.skeleton.names[0]:  # the root's heading bound acts on the figure only
            np.testing.assert_allclose(curves.emphasised[row], figure.emphasised[:, j, a], atol=1e-9)
    # The offset channel gains its change per period before the capture, not after (cycle there).
    inside = capture_cycle_curves(motion, result.emphasised, [result.keys.index(offset)], [offset],
                                  np.array([f0 + 1.0, f0, f1]))
    assert inside is not None
    change = inside.original[0, 2] - inside.original[0, 1]
    assert abs(change) > 1e-6
    moved = capture_cycle_curves(motion, result.emphasised, [result.keys.index(offset)], [offset],
                                 np.array([f0 + 1.0 - period, f0 + 1.0 - 2 * period, f0 + 1.0 + period]))
    assert moved is not None
    expected = inside.original[0, 0] + np.array([-change, -2 * change, 0.0])
    np.testing.assert_allclose(moved.original[0], expected, atol=1e-9)


def test_no_repeating_side_no_curves_and_the_ranges_in_view() -> None:
    motion = _capture()
    result = emphasize(motion)
    keys = list(motion.rotations)[:1]
    assert capture_cycle_curves(motion, result.emphasised, [0], keys, np.array([1.0])) is None
    cycle = capture_cycle(_cyclic(_capture(), ("constant", "cycle")))
    assert cycle is not None
    f0, f1 = cycle.span
    assert cycle_ranges(cycle, (f0 - 10.0, f1 + 10.0)) == (None, (f1, f1 + 10.0))
    assert cycle_ranges(cycle, (f0 + 1.0, f1 - 1.0)) == (None, None)
    both = capture_cycle(_cyclic(_capture(), ("cycle", "cycle_offset")))
    assert both is not None
    assert cycle_ranges(both, (f0 - 10.0, f0 + 1.0)) == ((f0 - 10.0, f0), None)
