"""MotionChange: what an edit changed, computed once; past_half: the one "redo everything" test."""

from __future__ import annotations

from engine.demos import load_demo
from engine.incremental.change import motion_change, past_half, same_channel_set
from engine.model.site_controls import SiteControl


def test_past_half_is_strictly_more_than_half() -> None:
    assert not past_half(2, 4)
    assert past_half(3, 4)
    assert not past_half(0, 0)
    assert past_half(1, 1)


def test_a_key_edit_changes_its_channel_only() -> None:
    motion = load_demo("punch")
    keys = motion.channel_keys()
    obj, axis = keys[3]
    channel = motion.rotations[(obj, axis)]
    edited = motion.with_channel(obj, axis, channel.with_key(0, float(channel.times[0]),
                                                             float(channel.values[0]) + 5.0))
    change = motion_change(motion, edited, keys)
    assert same_channel_set(motion, edited)
    assert change.edited == (3,) and change.redo == (3,) and not change.retuned
    assert change.edited_keys() == [(obj, axis)]
    assert not change.everything


def test_a_global_rate_retunes_every_object_and_redoes_everything() -> None:
    motion = load_demo("punch")
    keys = motion.channel_keys()
    change = motion_change(motion, motion.with_settings(motion.settings.updated(a_rate=0.9)), keys)
    assert change.edited == () and change.redo == tuple(range(len(keys)))
    assert change.retuned == frozenset(motion.skeleton.names)
    assert change.everything


def test_a_site_control_redoes_the_channels_of_its_axis_only() -> None:
    motion = load_demo("punch")
    keys = motion.channel_keys()
    obj, axis = keys[0]
    control = SiteControl(axis, "turn", float(motion.rotations[(obj, axis)].times[1]), False, 1.0)
    change = motion_change(motion, motion.with_site_controls(obj, (control,)), keys)
    assert change.recontrolled == (0,) and change.redo == (0,) and change.edited == ()
