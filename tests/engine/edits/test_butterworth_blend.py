"""engine.edits.butterworth_blend: Blender's Butterworth Smooth (its filter against scipy's
Butterworth design and sosfilt, a test dependency only), its blend in / out on hand-computed
keys, and the Blend menu's entry blending towards it."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from engine.edits.blend_tools import SPECS, blend_keys, smoothed_target
from engine.edits.butterworth_blend import (
    CUTOFF,
    EXTRA_SAMPLES,
    ORDER,
    butterworth_target,
    filter_forward_backward,
    section_coefficients,
)
from engine.errors import EditError
from engine.model.curves import Channel
from engine.model.motion import Motion

W = ("waist", "x")


def sos(cutoff: float, rate: float, order: int) -> np.ndarray:
    """Blender's sections as scipy's second-order sections: A (1 + 2 z^-1 + z^-2) /
    (1 - d1 z^-1 - d2 z^-2)."""
    a, d1, d2 = section_coefficients(cutoff, rate, order)
    return np.column_stack([a, 2 * a, a, np.ones_like(a), -d1, -d2])


@pytest.mark.parametrize(("cutoff", "rate", "order"), [(3.0, 24.0, 4), (5.0, 30.0, 1), (2.0, 120.0, 3)])
def test_the_sections_are_a_butterworth_of_twice_the_order(cutoff: float, rate: float, order: int) -> None:
    w = np.linspace(0.0, rate / 2.0, 64, endpoint=False)
    _, ours = scipy.signal.sosfreqz(sos(cutoff, rate, order), worN=w, fs=rate)
    _, theirs = scipy.signal.sosfreqz(scipy.signal.butter(2 * order, cutoff, fs=rate, output="sos"), worN=w,
                                      fs=rate)
    assert np.abs(ours) == pytest.approx(np.abs(theirs), abs=1e-9)
    assert abs(ours[0]) == pytest.approx(1.0)  # a constant passes


def test_forward_then_backward_from_offsets() -> None:
    rng = np.random.default_rng(7)
    rows = [np.cumsum(rng.normal(size=n)) + 30.0 for n in (40, 25, 1)]
    out = filter_forward_backward(rows, 3.0, 24.0, 4)
    sections = sos(3.0, 24.0, 4)
    for row, got in zip(rows, out, strict=True):
        forward = scipy.signal.sosfilt(sections, row - row[0]) + row[0]
        backward = scipy.signal.sosfilt(sections, (forward - forward[-1])[::-1])[::-1] + forward[-1]
        assert got == pytest.approx(backward, abs=1e-9)
        assert got.shape == row.shape
    assert out[2].tolist() == rows[2].tolist()


def test_parameters_are_checked(motion: Motion) -> None:
    with pytest.raises(EditError, match="filter order"):
        section_coefficients(3.0, 24.0, 0)
    with pytest.raises(EditError, match="cutoff"):
        section_coefficients(-1.0, 24.0, 2)
    with pytest.raises(EditError, match="samples per frame"):
        butterworth_target(motion, {(W, 1)}, samples_per_frame=0)
    with pytest.raises(EditError, match="blend in / out"):
        butterworth_target(motion, {(W, 1)}, blend_in_out=-1)


def jittery(motion: Motion) -> Motion:
    t = np.arange(0, 41, dtype=np.float64)
    v = 10.0 * np.sin(t / 6.0) + np.where(t % 2 == 0, 1.5, -1.5)
    return motion.with_channel("waist", "x", Channel.make(t, v, modes=np.full(t.size, 2)))


def reference(motion: Motion, first: int, last: int, blend_in_out: int) -> np.ndarray:
    """Blender's rule for one run at one sample a frame, written out with scipy."""
    channel = motion.rotations[W]
    t = channel.times
    count = (int(t[last] - t[first]) + 1 + 2 * ORDER) + EXTRA_SAMPLES
    x = channel.evaluate(t[first] - ORDER + np.arange(count), motion.interpolant)
    sections = sos(CUTOFF, motion.fps, ORDER)
    f = scipy.signal.sosfilt(sections, x - x[0]) + x[0]
    y = scipy.signal.sosfilt(sections, (f - f[-1])[::-1])[::-1] + f[-1]
    s, e = ORDER, int(t[last] - t[first]) + ORDER
    b = min(blend_in_out, (e - s) // 2)
    m = last - first + 1
    out = []
    for j in range(m):
        p = int(t[first + j] - t[first]) + ORDER
        if b == 0:
            out.append(y[p])
            continue
        w = min(j / b, 1.0) if j < m // 2 else min((m - 1 - j) / b, 1.0)
        if p - s <= b:
            k = p - s
            q = (k / b) * (y[s + b] + (y[s + b - 1] - y[s + b]) * (b - k)) + (1 - k / b) * (
                x[s] + (x[s] - x[s - 1]) * k)
        elif e - p <= b:
            k = e - p
            q = (k / b) * (y[e - b] + (y[e - b] - y[e - b - 1]) * (b - k)) + (1 - k / b) * (
                x[e] + (x[e] - x[e + 1]) * k)
        else:
            q = y[p]
        out.append(w * y[p] + (1 - w) * q)
    return np.array(out)


@pytest.mark.parametrize("blend_in_out", [0, 1, 3])
def test_a_run_against_the_rule_written_out(motion: Motion, blend_in_out: int) -> None:
    keyed = jittery(motion)
    chosen = {(W, i) for i in range(8, 31)}
    new = butterworth_target(keyed, chosen, blend_in_out=blend_in_out).rotations[W].values
    assert new[8:31] == pytest.approx(reference(keyed, 8, 30, blend_in_out), abs=1e-9)
    old = keyed.rotations[W].values
    assert np.array_equal(new[:8], old[:8]) and np.array_equal(new[31:], old[31:])
    if blend_in_out == 1:  # Blender's default: the run's ends keep their values
        assert new[8] == old[8] and new[30] == old[30]
    # The frame-to-frame jitter (+-1.5 at 12 Hz, above the 3 Hz cutoff) goes.
    middle = new[12:27] - 10.0 * np.sin(np.arange(12, 27) / 6.0)
    assert np.max(np.abs(middle)) < 0.5


def test_a_constant_passes_and_the_input_stays(motion: Motion) -> None:
    flat = motion.with_channel("waist", "x", Channel.make([0, 1, 2, 3, 4], [7, 7, 7, 7, 7]))
    assert butterworth_target(flat, {(W, 1), (W, 2), (W, 3)}) is flat
    keyed = jittery(motion)
    before = keyed.rotations[W].values.copy()
    butterworth_target(keyed, {(W, 5), (W, 6), (W, 20)})
    assert np.array_equal(keyed.rotations[W].values, before)


def test_the_blend_entry_goes_from_the_keys_to_the_smoothing(motion: Motion) -> None:
    spec = SPECS["butterworth_smooth"]
    assert (spec.label, spec.low, spec.high, spec.start, spec.overshoot) == (
        "Butterworth smooth", 0, 1, 0, False)
    keyed = jittery(motion)
    chosen = {(W, i) for i in range(8, 31)}
    target = smoothed_target(keyed, chosen, "butterworth_smooth")
    smooth = target.rotations[W].values
    old = keyed.rotations[W].values
    assert blend_keys(keyed, chosen, "butterworth_smooth", 0.0).motion is keyed
    full = blend_keys(keyed, chosen, "butterworth_smooth", 1.0, target=target).motion.rotations[W].values
    assert np.array_equal(full, smooth)
    half = blend_keys(keyed, chosen, "butterworth_smooth", 0.5).motion.rotations[W].values
    assert half == pytest.approx(old + 0.5 * (smooth - old), abs=1e-12)
    with pytest.raises(EditError, match="between 0% and 100%"):
        blend_keys(keyed, chosen, "butterworth_smooth", 1.2, overshoot=True)


@pytest.mark.parametrize(("cutoff", "rate", "order"), [(3.0, 120.0, 4), (0.5, 240.0, 2), (11.9, 24.0, 3),
                                                       (12.0, 24.0, 2), (0.0, 24.0, 1)])
def test_the_convolution_is_the_recursion(cutoff: float, rate: float, order: int) -> None:
    from engine.edits.butterworth_blend import _cascade, _run_sections

    rng = np.random.default_rng(3)
    x = np.cumsum(rng.normal(size=(3, 700)), axis=-1)
    coefficients = section_coefficients(cutoff, rate, order)
    slow = _cascade(x, coefficients)
    assert _run_sections(x, coefficients) == pytest.approx(slow, abs=1e-8 * (1.0 + np.abs(slow).max()))
