"""Key lists and the vectorised interpolator: PCHIP must equal scipy's, linear np.interp."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.interpolate import PchipInterpolator

from engine.errors import KeyListError
from engine.model import curves
from engine.model.curves import Channel, PackedCurves, interpolate
from tests.engine.strategies import key_lists


def scipy_reference(channel: Channel, query: np.ndarray) -> np.ndarray:
    if len(channel) == 1:
        return np.full(query.shape, channel.values[0])
    clamped = np.clip(query, channel.times[0], channel.times[-1])
    with np.errstate(over="ignore"):  # scipy's harmonic mean of denormal slopes
        return PchipInterpolator(channel.times, channel.values)(clamped)


@settings(max_examples=150, deadline=None)
@given(st.lists(key_lists(), min_size=1, max_size=6),
       st.lists(st.floats(-100.0, 400.0), min_size=1, max_size=40))
def test_pchip_equals_scipy_for_many_channels_at_any_queries(
    channels: list[Channel], qs: list[float]
) -> None:
    query = np.array(qs)  # unsorted, with repeats, inside and outside the keys
    packed = PackedCurves.from_channels(channels)
    got = packed.evaluate(query)
    got_frames_first = packed.evaluate(query, frames_first=True)
    for c, channel in enumerate(channels):
        np.testing.assert_allclose(got[c], scipy_reference(channel, query), rtol=0, atol=1e-9)
    np.testing.assert_array_equal(got_frames_first, got.T)


@settings(max_examples=100, deadline=None)
@given(st.lists(key_lists(), min_size=1, max_size=5), st.floats(-20.0, 20.0), st.integers(1, 300))
def test_whole_frame_grid_path_equals_scipy(channels: list[Channel], start: float, n: int) -> None:
    query = np.floor(start) + np.arange(float(n))  # the arithmetic (uniform grid) path
    packed = PackedCurves.from_channels(channels)
    got = packed.evaluate(query)
    for c, channel in enumerate(channels):
        np.testing.assert_allclose(got[c], scipy_reference(channel, query), rtol=0, atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(st.lists(key_lists(), min_size=1, max_size=5),
       st.lists(st.floats(-100.0, 400.0), min_size=1, max_size=40))
def test_linear_equals_np_interp(channels: list[Channel], qs: list[float]) -> None:
    query = np.array(qs)
    got = PackedCurves.from_channels(channels).evaluate(query, "linear")
    for c, channel in enumerate(channels):
        np.testing.assert_allclose(got[c], np.interp(query, channel.times, channel.values), atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(key_lists(min_keys=2))
def test_pchip_never_overshoots_its_keys(channel: Channel) -> None:
    dense = np.linspace(channel.times[0] - 1, channel.times[-1] + 1, 2000)
    values = channel.evaluate(dense)
    assert values.min() >= channel.values.min() - 1e-9
    assert values.max() <= channel.values.max() + 1e-9
    # and between two equal keys it is flat
    for i in np.flatnonzero(np.diff(channel.values) == 0):
        inside = np.linspace(channel.times[i], channel.times[i + 1], 50)
        np.testing.assert_allclose(channel.evaluate(inside), channel.values[i], atol=1e-12)


@given(st.lists(st.floats(-1e4, 1e4), min_size=1, max_size=200),
       st.lists(st.floats(-1e4, 1e4), min_size=2, max_size=200))
def test_queries_before_equals_searchsorted(keys: list[float], qs: list[float]) -> None:
    t = np.array(keys)
    for q in (np.sort(np.array(qs)), np.arange(-3.0, 500.0), np.arange(0.0, 50.0) * 0.1):
        grid = curves._uniform_grid(q)
        np.testing.assert_array_equal(curves._queries_before(q, t, grid), np.searchsorted(q, t))


def test_hand_values_of_pchip() -> None:
    # Keys (0, 0), (1, 1), (2, 0): slopes m0 = 1, m1 = -1 differ in sign, so d1 = 0.
    # End rule: d0 = ((2 h0 + h1) m0 - h0 m1) / (h0 + h1) = (3 + 1) / 2 = 2, same sign
    # as m0 and not above 3 |m0|, so it stays 2. At s = 0.5 the Hermite basis is
    # h00 = h01 = 0.5, h10 = 0.125, h11 = -0.125:
    # f(0.5) = 0.5 * 0 + 0.125 * 2 + 0.5 * 1 - 0.125 * 0 = 0.75 (and 0.75 at 1.5 by symmetry).
    assert interpolate([0, 1, 2], [0, 1, 0], 0.5) == pytest.approx(0.75)
    assert interpolate([0, 1, 2], [0, 1, 0], 1.5) == pytest.approx(0.75)
    assert interpolate([0, 1, 2], [0, 1, 0], [-5, 1, 9]).tolist() == [0.0, 1.0, 0.0]
    assert interpolate([0, 4], [2, 6], 1.0) == pytest.approx(3.0)  # two keys: a line
    assert interpolate([3], [7], [0, 3, 10]).tolist() == [7.0, 7.0, 7.0]  # one key: constant


def test_query_shape_out_and_errors() -> None:
    channel = Channel.make([0, 10, 20], [0, 10, 0])
    q = np.array([[0.0, 5.0], [10.0, 15.0]])
    assert channel.evaluate(q).shape == (2, 2)
    packed = PackedCurves.from_channels([channel, Channel.make([0, 1], [1, 2])])
    out = np.full((3, 2), np.nan)
    back = packed.evaluate([0.0, 0.5, 1.0], frames_first=True, out=out)
    assert back is out
    np.testing.assert_allclose(out[:, 1], [1.0, 1.5, 2.0])
    assert packed.evaluate([]).shape == (2, 0)
    assert PackedCurves.from_channels([]).evaluate([1.0, 2.0]).shape == (0, 2)
    with pytest.raises(ValueError, match="unknown interpolant 'cubic'"):
        packed.evaluate([0.0], "cubic")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="out has shape"):
        packed.evaluate([0.0, 1.0], out=np.empty((2, 3)))


def test_blocks_and_groups_give_the_same_values(monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(3)
    channels = [Channel.make(np.cumsum(rng.uniform(0.5, 3, 40)), rng.normal(0, 30, 40)) for _ in range(9)]
    packed = PackedCurves.from_channels(channels)
    q = np.arange(0.0, 130.0)
    whole = packed.evaluate(q)
    monkeypatch.setattr(curves, "_BLOCK_VALUES", 100)  # one channel per block
    monkeypatch.setattr(curves, "_BLOCK_KEYS", 50)  # about one channel per group
    np.testing.assert_array_equal(packed.evaluate(q), whole)


@pytest.mark.parametrize(
    ("times", "values", "message"),
    [
        ([0, 1], [0], "2 key times but 1 values"),
        ([], [], "at least one key"),
        ([0, float("nan")], [0, 1], "finite"),
        ([0, 1], [0, float("inf")], "finite"),
        ([0, 2, 2], [0, 1, 2], "key 2 at frame 2 follows frame 2"),
        ([0, 3, 1], [0, 1, 2], "key 2 at frame 1 follows frame 3"),
    ],
)
def test_channel_make_rejects_bad_key_lists(times: list[float], values: list[float], message: str) -> None:
    with pytest.raises(KeyListError, match=message):
        Channel.make(times, values)


def test_channels_are_read_only_copies() -> None:
    times = np.array([0.0, 1.0])
    channel = Channel.make(times, [1.0, 2.0])
    times[0] = 5.0
    assert channel.times[0] == 0.0
    with pytest.raises(ValueError):
        channel.values[0] = 9.0
    moved = channel.with_key(1, 2.0, 4.0)
    assert channel == Channel.make([0, 1], [1, 2]) and moved == Channel.make([0, 2], [1, 4])
    assert channel.with_inserted(0.5, 7.0) == Channel.make([0, 0.5, 1], [1, 7, 2])
    assert channel.without([0]) == Channel.make([1], [2])


def test_out_and_frames_first_with_unsorted_queries() -> None:
    packed = PackedCurves.from_channels([Channel.make([0, 5, 10], [0, 8, 2]), Channel.make([1, 2], [3, 4])])
    q = np.array([7.5, -1.0, 3.0, 12.0, 1.5])
    expected = packed.evaluate(np.sort(q))[:, np.argsort(np.argsort(q))]
    rows = np.empty((2, 5))
    assert packed.evaluate(q, out=rows) is rows
    np.testing.assert_array_equal(rows, expected)
    cols = np.empty((5, 2))
    assert packed.evaluate(q, frames_first=True, out=cols) is cols
    np.testing.assert_array_equal(cols, expected.T)


_EXTREME = st.sampled_from([0.0, -0.0, 1e-310, -1e-200, 5e-324, 1e150, -1e300, 7.5, -3.25]) | st.floats(
    -1e6, 1e6, allow_nan=False)


@st.composite
def _wild_channel(draw: st.DrawFn) -> Channel:
    """Key values with zeros of both signs, subnormals and huge ones; widths from 1e-300 up."""
    n = draw(st.integers(1, 8))
    steps = draw(st.lists(st.sampled_from([1e-300, 1e-120, 1e-90, 0.25, 1.0, 8.0, 1e90, 1e120]),
                          min_size=n, max_size=n))
    times = draw(st.sampled_from([-3.0, 0.0, 1e6])) + np.cumsum(steps)
    if np.any(np.diff(times) <= 0.0) or not np.all(np.isfinite(times)):
        times = np.arange(float(n))
    values = draw(st.lists(_EXTREME, min_size=n, max_size=n))
    modes = draw(st.none() | st.lists(st.integers(0, 3), min_size=n, max_size=n))
    return Channel.make(times, values, modes)


@settings(max_examples=300, deadline=None)
@given(st.lists(_wild_channel() | key_lists(), min_size=1, max_size=5), st.sampled_from(curves.INTERPOLANTS))
def test_values_at_own_keys_are_what_evaluating_there_gives(channels: list[Channel], method: str) -> None:
    packed = PackedCurves.from_channels(channels)
    exact = curves.values_at_own_keys(packed)
    assert exact.shape == (len(channels),) and exact.dtype == bool
    for channel, same in zip(channels, exact, strict=True):
        if same:
            got = PackedCurves.from_channels([channel]).evaluate(channel.times, method)  # type: ignore[arg-type]
            assert got.tobytes() == channel.values.tobytes()  # bit for bit
            assert not np.any(channel.values == 0.0)


def test_values_at_own_keys_on_ordinary_keys() -> None:
    ordinary = Channel.make([0.0, 4.0, 9.0, 10.5], [10.0, -3.0, 2.5, 2.5])
    zero = Channel.make([0.0, 4.0], [0.0, 1.0])  # a zero's sign would depend on the piece
    steep = Channel.make([0.0, 1e-120, 1.0], [1.0, 2.0, 3.0])
    single = Channel.make([3.0], [-7.0])
    packed = PackedCurves.from_channels([ordinary, zero, steep, single, ordinary.with_modes([2, 3, 1, 0])])
    np.testing.assert_array_equal(curves.values_at_own_keys(packed), [True, False, False, True, True])
    assert curves.values_at_own_keys(PackedCurves.from_channels([])).shape == (0,)


#: Not -0.0: there a packed evaluation's zero signs depend on the channels packed together
#: (scalar_value_at's caller evaluates packed there).
_QUERY = (st.sampled_from([0.0, 1.0, 2.5, -1e9, 1e9]) | st.floats(-100.0, 400.0)).map(lambda q: q + 0.0)


def _scalar(channel: Channel, q: float, method: str) -> float:
    modes = None if channel.modes is None else channel.modes.tolist()
    return curves.scalar_value_at(channel.times.tolist(), channel.values.tolist(), modes, q, method)  # type: ignore[arg-type]


@settings(max_examples=400, deadline=None)
@example(channels=[Channel.make([1.0], [-40.0]), Channel.make([-3.0], [-0.0], modes=[1])], qs=[0.0],
         method="pchip")  # a one-key channel with a mode: no interval, held -0.0 (the ordinary pieces)
@given(st.lists(_wild_channel() | key_lists(), min_size=1, max_size=4),
       st.lists(_QUERY, min_size=1, max_size=4), st.sampled_from(curves.INTERPOLANTS))
def test_scalar_value_is_the_evaluation_bit_for_bit(channels: list[Channel], qs: list[float],
                                                    method: str) -> None:
    # Alone, packed with others (some with modes: the group takes the mixed path) and at
    # each channel's own key times.
    packed = PackedCurves.from_channels(channels)
    for q in qs + [float(t) for t in channels[0].times[:3]]:
        with np.errstate(all="ignore"):  # wild keys: inf * 0 in the pieces, NaN values
            together = packed.evaluate(np.array([q]), method)[:, 0]  # type: ignore[arg-type]
        for channel, want in zip(channels, together, strict=True):
            with np.errstate(all="ignore"):
                alone = PackedCurves.from_channels([channel]).evaluate(np.array([q]), method)[0, 0]  # type: ignore[arg-type]
            got = _scalar(channel, q, method)
            assert np.float64(got).tobytes() == alone.tobytes(), (channel, q, got, alone)
            # Packed with a channel that has per-key modes, the group takes the mixed (cubic)
            # form, whose zero terms can turn a -0.0 into 0.0 (keys underflowing to zero, as
            # values of 1e-255 over 1e90 frames do): bit for bit but for the sign of a zero.
            assert (np.float64(got) + 0.0).tobytes() == (want + 0.0).tobytes(), (channel, q, got, want)


@settings(max_examples=400, deadline=None)
@given(st.lists(_wild_channel() | key_lists(), min_size=1, max_size=6),
       st.lists(_QUERY, min_size=1, max_size=4), st.sampled_from(curves.INTERPOLANTS))
def test_values_at_one_frame_are_the_evaluation_bit_for_bit(channels: list[Channel], qs: list[float],
                                                            method: str) -> None:
    # Without per-key modes (with them: None, the caller evaluates packed); before, on,
    # between and after the keys; wild keys (zeros of both signs, subnormals, huge values).
    plain = [Channel.make(c.times, c.values) for c in channels]
    packed = PackedCurves.from_channels(plain)
    for q in qs + [float(t) for t in plain[0].times[:3]] + [float(plain[-1].times[-1]) + 1.0]:
        got = curves.values_at_one_frame(packed, q, method)  # type: ignore[arg-type]
        if packed.times.size < 2:
            assert got is None
            continue
        with np.errstate(all="ignore"):
            want = packed.evaluate(np.array([q]), method)[:, 0]  # type: ignore[arg-type]
        assert got is not None and got.tobytes() == want.tobytes(), (q, got, want)
    assert curves.values_at_one_frame(packed, -0.0, method) is None  # type: ignore[arg-type]
    moded = PackedCurves.from_channels([plain[0].with_modes([1] * len(plain[0])), *plain])
    assert curves.values_at_one_frame(moded, 1.0, method) is None  # type: ignore[arg-type]
