"""Decimate's and clean's removal errors from each removal's six kept neighbours alone
(engine.edits.local_removal, through FilterPlan) against the per-channel rules of
``reference_filters`` (whole trial curves evaluated on the whole grid), bit for bit, on seeded
random channels: short ones (every end case: one, two and three keys left, a clean removing a
last key), fractional key times (channels on different sample grids), per-key linear and
constant intervals, the linear interpolant, partial selections and a plan stepped through
tolerances."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from engine.edits import filters
from engine.edits.selection import KeyRef
from engine.model.curves import Channel
from engine.model.motion import Motion
from tests.engine.edits import reference_filters
from tests.engine.edits.test_planned_rules import same

CASES = 40


def random_motion(motion: Motion, rng: np.random.Generator) -> Motion:
    """The conftest motion's three channels replaced by random ones (1 to 40 keys)."""
    out = motion
    for obj, axis in (("waist", "x"), ("arm", "x"), ("arm", "z")):
        n = int(rng.choice([1, 2, 3, 4, 5, 7, int(rng.integers(8, 41))]))
        steps = rng.choice([1.0, 2.0, 3.0, 8.0], size=n) if rng.random() < 0.6 else rng.uniform(0.3, 6.0, n)
        times = np.cumsum(steps) + float(rng.integers(0, 5))
        scale = float(rng.choice([0.3, 1.0, 5.0]))
        values = np.cumsum(rng.normal(0.0, scale, n))
        if n > 6 and rng.random() < 0.5:
            values[2:5] = values[2]  # a flat run (clean's case)
        codes = None
        if rng.random() < 0.4:
            codes = rng.choice(np.array([0, 1, 2, 3], dtype=np.int8), size=n, p=[0.6, 0.2, 0.1, 0.1])
        out = out.with_channel(obj, axis, Channel.make(times, values, codes))
    if rng.random() < 0.25:
        out = replace(out, interpolant="linear")
    return out


def random_selection(motion: Motion, rng: np.random.Generator) -> frozenset[KeyRef]:
    every = [(k, i) for k, c in motion.rotations.items() for i in range(len(c))]
    if rng.random() < 0.5:
        return frozenset(every)
    chosen = frozenset(ref for ref in every if rng.random() < 0.7)
    return chosen or frozenset(every[:1])


@pytest.mark.parametrize("seed", range(CASES))
def test_random_channels_equal_the_reference(motion: Motion, seed: int) -> None:
    rng = np.random.default_rng(1000 + seed)
    hand = random_motion(motion, rng)
    selected = random_selection(hand, rng)
    plan = filters.FilterPlan(hand, selected)
    for tolerance in (0.0, *np.round(rng.uniform(0.05, 4.0, 4), 3)):
        same(plan.decimate(tolerance), reference_filters.decimate_keys(hand, selected, tolerance))
        same(plan.clean(tolerance), reference_filters.clean_keys(hand, selected, tolerance))
    packed = plan._packed
    assert packed is not None and packed.local.all()  # the local path ran


def test_the_end_cases_were_met(motion: Motion) -> None:
    # The random cases above reach channels reduced to one and two keys and clean's removal
    # of a channel's last key (so those rules are compared, not only the interior one).
    seen = {"one": False, "two": False, "last": False}
    for seed in range(CASES):
        rng = np.random.default_rng(1000 + seed)
        hand = random_motion(motion, rng)
        selected = random_selection(hand, rng)
        for tolerance in (0.0, *np.round(rng.uniform(0.05, 4.0, 4), 3)):
            result = filters.FilterPlan(hand, selected).clean(tolerance)
            for key, channel in result.motion.rotations.items():
                before = hand.rotations[key]
                seen["one"] |= len(channel) == 1 < len(before)
                seen["two"] |= len(channel) == 2 < len(before)
                seen["last"] |= len(channel) < len(before) and channel.times[-1] != before.times[-1]
    assert all(seen.values()), seen
