"""Bézier keys against Blender's own F-curves (``bpy``, in ``.venv-blender``, built by
``make test``): the same keys and handle types, handles recomputed by ``fcurve.update()``
and values by ``fcurve.evaluate``, compared with :mod:`engine.model.bezier` through
:class:`~engine.model.curves.Channel`.

Tolerance: 1e-6 of the magnitudes float32 rounds (:func:`tolerances`: the largest key or
handle coordinate, at least 1; for a value, also its interval's cubic coefficients). Blender
stores keys and handles and computes in float32 (7 significant digits, a few roundings per
number), the engine in float64 on the same float32 inputs: the engine's solve agrees with a
200-step bisection in float64 to the last bits, Blender's values differ from both by up to
about 1e-6 of those magnitudes. Free handles are drawn at most 0.6 of their interval
long in time (and at least 0.15), so the time cubic's slope stays well away from zero: where
it vanishes (a handle of no length in time, or handles as long as the interval on both
sides) a float32 rounding of the time moves the parameter by its square or cube root, and
an aligned handle much longer than the other side multiplies that side's rounding by the
ratio; there no two implementations agree to 1e-6."""

from __future__ import annotations

from typing import Any

import pytest

bpy = pytest.importorskip("bpy", reason="bpy (Blender as a module) is in .venv-blender: make test runs these")

import numpy as np  # noqa: E402

from engine.model.bezier import ALIGNED, FREE, HANDLE_TYPES, handle_rows  # noqa: E402
from engine.model.curves import BEZIER, CONSTANT, LINEAR, Channel  # noqa: E402

_BLENDER_TYPES = {"auto_clamped": "AUTO_CLAMPED", "auto": "AUTO", "vector": "VECTOR",
                  "aligned": "ALIGNED", "free": "FREE"}
_BLENDER_MODES = {BEZIER: "BEZIER", LINEAR: "LINEAR", CONSTANT: "CONSTANT"}


def _f32(x: Any) -> Any:
    return np.asarray(x, dtype=np.float32).astype(np.float64)


def _fcurve() -> Any:
    action = bpy.data.actions.new("bezier")
    slot = action.slots.new(id_type="OBJECT", name="bezier")
    strip = action.layers.new("layer").strips.new(type="KEYFRAME")
    return strip.channelbag(slot, ensure=True).fcurves.new("location", index=0)


def blender_curve(times: Any, values: Any, modes: Any, types: Any, left: Any, right: Any) -> Any:
    """An F-curve with these keys, interpolations, handle types (codes, ``(n, 2)``) and
    handle points (used by free and aligned sides), updated (handles recomputed)."""
    fc = _fcurve()
    fc.keyframe_points.add(len(times))
    for i, kp in enumerate(fc.keyframe_points):
        kp.co = (times[i], values[i])
        kp.interpolation = _BLENDER_MODES[int(modes[i])]
        kp.handle_left_type = _BLENDER_TYPES[HANDLE_TYPES[int(types[i][0])]]
        kp.handle_right_type = _BLENDER_TYPES[HANDLE_TYPES[int(types[i][1])]]
        kp.handle_left = tuple(left[i])
        kp.handle_right = tuple(right[i])
        # Blender orders aligned handles by selection: with the left handle selected (as a
        # key is once inserted) the right one follows it, the engine's rule.
        kp.select_control_point, kp.select_left_handle, kp.select_right_handle = True, True, False
    # Only once the keys are apart: this update merges keys at one frame (all at 0 when added).
    fc.auto_smoothing = "NONE"
    fc.extrapolation = "CONSTANT"
    fc.update()
    return fc


def random_keys(rng: np.random.Generator, n: int, scale: float) -> tuple[Any, ...]:
    """``n`` keys (times from about 0, values within ``scale``), 80 % Bézier, random handle
    types; the free and aligned handles 0.15 to 0.6 of their interval long in time, at
    slopes within a quarter of the scale per frame."""
    times = _f32(np.cumsum(rng.uniform(1.0, 8.0, n)) + rng.uniform(-5.0, 5.0))
    values = _f32(rng.uniform(-scale, scale, n))
    values[rng.random(n) < 0.15] = values[0]  # equal keys: flat auto-clamped handles
    modes = np.where(rng.random(n) < 0.8, BEZIER, rng.choice([LINEAR, CONSTANT], n))
    types = rng.integers(0, len(HANDLE_TYPES), (n, 2))
    gaps = np.diff(times)
    before = rng.uniform(0.15, 0.6, n) * np.concatenate([[gaps[0]], gaps])
    after = rng.uniform(0.15, 0.6, n) * np.concatenate([gaps, [gaps[-1]]])
    slopes = rng.uniform(-0.25 * scale, 0.25 * scale, (n, 2))
    left = np.column_stack([times - before, values - before * slopes[:, 0]])
    right = np.column_stack([times + after, values + after * slopes[:, 1]])
    return times, values, modes, types, _f32(left), _f32(right)


