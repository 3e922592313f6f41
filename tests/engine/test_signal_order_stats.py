"""engine.signal's order statistics (sorted_unique, median, percentile) give numpy's numbers
bit for bit, and importing them or calling them does not import numpy.ma."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from engine.signal import median, percentile, sorted_unique

SIZES = [1, 2, 3, 4, 5, 7, 10, 64, 101, 1000]


@pytest.mark.parametrize("n", SIZES)
def test_sorted_unique_is_numpys(n: int) -> None:
    rng = np.random.default_rng(n)
    for values in (rng.integers(-5, 5, n), rng.integers(0, 3, (n, 2)), np.arange(n)[::-1].astype(np.intp)):
        got, want = sorted_unique(values), np.unique(values)
        assert got.dtype == want.dtype
        assert np.array_equal(got, want)
    assert sorted_unique(np.zeros(0, dtype=np.intp)).size == 0


@pytest.mark.parametrize("n", SIZES)
def test_median_is_numpys_bit_for_bit(n: int) -> None:
    rng = np.random.default_rng(100 + n)
    for values in (rng.normal(size=n) * 1e3, rng.integers(0, 3, n).astype(np.float64) / 3.0,
                   rng.normal(size=(n, 3))):
        assert median(values) == float(np.median(values))


@pytest.mark.parametrize("n", SIZES)
@pytest.mark.parametrize("q", [0.0, 1.0, 5.0, 10.0, 33.3, 50.0, 75.0, 90.0, 99.0, 100.0])
def test_percentile_is_numpys_bit_for_bit(n: int, q: float) -> None:
    rng = np.random.default_rng(200 + n)
    for values in (rng.normal(size=n) * 1e3, rng.integers(0, 4, n).astype(np.float64) / 7.0,
                   rng.normal(size=(n, 2))):
        assert percentile(values, q) == float(np.percentile(values, q))


def test_a_nan_gives_nan_as_numpys() -> None:
    values = np.array([1.0, np.nan, 3.0, 4.0])
    assert np.isnan(median(values)) and np.isnan(percentile(values, 20.0))
    assert np.isnan(median(np.zeros(0)))


def test_input_is_not_modified() -> None:
    values = np.array([3.0, 1.0, 2.0, 0.5])
    before = values.copy()
    median(values), percentile(values, 30.0), sorted_unique(values.astype(int))
    assert np.array_equal(values, before)


def test_they_do_not_import_numpy_ma() -> None:
    code = ("import sys; import numpy as np; from engine.signal import median, percentile, sorted_unique; "
            "median(np.arange(5.0)); percentile(np.arange(5.0), 10.0); sorted_unique(np.arange(3)); "
            "print('numpy.ma' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("seed", range(4))
def test_unwrap_degrees_is_numpys_unwrap_bit_for_bit(seed: int) -> None:
    from engine.capture.key_extraction import unwrap_degrees

    rng = np.random.default_rng(seed)
    smooth = np.cumsum(rng.normal(scale=3.0, size=(6, 50)), axis=1)
    wrapped = (smooth + 180.0) % 360.0 - 180.0  # some rows jump at the wrap
    wrapped[0] = np.where(np.arange(50) % 2, -0.0, 0.0)  # signed zeros, no jump
    wrapped[1, 10] = np.nan
    for values in (wrapped, wrapped[2:4], wrapped.reshape(2, 3, 50), wrapped[:, :1], smooth):
        got, want = unwrap_degrees(values), np.unwrap(values, period=360.0, axis=-1)
        assert got.shape == want.shape
        assert np.array_equal(got.view(np.int64), want.view(np.int64))
