"""Shape inputs after a key drag on an object whose channels are keyed at different times.

emphasize_after keeps, for the object an edit changed, its equation-7 intermediates
(the angles at its key times, their cosines and sines, the rotated segment, the way
back); the next edit of one channel's key values recomputes only what that channel
feeds. The property test drags key values, moves key times (the union of the
object's key times changes), inserts and deletes keys, edits a translation and a
key mode, and compares every result's shapes bit for bit (zero signs too) with a
fresh emphasize's.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import engine.incremental.work as work_module
from engine.method.emphasis import ObjectShape, emphasize, emphasize_after
from engine.model.curves import Channel
from engine.model.motion import Capture, Motion
from engine.model.settings import EmphasisSettings
from engine.model.skeleton import AXES, Segment, Skeleton, SkeletonObject

_TREE = [
    # name, parent, offset, bone axis, rotation order, check override
    ("hips", None, (0.0, 1.0, 0.0), (0.0, 1.0, 0.0), "XYZ", None),
    ("thigh", "hips", (0.0, 0.0, 0.0), (0.0, -1.0, 0.0), "ZXY", None),  # joint on the parent's joint
    ("shin", "thigh", (0.0, -0.5, 0.0), (0.0, -1.0, 0.0), "ZYX", None),
    ("arm", "hips", (0.2, 0.3, 0.0), (1.0, 0.0, 0.0), "XZY", None),
    ("hand", "arm", (0.4, 0.0, 0.0), (1.0, 0.0, 0.0), "YZX", -1),  # Check overridden
]
_MOVING = ("thigh", "shin", "arm", "hand")


def _motion(seed: int, interpolant: str) -> Motion:
    """Each axis keyed at its own times (many keys: a drag's window lies inside the channel
    or reaches an end), values with holds, zeros and a few wild ones."""
    rng = np.random.default_rng(seed)
    sk = Skeleton.build([SkeletonObject(name, parent, offset, Segment(0.5, bone_axis=bone), order, check)
                         for name, parent, offset, bone, order, check in _TREE])
    rotations = {}
    for name in sk.names:
        for axis in AXES:
            if name == "hand" and axis == "y":
                continue  # an axis without keys reads 0
            times = np.unique(rng.choice(np.arange(0.0, 120.0), size=int(rng.integers(2, 40)), replace=False))
            if rng.random() < 0.2:
                times = times + rng.random() * 0.5  # not whole frames
            elif times[0] == 0.0 and rng.random() < 0.5:
                times[0] = -0.0  # a key at -0.0 (where zero signs depend on the neighbours)
            values = rng.choice([-30.0, -5.0, 0.0, 0.0, 12.0, 40.0, 1e-3, 170.0], size=times.size)
            values = values + np.where(rng.random(times.size) < 0.5, rng.normal(size=times.size), 0.0)
            rotations[(name, axis)] = Channel.make(times, values)
    translations = {("thigh", "y"): Channel.make([0.0, 60.0, 119.0], [0.0, 0.2, 0.0])}
    frames = np.arange(120.0)
    capture = Capture(frames, {}, {("arm", "z"): 0.05 * np.sin(frames / 5.0)})
    return Motion(sk, rotations, 24.0, EmphasisSettings(t_rate=0.4, a_rate=0.6, shape_rate=0.02),
                  translations=translations, interpolant=interpolant,  # type: ignore[arg-type]
                  capture=capture)


def _bits(a: Any) -> tuple[str, tuple[int, ...], bytes]:
    array = np.asarray(a)
    return str(array.dtype), array.shape, array.tobytes()


def assert_same_shapes(got: dict[str, ObjectShape], want: dict[str, ObjectShape]) -> None:
    assert list(got) == list(want)
    for name, shape in want.items():
        mine = got[name]
        for x, y in ((mine.curve.times, shape.curve.times), (mine.curve.values, shape.curve.values),
                     (mine.checks, shape.checks), (mine.axes, shape.axes)):
            assert _bits(x) == _bits(y), name


def _edit(motion: Motion, kind: str, pick: int, unit: float) -> Motion:
    obj = _MOVING[pick % len(_MOVING)]
    axes = [axis for axis in AXES if (obj, axis) in motion.rotations]
    axis = axes[(pick // 7) % len(axes)]
    channel = motion.rotations[(obj, axis)]
    n = len(channel)
    i = (pick // 31) % n
    if kind == "value":  # one key dragged vertically: the union of key times unchanged
        values = channel.values.copy()
        values[i] = [0.0, -0.0, values[i] + 40.0 * unit - 20.0, 1e6 * unit][pick % 4] if pick % 5 == 0 else \
            values[i] + 40.0 * unit - 20.0
        return motion.with_channel(obj, axis, Channel.make(channel.times, values))
    if kind == "values":  # a few neighbouring keys together
        values = channel.values.copy()
        values[i: i + 3] *= 1.0 - 2.0 * unit
        return motion.with_channel(obj, axis, Channel.make(channel.times, values))
    if kind == "time":  # one key moved in time: the union changes
        lo = channel.times[i - 1] if i > 0 else channel.times[i] - 5.0
        hi = channel.times[i + 1] if i + 1 < n else channel.times[i] + 5.0
        return motion.with_channel(obj, axis, channel.with_key(i, lo + (hi - lo) * (0.1 + 0.8 * unit),
                                                               float(channel.values[i])))
    if kind == "insert":
        time = float(channel.times[-1]) + 1.0 + 3.0 * unit
        return motion.with_channel(obj, axis, channel.with_inserted(time, 25.0 * unit))
    if kind == "delete":
        return motion if n < 3 else motion.with_channel(obj, axis, channel.without([i]))
    if kind == "mode":
        modes = channel.mode_codes()
        modes[i] = pick % 4
        return motion.with_channel(obj, axis, channel.with_modes(modes))
    if kind == "translate":
        key = ("thigh", "y")
        translations = dict(motion.translations)
        translations[key] = Channel.make(translations[key].times, translations[key].values + 0.1 * unit)
        return Motion(motion.skeleton, motion.rotations, motion.fps, motion.settings, motion.overrides,
                      translations, motion.interpolant, motion.capture)
    raise AssertionError(kind)


_EDITS = st.tuples(
    st.sampled_from(["value"] * 8 + ["values"] * 2 + ["time", "insert", "delete", "mode", "translate"]),
    st.integers(0, 100_000), st.integers(0, 1000).map(lambda i: i / 1000.0),
    st.sampled_from([True] * 4 + [False]))


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**16), st.sampled_from(["pchip", "linear"]), st.lists(_EDITS, min_size=1, max_size=16))
def test_shapes_after_key_edits_equal_a_fresh_emphasize_bit_for_bit(seed: int, interpolant: str,
                                                                    edits: list[Any]) -> None:
    motion = _motion(seed, interpolant)
    result = emphasize(motion)
    _ = result.shapes
    for kind, pick, unit, look in edits:
        motion = _edit(motion, kind, pick, unit)
        result = emphasize_after(motion, result)
        if look:  # not every result's shapes are looked at
            assert_same_shapes(result.shapes, emphasize(motion).shapes)
    assert_same_shapes(result.shapes, emphasize(motion).shapes)


def _spy_kept_work(monkeypatch: pytest.MonkeyPatch) -> list[bool]:
    """Per call of the kept-work path (shape_work_after), whether it applied."""
    taken: list[bool] = []
    real = work_module.shape_work_after

    def spy(*args: Any) -> Any:
        done = real(*args)
        taken.append(done is not None)
        return done

    monkeypatch.setattr(work_module, "shape_work_after", spy)
    return taken

def test_a_drag_step_recomputes_from_the_kept_work(monkeypatch: pytest.MonkeyPatch) -> None:
    motion = _motion(3, "pchip")
    result = emphasize(motion)
    _ = result.shapes
    taken = _spy_kept_work(monkeypatch)
    channel = motion.rotations[("shin", "y")]
    i = len(channel) // 2
    for step in range(4):
        values = channel.values.copy()
        values[i] += 3.0 * (step + 1)
        motion = motion.with_channel("shin", "y", Channel.make(channel.times, values))
        result = emphasize_after(motion, result)
        assert_same_shapes(result.shapes, emphasize(motion).shapes)
    # The first step builds the work (the previous result kept none); the others use it.
    assert taken == [True] * 3
    assert result.work.kept_shape_work() == {"shin"}
    # A key time moved: computed afresh (another union of key times), equal all the same.
    motion = motion.with_channel("shin", "y", channel.with_key(i, float(channel.times[i]) + 0.25,
                                                               float(channel.values[i])))
    result = emphasize_after(motion, result)
    assert_same_shapes(result.shapes, emphasize(motion).shapes)
    assert taken == [True] * 3 + [False]


def test_many_changed_keys_are_computed_afresh_and_equal(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every key of a channel moved in value (G on a whole channel): beyond SCALAR_QUERIES key
    times the kept work is declined (the vectorised path is quicker); the shapes are the same."""
    from engine.method import shape_emphasis

    monkeypatch.setattr(shape_emphasis, "SCALAR_QUERIES", 4)
    motion = _motion(3, "pchip")
    result = emphasize(motion)
    _ = result.shapes
    taken = _spy_kept_work(monkeypatch)
    channel = motion.rotations[("shin", "y")]
    values = channel.values.copy()
    values[len(values) // 2] += 1.0  # one key: the work is built (and kept) by this step
    one = motion.with_channel("shin", "y", Channel.make(channel.times, values))
    result = emphasize_after(one, result)
    _ = result.shapes
    moved = one.with_channel("shin", "y", Channel.make(channel.times, values + 2.0))
    after = emphasize_after(moved, result)
    assert_same_shapes(after.shapes, emphasize(moved).shapes)
    assert taken and taken[-1] is False


def test_an_edit_all_along_a_channel_is_redone_whole(monkeypatch: pytest.MonkeyPatch) -> None:
    """A tween of every other key changes the angles at most key times: the kept work is not
    used (Python floats key by key would cost more than one packed evaluation); equal all the same."""
    from engine.method.shape_emphasis import SCALAR_QUERIES

    motion = _motion(5, "pchip")
    times = np.arange(0.0, 3.0 * (SCALAR_QUERIES + 10), 3.0)
    values = 20.0 * np.sin(times / 17.0)
    motion = motion.with_channel("shin", "y", Channel.make(times, values))
    result = emphasize(motion)
    _ = result.shapes
    taken = _spy_kept_work(monkeypatch)
    for step in range(2):
        changed = values.copy()
        changed[1::2] += 2.0 * (step + 1)
        motion = motion.with_channel("shin", "y", Channel.make(times, changed))
        result = emphasize_after(motion, result)
        assert_same_shapes(result.shapes, emphasize(motion).shapes)
    assert taken[-1] is False


def _keyed_together(seed: int, interpolant: str) -> Motion:
    """:func:`_motion` with every object's axes keyed at the same times (a capture's keys, the
    studio's "poses"): a dragged key's angles at the object's key times are its key values
    where the keys near it are tame, evaluated otherwise (zeros, huge slopes)."""
    motion = _motion(seed, interpolant)
    rng = np.random.default_rng(seed + 1)
    rotations = {}
    for name in motion.skeleton.names:
        times = np.unique(rng.choice(np.arange(0.0, 120.0), size=int(rng.integers(3, 30)), replace=False))
        for axis in AXES:
            if (name, axis) in motion.rotations:
                values = rng.choice([-30.0, -5.0, 0.0, 12.0, 40.0, 1e-3, 170.0, 1e103], size=times.size)
                noise = rng.normal(size=times.size) * (values != 0.0)
                rotations[(name, axis)] = Channel.make(times, values + noise)
    return Motion(motion.skeleton, rotations, motion.fps, motion.settings, translations=motion.translations,
                  interpolant=motion.interpolant, capture=motion.capture)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**16), st.sampled_from(["pchip", "linear"]),
       st.lists(st.tuples(st.integers(0, 100_000), st.integers(0, 1000).map(lambda i: i / 1000.0)),
                min_size=1, max_size=10))
