"""Filtering channels by name and the hide hotkeys."""

from __future__ import annotations

from engine.edits.channel_filter import channel_name, filtered, hidden_after, matches
from engine.edits.channels import ChannelFlags

CHANNELS = [("LeftArm", "x"), ("LeftArm", "z"), ("RightForeArm", "x"), ("Hips", "y")]


def test_substring_is_case_insensitive() -> None:
    assert matches("arm", "LeftArm.x") and matches("ARM", "LeftArm.x")
    assert not matches("leg", "LeftArm.x")
    assert matches("", "anything") and matches("   ", "anything")
    assert filtered(CHANNELS, "forearm") == [("RightForeArm", "x")]
    assert filtered(CHANNELS, ".x") == [("LeftArm", "x"), ("RightForeArm", "x")]
    assert channel_name(("Hips", "y")) == "Hips.y"


def test_wildcards_match_the_whole_name() -> None:
    assert filtered(CHANNELS, "left*") == [("LeftArm", "x"), ("LeftArm", "z")]
    assert filtered(CHANNELS, "*arm.x") == [("LeftArm", "x"), ("RightForeArm", "x")]
    assert filtered(CHANNELS, "hips.?") == [("Hips", "y")]
    assert filtered(CHANNELS, "arm*") == []  # a wildcard pattern matches whole names
    assert filtered(CHANNELS, "*.[yz]") == [("LeftArm", "z"), ("Hips", "y")]


def test_hide_modes() -> None:
    flags = ChannelFlags(solo=frozenset({("Hips", "y")}))
    chosen = [("LeftArm", "x")]
    hid = hidden_after(flags, CHANNELS, chosen, "selected")
    assert hid.hidden == {("LeftArm", "x")} and hid.solo == flags.solo
    others = hidden_after(flags, CHANNELS, chosen, "unselected")
    assert others.hidden == set(CHANNELS) - {("LeftArm", "x")}
    assert hidden_after(others, CHANNELS, chosen, "reveal").hidden == frozenset()
    assert hidden_after(flags, CHANNELS, [], "selected") is flags
