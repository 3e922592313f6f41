"""A spliced sample plan extends its replaced curves by a loop's period all at once
(``_looped_all``): each curve's keys are those of extending it alone (``_looped``), bit for bit."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from engine.method.sampling import _looped, _looped_all
from engine.model.bezier import HANDLE_COLUMNS


def _keys(rng: np.random.Generator, span: tuple[float, float]) -> tuple:
    lo, hi = span
    n = int(rng.integers(1, 7))
    inner = np.sort(rng.uniform(lo, hi, size=max(n - 2, 0)))
    times = np.unique(np.concatenate([[lo], inner, [hi]])) if rng.random() < 0.7 else np.sort(
        rng.uniform(lo - 3.0, hi + 3.0, size=n))  # most wrap (first key on lo, last on hi)
    if rng.random() < 0.1 and times.size > 2:
        times[1] = np.nextafter(times[0], np.inf)  # an added key may round onto its neighbour
    values = rng.choice([0.0, -0.0, 5.0, -40.0, 1e-3], size=times.size) + rng.normal(size=times.size)
    modes = None if rng.random() < 0.5 else rng.integers(0, 3, size=times.size).astype(np.int8)
    if modes is not None and rng.random() < 0.3:
        modes[:] = 0  # all inherit
    handles = None if rng.random() < 0.7 else rng.normal(size=(times.size, HANDLE_COLUMNS))
    return times, values, modes, handles


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 2**16), st.integers(0, 6))
def test_many_curves_extended_together_equal_each_extended_alone(seed: int, count: int) -> None:
    rng = np.random.default_rng(seed)
    span = (float(rng.integers(-5, 5)), float(rng.integers(6, 40)))
    keys = [_keys(rng, span) for _ in range(count)]
    for loop in (span, None):
        got = _looped_all(keys, loop)
        assert len(got) == len(keys)
        for mine, one in zip(got, [_looped(k, loop) for k in keys], strict=True):
            for x, y in zip(mine, one, strict=True):
                assert (x is None) == (y is None)
                if x is not None:
                    assert x.dtype == y.dtype and x.shape == y.shape
                    assert x.tobytes() == y.tobytes()
