"""engine.edits.filters: Euler filter, Gaussian and Butterworth smoothing, decimate, clean."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from engine.edits.filters import (
    butterworth_coefficients,
    butterworth_filtfilt,
    clean_keys,
    decimate_keys,
    euler_filter,
    max_deviation,
    sample_times,
    smooth_butterworth,
    smooth_gaussian,
)
from engine.edits.selection import all_keys
from engine.errors import EditError
from engine.model.curves import Channel
from engine.model.motion import Motion

W = ("waist", "x")


def keyed(motion: Motion, times: list[float], values: list[float], key: tuple[str, str] = W) -> Motion:
    return motion.with_channel(key[0], key[1], Channel.make(times, values))


def every_key(motion: Motion, key: tuple[str, str] = W) -> frozenset[tuple[tuple[str, str], int]]:
    return all_keys(motion, [key])


# -- Butterworth -------------------------------------------------------------------------------
def test_butterworth_coefficients_by_hand() -> None:
    # cutoff a quarter of the rate: K = tan(pi / 4) = 1, D = 2 + sqrt(2).
    b, a = butterworth_coefficients(30.0, 120.0)
    d = 2.0 + math.sqrt(2.0)
    assert b == pytest.approx((1 / d, 2 / d, 1 / d))
    assert a == pytest.approx((1.0, 0.0, (2.0 - math.sqrt(2.0)) / d))
    assert sum(b) / sum(a) == pytest.approx(1.0)  # DC gain 1
    assert b[0] - b[1] + b[2] == 0.0  # no gain at Nyquist


def test_butterworth_passes_dc_exactly_and_removes_nyquist() -> None:
    constant = np.full(400, -37.25)
    assert np.max(np.abs(butterworth_filtfilt(constant, 6.0, 120.0) - constant)) < 1e-9
    alternating = (-1.0) ** np.arange(1000)
    out = butterworth_filtfilt(alternating, 6.0, 120.0)
    assert np.max(np.abs(out[100:-100])) < 1e-9
    ramp = np.linspace(0.0, 50.0, 300)  # zero phase: a straight line stays, the odd padding keeps its ends
    off = np.abs(butterworth_filtfilt(ramp, 6.0, 120.0) - ramp)
    assert np.max(off[60:-60]) < 1e-6 and np.max(off) < 0.01


def test_butterworth_matches_a_forward_backward_recursion() -> None:
    """The closed-form FFT path equals the biquad recursion run forward and backward from
    steady state on the odd-padded samples."""
    rng = np.random.default_rng(7)
    x = rng.normal(size=120).cumsum()
    cutoff, rate = 10.0, 120.0
    b, a = butterworth_coefficients(cutoff, rate)
    pad = 12  # max(9, 120 / 10)
    padded = np.concatenate([2 * x[0] - x[pad:0:-1], x, 2 * x[-1] - x[-2:-pad - 2:-1]])

    def run(s: np.ndarray) -> np.ndarray:
        y = np.empty_like(s)
        y1 = y2 = x1 = x2 = s[0]  # steady state at the first sample: output = input
        for i, xi in enumerate(s):
            yi = b[0] * xi + b[1] * x1 + b[2] * x2 - a[1] * y1 - a[2] * y2
            x2, x1, y2, y1 = x1, xi, y1, yi
            y[i] = yi
        return y

    expected = run(run(padded)[::-1])[::-1][pad:pad + x.size]
    assert np.max(np.abs(butterworth_filtfilt(x, cutoff, rate) - expected)) < 1e-9


@pytest.mark.parametrize("cutoff", [0.0, -1.0, 60.0, float("nan")])
def test_butterworth_refuses_a_cutoff_outside_the_band(cutoff: float) -> None:
    with pytest.raises(EditError, match="cutoff"):
        butterworth_coefficients(cutoff, 120.0)


# -- smoothing keys ----------------------------------------------------------------------------
def test_gaussian_smooth_of_a_spike_by_hand(motion: Motion) -> None:
    # Keys every frame, linear between whole frames: the sampled curve is the key values.
    values = [0.0] * 21
    values[10] = 10.0
    m = keyed(motion, list(range(21)), values)
    done = smooth_gaussian(m, {(W, 10)}, 1.0)
    w = np.exp(-0.5 * np.arange(-4, 5) ** 2)
    w /= w.sum()
    assert done.motion.rotations[W].values[10] == pytest.approx(10.0 * w[4])
    assert done.motion.rotations[W].values[9] == 0.0  # not selected
    assert done.count == 1 and done.selection == {(W, 10)}


def test_smoothing_keeps_a_flat_curve_and_straight_lines(motion: Motion) -> None:
    flat = keyed(motion, [0, 8, 16, 24], [5, 5, 5, 5])
    assert smooth_butterworth(flat, every_key(flat), 6.0).motion is flat
    assert smooth_gaussian(flat, every_key(flat), 3.0).motion is flat
    line = keyed(motion, list(range(0, 41, 4)), [2.0 * t for t in range(0, 41, 4)])
    inner = {(W, i) for i in range(2, 9)}  # away from the ends (repeated by the Gaussian)
    out = smooth_gaussian(line, inner, 1.5).motion.rotations[W].values
    assert out == pytest.approx(line.rotations[W].values, abs=1e-9)


def test_butterworth_smooth_damps_a_jitter(motion: Motion) -> None:
    t = np.arange(0, 241, dtype=float)
    jitter = 10.0 * (-1.0) ** t
    m = keyed(motion, list(t), list(jitter))
    m = Motion(m.skeleton, m.rotations, fps=120.0)
    out = smooth_butterworth(m, every_key(m), 6.0).motion.rotations[W].values
    assert np.max(np.abs(out[40:-40])) < 0.01  # 10 degrees of jitter damped 1000 times


def test_smoothing_refuses_bad_parameters(motion: Motion) -> None:
    with pytest.raises(EditError, match="sigma"):
        smooth_gaussian(motion, every_key(motion), 0.0)
    with pytest.raises(EditError, match="cutoff"):
        smooth_butterworth(motion, every_key(motion), motion.fps)
    with pytest.raises(EditError, match="no keys"):
        smooth_gaussian(motion, set(), 1.0)


# -- Euler filter ------------------------------------------------------------------------------
def test_euler_filter_unwraps_a_360_jump(motion: Motion) -> None:
    m = keyed(motion, [0, 10, 20, 30], [170, 178, -176, -170])  # waist.x alone: 360 shifts only
    done = euler_filter(m, {(W, 2)})
    assert done.motion.rotations[W].values.tolist() == [170, 178, 184, 190]
    assert done.count == 2


def test_euler_filter_swaps_a_flipped_triple_to_the_same_rotation(motion: Motion) -> None:
    from engine.capture.euler import rotation_angle_between

    times = [0.0, 10.0, 20.0]
    x, y, z = [10.0, 12.0, 12.0 + 180.0], [20.0, 22.0, 180.0 - 24.0], [30.0, 32.0, 34.0 + 180.0]
    m = motion
    for axis, vals in zip("xyz", (x, y, z), strict=True):
        m = keyed(m, times, vals, ("arm", axis))
    order = m.skeleton.object("arm").rotation_order
    done = euler_filter(m, {(("arm", "x"), 0)} | {(("arm", "x"), 2)})
    after = np.array([[done.motion.rotations[("arm", a)].values[i] for a in "xyz"] for i in range(3)])
    assert after[2] == pytest.approx([12.0, 24.0, 34.0])  # the other family, nearest key 1
    before = np.array([x, y, z]).T
    assert rotation_angle_between(before, after, order) == pytest.approx([0, 0, 0], abs=1e-6)


# -- decimate and clean ------------------------------------------------------------------------
def test_decimate_drops_keys_on_a_straight_line(motion: Motion) -> None:
    m = keyed(motion, [0, 4, 8, 12, 16], [0, 4, 8, 12, 16])
    m = Motion(m.skeleton, m.rotations, interpolant="linear")
    done = decimate_keys(m, every_key(m), 0.01)
    assert done.motion.rotations[W].times.tolist() == [0, 16]
    assert done.count == 3 and done.selection == {(W, 0), (W, 1)}


def test_decimate_keeps_a_corner_and_the_unselected_keys(motion: Motion) -> None:
    m = keyed(motion, [0, 4, 8, 12, 16, 20], [0, 4, 8, 4, 0, 0])
    m = Motion(m.skeleton, m.rotations, interpolant="linear")
    done = decimate_keys(m, {(W, 1), (W, 2), (W, 3), (W, 4)}, 0.5)
    assert done.motion.rotations[W].times.tolist() == [0, 8, 16, 20]
    assert decimate_keys(m, {(W, 1)}, 0.5).motion.rotations[W].times.tolist() == [0, 8, 12, 16, 20]


def test_clean_removes_a_flat_run_as_blender_does(motion: Motion) -> None:
    m = keyed(motion, [0, 4, 8, 12, 16, 20, 24], [0, 5, 5, 5.001, 5, 5, 0])
    linear = Motion(m.skeleton, m.rotations, interpolant="linear")
    done = clean_keys(linear, every_key(linear), 0.01)
    # Keys 2..4 lie flat between 4/5 and 20/5 within 0.01 (key 5 is not: its next key is 0).
    assert done.motion.rotations[W].times.tolist() == [0, 4, 20, 24]
    assert done.selection == {(W, i) for i in range(4)}
    # Under PCHIP dropping key 2 would bend the first interval (its end slope reads keys 0..2)
    # by 0.12 degrees: it stays, and the curve never moves by more than the tolerance.
    pchip = clean_keys(m, every_key(m), 0.01)
    kept = pchip.motion.rotations[W].times.tolist()
    assert 8.0 in kept and 12.0 not in kept
    assert max_deviation(m.rotations[W], pchip.motion.rotations[W]) <= 0.01
    sloped = keyed(motion, [0, 4, 8], [0, 4, 8])  # not flat: Clean leaves it (Decimate would not)
    assert clean_keys(sloped, every_key(sloped), 0.01).motion is sloped


def test_bad_tolerance_is_refused(motion: Motion) -> None:
    for tool in (clean_keys, decimate_keys):
        with pytest.raises(EditError, match="tolerance"):
            tool(motion, every_key(motion), -1.0)


curves = st.lists(st.floats(-90.0, 90.0, allow_nan=False), min_size=3, max_size=30)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(values=curves, tolerance=st.sampled_from([0.0, 0.1, 1.0, 5.0]),
       interpolant=st.sampled_from(["pchip", "linear"]))
def test_clean_and_decimate_never_move_the_curve_by_more_than_the_tolerance(
        motion: Motion, values: list[float], tolerance: float, interpolant: str) -> None:
    # Keys every 3 frames; rounded values make flat runs likely.
    rounded = [round(v / 4.0) * 4.0 for v in values]
    m = keyed(motion, [3.0 * i for i in range(len(rounded))], rounded)
    m = Motion(m.skeleton, m.rotations, interpolant=interpolant)  # type: ignore[arg-type]
    for tool in (clean_keys, decimate_keys):
        done = tool(m, every_key(m), tolerance)
        after = done.motion.rotations[W]
        assert max_deviation(m.rotations[W], after, m.interpolant) <= tolerance + 1e-9
        assert after.times[0] == 0.0 and len(after) == len(rounded) - done.count


def test_sample_times_are_whole_frames_and_keys() -> None:
    assert sample_times(Channel.make([0.5, 2.0, 3.25], [0, 0, 0])).tolist() == [0.5, 1.0, 2.0, 3.0, 3.25]
