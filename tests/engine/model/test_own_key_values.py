"""``own_key_values_exact``: when a channel's evaluation at its own keys is its key values."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from engine.model.curves import own_key_values_exact, scalar_values_at


def test_tame_keys_are_exact_and_zeros_or_wild_slopes_are_not() -> None:
    t, v = [0.0, 2.0, 5.0, 6.0], [1.0, -3.0, 4.5, 2.0]
    assert own_key_values_exact(t, v, 0, 4)
    assert not own_key_values_exact(t, [1.0, 0.0, 4.5, 2.0], 0, 4)
    assert own_key_values_exact(t, [0.0, -3.0, 4.5, 2.0], 1, 4)  # the zero is not asked for
    assert not own_key_values_exact(t, [1.0, 1e103, 4.5, 2.0], 2, 3)  # a slope beyond 1e100
    assert not own_key_values_exact(t, [1.0, math.nan, 4.5, 2.0], 0, 1)
    assert not own_key_values_exact([0.0, 1e-101, 1.0], [1.0, 2.0, 3.0], 0, 3)  # a width below 1e-100


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 2**16), st.sampled_from(["pchip", "linear"]))
def test_exact_means_the_scalar_evaluation_gives_the_key_values_bit_for_bit(seed: int, method: str) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 9))
    t = np.cumsum(rng.choice([1e-3, 0.5, 1.0, 3.0, 1e5], size=n)).tolist()
    v = rng.choice([0.0, -0.0, 1e-300, -2.0, 7.5, 1e102, -1e50], size=n)
    v = v + rng.normal(size=n) * (rng.random(n) < 0.5)
    values = v.tolist()
    lo = int(rng.integers(0, n))
    hi = int(rng.integers(lo + 1, n + 1))
    got = scalar_values_at(t, values, t[lo:hi], method)  # type: ignore[arg-type]
    if own_key_values_exact(t, values, lo, hi):
        assert np.array(got).tobytes() == v[lo:hi].tobytes()