def engine_channel(times: Any, values: Any, modes: Any, types: Any, left: Any, right: Any) -> Channel:
    rows = handle_rows(left, right, types[:, 0], types[:, 1], times, values)
    return Channel.make(times, values, modes, rows)


def _points(fc: Any) -> Any:
    return np.array([[*kp.handle_left, *kp.handle_right] for kp in fc.keyframe_points])


def tolerances(times: Any, values: Any, modes: Any, theirs: Any, query: Any) -> tuple[Any, Any]:
    """1e-6 of what float32 rounds (module docstring): per key for its handles, per query
    for its value.

    A key's handles: the scale (largest key or handle time or value, at least 1), times the
    ratio of its two handles' lengths (an aligned handle turned after a short one inherits
    that one's rounding so magnified). A value: the same for its interval's two keys, or
    the sum of the magnitudes of Blender's value cubic's coefficients there
    (``c0 + s c1 + s^2 c2 + s^3 c3``, evaluated in float32) when larger."""
    scale = max(1.0, float(np.abs(theirs).max()), float(np.abs(values).max()), float(np.abs(times).max()))
    left = np.hypot(theirs[:, 0] - times, theirs[:, 1] - values)
    right = np.hypot(theirs[:, 2] - times, theirs[:, 3] - values)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.nan_to_num(np.maximum(left / right, right / left), nan=1.0, posinf=1.0)
    per_key = 1e-6 * scale * np.maximum(ratio, 1.0)
    g = np.clip(np.searchsorted(times, query, side="right") - 1, 0, times.size - 2)
    y0, y1, y2, y3 = values[g], theirs[g, 3], theirs[g + 1, 1], values[g + 1]
    coefficients = (np.abs(y0) + 3 * np.abs(y1 - y0) + 3 * np.abs(y0 - 2 * y1 + y2)
                    + np.abs(y3 - y0 + 3 * (y1 - y2)))
    in_bezier = np.where(modes[g] == BEZIER, coefficients, 0.0)
    per_value = np.maximum(np.maximum(per_key[g], per_key[g + 1]), 1e-6 * in_bezier)
    return per_key, per_value


@pytest.mark.parametrize("seed", range(100))
def test_random_keys_match_blender(seed: int) -> None:
    rng = np.random.default_rng(seed)
    scale = float(rng.choice([1.0, 30.0, 180.0]))
    keys = random_keys(rng, int(rng.integers(2, 9)), scale)
    times, values, modes = keys[:3]
    fc = blender_curve(*keys)
    channel = engine_channel(*keys)
    ours = channel.handle_points()
    theirs = _points(fc)
    query = _f32(rng.uniform(times[0] - 3.0, times[-1] + 3.0, 400))
    # Blender returns a key's value within 1e-4 frames of it: stay off the keys.
    query = query[np.abs(query[:, None] - times[None, :]).min(axis=1) > 1e-3]
    per_key, per_value = tolerances(times, values, modes, theirs, query)
    assert np.all(np.abs(ours - theirs) <= per_key[:, None])
    expected = np.array([fc.evaluate(float(q)) for q in query])
    assert np.all(np.abs(channel.evaluate(query) - expected) <= per_value)


def test_a_handle_longer_than_its_interval_is_scaled_as_blender_does() -> None:
    # Right handle of the first key 1.5 intervals long, the second key's left half of one.
    keys = (np.array([0.0, 10.0]), np.array([0.0, 10.0]), np.array([BEZIER, BEZIER]),
            np.array([[FREE, FREE], [FREE, FREE]]), np.array([[-1.0, 0.0], [5.0, 10.0]]),
            np.array([[15.0, 10.0], [11.0, 10.0]]))
    fc = blender_curve(*keys)
    channel = engine_channel(*keys)
    query = np.linspace(0.3, 9.7, 48)
    expected = np.array([fc.evaluate(float(q)) for q in query])
    np.testing.assert_allclose(channel.evaluate(query), expected, rtol=0, atol=1e-5)


def test_aligned_beside_auto_clamped_and_both_aligned_match_blender() -> None:
    times, values = np.array([0.0, 10.0, 20.0]), np.array([0.0, 10.0, 4.0])
    for types in ([ALIGNED, 0], [0, ALIGNED], [ALIGNED, ALIGNED], [ALIGNED, 2]):
        all_types = np.array([[0, 0], types, [0, 0]])
        left = np.array([[-3.0, 0.0], [8.0, 12.0], [17.0, 4.0]])
        right = np.array([[3.0, 0.0], [13.0, 9.0], [23.0, 4.0]])
        keys = (times, values, np.full(3, BEZIER), all_types, left, right)
        fc = blender_curve(*keys)
        np.testing.assert_allclose(engine_channel(*keys).handle_points(), _points(fc), atol=1e-5)
