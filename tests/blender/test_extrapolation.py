"""Pre and post infinity against Blender's own F-curves (``bpy``, in ``.venv-blender``):
``fcurve.extrapolation`` LINEAR and a Cycles modifier (Repeat Motion, Repeat with Offset),
evaluated beyond the keys by ``fcurve.evaluate``, compared with
:class:`~engine.model.curves.Channel` with the same keys (float32 inputs; tolerance 1e-6 of
the largest magnitude, as in ``test_bezier.py``)."""

from __future__ import annotations

from typing import Any

import pytest

bpy = pytest.importorskip("bpy", reason="bpy (Blender as a module) is in .venv-blender: make test runs these")

import numpy as np  # noqa: E402

from engine.model.curves import BEZIER, LINEAR, Channel  # noqa: E402
from tests.blender.test_bezier import blender_curve  # noqa: E402

TIMES = np.array([0.0, 6.0, 14.0, 20.0])
VALUES = np.array([0.0, 8.0, -3.0, 5.0])


def _curve(mode: int, extrapolation: str, cycles: str | None) -> Any:
    n = TIMES.size
    types = np.zeros((n, 2), dtype=int)  # auto-clamped
    points = np.column_stack([TIMES, VALUES])
    fc = blender_curve(TIMES, VALUES, np.full(n, mode), types, points, points)
    fc.extrapolation = extrapolation
    if cycles is not None:
        modifier = fc.modifiers.new("CYCLES")
        modifier.mode_before = modifier.mode_after = cycles
    fc.update()
    return fc


@pytest.mark.parametrize("mode", [BEZIER, LINEAR])
@pytest.mark.parametrize(("extrapolation", "cycles", "ours"), [
    ("LINEAR", None, ("linear", "linear")),
    ("CONSTANT", "REPEAT", ("cycle", "cycle")),
    ("CONSTANT", "REPEAT_OFFSET", ("cycle_offset", "cycle_offset")),
])
def test_beyond_the_keys_as_blender(mode: int, extrapolation: str, cycles: str | None,
                                    ours: tuple[str, str]) -> None:
    fc = _curve(mode, extrapolation, cycles)
    channel = Channel.make(TIMES, VALUES, np.full(TIMES.size, mode), extrapolation=ours)
    queries = np.concatenate([np.linspace(-30.0, -0.5, 23), np.linspace(20.5, 55.0, 29)])
    blender = np.array([fc.evaluate(float(q)) for q in queries])
    scale = max(1.0, float(np.abs(VALUES).max()), float(np.abs(queries).max()))
    np.testing.assert_allclose(channel.evaluate(queries), blender, rtol=0, atol=1e-6 * scale * 4)
