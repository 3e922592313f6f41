"""engine.edits.ease_blend and the Blend menu's Ease (Blender): Blender's Ease Keys sigmoid on
hand-computed keys."""

from __future__ import annotations

import math

import numpy as np
import pytest

from engine.edits.blend_tools import SPECS, blend_keys
from engine.edits.ease_blend import ease_fraction, ease_run
from engine.errors import EditError
from engine.model.curves import Channel
from engine.model.motion import Motion

W = ("waist", "x")
MIDDLE = {(W, 1), (W, 2), (W, 3)}
# g(x) = (z / sqrt(1 + z^2) + 1) / 2, z = (x + f) w. At f = 0, w = 2: g(-1) = (1 - 2/sqrt5) / 2,
# g(1) = (1 + 2/sqrt5) / 2, g(-0.5) = (1 - 1/sqrt2) / 2, so the key a quarter of the way goes
# (2/sqrt5 - 1/sqrt2) / (4/sqrt5) = 1/2 - sqrt5 / (4 sqrt2) of the way from L to R.
QUARTER = 0.5 - math.sqrt(5.0) / (4.0 * math.sqrt(2.0))


def test_the_fraction_by_hand() -> None:
    assert ease_fraction([-1.0, -0.5, 0.0, 0.5, 1.0], 0.0) == pytest.approx(
        [0.0, QUARTER, 0.5, 1.0 - QUARTER, 1.0], abs=1e-12)
    # f = 1: g(0): z = 2; g(-1): z = 0 (1/2); g(1): z = 4, so (2/sqrt5) / (4/sqrt17).
    bent = math.sqrt(17.0) / (2.0 * math.sqrt(5.0))
    assert float(ease_fraction(0.0, 1.0)[()]) == pytest.approx(bent)
    assert float(ease_fraction(0.0, -1.0)[()]) == pytest.approx(1.0 - bent)
    # A sharper S: at w = 4 the quarter key goes (4/sqrt17 - 2/sqrt5) / (8/sqrt17) of the way.
    sharp = (4.0 / math.sqrt(17.0) - 2.0 / math.sqrt(5.0)) / (8.0 / math.sqrt(17.0))
    assert float(ease_fraction(-0.5, 0.0, 4.0)[()]) == pytest.approx(sharp)
    assert sharp < QUARTER


def test_a_run_between_its_keys() -> None:
    new = ease_run([1.0, 2.0, 3.0], 0.0, 0.0, 4.0, 10.0, 0.0)
    assert new is not None
    assert new.tolist() == pytest.approx([10 * QUARTER, 5.0, 10 * (1 - QUARTER)])
    assert ease_run([2.0], 2.0, 1.0, 2.0, 3.0, 0.0) is None  # L and R share a time
    with pytest.raises(EditError, match="sharpness"):
        ease_run([1.0], 0.0, 0.0, 2.0, 1.0, 0.0, sharpness=0.0)
    with pytest.raises(EditError, match="factor"):
        ease_fraction(0.0, math.nan)


@pytest.fixture
def keyed(motion: Motion) -> Motion:
    channel = Channel.make([0, 10, 20, 30, 40], [0, 5, 8, 4, 20], modes=[2, 2, 2, 2, 2])
    return motion.with_channel("waist", "x", channel)


def test_the_blend_entry_places_the_keys_whatever_their_values(keyed: Motion) -> None:
    spec = SPECS["ease_blender"]
    assert (spec.label, spec.low, spec.high, spec.start, spec.overshoot) == (
        "Ease (Blender)", -1, 1, 0, False)
    done = blend_keys(keyed, MIDDLE, "ease_blender", 0.0)  # L = (0, 0), R = (40, 20)
    assert done.motion.rotations[W].values.tolist() == pytest.approx(
        [0, 20 * QUARTER, 10, 20 * (1 - QUARTER), 20])
    assert done.count == 3 and done.selection == MIDDLE
    bent = blend_keys(keyed, {(W, 2)}, "ease_blender", 1.0).motion.rotations[W].values
    # The run is key 2 alone: L = (10, 5), R = (30, 4), x = 0.
    assert float(bent[2]) == pytest.approx(5 - math.sqrt(17.0) / (2.0 * math.sqrt(5.0)))
    sharp = blend_keys(keyed, MIDDLE, "ease_blender", 0.0, sharpness=4.0).motion.rotations[W].values
    assert float(sharp[1]) < float(done.motion.rotations[W].values[1])
    with pytest.raises(EditError, match="between -100% and 100%"):
        blend_keys(keyed, MIDDLE, "ease_blender", 1.5, overshoot=True)  # Blender allows none
    assert keyed.rotations[W].values.tolist() == [0, 5, 8, 4, 20]  # the input untouched


def test_a_one_key_channel_is_left_alone(motion: Motion) -> None:
    one = motion.with_channel("waist", "x", Channel.make([5], [3]))
    done = blend_keys(one, {(W, 0)}, "ease_blender", 0.5)
    assert done.motion is one and "1 key" in done.note
    assert np.array_equal(one.rotations[W].values, [3])
