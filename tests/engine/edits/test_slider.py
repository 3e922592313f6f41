"""engine.edits.slider: the modal tween slider's mouse, Ctrl, Shift and typed mapping
(Blender's ED_slider)."""

from __future__ import annotations

import pytest

from engine.edits.slider import SLIDE_PIXELS, SliderState


def test_the_mouse_covers_the_range_in_300_pixels_and_clamps() -> None:
    s = SliderState.start(100.0)
    assert s.amount() == 0.0 and s.percent_text() == "+0 %"
    s = s.moved(100.0 + SLIDE_PIXELS / 4)
    assert s.amount() == pytest.approx(0.5) and s.percent_text() == "+50 %"
    s = s.moved(100.0 - SLIDE_PIXELS)  # far left: clamped, but the raw amount is kept
    assert s.amount() == -1.0 and s.raw == pytest.approx(-2.0)
    s = s.moved(100.0 - SLIDE_PIXELS + 75)
    assert s.amount() == -1.0 and s.raw == pytest.approx(-1.5)  # inside once the raw amount is
    assert SliderState.start(0.0).moved(-1.0).percent_text() == "-1 %"


def test_shift_counts_an_eighth_and_ctrl_rounds_to_tenths() -> None:
    s = SliderState.start(0.0).moved(120.0, precision=True)
    assert s.amount() == pytest.approx(120 * 2 / 300 / 8)
    s = SliderState.start(0.0).moved(50.0)  # 0.333...
    assert s.with_increments(True).amount() == pytest.approx(0.3)
    assert s.with_increments(True).with_increments(False).amount() == pytest.approx(1 / 3)
    assert SliderState.start(0.0).moved(-5.0).with_increments(True).amount() == 0.0


def test_typed_numbers_are_percent_and_replace_the_mouse() -> None:
    s = SliderState.start(0.0).moved(30.0)
    for key in "40":
        s = s.typed_key(key)
    assert s.amount() == pytest.approx(0.4) and s.percent_text() == "+40 % [typed 40]"
    s = s.typed_key("-")
    assert s.amount() == pytest.approx(-0.4)
    s = s.typed_key(".").typed_key("5").typed_key(".")
    assert s.typed == "-40.5" and s.amount() == pytest.approx(-0.405)
    assert s.with_increments(True).amount() == pytest.approx(-0.405)  # never snapped
    s = s.typed_key("backspace").typed_key("backspace").typed_key("0").typed_key("0")
    assert s.typed == "-4000" and s.amount() == -1.0  # clamped
    s = SliderState.start(0.0).moved(30.0).typed_key("-")
    assert s.typed_amount() is None and s.amount() == pytest.approx(0.2)  # "-" is no number yet
    assert s.typed_key("x") == s
