"""A rate change (every channel re-emphasised) splices the sample plan too (issue 10): the
emphasised rotations go in whole, and the one-frame sample after it equals a fresh full
emphasize + sample bit for bit, capture layer and planting included, at whole, fractional,
0.0 and -0.0 frames, with key edits and further rate changes in between."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import engine.incremental.work as work_module
from engine.formats.bvh import load_bvh
from engine.method.emphasis import EmphasisResult, emphasize, emphasize_after, sample
from engine.method.sampling import plan_sampling
from engine.model.motion import Motion
from tests.engine.method.test_emphasis_incremental import FIELDS, random_motion, user_edit
from tests.engine.method.test_sample_plan_splice import assert_same_plan, captured_motion, fresh_plan

_FRAMES = (3.0, 0.0, -0.0, 7.25, 30.5, 100.0, -4.5)


def _assert_same_sample(result: EmphasisResult, motion: Motion, frame: float) -> None:
    got, want = sample(result, [frame]), sample(emphasize(motion), [frame])
    for name in ("original", "emphasised", "size", "translation"):
        assert getattr(got, name).tobytes() == getattr(want, name).tobytes(), (name, frame)


_STEPS = st.tuples(
    st.sampled_from(["global", "global", "global", "override", "move", "value", "mode"]),
    st.integers(0, 10_000), st.integers(0, 1000).map(lambda i: i / 1000.0), st.sampled_from(FIELDS),
    st.lists(st.sampled_from(_FRAMES), max_size=3))


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**16), st.lists(_STEPS, min_size=1, max_size=10), st.booleans())
def test_one_frame_after_rate_changes_equals_a_fresh_sample(seed: int, steps: list[Any],
                                                            captured: bool) -> None:
    motion = random_motion(seed)
    if captured:
        motion = captured_motion(motion)
    result = emphasize(motion)
    for frame in _FRAMES[:3]:
        sample(result, [frame])
    for kind, pick, unit, field, frames in steps:
        motion = user_edit(motion, kind, pick, unit, field)
        result = emphasize_after(motion, result)
        for frame in frames:  # some results are not sampled: the next splices from further back
            _assert_same_sample(result, motion, frame)
    assert_same_plan(result.sample_plan(), fresh_plan(result))


@pytest.mark.parametrize("field", ["a_rate", "t_rate", "shape_rate"])
def test_rate_steps_on_the_capture_splice_their_plans(cmu_bvh: Path, field: str,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    motion = load_bvh(cmu_bvh, "every:8")
    motion = motion.with_settings(motion.settings.updated(shape_rate=0.01))
    if field == "t_rate":
        for name in motion.skeleton.names[1:4]:
            motion = motion.with_override(name, motion.settings.updated(t_rate=0.3, a_rate=0.7))
    assert motion.plant_intervals()
    result = emphasize(motion)
    frames = [990.0, 990.5, 0.0, -0.0]
    for frame in frames:
        sample(result, [frame])
    built: list[int] = []
    monkeypatch.setattr(work_module, "plan_sampling", lambda r: (built.append(1), plan_sampling(r))[1])
    top = 0.02 if field == "shape_rate" else 1.0
    for step in range(5):
        edited = motion.with_settings(motion.settings.updated(**{field: top * (0.2 + 0.15 * step)}))
        result = emphasize_after(edited, result)
        if step == 2:
            continue  # an unsampled step
        before = len(built)
        _ = result.sample_plan()
        assert len(built) == before  # spliced, not rebuilt
        for frame in frames:
            _assert_same_sample(result, edited, frame)
    assert_same_plan(result.sample_plan(), fresh_plan(result))
