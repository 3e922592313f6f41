"""MotionChange: what an edit changed, computed once; past_half: the one "redo everything" test."""

from __future__ import annotations

import dataclasses

import numpy as np

from engine.demos import load_demo
from engine.incremental.change import edit_change, motion_change, past_half, same_channel_set
from engine.model.curves import Channel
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


def test_what_equation_7_and_the_views_read_is_recorded() -> None:
    motion = load_demo("punch")
    keys = motion.channel_keys()
    obj, axis = keys[3]
    channel = motion.rotations[(obj, axis)]
    edited = motion.with_channel(obj, axis, channel.with_key(0, float(channel.times[0]),
                                                             float(channel.values[0]) + 5.0))
    change = motion_change(motion, edited, keys)
    assert change.is_from(motion) and not change.is_from(edited)
    assert change.resourced_objects() == {obj} and not change.shapes_unchanged
    assert (obj, axis) not in change.untouched_channels()
    assert change.untouched_channels() == frozenset(keys) - {(obj, axis)}
    assert change.unangled_channels() == change.untouched_channels()
    assert obj not in change.unshaped_objects() and len(change.unshaped_objects()) == len(motion.skeleton) - 1
    shaped = motion.with_settings(motion.settings.updated(shape_rate=0.05))
    change = motion_change(motion, shaped, keys)
    # (Objects with their own settings keep their shape rate.)
    assert change.reshaped == {n for n in motion.skeleton.names if n not in motion.overrides}
    assert change.reshaped and not change.retuned and not change.redo
    assert change.untouched_channels() == {key for key in keys if key[0] in motion.overrides}
    assert change.unangled_channels() == frozenset(keys)  # angles alone: every channel the same
    assert change.unshaped_objects() == set(motion.overrides) and change.resourced_objects() == frozenset()
    same = motion_change(motion, motion.with_settings(motion.settings.updated(preserve_volume=True)), keys)
    assert same.shapes_unchanged and same.untouched_channels() == frozenset(keys)


def test_a_translation_edit_is_recorded_in_skeleton_order() -> None:
    motion = load_demo("punch")
    keys = motion.channel_keys()
    name = motion.skeleton.names[0]
    moved = dataclasses.replace(motion, translations={
        **motion.translations, (name, "y"): Channel.make(np.array([0.0, 10.0]), np.array([0.0, 1.0]))})
    change = motion_change(motion, moved, keys)
    assert change.translated == ((name, "y"),) and change.resourced_objects() == {name}
    assert not change.redo and not change.shapes_unchanged
    assert edit_change(motion, moved) == change


def test_no_record_describes_another_channel_set() -> None:
    motion = load_demo("punch")
    other = load_demo("arch-and-spread")
    assert edit_change(motion, other) is None


def test_unangled_channels_leave_out_retuned_objects_and_a_new_capture_or_interpolant() -> None:
    motion = load_demo("punch")
    keys = motion.channel_keys()
    name = motion.skeleton.names[1]
    both = motion.with_override(name, motion.settings_for(name).updated(a_rate=0.9, shape_rate=0.04))
    change = motion_change(motion, both, keys)
    assert change.unangled_channels() == {key for key in keys if key[0] != name}
    linear = dataclasses.replace(motion, interpolant="linear")
    assert motion_change(motion, linear, keys).unangled_channels() == frozenset()
