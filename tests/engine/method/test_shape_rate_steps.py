"""A shape-rate or stretch / squash step recomputes each object's sizes from its prepared
equation-7 inputs (issue 10): equal bit for bit to shape emphasis computed afresh, at
rates from 0 to the largest allowed, with the switches in every combination."""

from __future__ import annotations

from typing import Any

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from engine.errors import EmphasisError
from engine.method.emphasis import emphasize, emphasize_after
from engine.model.motion import Motion
from engine.model.settings import MAX_MAGNITUDE
from tests.engine.method.test_emphasis_incremental import random_motion

_RATES = st.sampled_from([0.0, 1e-300, 0.01, 0.05, 1.0, 1e3, 1e6, MAX_MAGNITUDE]) | st.floats(0.0, 2.0)


def _shapes_or_error(result: Any) -> Any:  # noqa: ANN401 - a dict of shapes or the error's text
    try:
        return result.shapes
    except EmphasisError as error:
        return str(error)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**16),
       st.lists(st.tuples(_RATES, st.booleans(), st.booleans(), st.integers(0, 5)), min_size=1, max_size=8))
def test_shape_steps_equal_shapes_afresh(seed: int, steps: list[tuple[float, bool, bool, int]]) -> None:
    motion: Motion = random_motion(seed).with_settings(random_motion(seed).settings.updated(shape_rate=0.02))
    result = emphasize(motion)
    _ = result.shapes
    names = motion.skeleton.names
    for rate, stretch, squash, pick in steps:
        changed = motion.settings_for(names[pick % len(names)]).updated(
            shape_rate=rate, stretch=stretch, squash=squash)
        motion = (motion.with_settings(changed) if pick % 2 else
                  motion.with_override(names[pick % len(names)], changed))
        result = emphasize_after(motion, result)
        got, want = _shapes_or_error(result), _shapes_or_error(emphasize(motion))
        if isinstance(want, str):
            assert got == want
            result = emphasize(motion.with_settings(motion.settings.updated(shape_rate=0.02)))
            motion = result.motion
            continue
        assert list(got) == list(want)
        for name, shape in want.items():
            mine = got[name]
            assert mine.curve.values.tobytes() == shape.curve.values.tobytes(), name
            assert mine.curve.times.tobytes() == shape.curve.times.tobytes()
            np.testing.assert_array_equal(mine.checks, shape.checks)
            np.testing.assert_array_equal(mine.axes, shape.axes)
            assert not mine.curve.values.flags.writeable
