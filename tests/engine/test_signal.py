"""engine.signal gives scipy's results (scipy is a test dependency only; the engine runs
where there is none, as in Blender)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.fft
import scipy.ndimage
import scipy.signal
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from engine import signal

finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)
# Halves make ties and flat tops (plateaus) common, where peak rules differ most.
halves = st.integers(-8, 8).map(lambda v: v / 2.0)
samples = st.one_of(arrays(np.float64, st.integers(0, 60), elements=finite),
                    arrays(np.float64, st.integers(0, 60), elements=halves))


@settings(max_examples=100, deadline=None)
@given(samples, st.sampled_from([0.0, 0.5, 1.0, 3.0]))
def test_find_peaks_is_scipys(x: np.ndarray, prominence: float) -> None:
    expected, props = scipy.signal.find_peaks(x, prominence=prominence)
    peaks, prominences = signal.find_peaks(x, prominence)
    np.testing.assert_array_equal(peaks, expected)
    np.testing.assert_allclose(prominences, props["prominences"], rtol=0, atol=1e-9)


def test_find_peaks_by_hand() -> None:
    x = np.array([0.0, 2.0, 2.0, 2.0, 1.0, 3.0, 0.5, 0.5, 4.0, 4.0])
    peaks, prominences = signal.find_peaks(x)
    # The flat top 1..3 peaks at its middle; the flat end 8..9 is no peak.
    np.testing.assert_array_equal(peaks, [2, 5])
    # 2 at index 2: the lowest on the left is 0, on the right (to the 3) is 1 -> 2 - 1.
    # 3 at index 5: left to the start (min 0), right to the 4 (min 0.5) -> 3 - 0.5.
    np.testing.assert_allclose(prominences, [1.0, 2.5])
    assert signal.find_peaks(x, 2.0)[0].tolist() == [5]


def test_find_peaks_on_a_long_signal_matches() -> None:
    x = np.random.default_rng(1).normal(size=50_000).cumsum()
    expected, props = scipy.signal.find_peaks(x, prominence=2.0)
    peaks, prominences = signal.find_peaks(x, 2.0)
    np.testing.assert_array_equal(peaks, expected)
    np.testing.assert_allclose(prominences, props["prominences"], atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(arrays(np.float64, st.integers(1, 80), elements=finite), st.sampled_from([0.2, 0.7, 1.0, 2.5, 12.0]))
def test_gaussian_filter1d_is_scipys(x: np.ndarray, sigma: float) -> None:
    np.testing.assert_allclose(signal.gaussian_filter1d(x, sigma),
                               scipy.ndimage.gaussian_filter1d(x, sigma, mode="nearest"), atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(arrays(np.float64, st.integers(1, 80), elements=finite), st.integers(1, 9))
def test_uniform_filter1d_is_scipys(x: np.ndarray, size: int) -> None:
    np.testing.assert_allclose(signal.uniform_filter1d(x, size),
                               scipy.ndimage.uniform_filter1d(x, size=size, mode="nearest"), atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(arrays(np.float64, st.tuples(st.integers(1, 4), st.integers(1, 50)), elements=finite),
       arrays(np.float64, st.integers(1, 12), elements=st.floats(-3, 3)))
def test_correlate1d_is_scipys_along_the_last_axis(x: np.ndarray, weights: np.ndarray) -> None:
    np.testing.assert_allclose(signal.correlate1d(x, weights),
                               scipy.ndimage.correlate1d(x, weights, axis=-1, mode="nearest"), atol=1e-9)


def test_filters_work_along_any_axis() -> None:
    x = np.random.default_rng(2).normal(size=(30, 4, 2))
    for axis in (0, 1, -1):
        np.testing.assert_allclose(signal.gaussian_filter1d(x, 1.7, axis=axis),
                                   scipy.ndimage.gaussian_filter1d(x, 1.7, axis=axis, mode="nearest"),
                                   atol=1e-9)


def test_filters_leave_their_input_alone() -> None:
    x = np.arange(10.0)
    before = x.copy()
    signal.gaussian_filter1d(x, 2.0)
    signal.uniform_filter1d(x, 3)
    signal.find_peaks(-x)
    np.testing.assert_array_equal(x, before)
    assert signal.gaussian_filter1d(x, 0.0).tolist() == x.tolist()
    with pytest.raises(ValueError, match="at least 1 sample"):
        signal.uniform_filter1d(x, 0)


def test_next_fast_len_is_scipys_real_length() -> None:
    for n in range(0, 5000):
        assert signal.next_fast_len(n) == scipy.fft.next_fast_len(max(n, 1), real=True), n
