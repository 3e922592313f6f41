"""The Bézier sampler's fast paths (engine.model.curves: the whole-frame shape table, runs written
as slices or scattered, the held ends of all-Bézier channels) give the bits of the per-value
solve (:func:`engine.model.bezier.bezier_values`) whatever the grid, the layout and the keys."""

from __future__ import annotations

import numpy as np
import pytest

from engine.model.bezier import FREE, bezier_values, handle_rows
from engine.model.curves import BEZIER, LINEAR, Channel, PackedCurves


def _reference(channel: Channel, q: np.ndarray) -> np.ndarray:
    """Each value by its own interval's per-value solve, the ends held."""
    t, v = channel.times, channel.values
    points = channel.handle_points()
    out = np.empty(q.size)
    g = np.clip(np.searchsorted(t, q, side="right") - 1, 0, t.size - 1)
    for i, (query, k) in enumerate(zip(q, g, strict=True)):
        if query <= t[0] and channel.mode_codes()[0] == BEZIER and t.size > 1:
            k = 0
        if k == t.size - 1 or channel.mode_codes()[k] != BEZIER:
            out[i] = channel.evaluate([query])[0] if k != t.size - 1 else v[-1]
            continue
        out[i] = bezier_values(t[k:k + 1], v[k:k + 1], t[k + 1:k + 2], v[k + 1:k + 2], points[k:k + 1, 2:4],
                               points[k + 1:k + 2, 0:2], np.array([query]))[0]
    return out


def _channels(rng: np.random.Generator, count: int, gaps: bool) -> list[Channel]:
    out = []
    for c in range(count):
        n = int(rng.integers(2, 9))
        t = np.cumsum(rng.integers(1, 7, n)).astype(float) + float(rng.integers(-8, 8))
        v = rng.normal(0.0, 15.0, n)
        modes = np.full(n, BEZIER)
        if gaps:
            modes[1::2] = LINEAR  # every other interval not Bézier: runs with gaps between them
        rows = None
        if c % 2:
            types = np.full(n, FREE)
            left = np.column_stack([t - rng.uniform(0.2, 3.0, n), v + rng.normal(0, 6, n)])
            right = np.column_stack([t + rng.uniform(0.2, 3.0, n), v + rng.normal(0, 6, n)])
            rows = handle_rows(left, right, types, types, t, v)
        out.append(Channel.make(t, v, modes, rows))
    return out


@pytest.mark.parametrize("gaps", [False, True])  # slices / scattered runs
@pytest.mark.parametrize("grid", [np.arange(-15.0, 60.0), np.arange(3.0, 20.0), np.arange(-30.0, -20.0),
                                  np.arange(-15.0, 60.0) + 0.25])
def test_every_path_gives_the_per_value_bits(gaps: bool, grid: np.ndarray) -> None:
    rng = np.random.default_rng(11)
    channels = _channels(rng, 90, gaps)  # more stretches than the slice limit when gappy
    packed = PackedCurves.from_channels(channels)
    out = np.full((len(channels), grid.size), np.nan)  # nothing left unwritten
    packed.evaluate(grid, out=out)
    first = PackedCurves.from_channels(channels).evaluate(grid, frames_first=True)
    for i, channel in enumerate(channels):
        expected = _reference(channel, grid)
        np.testing.assert_array_equal(out[i], expected, err_msg=f"channel {i}")
        np.testing.assert_array_equal(first[:, i], expected, err_msg=f"channel {i}, frames first")
