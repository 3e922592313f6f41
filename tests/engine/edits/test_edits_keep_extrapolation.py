"""Every key edit keeps the edited channel's pre and post infinity (engine.model.extrapolation):
a tween, a filter, a transform or a snap rebuilds a channel's keys, never its extrapolation."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from engine.edits import filters, snapping, transform, tween
from engine.edits.selection import KeyRef
from engine.model.curves import Channel
from engine.model.motion import Motion

W = ("waist", "x")
MIDDLE: set[KeyRef] = {(W, 1), (W, 2), (W, 3)}

EDITS: dict[str, Callable[[Motion], Motion]] = {
    "tween": lambda m: tween.tween_keys(m, MIDDLE, "tween", 0.5).motion,
    "push": lambda m: tween.tween_keys(m, MIDDLE, "push", 0.5).motion,
    "gaussian": lambda m: filters.smooth_gaussian(m, MIDDLE, 2.0).motion,
    "butterworth": lambda m: filters.smooth_butterworth(m, MIDDLE, 4.0).motion,
    "decimate": lambda m: filters.decimate_keys(m, MIDDLE, 50.0).motion,
    "clean": lambda m: filters.clean_keys(m, {(W, i) for i in range(7)}, 0.5).motion,
    "grab": lambda m: transform.grab_keys(m, MIDDLE, 1.0, 3.0).motion,
    "scale": lambda m: transform.scale_about(m, MIDDLE, 1.0, 1.5).motion,
    "rotate": lambda m: transform.rotate_about(m, MIDDLE, 10.0).motion,
    "to value": lambda m: snapping.keys_to_value(m, MIDDLE, 7.0).motion,
    "to nearest frame": lambda m: snapping.keys_to_nearest(m, {(W, 2)}).motion,
}


@pytest.mark.parametrize("name", sorted(EDITS))
def test_an_edit_keeps_the_channels_extrapolation(motion: Motion, name: str) -> None:
    channel = Channel.make([0, 10, 20.5, 30, 40, 50, 60], [0, 5, 8, 4, 20, 20, 20],
                           extrapolation=("linear", "cycle_offset"))
    keyed = motion.with_channel("waist", "x", channel)
    edited = EDITS[name](keyed)
    assert edited is not keyed, f"{name} changed nothing: the test would not see a reset"
    assert edited.rotations[W].extrapolation == channel.extrapolation
