"""changed_span: outside the span it reports, two versions of a channel interpolate
bit for bit the same, for every kind of edit and both interpolants."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from engine.model.curve_spans import changed_span
from engine.model.curves import INTERPOLANTS, Channel


def _channel(rng: np.random.Generator, count: int, with_modes: bool) -> Channel:
    times = np.cumsum(rng.uniform(0.5, 12.0, count))
    values = rng.normal(0.0, 30.0, count)
    modes = rng.integers(0, 4, count) if with_modes else None
    if modes is not None and not modes.any():
        modes[0] = 2
    return Channel.make(times, values, modes)


def _edited(rng: np.random.Generator, channel: Channel, kind: int) -> Channel:
    n = len(channel)
    i = int(rng.integers(0, n))
    if kind == 0 or n < 3:  # a key's value moves (a drag), maybe several keys
        values = channel.values.copy()
        chosen = rng.integers(i, min(n, i + int(rng.integers(1, 4))), size=2)
        values[chosen] += rng.normal(0.0, 10.0, chosen.size)
        return Channel.make(channel.times, values, channel.modes)
    if kind == 1:  # a key moves in time between its neighbours
        lo = channel.times[i - 1] if i > 0 else channel.times[0] - 10.0
        hi = channel.times[i + 1] if i < n - 1 else channel.times[-1] + 10.0
        return channel.with_key(i, float(rng.uniform(lo, hi)) if hi - lo > 1e-6 else float(channel.times[i]),
                                float(channel.values[i] + 5.0))
    if kind == 2:  # an insert
        at = float(rng.uniform(channel.times[0] - 5.0, channel.times[-1] + 5.0))
        if np.any(channel.times == at):
            at += 0.25
        return channel.with_inserted(at, float(rng.normal(0.0, 30.0)))
    if kind == 3:  # a delete
        return channel.without([i])
    modes = channel.mode_codes()  # a key's interpolation changes
    modes[i] = (modes[i] + 1) % 4
    return channel.with_modes(modes if modes.any() else None)


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), count=st.integers(1, 40), kind=st.integers(0, 4),
       with_modes=st.booleans())
def test_outside_the_span_both_versions_interpolate_bit_for_bit_the_same(
        seed: int, count: int, kind: int, with_modes: bool) -> None:
    rng = np.random.default_rng(seed)
    old = _channel(rng, count, with_modes)
    new = _edited(rng, old, kind)
    span = changed_span(old, new)
    lo, hi = float(min(old.times[0], new.times[0])) - 20.0, float(max(old.times[-1], new.times[-1])) + 20.0
    query = np.concatenate([np.linspace(lo, hi, 2001), old.times, new.times])
    for method in INTERPOLANTS:
        a, b = old.evaluate(query, method), new.evaluate(query, method)
        if span is None:
            assert np.array_equal(a, b)
            continue
        outside = (query < span[0]) | (query > span[1])
        assert np.array_equal(a[outside], b[outside])


def test_a_drag_of_one_middle_key_changes_only_a_few_keys_around_it() -> None:
    times = np.arange(0.0, 200.0, 8.0)
    old = Channel.make(times, np.sin(times / 20.0) * 30.0)
    new = old.with_key(12, float(times[12]), float(old.values[12] + 7.0))
    assert changed_span(old, new) == (float(times[9]), float(times[15]))
    assert changed_span(old, old) is None
    assert changed_span(old, Channel.make(old.times, old.values.copy())) is None  # equal, not the same object


def test_an_edit_near_an_end_reaches_the_held_values_beyond_it() -> None:
    times = np.arange(0.0, 100.0, 10.0)
    old = Channel.make(times, times * 0.5)
    first = old.with_key(1, 10.0, 40.0)
    assert changed_span(old, first) == (-np.inf, float(times[4]))
    last = old.with_key(9, 90.0, -3.0)
    assert changed_span(old, last) == (float(times[6]), np.inf)
    assert changed_span(old, old.with_modes([0] * 9 + [3])) == (float(times[6]), np.inf)
