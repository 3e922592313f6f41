"""A distinct colour per shown channel: ten x-channels get ten shades of the x family, a
lone channel keeps its axis colour; the editor's pens follow, chosen once per channel set."""

from __future__ import annotations

import colorsys

from PySide6.QtWidgets import QApplication

from app.studio.curves.channel_colours import channel_colours
from app.studio.curves.curve_editor import AXIS_COLOURS


def _hue(rgb: tuple[int, int, int]) -> float:
    h = colorsys.rgb_to_hsv(*(c / 255.0 for c in rgb))[0] * 360.0
    return h - 360.0 if h > 180.0 else h


def test_ten_x_channels_get_ten_reddish_colours() -> None:
    keys = [(f"o{i}", "x") for i in range(10)] + [("o0", "y")]
    colours = channel_colours(keys, AXIS_COLOURS)
    xs = [colours[k] for k in keys[:10]]
    assert len(set(xs)) == 10
    assert all(abs(_hue(c) - _hue(AXIS_COLOURS["x"])) <= 36.0 for c in xs)  # still the x family
    assert colours[("o0", "y")] == AXIS_COLOURS["y"]


def test_the_editor_draws_each_channel_in_its_colour(window) -> None:  # type: ignore[no-untyped-def]
    window.document.set_selection(list(window.document.motion.skeleton.names))
    QApplication.processEvents()
    editor = window.curve_editor
    shown = editor.shown_channels()
    xs = [k for k in shown if k[1] == "x"]
    assert len(xs) >= 3
    pens = {editor.emphasised_curves.pen(k).color().getRgb()[:3] for k in xs}
    assert len(pens) == len(xs)
    assert editor.original_curves.pen(xs[0]).color() == editor.emphasised_curves.pen(xs[0]).color()
