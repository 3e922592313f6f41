"""emphasize_after: what an edit recomputes, and that the result equals a full emphasize in every value.

The property test runs random edit sequences (key moves, inserts and deletes,
translation edits, global settings, per-object overrides, switches, site controls, undo and redo
to any earlier or later motion) and compares each incremental result with
``emphasize`` of the same motion: packed curves, sites, shape inputs and size keys,
and samples, all exactly equal.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import engine.incremental.work as work_module
import engine.method.emphasis as emphasis_module
import engine.method.shape_emphasis as shape_emphasis_module
from engine.demos import load_demo
from engine.method.emphasis import (
    EmphasisResult,
    emphasize,
    emphasize_after,
    sample,
    shape_emphasis,
    shape_inputs,
)
from engine.model.bezier import ALIGNED, FREE
from engine.model.curves import BEZIER, Channel
from engine.model.motion import Capture, Motion
from engine.model.settings import EmphasisSettings
from engine.model.site_controls import SiteControl, with_control
from engine.model.skeleton import AXES, Segment, Skeleton, SkeletonObject, forward_kinematics, interior_angles

PROPERTY = settings(max_examples=60, deadline=None)

_TREE = [
    # name, parent, offset, bone axis, rotation order, check override
    ("hips", None, (0.0, 1.0, 0.0), (0.0, 1.0, 0.0), "XYZ", None),
    ("thigh", "hips", (0.0, 0.0, 0.0), (0.0, -1.0, 0.0), "ZXY", None),  # joint on the parent's joint
    ("shin", "thigh", (0.0, -0.5, 0.0), (0.0, -1.0, 0.0), "ZYX", None),
    ("chest", "hips", (0.0, 0.3, 0.0), (0.0, 1.0, 0.0), "YXZ", None),
    ("arm", "chest", (0.2, 0.3, 0.0), (1.0, 0.0, 0.0), "XZY", None),
    ("hand", "arm", (0.4, 0.0, 0.0), (1.0, 0.0, 0.0), "YZX", -1),  # Check overridden
]


def _skeleton() -> Skeleton:
    return Skeleton.build([SkeletonObject(name, parent, offset, Segment(0.5, bone_axis=bone), order, check)
                           for name, parent, offset, bone, order, check in _TREE])


def random_motion(seed: int, loop: bool = False) -> Motion:
    """Channels with different key times per axis (an object's key times are their union),
    holds (starts and stops), a keyed translation on one child and a captured one on another.

    ``loop``: a looping clip (frames 0 to 47): most channels keyed on both ends, their last
    value their first (or a little off it, or a whole turn on: they wrap), the others not."""
    rng = np.random.default_rng(seed)
    sk = _skeleton()
    rotations = {}
    for name in sk.names:
        for axis in AXES:
            if name == "hand" and axis == "y":
                continue  # an axis without keys reads 0
            times = np.unique(rng.choice(np.arange(0.0, 48.0), size=int(rng.integers(2, 9)), replace=False))
            values = rng.choice([-30.0, -5.0, 0.0, 0.0, 12.0, 40.0], size=times.size)
            if loop and rng.random() < 0.8:
                inner = rng.choice(np.arange(1.0, 47.0), size=int(rng.integers(0, 7)), replace=False)
                times = np.unique(np.concatenate([[0.0, 47.0], inner]))
                values = rng.choice([-30.0, -5.0, 0.0, 0.0, 12.0, 40.0], size=times.size)
                values[-1] = values[0] + rng.choice([0.0, 0.0, 0.4, 360.0])
            rotations[(name, axis)] = Channel.make(times, values)
    translations = {("hips", "y"): Channel.make([0.0, 24.0, 47.0], [0.0, 0.2, 0.0]),
                    ("chest", "x"): Channel.make([0.0, 30.0], [0.0, 0.1])}
    frames = np.arange(48.0)
    capture = Capture(frames, {}, {("arm", "z"): 0.05 * np.sin(frames / 5.0)})
    return Motion(sk, rotations, 24.0, EmphasisSettings(t_rate=0.4, a_rate=0.6, shape_rate=0.02),
                  translations=translations, capture=capture, loop=loop)


def assert_same_result(got: EmphasisResult, want: EmphasisResult) -> None:
    """Every value of the two results is the same (arrays exactly equal)."""
    assert got.keys == want.keys
    for a, b in ((got.original, want.original), (got.emphasised, want.emphasised)):
        for x, y in ((a.times, b.times), (a.values, b.values), (a.offsets, b.offsets)):
            assert x.dtype == y.dtype
            np.testing.assert_array_equal(x, y)
        np.testing.assert_array_equal(a.mode_codes(), b.mode_codes())  # None reads as all 0
    for field in ("channel", "kind", "key", "time", "angle"):
        x, y = getattr(got.packed_sites, field), getattr(want.packed_sites, field)
        assert x.dtype == y.dtype, field
        np.testing.assert_array_equal(x, y, err_msg=field)
    # The effective flags (shared or spliced from the previous result's when it had them).
    np.testing.assert_array_equal(got.site_effective, want.site_effective)
    assert not got.site_effective.flags.writeable
    assert list(got.shapes) == list(want.shapes)
    for name, shape in want.shapes.items():
        mine = got.shapes[name]
        np.testing.assert_array_equal(mine.curve.times, shape.curve.times)
        np.testing.assert_array_equal(mine.curve.values, shape.curve.values)
        np.testing.assert_array_equal(mine.checks, shape.checks)
        np.testing.assert_array_equal(mine.axes, shape.axes)
    frames = np.concatenate([np.arange(-2.0, 50.0, 0.5), [7.25]])
    for q in (frames, frames[10:11]):
        s, t = sample(got, q), sample(want, q)
        for field in ("original", "emphasised", "size", "translation"):
            np.testing.assert_array_equal(getattr(s, field), getattr(t, field), err_msg=field)


FIELDS = ("t_rate", "a_rate", "shape_rate", "anticipation", "turn", "reaction", "stretch", "squash")


def _changed_settings(base: EmphasisSettings, field: str, unit: float) -> EmphasisSettings:
    if field in ("t_rate", "a_rate"):
        return base.updated(**{field: round(unit, 3)})
    if field == "shape_rate":
        return base.updated(shape_rate=round(unit * 0.05, 4))
    return base.updated(**{field: not getattr(base, field)})


def step_history(history: list[Motion], at: int, kind: str, pick: int, unit: float,
                 field: str) -> tuple[Motion, int]:
    """One step of an edit sequence over an undo ``history`` (changed in place) whose
    current motion is ``history[at]``: undo or redo to any motion of it (the very objects
    it had), or an edit that drops the redo tail; returns the motion and its place."""
    if kind == "undo":
        at = pick % (at + 1)
        return history[at], at
    if kind == "redo":
        at = at + pick % (len(history) - at)
        return history[at], at
    motion = user_edit(history[at], kind, pick, unit, field)
    del history[at + 1:]
    history.append(motion)
    return motion, at + 1


def user_edit(motion: Motion, kind: str, pick: int, unit: float, field: str) -> Motion:
    """One user edit of ``motion`` (``pick`` and ``unit`` choose where and how much)."""
    keys = motion.channel_keys()
    obj, axis = keys[pick % len(keys)]
    channel = motion.rotations[(obj, axis)]
    if kind == "move":
        i = pick % len(channel)
        lo = channel.times[i - 1] if i > 0 else channel.times[i] - 5.0
        hi = channel.times[i + 1] if i + 1 < len(channel) else channel.times[i] + 5.0
        time = lo + (hi - lo) * (0.1 + 0.8 * unit)
        value = channel.values[i] + 20.0 * unit - 10.0
        return motion.with_channel(obj, axis, channel.with_key(i, time, value))
    if kind == "value":  # a vertical drag of several keys of one channel
        values = channel.values + np.where(np.arange(len(channel)) % 2 == pick % 2, 15.0 * unit, 0.0)
        return motion.with_channel(obj, axis, Channel.make(channel.times, values))
    if kind == "mode":  # one key's interpolation: inherit, pchip, linear, constant or Bézier
        modes = channel.mode_codes()
        i = pick % len(channel)
        modes[i] = pick % 5
        edited = channel.with_modes(modes)
        if modes[i] == BEZIER and pick % 3 == 0:  # free and aligned handles, else auto-clamped
            rows = edited.handle_rows()
            rows[i] = [-1.5 * unit - 0.1, 8.0 * unit - 4.0, 2.0 * unit + 0.1, 5.0 - 10.0 * unit,
                       FREE, ALIGNED]
            edited = edited.with_handles(rows)
        return motion.with_channel(obj, axis, edited)
    if kind == "insert":
        time = float(channel.times[0]) - 1.0 - 3.0 * unit
        return motion.with_channel(obj, axis, channel.with_inserted(time, 25.0 * unit))
    if kind == "delete":
        if len(channel) < 2:
            return motion
        return motion.with_channel(obj, axis, channel.without([pick % len(channel)]))
    if kind == "translate":
        key = ("chest", "x")
        current = motion.translations[key]
        translations = dict(motion.translations)
        translations[key] = Channel.make(current.times, current.values + 0.1 * unit)
        return Motion(motion.skeleton, motion.rotations, motion.fps, motion.settings, motion.overrides,
                      translations, motion.interpolant, motion.capture, site_controls=motion.site_controls,
                      loop=motion.loop)
    if kind == "loop":  # the clip loops, or plays once
        return motion.with_loop(not motion.loop)
    if kind == "global":
        return motion.with_settings(_changed_settings(motion.settings, field, unit))
    if kind == "override":
        return motion.with_override(obj, _changed_settings(motion.settings_for(obj), field, unit))
    if kind == "clear":
        return motion.with_override(obj, None)
    if kind == "control":  # one site switched off or scaled (0..2), or its control removed
        sites = emphasize(motion).sites
        if not sites:
            return motion
        site = sites[pick % len(sites)]
        key_time = float(motion.rotations[(site.object, site.axis)].times[site.key])
        control = SiteControl(site.axis, site.kind, key_time, on=pick % 3 != 0, scale=round(2.0 * unit, 3))
        if pick % 7 == 0:
            control = SiteControl(site.axis, site.kind, key_time)  # neutral: the control goes
        return motion.with_site_controls(site.object, with_control(motion.site_controls.get(site.object, ()),
                                                                   control))
    raise AssertionError(kind)


EDITS = st.tuples(
    st.sampled_from(["move", "move", "value", "mode", "mode", "insert", "delete", "translate", "global",
                     "override",
                     "clear", "control", "control", "undo", "redo", "loop"]),
    st.integers(0, 10_000), st.integers(0, 1000).map(lambda i: i / 1000.0), st.sampled_from(FIELDS),
    st.booleans())


@PROPERTY
@given(st.integers(0, 2**16), st.lists(EDITS, min_size=1, max_size=14), st.booleans())
def test_every_incremental_result_equals_a_full_emphasize(seed: int, edits: list[Any], loop: bool) -> None:
    history = [random_motion(seed, loop)]
    at = 0
    result = emphasize(history[0])
    _ = result.shapes
    for kind, pick, unit, field, look in edits:
        motion, at = step_history(history, at, kind, pick, unit, field)
        result = emphasize_after(motion, result)
        if look:  # the studio looks at the shapes of most results, not necessarily all
            _ = result.shapes
        assert result.motion is motion
        assert_same_result(result, emphasize(motion))


def _count_calls(monkeypatch: pytest.MonkeyPatch, name: str, module: Any = emphasis_module) -> list[Any]:
    """Record the first argument after the motion (or the curves) of each call to ``name`` of ``module``."""
    calls: list[Any] = []
    real: Callable[..., Any] = getattr(module, name)

    def spy(*args: Any, **kwargs: Any) -> Any:
        calls.append(args[1] if name != "emphasize_packed" else args[0].count)
        return real(*args, **kwargs)

    monkeypatch.setattr(module, name, spy)
    return calls


def test_a_key_edit_re_emphasises_its_channel_and_the_shape_of_its_object_only(
        monkeypatch: pytest.MonkeyPatch) -> None:
    motion = random_motion(3)
    before = emphasize(motion)
    shapes = before.shapes
    channels = _count_calls(monkeypatch, "emphasize_packed")
    objects = _count_calls(monkeypatch, "_shape_inputs_at", shape_emphasis_module)
    channel = motion.rotations[("arm", "x")]
    edited = motion.with_channel("arm", "x", channel.with_key(0, float(channel.times[0]), 33.0))
    after = emphasize_after(edited, before)
    assert channels == [1]  # one channel's angle emphasis
    assert after.shapes["arm"] is not shapes["arm"]
    assert objects == ["arm"]  # one object's equation-7 inputs; its children keep theirs
    assert all(after.shapes[name] is shapes[name] for name in shapes if name != "arm")
    monkeypatch.undo()
    assert_same_result(after, emphasize(edited))


def test_a_key_edit_flags_the_sites_of_its_channel_only(monkeypatch: pytest.MonkeyPatch) -> None:
    motion = random_motion(3)
    before = emphasize(motion)
    _ = before.site_effective
    counted: list[int] = []
    real = work_module.effective_sites
    monkeypatch.setattr(work_module, "effective_sites",
                        lambda curves, *args: (counted.append(curves.count), real(curves, *args))[1])
    channel = motion.rotations[("arm", "x")]
    edited = motion.with_channel("arm", "x", channel.with_key(0, float(channel.times[0]), 33.0))
    after = emphasize_after(edited, before)
    assert after.work.known_site_effective() is not None and counted == [1]  # the edited sites alone
    rated = emphasize_after(edited.with_settings(edited.settings.updated(shape_rate=0.03)), after)
    assert rated.site_effective is after.site_effective  # no angle emphasis redone: shared
    monkeypatch.undo()
    assert_same_result(after, emphasize(edited))
    assert_same_result(rated, emphasize(rated.motion))


def test_a_shape_rate_or_switch_change_is_arithmetic_on_the_shared_inputs(
        monkeypatch: pytest.MonkeyPatch) -> None:
    motion = random_motion(4)
    before = emphasize(motion)
    _ = before.shapes
    channels = _count_calls(monkeypatch, "emphasize_packed")
    objects = _count_calls(monkeypatch, "_shape_inputs_at", shape_emphasis_module)
    previous = before
    for changed in (motion.with_settings(motion.settings.updated(shape_rate=0.04)),
                    motion.with_settings(motion.settings.updated(shape_rate=0.04, squash=False)),
                    motion.with_override("arm", motion.settings.updated(shape_rate=0.5, stretch=False))):
        result = emphasize_after(changed, previous)
        _ = result.shapes
        assert channels == [] and objects == []
        assert result.original is before.original and result.emphasised is before.emphasised
        monkeypatch.undo()
        assert_same_result(result, emphasize(changed))
        channels = _count_calls(monkeypatch, "emphasize_packed")
        objects = _count_calls(monkeypatch, "_shape_inputs_at", shape_emphasis_module)
        previous = result


def test_an_override_re_emphasises_the_channels_of_its_object_only(monkeypatch: pytest.MonkeyPatch) -> None:
    motion = random_motion(5)
    before = emphasize(motion)
    channels = _count_calls(monkeypatch, "emphasize_packed")
    own = motion.with_override("shin", EmphasisSettings(t_rate=0.9, a_rate=0.1))
    after = emphasize_after(own, before)
    assert channels == [3]
    assert after.original is before.original
    monkeypatch.undo()
    assert_same_result(after, emphasize(own))


def test_checks_in_the_parent_frame_are_those_of_world_space_forward_kinematics() -> None:
    # The interior angle is measured in the parent's frame (shape_inputs); forward
    # kinematics of the whole pose in world space gives the same angles and signs.
    for motion in (random_motion(6), load_demo("punch"), load_demo("arch-and-spread")):
        sk = motion.skeleton
        result = emphasize(motion)
        for name, shape in shape_emphasis(motion, result.original, result.keys).items():
            if sk.object(name).check is not None:
                continue
            times = shape.curve.times
            angles = np.zeros((times.size, len(sk), 3))
            for (obj, axis), channel in motion.rotations.items():
                angles[:, sk.index(obj), AXES.index(axis)] = channel.evaluate(times, motion.interpolant)
            translation = np.zeros_like(angles)
            for (obj, axis), channel in motion.translations.items():
                translation[:, sk.index(obj), AXES.index(axis)] = channel.evaluate(times, motion.interpolant)
            if motion.capture is not None:
                for (obj, axis), dense in motion.capture.translations.items():
                    translation[:, sk.index(obj), AXES.index(axis)] = np.interp(
                        times, motion.capture.frames, dense)
            world = interior_angles(sk, forward_kinematics(sk, angles, translation))[:, sk.index(name)]
            inputs = shape_inputs(motion, name)
            assert inputs is not None
            local = shape_emphasis_module._interior_in_parent_frame(
                motion, name, times, shape_emphasis_module._key_angles(motion, name, times))
            np.testing.assert_allclose(local, world, atol=1e-9)
            np.testing.assert_array_equal(inputs.checks, np.where(np.diff(world) >= -1e-6, 1, -1))
