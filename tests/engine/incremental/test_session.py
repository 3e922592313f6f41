"""EditSession: one edited motion's incremental emphasis, equal to a fresh computation."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from engine.incremental.change import edit_change
from engine.incremental.session import EditSession
from engine.method.emphasis import emphasize, sample
from tests.engine.method.test_emphasis_incremental import (
    EDITS,
    PROPERTY,
    assert_same_result,
    random_motion,
    step_history,
)


@PROPERTY
@given(st.integers(0, 2**16), st.lists(EDITS, min_size=1, max_size=10), st.booleans())
def test_every_session_result_and_sample_equals_a_fresh_computation(seed: int, edits: list[Any],
                                                                     loop: bool) -> None:
    history = [random_motion(seed, loop)]
    at = 0
    session = EditSession()
    session.emphasize(history[0])
    for kind, pick, unit, field, look in edits:
        motion, at = step_history(history, at, kind, pick, unit, field)
        result = session.emphasize(motion)
        assert session.result is result and result.motion is motion
        if look:  # a one-frame sample through the session, as the viewport draws
            frame = [float(pick % 40) + unit]
            fresh = sample(emphasize(motion), frame)
            got = session.sample(frame)
            for name in ("original", "emphasised", "size", "translation"):
                np.testing.assert_array_equal(getattr(got, name), getattr(fresh, name), err_msg=name)
        assert_same_result(result, emphasize(motion))


def test_the_same_motion_gives_the_same_result_and_forget_drops_it() -> None:
    motion = random_motion(3)
    session = EditSession()
    with pytest.raises(ValueError, match="before any emphasize"):
        session.sample([1.0])
    first = session.emphasize(motion)
    assert session.emphasize(motion) is first
    session.forget()
    assert session.result is None
    assert session.emphasize(motion) is not first


@PROPERTY
@given(st.integers(0, 2**16), st.lists(EDITS, min_size=1, max_size=10), st.booleans())
def test_a_session_given_each_edits_change_equals_a_fresh_computation(seed: int, edits: list[Any],
                                                                     loop: bool) -> None:
    """The studio's path: the document computes each edit's MotionChange once (edit_change) and
    hands it to the session, which uses it instead of diffing the motions again."""
    history = [random_motion(seed, loop)]
    at = 0
    session = EditSession()
    session.emphasize(history[0])
    for kind, pick, unit, field, look in edits:
        before = history[at]
        motion, at = step_history(history, at, kind, pick, unit, field)
        change = edit_change(before, motion)
        result = session.emphasize(motion, change)
        assert result.motion is motion
        if change is not None and motion is not before:
            assert result.change is change  # the record given, not one computed again
        if look:
            frame = [float(pick % 40) + unit]
            fresh = sample(emphasize(motion), frame)
            got = session.sample(frame)
            for name in ("original", "emphasised", "size", "translation"):
                np.testing.assert_array_equal(getattr(got, name), getattr(fresh, name), err_msg=name)
        assert_same_result(result, emphasize(motion))


def test_a_change_of_another_edit_is_not_used() -> None:
    motion = random_motion(4)
    session = EditSession()
    session.emphasize(motion)
    channel = motion.rotations[("arm", "x")]
    one = motion.with_channel("arm", "x", channel.with_key(0, float(channel.times[0]), 20.0))
    two = one.with_channel("arm", "x", channel.with_key(0, float(channel.times[0]), 30.0))
    stale = edit_change(one, two)  # not of the session's motion
    result = session.emphasize(two, stale)
    assert result.change is not stale and result.change is not None and result.change.is_from(motion)
    assert_same_result(result, emphasize(two))


def test_a_result_is_frozen_data() -> None:
    result = EditSession().emphasize(random_motion(5))
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.motion = random_motion(6)  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.work = None  # type: ignore[misc, assignment]


def test_what_planting_remembers_is_kept_along_a_session_not_in_the_sampler() -> None:
    motion = random_motion(7)
    session = EditSession()
    first = session.emphasize(motion)
    channel = motion.rotations[("arm", "x")]
    edited = motion.with_channel("arm", "x", channel.with_key(0, float(channel.times[0]), 25.0))
    second = session.emphasize(edited)
    plants = first.sample_plan()[1].plants
    assert second.sample_plan()[1].plants is plants  # handed from one edit's result to the next
    assert emphasize(motion).sample_plan()[1].plants is not plants  # a one-off result keeps its own