def test_drags_on_channels_keyed_together_equal_a_fresh_emphasize_bit_for_bit(
        seed: int, interpolant: str, edits: list[Any]) -> None:
    """The kept work's shortcut (a channel keyed at all its object's key times takes its key
    values there, :func:`engine.model.curves.own_key_values_exact`) gives the fresh shapes."""
    motion = _keyed_together(seed, interpolant)
    result = emphasize(motion)
    _ = result.shapes
    for pick, unit in edits:
        motion = _edit(motion, "value", pick, unit)
        result = emphasize_after(motion, result)
        assert_same_shapes(result.shapes, emphasize(motion).shapes)


def test_a_drag_on_channels_keyed_together_reads_key_values(monkeypatch: pytest.MonkeyPatch) -> None:
    """The shortcut is taken (no scalar evaluation) and stale angles would show: a drag step
    after another gives the fresh shapes, the kept work's angles being the new key values."""
    from engine.method import shape_emphasis

    motion = _keyed_together(7, "pchip")
    result = emphasize(motion)
    _ = result.shapes
    evaluated: list[int] = []
    real = shape_emphasis.scalar_values_at
    monkeypatch.setattr(shape_emphasis, "scalar_values_at",
                        lambda *a: evaluated.append(1) or real(*a))  # type: ignore[func-returns-value]
    channel = motion.rotations[("shin", "y")]
    values = 10.0 + 3.0 * np.arange(len(channel)) % 7.0  # tame: the shortcut applies
    motion = motion.with_channel("shin", "y", Channel.make(channel.times, values))
    result = emphasize_after(motion, result)
    _ = result.shapes
    i = len(values) // 2
    for step in range(3):
        values = values.copy()
        values[i] = 25.0 + 7.0 * step
        motion = motion.with_channel("shin", "y", Channel.make(channel.times, values))
        result = emphasize_after(motion, result)
        assert_same_shapes(result.shapes, emphasize(motion).shapes)
    assert result.work.kept_shape_work() == {"shin"}
    kept = result.work._known_work["shin"]
    assert np.array_equal(kept.theta[:, 1], values)
    assert not evaluated
