"""The sample plan of a result made by emphasize_after is the previous plan with the changed
curves spliced in (issue 10): it equals a plan built afresh in every value, the capture
layer included (an edited channel leaving its baseline, and coming back to it), and a
result holds at most one earlier plan, never a chain of results."""

from __future__ import annotations

import gc
import weakref
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import engine.incremental.work as work_module
from engine.formats.bvh import load_bvh
from engine.method.emphasis import EmphasisResult, emphasize, emphasize_after, keys_near, sample
from engine.method.sampling import PlanMemo, Rows, SamplePlan, plan_sampling
from engine.model.curves import Channel, PackedCurves
from engine.model.motion import Capture, Motion
from tests.engine.method.test_emphasis_incremental import (
    EDITS,
    assert_same_result,
    random_motion,
    step_history,
    user_edit,
)


def _rows(rows: Rows) -> np.ndarray:
    return np.arange(rows.start, rows.stop) if isinstance(rows, slice) else np.asarray(rows)


def _same_curves(a: PackedCurves, b: PackedCurves) -> None:
    for x, y in ((a.times, b.times), (a.values, b.values), (a.offsets, b.offsets)):
        assert x.dtype == y.dtype
        np.testing.assert_array_equal(x, y)
    np.testing.assert_array_equal(a.mode_codes(), b.mode_codes())  # None reads as all 0


def fresh_plan(result: EmphasisResult) -> tuple[SamplePlan, PlanMemo]:
    """``result``'s sample plan built afresh, with an empty memo."""
    return plan_sampling(result), PlanMemo()


def assert_same_plan(got_plan: tuple[SamplePlan, PlanMemo], want_plan: tuple[SamplePlan, PlanMemo]) -> None:
    """Every value :func:`sample` reads of the two plans (with their memos) is the same."""
    (got, got_memo), (want, want_memo) = got_plan, want_plan
    assert got.n_objects == want.n_objects
    _same_curves(got_memo.curves(got), want_memo.curves(want))
    _same_curves(got_memo.baseline_curves(got), want_memo.baseline_curves(want))
    np.testing.assert_array_equal(got.rows, want.rows)
    np.testing.assert_array_equal(got.fill, want.fill)
    assert (got.sizes, got.baselines) == (want.sizes, want.baselines)
    assert len(got_memo.parts(got)) == len(want_memo.parts(want))
    for p, q in zip(got_memo.parts(got), want_memo.parts(want), strict=True):
        _same_curves(p.curves, q.curves)
        assert type(p.rows) is type(q.rows)
        np.testing.assert_array_equal(_rows(p.rows), _rows(q.rows))
        assert (p.region, p.fill, p.floor) == (q.region, q.fill, q.floor)
    assert (got.capture_frames is None) == (want.capture_frames is None)
    if got.capture_frames is not None:
        np.testing.assert_array_equal(got.capture_frames, want.capture_frames)
    assert len(got.capture_series) == len(want.capture_series)
    for x, y in zip(got.capture_series, want.capture_series, strict=True):
        np.testing.assert_array_equal(x, y)
    for mine, theirs in ((got.layer, want.layer), (got.edited, want.edited),
                         (got.capture_translation, want.capture_translation)):
        for x, y in zip(mine, theirs, strict=True):
            np.testing.assert_array_equal(_rows(x), _rows(y))
    assert got.sources.capture_edited == want.sources.capture_edited
    curves = got_memo.curves(got)
    for array in (curves.times, curves.values, curves.offsets):
        assert not array.flags.writeable


def captured_motion(motion: Motion) -> Motion:
    """``motion`` on a dense capture of its own rotations (plus a wobble), the keys its
    baseline: every channel starts on the layer, an edit moves it to "edited"."""
    assert motion.capture is not None
    frames = motion.capture.frames
    rotations = {key: channel.evaluate(frames, motion.interpolant) + 0.5 * np.sin(frames / (3.0 + i))
                 for i, (key, channel) in enumerate(motion.rotations.items())}
    capture = Capture(frames, rotations, dict(motion.capture.translations), dict(motion.rotations))
    return Motion(motion.skeleton, motion.rotations, motion.fps, motion.settings, motion.overrides,
                  motion.translations, motion.interpolant, capture, loop=motion.loop)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**16), st.lists(st.tuples(EDITS, st.booleans()), min_size=1, max_size=12),
       st.booleans())
def test_a_spliced_plan_equals_a_plan_built_afresh(seed: int, edits: list[Any], loop: bool) -> None:
    history = [captured_motion(random_motion(seed, loop))]
    at = 0
    result = emphasize(history[0])
    for frame in (3.0, 0.0, -0.0):
        sample(result, [frame])
    for (kind, pick, unit, field, look), sampled in edits:
        motion, at = step_history(history, at, kind, pick, unit, field)
        result = emphasize_after(motion, result)
        if look:
            _ = result.shapes
        if sampled:  # the viewport samples most results, not necessarily all
            # The frame sampled before: its values are the earlier plan's but for the changed curves.
            full = emphasize(motion)
            for frame in (3.0, 0.0, -0.0):  # -0.0: the zeros' signs are the packed evaluation's
                got, want = sample(result, [frame]), sample(full, [frame])
                for name in ("original", "emphasised", "size", "translation"):
                    x, y = getattr(got, name), getattr(want, name)
                    assert x.tobytes() == y.tobytes(), (name, frame)
            assert_same_plan(result.sample_plan(), fresh_plan(result))
            assert result.work.plan_base() is None  # dropped once the plan is built
            plan, memo = result.sample_plan()
            np.testing.assert_array_equal(memo.at(plan, np.array([3.0]), motion.interpolant),
                                          keys_near(memo.curves(plan), 3.0).evaluate(
                                              np.array([3.0]), motion.interpolant))
    assert_same_plan(result.sample_plan(), fresh_plan(result))
    assert_same_result(result, emphasize(result.motion))


