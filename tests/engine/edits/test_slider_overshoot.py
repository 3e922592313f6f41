"""engine.edits.slider: Blender's E (overshoot) and the other slider operators' bounds, start and
frames; engine.edits.tween with an overshoot."""

from __future__ import annotations

import pytest

from engine.edits.slider import SliderState
from engine.edits.tween import tween_keys
from engine.errors import EditError
from engine.model.curves import Channel
from engine.model.motion import Motion

W = ("waist", "x")


def test_e_lifts_the_bounds_and_toggles_back() -> None:
    state = SliderState.start(100.0).moved(400.0)  # 300 px: +2 raw
    assert state.raw == pytest.approx(2.0) and state.amount() == 1.0
    over = state.toggled_overshoot()
    assert over.overshoot and over.amount() == pytest.approx(2.0)
    assert over.percent_text() == "+200 % [overshoot]"
    assert over.toggled_overshoot().amount() == 1.0  # off again: clamped
    typed = over.typed_key("3").typed_key("5").typed_key("0")
    assert typed.amount() == pytest.approx(3.5)  # typed, with the overshoot: not clamped
    assert typed.toggled_overshoot().amount() == 1.0
    # A slider that takes none ignores E.
    fixed = SliderState.start(0.0, allow_overshoot=False).moved(450.0)
    assert fixed.toggled_overshoot() == fixed and fixed.amount() == 1.0


def test_a_slider_has_its_own_bounds_start_and_unit() -> None:
    scale = SliderState.start(0.0, low=0.0, high=2.0, at=1.0)
    assert scale.amount() == 1.0
    assert scale.moved(-75.0).amount() == pytest.approx(0.5)  # 300 px over 0 .. 2
    assert scale.moved(-300.0).amount() == 0.0
    frames = SliderState.start(0.0, low=-10.0, high=10.0, percent=False)
    assert frames.moved(45.0).amount() == pytest.approx(3.0)
    assert frames.moved(45.0).with_increments(True).moved(55.0).amount() == 4.0  # Ctrl: whole frames
    assert frames.typed_key("2").typed_key(".").typed_key("5").amount() == 2.5  # frames, not percent
    assert frames.moved(-22.5).percent_text() == "-1.5 frames"
    assert frames.typed_key("4").typed_key("0").amount() == 10.0  # clamped without E


def test_the_tween_rules_take_an_overshoot_only_when_asked(motion: Motion) -> None:
    keyed = motion.with_channel("waist", "x", Channel.make([0, 10, 20], [0, 5, 20]))
    with pytest.raises(EditError, match="between -1 and 1"):
        tween_keys(keyed, {(W, 1)}, "tween", 1.5)
    done = tween_keys(keyed, {(W, 1)}, "tween", 1.5, overshoot=True)  # f = 1.25: past the next key
    assert float(done.motion.rotations[W].values[1]) == pytest.approx(25.0)
    blended = tween_keys(keyed, {(W, 1)}, "blend", -2.0, overshoot=True)  # twice towards 0
    assert float(blended.motion.rotations[W].values[1]) == pytest.approx(-5.0)
