"""engine.edits.extrapolation: the Channel > Extrapolation commands on the chosen channels and
their objects' translations, one edit each."""

from __future__ import annotations

from dataclasses import replace

import pytest

from engine.edits.extrapolation import set_extrapolation
from engine.errors import EditError
from engine.model.curves import Channel
from engine.model.motion import Motion

WAIST, ARM = ("waist", "x"), ("arm", "x")


def test_make_cyclic_clear_cyclic_and_linear(motion: Motion) -> None:
    walking = replace(motion, translations={("waist", "z"): Channel.make([0.0, 32.0], [0.0, 2.0])})
    result = set_extrapolation(walking, [WAIST], "make_cyclic_offset")
    assert result.count == 2 and "make cyclic with offset" in result.note
    new = result.motion
    assert new.rotations[WAIST].extrapolation == (3, 3)
    assert new.translations[("waist", "z")].extrapolation == (3, 3)
    assert new.rotations[ARM].extrapolation == (0, 0)  # not chosen
    assert walking.rotations[WAIST].extrapolation == (0, 0)  # the input is not modified
    linear_pre = new.with_channel(*WAIST, new.rotations[WAIST].with_extrapolation(("linear", "cycle")))
    cleared = set_extrapolation(linear_pre, [WAIST], "clear_cyclic").motion
    assert cleared.rotations[WAIST].extrapolation == (1, 0)  # linear kept, cyclic cleared
    assert set_extrapolation(new, [WAIST, ARM], "linear").motion.rotations[ARM].extrapolation == (1, 1)
    again = set_extrapolation(new, [WAIST], "make_cyclic_offset")
    assert again.motion is new and again.count == 0
    back = set_extrapolation(new, [WAIST], "constant").motion
    assert back.rotations == walking.rotations and back.translations == walking.translations
    with pytest.raises(EditError):
        set_extrapolation(motion, [], "linear")
    with pytest.raises(EditError):
        set_extrapolation(motion, [WAIST], "bounce")  # type: ignore[arg-type]