def test_an_edited_channel_leaves_the_layer_and_comes_back() -> None:
    motion = captured_motion(random_motion(11))
    key = ("arm", "x")
    channel = motion.rotations[key]
    moved = motion.with_channel(*key, channel.with_key(1, float(channel.times[1]), 33.0))
    again = moved.with_channel(*key, moved.rotations[key].with_key(1, float(channel.times[1]), 34.0))
    back = again.with_channel(*key, channel)  # the baseline's own object
    copy = again.with_channel(*key, Channel.make(channel.times, channel.values))  # equal to it
    result = emphasize(motion)
    plans = [result.sample_plan()[0]]
    for edited in (moved, again, back, moved, copy):
        result = emphasize_after(edited, result)
        base = result.work.plan_base()
        assert base is not None
        plans.append(result.sample_plan()[0])
        assert plans[-1] is not base and plans[-1].rows is base.rows  # spliced, not rebuilt
        assert_same_plan(result.sample_plan(), fresh_plan(result))
        assert_same_result(result, emphasize(edited))
    row = 3 * motion.skeleton.index("arm")
    assert [int(p.baselines.stop - p.baselines.start) for p in plans] == [0, 1, 1, 0, 1, 0]
    assert row in _rows(plans[1].edited[0]) and row not in _rows(plans[1].layer[0])
    assert row in _rows(plans[3].layer[0])


def test_a_result_holds_one_earlier_plan_never_a_chain_of_results() -> None:
    motion = captured_motion(random_motion(12))
    key = ("shin", "z")
    first = emphasize(motion)
    plan = first.sample_plan()[0]
    gone = weakref.ref(first)
    result = first
    del first
    for step in range(30):  # a drag the viewport never samples
        channel = result.motion.rotations[key]
        result = emphasize_after(result.motion.with_channel(
            *key, Channel.make(channel.times, channel.values + 0.5 * (step % 3 + 1))), result)
        assert result.work.plan_base() is plan
    gc.collect()
    assert gone() is None  # the first result is not kept alive by the plan it made
    assert_same_plan(result.sample_plan(), fresh_plan(result))
    assert result.work.plan_base() is None


def test_a_translation_edit_or_another_capture_builds_the_plan_afresh(
        monkeypatch: pytest.MonkeyPatch) -> None:
    motion = captured_motion(random_motion(13))
    result = emphasize(motion)
    _ = result.sample_plan()
    translated = user_edit(motion, "translate", 0, 0.5, "t_rate")
    built: list[int] = []
    monkeypatch.setattr(work_module, "plan_sampling", lambda r: (built.append(1), plan_sampling(r))[1])
    after = emphasize_after(translated, result)
    assert_same_plan(after.sample_plan(), fresh_plan(after))
    assert built == [1]
    other = Motion(motion.skeleton, motion.rotations, motion.fps, motion.settings, motion.overrides,
                   motion.translations, motion.interpolant, captured_motion(motion).capture)
    again = emphasize_after(other, result)
    assert_same_plan(again.sample_plan(), fresh_plan(again))
    assert built == [1, 1]


def test_a_key_drag_on_the_capture_splices_its_plans(cmu_bvh: Path) -> None:
    motion = load_bvh(cmu_bvh, "every:8")
    motion = motion.with_settings(motion.settings.updated(shape_rate=0.01))
    key = next(k for k in motion.rotations if k[0] == "LeftArm")
    channel = motion.rotations[key]
    result = emphasize(motion)
    sample(result, [990.0])
    for step in range(4):
        values = channel.values.copy()
        values[40] += 1.0 + step
        edited = motion.with_channel(*key, Channel.make(channel.times, values, channel.modes))
        result = emphasize_after(edited, result)
        if step == 2:
            continue  # an unsampled step: the next plan splices from the one before
        got = sample(result, [990.0])
        assert_same_plan(result.sample_plan(), fresh_plan(result))
        want = sample(emphasize(edited), [990.0])
        for name in ("original", "emphasised", "size", "translation"):
            np.testing.assert_array_equal(getattr(got, name), getattr(want, name), err_msg=name)


def test_frames_sampled_while_a_channel_was_edited_read_after_it_comes_back() -> None:
    # An edit moves a channel off the capture layer (one more baseline curve) and its undo moves
    # it back: a frame inherited through the longer plan must not name its extra curve in the
    # shorter plan (an IndexError after a key drag's undo on cesium-man.glb).
    motion = captured_motion(random_motion(11))
    key = ("arm", "x")
    channel = motion.rotations[key]
    moved = motion.with_channel(*key, channel.with_key(1, float(channel.times[1]), 33.0))
    again = moved.with_channel(*key, moved.rotations[key].with_key(1, float(channel.times[1]), 34.0))
    result = emphasize(motion)
    sample(result, [3.0])  # known to the plan without the edit, then inherited along the steps
    for edited in (moved, again, motion, moved, motion):
        result = emphasize_after(edited, result)
        full = emphasize(edited)
        # A frame of every step's own; the inherited one only once the channel is back.
        for frame in (5.5, 3.0) if edited is motion else (5.5,):
            got, want = sample(result, [frame]), sample(full, [frame])
            for name in ("original", "emphasised", "size", "translation"):
                assert getattr(got, name).tobytes() == getattr(want, name).tobytes(), (name, frame)
        assert_same_plan(result.sample_plan(), fresh_plan(result))
