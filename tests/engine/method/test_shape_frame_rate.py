"""Shape emphasis (equation 7) measures the angular speed per reference frame of 1/24 s.

The same motion at 24, 30, 60 and 120 fps (its keys at the same seconds) gets the same
sizes; at 24 fps (the paper's demos) nothing changes. Every shape path agrees: a fresh
emphasize, a shape-rate step and a key drag through emphasize_after.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from engine.demos import load_demo
from engine.method.emphasis import REFERENCE_FPS, emphasize, emphasize_after, sample
from engine.method.explain import shape_key_explanation
from engine.model.curves import Channel
from engine.model.motion import Motion

FRAME_RATES = (24.0, 30.0, 60.0, 120.0)


def _at_rate(motion: Motion, fps: float) -> Motion:
    """``motion`` (24 fps) with every key at the same second at ``fps``."""
    scale = fps / motion.fps

    def scaled(channels: dict[tuple[str, str], Channel]) -> dict[tuple[str, str], Channel]:
        return {k: Channel.make(c.times * scale, c.values, c.modes) for k, c in channels.items()}

    return replace(motion, rotations=scaled(dict(motion.rotations)),
                   translations=scaled(dict(motion.translations)), fps=fps)


def _punch(shape_rate: float = 0.05) -> Motion:
    motion = load_demo("punch")
    assert motion.fps == REFERENCE_FPS
    return motion.with_settings(motion.settings.updated(shape_rate=shape_rate))


def _size_keys(motion: Motion) -> dict[str, np.ndarray]:
    return {name: shape.curve.values for name, shape in emphasize(motion).shapes.items()}


def test_the_same_motion_at_four_frame_rates_gets_the_same_sizes() -> None:
    reference = _size_keys(_at_rate(_punch(), 24.0))
    assert any(np.ptp(v) > 0.5 for v in reference.values())  # the extreme rate sizes visibly
    for fps in FRAME_RATES:
        sizes = _size_keys(_at_rate(_punch(), fps))
        assert sizes.keys() == reference.keys()
        for name, values in reference.items():
            # The issue asks 1 %; the rule gives rounding.
            np.testing.assert_allclose(sizes[name], values, rtol=1e-9, err_msg=f"{name} at {fps:g} fps")


def test_sampled_sizes_at_the_same_seconds_agree() -> None:
    seconds = np.linspace(0.0, 1.0, 25)
    reference = sample(emphasize(_at_rate(_punch(), 24.0)), seconds * 24.0).size
    for fps in FRAME_RATES[1:]:
        sizes = sample(emphasize(_at_rate(_punch(), fps)), seconds * fps).size
        np.testing.assert_allclose(sizes, reference, rtol=0.01)


def test_the_paper_demo_at_24_fps_is_unchanged() -> None:
    """Fig. 8: the forearm stretched to 1.275 at frame 8, squashed to 0.675 at 16 (rate 0.02)."""
    result = emphasize(_punch(0.02))
    curve = result.shapes["forearm_l"].curve
    assert curve.values[list(curve.times).index(8.0)] == pytest.approx(1.275, abs=1e-12)
    assert curve.values[list(curve.times).index(16.0)] == pytest.approx(0.675, abs=1e-12)


@pytest.mark.parametrize("fps", [30.0, 120.0])
def test_incremental_shape_paths_scale_the_same(fps: float) -> None:
    motion = _at_rate(_punch(0.02), fps)
    before = emphasize(motion)
    _ = before.shapes
    # A shape-rate step, then a key drag on the forearm: each as a fresh emphasize gives.
    stepped = motion.with_settings(motion.settings.updated(shape_rate=0.05))
    after = emphasize_after(stepped, before)
    channel = stepped.rotations[("forearm_l", "x")]
    dragged = stepped.with_channel("forearm_l", "x", Channel.make(channel.times, channel.values + 7.0))
    after_drag = emphasize_after(dragged, after)
    for incremental, fresh_motion in ((after, stepped), (after_drag, dragged)):
        fresh = emphasize(fresh_motion)
        assert incremental.shapes.keys() == fresh.shapes.keys()
        for name, shape in fresh.shapes.items():
            np.testing.assert_array_equal(incremental.shapes[name].curve.values, shape.curve.values)


def test_a_frame_rate_change_is_not_taken_for_the_same_shape_inputs() -> None:
    motion = _punch()
    before = emphasize(motion)
    _ = before.shapes
    faster = replace(motion, fps=48.0)
    after = emphasize_after(faster, before)
    fresh = emphasize(faster)
    for name, shape in fresh.shapes.items():
        np.testing.assert_array_equal(after.shapes[name].curve.values, shape.curve.values)
    assert not all(np.array_equal(after.shapes[n].curve.values, before.shapes[n].curve.values)
                   for n in fresh.shapes)


def test_the_explanation_states_the_reference_frame_off_24_fps() -> None:
    result = emphasize(_at_rate(_punch(), 120.0))
    shape = result.shapes["forearm_l"]
    text = shape_key_explanation(result, shape.keys[1])
    assert "fps/24" in text and "120/24" in text
    at_24 = emphasize(_punch())
    assert "fps/24" not in shape_key_explanation(at_24, at_24.shapes["forearm_l"].keys[1])
