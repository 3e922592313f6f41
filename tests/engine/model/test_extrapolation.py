"""engine.model.extrapolation: pre and post infinity (constant, linear, cycle, cycle with offset)
on hand-computed cases, packed and alone, with every interpolation."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from engine.errors import KeyListError
from engine.model.bezier import FREE, handle_rows
from engine.model.curves import BEZIER, CONSTANT, LINEAR, Channel, PackedCurves
from engine.model.extrapolation import CYCLE, CYCLE_OFFSET, LINEAR_EXTRAPOLATION, frozen_extrapolation, names
from tests.engine.strategies import key_lists

# Keys 0/0, 10/10, 20/4: the period is 20 frames, the change of value 4.
T, V = [0.0, 10.0, 20.0], [0.0, 10.0, 4.0]


def test_constant_is_the_default_and_names_read() -> None:
    c = Channel.make(T, V)
    assert c.extrapolation == (0, 0)
    np.testing.assert_array_equal(c.evaluate([-5.0, 25.0]), [0.0, 4.0])
    assert frozen_extrapolation(("linear", "cycle_offset")) == (LINEAR_EXTRAPOLATION, CYCLE_OFFSET)
    assert names((2, 3)) == ("cycle", "cycle_offset")
    for bad in (("linear",), ("linear", "bounce"), (0, 9), "cycle", (True, 0)):
        with pytest.raises(KeyListError):
            Channel.make(T, V, extrapolation=bad)


def test_cycle_repeats_the_keyed_range() -> None:
    c = Channel.make(T, V, extrapolation=("cycle", "cycle"))
    inside = np.linspace(0.5, 19.5, 39)  # (at 20 exactly: the last key itself)
    np.testing.assert_allclose(c.evaluate(inside + 20.0), c.evaluate(inside), atol=1e-12)
    np.testing.assert_allclose(c.evaluate(inside - 40.0), c.evaluate(inside), atol=1e-12)
    # A whole number of periods after the last key is the last key (4), before the first key
    # the first (0): Blender's Cycles modifier on a cycle whose ends differ.
    np.testing.assert_array_equal(c.evaluate([30.0, -10.0, 40.0, 60.0, -20.0, -40.0]),
                                  [10.0, 10.0, 4.0, 4.0, 0.0, 0.0])
    # Inside the keys nothing changes.
    np.testing.assert_array_equal(c.evaluate(inside), Channel.make(T, V).evaluate(inside))


def test_cycle_with_offset_adds_the_change_of_value_per_period() -> None:
    c = Channel.make(T, V, extrapolation=("cycle_offset", "cycle_offset"))
    np.testing.assert_allclose(c.evaluate([30.0, 50.0, -10.0, -30.0]), [14.0, 18.0, 6.0, 2.0])
    q = np.linspace(20.5, 60.0, 30)
    base = Channel.make(T, V)
    n = np.floor(q / 20.0)
    np.testing.assert_allclose(c.evaluate(q), base.evaluate(q - 20.0 * n) + 4.0 * n, atol=1e-12)


def test_linear_extends_the_end_slope_of_each_interpolation() -> None:
    lin = Channel.make(T, V, [LINEAR] * 3, extrapolation=("linear", "linear"))
    np.testing.assert_allclose(lin.evaluate([-5.0, 25.0]), [-5.0, 4.0 - 0.6 * 5.0])
    const = Channel.make(T, V, [CONSTANT] * 3, extrapolation=("linear", "linear"))
    np.testing.assert_array_equal(const.evaluate([-5.0, 25.0]), [0.0, 4.0])  # slope 0: held
    # pchip: its end derivative (the three-point formula): at key 0 ((2h0 + h1) m0 - h0 m1) / (h0 + h1).
    pchip = Channel.make(T, V, extrapolation=("linear", "linear"))
    d0 = ((2 * 10 + 10) * 1.0 - 10 * (-0.6)) / 20.0
    assert pchip.evaluate([-2.0])[0] == pytest.approx(-2.0 * d0)
    # Just past the end the line is tangent to the curve.
    eps = 1e-6
    slope_in = (pchip.evaluate([20.0])[0] - pchip.evaluate([20.0 - eps])[0]) / eps
    assert (pchip.evaluate([23.0])[0] - 4.0) / 3.0 == pytest.approx(slope_in, rel=1e-4)


def test_linear_bezier_uses_the_outer_handle_and_unflattens_auto_ends() -> None:
    types = np.full(3, FREE)
    t, v = np.array(T), np.array(V)
    left = np.column_stack([t - 2.0, v + np.array([-1.0, 0.0, 3.0])])
    right = np.column_stack([t + 2.0, v + np.array([1.0, 0.0, -6.0])])
    free = Channel.make(T, V, [BEZIER] * 3, handle_rows(left, right, types, types, t, v),
                        extrapolation=("linear", "linear"))
    # First key's left handle (-2, -1): slope 0.5; last key's right handle (22, -2): slope -3.
    np.testing.assert_allclose(free.evaluate([-4.0, 24.0]), [-2.0, 4.0 - 12.0])
    auto = Channel.make(T, V, [BEZIER] * 3, extrapolation=("linear", "constant"))
    points = auto.handle_points()
    # The first key's automatic handles point at the next key (the mirror rule), the last is flat.
    assert points[0, 3] == pytest.approx(10.0 / 2.5614) and points[2, 1] == 4.0
    assert auto.evaluate([-10.0])[0] == pytest.approx(-10.0)
    flat = Channel.make(T, V, [BEZIER] * 3)
    assert flat.handle_points()[0, 3] == 0.0


@pytest.mark.parametrize("modes", [None, [LINEAR] * 3, [BEZIER] * 3, [CONSTANT, BEZIER, 0]])
def test_packed_channels_extrapolate_as_each_alone(modes: list[int] | None) -> None:
    channels = [
        Channel.make(T, V, modes, extrapolation=("cycle", "cycle_offset")),
        Channel.make([5.0, 9.0], [1.0, -1.0], extrapolation=("linear", "cycle")),
        Channel.make([3.0], [7.0], extrapolation=("cycle", "linear")),  # one key: held
        Channel.make([2.0, 6.0, 30.0], [0.0, 5.0, 5.0], modes),
    ]
    packed = PackedCurves.from_channels(channels)
    q = np.arange(-45.0, 70.0)
    together = packed.evaluate(q)
    for i, c in enumerate(channels):
        np.testing.assert_allclose(together[i], c.evaluate(q), atol=1e-12)
        assert packed.channel(i) == c
    np.testing.assert_array_equal(packed.evaluate(q, frames_first=True), together.T)
    np.testing.assert_array_equal(packed.evaluate(q[::-1])[:, ::-1], together)
    np.testing.assert_array_equal(together[2], 7.0)
    assert CYCLE == 2


def test_edits_keep_the_extrapolation() -> None:
    c = Channel.make(T, V, extrapolation=("cycle", "linear"))
    for edited in (c.with_key(1, 11.0, 9.0), c.with_inserted(5.0, 2.0), c.without([1]),
                   c.with_modes([1, 2, 3]), c.with_handles(None)):
        assert edited.extrapolation == (2, 1)
    assert c != Channel.make(T, V) and hash(c) != hash(Channel.make(T, V))
    assert c.with_extrapolation(None) == Channel.make(T, V)


@settings(max_examples=80, deadline=None)
@given(st.lists(st.tuples(key_lists(min_keys=2, max_keys=8),
                          st.sampled_from([None, LINEAR, BEZIER, CONSTANT]),
                          st.tuples(st.integers(0, 3), st.integers(0, 3))), min_size=1, max_size=5),
       st.floats(-200.0, 200.0), st.integers(1, 60))
def test_property_packed_equals_alone_and_cycles_repeat(spec: list, start: float,  # type: ignore[type-arg]
                                                        count: int) -> None:
    """Packed with others, each channel extrapolates as alone; a cyclic side repeats its range
    (with offset: plus the change of value per period)."""
    channels = []
    for channel, mode, ext in spec:
        modes = None if mode is None else [mode] * len(channel)
        channels.append(Channel.make(channel.times, channel.values, modes, extrapolation=ext))
    q = start + 3.7 * np.arange(count)
    together = PackedCurves.from_channels(channels).evaluate(q)
    for row, c in zip(together, channels, strict=True):
        np.testing.assert_allclose(row, c.evaluate(q), rtol=0, atol=1e-9)
        t0, t1 = float(c.times[0]), float(c.times[-1])
        period, rise = t1 - t0, float(c.values[-1] - c.values[0])
        for side, outside in ((0, q < t0), (1, q > t1)):
            if c.extrapolation[side] not in (CYCLE, CYCLE_OFFSET) or not outside.any():
                continue
            n = np.floor((q[outside] - t0) / period)
            inside = np.clip(q[outside] - n * period, t0, t1)
            added = n * rise if c.extrapolation[side] == CYCLE_OFFSET else 0.0
            scale = 1.0 + float(np.abs(c.values).max()) + abs(rise) * float(np.abs(n).max())
            np.testing.assert_allclose(row[outside], c.evaluate(inside) + added, rtol=0, atol=1e-9 * scale)
