"""Bézier keys (engine/model/bezier.py through Channel): cubics and handles computed by hand.
The same rules against Blender itself: tests/blender/test_bezier.py."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from engine.errors import KeyListError
from engine.model.bezier import ALIGNED, AUTO, AUTO_CLAMPED, AUTO_FACTOR, FREE, VECTOR, handle_rows
from engine.model.curves import BEZIER, LINEAR, Channel, PackedCurves


def _bezier(times: list[float], values: list[float], left: list[tuple[float, float]],
            right: list[tuple[float, float]], types: list[tuple[int, int]]) -> Channel:
    lt, rt = zip(*types, strict=True)
    return Channel.make(times, values, [BEZIER] * len(times), handle_rows(left, right, lt, rt, times, values))


def _free(times: list[float], values: list[float], left: list[tuple[float, float]],
          right: list[tuple[float, float]]) -> Channel:
    return _bezier(times, values, left, right, [(FREE, FREE)] * len(times))


def test_handles_at_thirds_make_a_smoothstep_in_time() -> None:
    # x(s) = 3 s: the time is linear in the parameter; y(s) = 3 s^2 - 2 s^3.
    c = _free([0.0, 3.0], [0.0, 1.0], [(-1.0, 0.0), (2.0, 1.0)], [(1.0, 0.0), (4.0, 1.0)])
    s = np.array([0.0, 0.25, 0.5, 0.9])
    np.testing.assert_allclose(c.evaluate(3.0 * s), 3 * s**2 - 2 * s**3, rtol=0, atol=1e-14)


def test_the_time_cubic_is_solved_for_the_parameter() -> None:
    # Handles (0.5, 0) and (0.5, 1): x(s) = 1.5 s (1 - s) + s^3, y(s) = 3 s^2 - 2 s^3.
    c = _free([0.0, 1.0], [0.0, 1.0], [(-0.5, 0.0), (0.5, 1.0)], [(0.5, 0.0), (1.5, 1.0)])
    s = np.array([0.1, 0.25, 0.5, 0.8])
    x = 1.5 * s * (1 - s) + s**3
    np.testing.assert_allclose(c.evaluate(x), 3 * s**2 - 2 * s**3, rtol=0, atol=1e-13)
    assert c.evaluate(0.25 * 1.5 * 0.75 + 0.25**3) == pytest.approx(0.15625, abs=1e-14)


def _reference(points: list[tuple[float, float]], q: float) -> float:
    """The Bézier value at time q by bisection on the parameter (a monotone time cubic)."""
    (x0, y0), (x1, y1), (x2, y2), (x3, y3) = points

    def at(s: float, a: float, b: float, c: float, d: float) -> float:
        return (1 - s) ** 3 * a + 3 * (1 - s) ** 2 * s * b + 3 * (1 - s) * s * s * c + s**3 * d

    lo, hi = 0.0, 1.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if at(mid, x0, x1, x2, x3) < q else (lo, mid)
    return at(0.5 * (lo + hi), y0, y1, y2, y3)


def test_a_handle_longer_than_its_interval_is_scaled_toward_its_key() -> None:
    # The right handle (15, 10) is 1.5 intervals long: scaled to (10, 20/3); the left (5, 10) stays.
    c = _free([0.0, 10.0], [0.0, 10.0], [(-1.0, 0.0), (5.0, 10.0)], [(15.0, 10.0), (11.0, 10.0)])
    points = [(0.0, 0.0), (10.0, 20.0 / 3.0), (5.0, 10.0), (10.0, 10.0)]
    for q in (0.5, 2.0, 5.0, 7.5, 9.9):
        assert c.evaluate(q) == pytest.approx(_reference(points, q), abs=1e-12)
    assert c.evaluate(5.0) == pytest.approx(4.279746, abs=1e-6)  # Blender 5.0.1: 4.2797461


def test_a_handle_with_no_time_length_still_solves() -> None:
    c = _free([0.0, 4.0], [0.0, 2.0], [(0.0, 0.0), (4.0, 3.0)], [(0.0, 1.0), (4.0, 2.0)])
    points = [(0.0, 0.0), (0.0, 1.0), (4.0, 3.0), (4.0, 2.0)]
    for q in (1e-9, 0.01, 1.0, 2.0, 3.999):
        assert c.evaluate(q) == pytest.approx(_reference(points, q), abs=1e-9)


def test_values_at_keys_and_outside_are_the_keys() -> None:
    c = Channel.make([0.0, 4.0, 9.0], [1.0, -2.0, 5.0], [BEZIER] * 3)
    np.testing.assert_array_equal(c.evaluate([-3.0, 0.0, 4.0, 9.0, 20.0]), [1.0, 1.0, -2.0, 5.0, 5.0])


def test_auto_handles_follow_the_2_5614_rule() -> None:
    c = _bezier([0.0, 10.0, 20.0], [0.0, 10.0, 30.0], [(0, 0)] * 3, [(0, 0)] * 3, [(AUTO, AUTO)] * 3)
    points = c.handle_points()
    # The middle key: direction (1, 1) + (1, 2) = (2, 3), each side 10 / (2 * 2.5614) of it.
    f = 10.0 / (2.0 * AUTO_FACTOR)
    np.testing.assert_allclose(points[1], [10 - 2 * f, 10 - 3 * f, 10 + 2 * f, 10 + 3 * f], atol=1e-12)
    # End keys with automatic handles on both sides are flat; their handles 1 / 2.5614 of the interval.
    np.testing.assert_allclose(points[0], [-10 / AUTO_FACTOR, 0, 10 / AUTO_FACTOR, 0], atol=1e-12)
    np.testing.assert_allclose(points[2], [20 - 10 / AUTO_FACTOR, 30, 20 + 10 / AUTO_FACTOR, 30], atol=1e-12)


def test_auto_clamped_stops_at_the_next_key_and_turns_the_other_handle() -> None:
    # Keys (0, 0), (1, 10), (11, 11): direction (1, 10) + (1, 0.1); the right distance 10 is
    # capped at 5 times the left (1). The right handle would reach 10 + 10.1 * 5 / 5.1228 > 11:
    # clamped to 11, the left handle turned to keep the tangent.
    c = _bezier([0.0, 1.0, 11.0], [0.0, 10.0, 11.0], [(0, 0)] * 3, [(0, 0)] * 3,
                [(AUTO_CLAMPED, AUTO_CLAMPED)] * 3)
    lt, lv, rt, rv = c.handle_points()[1]
    length = 2 * AUTO_FACTOR
    assert rt == pytest.approx(1 + 2 * 5 / length) and rv == 11.0
    assert lt == pytest.approx(1 - 2 / length)
    assert lv == pytest.approx(10 + ((10 - 11) / (1 - rt)) * (lt - 1))
    auto = _bezier([0.0, 1.0, 11.0], [0.0, 10.0, 11.0], [(0, 0)] * 3, [(0, 0)] * 3, [(AUTO, AUTO)] * 3)
    assert auto.handle_points()[1, 3] == pytest.approx(10 + 10.1 * 5 / length)


def test_auto_clamped_is_flat_at_an_extreme_and_vector_points_a_third_of_the_way() -> None:
    c = _bezier([0.0, 10.0, 16.0], [0.0, 10.0, 4.0], [(0, 0)] * 3, [(0, 0)] * 3,
                [(VECTOR, VECTOR), (AUTO_CLAMPED, AUTO_CLAMPED), (VECTOR, VECTOR)])
    points = c.handle_points()
    assert points[1, 1] == 10.0 and points[1, 3] == 10.0
    np.testing.assert_allclose(points[0, 2:], [10 / 3, 10 / 3], atol=1e-12)
    np.testing.assert_allclose(points[2, :2], [16 - 2, 4 + 2], atol=1e-12)


def test_aligned_keeps_its_length_opposite_the_other_handle() -> None:
    # Left aligned at (8, 12) (length 2 sqrt 2), right auto-clamped at an extreme: flat.
    c = _bezier([0.0, 10.0, 20.0], [0.0, 10.0, 4.0], [(-3, 0), (8, 12), (17, 4)], [(3, 0), (13, 9), (23, 4)],
                [(0, 0), (ALIGNED, AUTO_CLAMPED), (0, 0)])
    lt, lv, rt, rv = c.handle_points()[1]
    assert (lt, lv) == pytest.approx((10 - 2 * np.sqrt(2), 10.0)) and rv == 10.0
    # Both aligned: the right follows the left, keeping its own length.
    both = _bezier([0.0, 10.0, 20.0], [0.0, 10.0, 4.0], [(-3, 0), (8, 12), (17, 4)],
                   [(3, 0), (13, 10), (23, 4)], [(0, 0), (ALIGNED, ALIGNED), (0, 0)])
    np.testing.assert_allclose(both.handle_points()[1], [8, 12, 10 + 3 / np.sqrt(2), 10 - 3 / np.sqrt(2)])


def test_free_handles_move_with_their_key_and_stay_on_their_side() -> None:
    c = _free([0.0, 10.0], [0.0, 10.0], [(1.0, 0.0), (5.0, 10.0)], [(3.0, 2.0), (9.0, 10.0)])
    points = c.handle_points()
    assert points[0, 0] == 0.0  # a left handle after its key: at the key's time
    assert points[1, 2] == 10.0  # a right handle before its key
    moved = c.with_key(1, 12.0, 4.0)
    np.testing.assert_allclose(moved.handle_points()[1], [7.0, 4.0, 12.0, 4.0])


def test_bad_handles_are_refused() -> None:
    with pytest.raises(KeyListError, match="shape"):
        Channel.make([0.0, 1.0], [0.0, 1.0], [BEZIER, 0], np.zeros((3, 6)))
    rows = np.zeros((2, 6))
    rows[0, 4] = 7
    with pytest.raises(KeyListError, match="type codes"):
        Channel.make([0.0, 1.0], [0.0, 1.0], [BEZIER, 0], rows)
    rows[0, 4] = 0
    rows[1, 1] = np.nan
    with pytest.raises(KeyListError, match="finite"):
        Channel.make([0.0, 1.0], [0.0, 1.0], [BEZIER, 0], rows)


def test_auto_clamped_rows_are_no_handles_and_equal_channels_hash_alike() -> None:
    a = Channel.make([0.0, 5.0], [1.0, 2.0], [BEZIER, 0], np.zeros((2, 6)))
    assert a.handles is None and a == Channel.make([0.0, 5.0], [1.0, 2.0], [BEZIER, 0])
    b = _free([0.0, 5.0], [1.0, 2.0], [(-1, 1), (4, 2)], [(1, 1.5), (6, 2)])
    assert b != a and hash(b) != hash(a)
    assert b == _free([0.0, 5.0], [1.0, 2.0], [(-1, 1), (4, 2)], [(1, 1.5), (6, 2)])


def test_packed_channels_with_and_without_bezier_evaluate_as_each_alone() -> None:
    q = np.linspace(-2.0, 30.0, 97)
    channels = [_free([0.0, 10.0, 20.0], [0.0, 5.0, -1.0], [(-1, 0), (7, 6), (18, -1)],
                      [(2, 1), (13, 3), (21, 0)]),
                Channel.make([0.0, 8.0, 25.0], [1.0, 3.0, 0.0]),
                Channel.make([3.0, 9.0, 12.0, 28.0], [0.0, 4.0, 1.0, 2.0], [BEZIER, LINEAR, BEZIER, 0]),
                Channel.make([5.0], [2.0], [BEZIER])]
    packed = PackedCurves.from_channels(channels)
    together = packed.evaluate(q)
    first = packed.evaluate(q, frames_first=True)
    for i, c in enumerate(channels):
        np.testing.assert_array_equal(together[i], c.evaluate(q))
        np.testing.assert_array_equal(first[:, i], c.evaluate(q))
        assert packed.channel(i) == c
    np.testing.assert_array_equal(packed.evaluate(q[::-1])[:, ::-1], together)  # unsorted queries
    # A value's bits do not depend on the others evaluated with it.
    for j in (0, 13, 50, 96):
        np.testing.assert_array_equal(packed.evaluate(q[j:j + 1])[:, 0], together[:, j])


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-100, 100), min_size=2, max_size=8),
       st.lists(st.floats(0.2, 20), min_size=8, max_size=8))
def test_auto_clamped_never_leaves_its_neighbouring_keys(values: list[float], gaps: list[float]) -> None:
    times = np.cumsum(gaps[: len(values)])
    c = Channel.make(times, values, [BEZIER] * len(values))
    q = np.linspace(times[0], times[-1], 2001)
    y = c.evaluate(q)
    g = np.clip(np.searchsorted(times, q, side="right") - 1, 0, len(values) - 2)
    v = np.asarray(values)
    lo, hi = np.minimum(v[g], v[g + 1]), np.maximum(v[g], v[g + 1])
    assert np.all(y >= lo - 1e-9) and np.all(y <= hi + 1e-9)


def test_whole_frames_take_the_shape_table_with_the_same_bits() -> None:
    """Whole-frame queries on whole-frame keys solve once per piece shape (shape_table); the
    values are bit for bit those of the per-value solve (a query off the grid forces it)."""
    from engine.model.bezier import FREE, handle_rows
    from engine.model.curves import BEZIER, PackedCurves

    rng = np.random.default_rng(7)
    channels = []
    for c in range(12):
        t = np.cumsum(rng.integers(1, 9, 10)).astype(float) - 3.0 * c
        v = rng.normal(0.0, 20.0, t.size)
        if c % 3 == 0:
            channels.append(Channel.make(t, v, [BEZIER] * t.size))  # auto-clamped
            continue
        types = np.full(t.size, FREE)
        left = np.column_stack([t - rng.uniform(0.0, 6.0, t.size), v + rng.normal(0, 9, t.size)])
        right = np.column_stack([t + rng.uniform(0.0, 6.0, t.size), v + rng.normal(0, 9, t.size)])
        right[::4, 0] = t[::4]  # no time extent: the safeguarded solve
        channels.append(Channel.make(t, v, [BEZIER] * t.size, handle_rows(left, right, types, types, t, v)))
    packed = PackedCurves.from_channels(channels)
    frames = np.arange(-40.0, 90.0)
    on_grid = packed.evaluate(frames)
    off_grid = PackedCurves.from_channels(channels).evaluate(np.append(frames, 1e6 + 0.5))[:, :-1]
    np.testing.assert_array_equal(on_grid, off_grid)
    np.testing.assert_array_equal(packed.evaluate(frames), on_grid)  # the kept setup again
    np.testing.assert_array_equal(packed.evaluate(frames, frames_first=True), on_grid.T)
    for i, channel in enumerate(channels):
        np.testing.assert_array_equal(channel.evaluate(frames), on_grid[i])
