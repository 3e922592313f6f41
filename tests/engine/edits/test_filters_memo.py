"""Decimate's and clean's steps over one FilterPlan (the removal errors from each removal's
neighbours, engine.edits.local_removal; remembered per key and trial neighbourhood where
windows are long, engine.edits.filters._Packed._removable; the first batch's errors once per
plan; each result kept per filter and tolerance, engine.edits.filters._Packed.results): every
step equals the per-channel rule of ``reference_filters`` bit for bit, whatever the steps
before it."""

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

#: Up and down, repeated and new values: later steps meet neighbourhoods seen before
#: (remembered errors) and new ones (evaluated).
STEPS = (0.5, 2.0, 0.5, 1.0, 3.0, 1.0, 0.2, 2.0, 0.7, 6.0, 0.7)


def noisy(motion: Motion, modes: bool = False) -> Motion:
    """Three long channels of random-walk keys (whole frames; one at half frames), seeded."""
    rng = np.random.default_rng(11)
    t = np.arange(0.0, 161.0, 2.0)
    out = motion
    for (obj, axis), scale in ((("waist", "x"), 1.5), (("arm", "x"), 3.0), (("arm", "z"), 0.7)):
        v = np.cumsum(rng.normal(0.0, scale, t.size))
        v[20:26] = v[20]  # a flat run (clean's case)
        codes = None
        if modes:
            codes = np.zeros(t.size, dtype=np.int8)
            codes[5::9], codes[7::11] = 2, 3  # linear and constant intervals
        times = t + 0.5 if axis == "z" else t
        out = out.with_channel(obj, axis, Channel.make(times, v, codes))
    return out


def every_key(motion: Motion) -> frozenset[KeyRef]:
    return frozenset((k, i) for k, c in motion.rotations.items() for i in range(len(c)))


def stepped(motion: Motion, selected: frozenset[KeyRef],
            memo: bool | None = None) -> filters.FilterPlan:
    plan = filters.FilterPlan(motion, selected)
    if memo is not None:  # the removal-error memo forced on or off (else: by window length)
        plan._packed = filters._Packed(motion, plan.chosen)
        plan._packed._memo_on = memo
    rules = (("decimate", reference_filters.decimate_keys), ("clean", reference_filters.clean_keys))
    for kind, rule in rules:
        for tolerance in STEPS:
            same(getattr(plan, kind)(tolerance), rule(motion, selected, tolerance))
    return plan


@pytest.mark.parametrize("modes", [False, True])
def test_a_plan_stepped_through_tolerances_equals_the_reference_at_every_step(motion: Motion,
                                                                               modes: bool) -> None:
    hand = noisy(motion, modes)
    plan = stepped(hand, every_key(hand))
    packed = plan._packed
    assert packed is not None and packed.local.all()  # the linked, local path ran
    # One result per filter and tolerance: the repeated tolerances answered from them.
    assert len(packed.results) == 2 * len(set(STEPS))


def test_the_linear_interpolant_and_part_of_the_keys(motion: Motion) -> None:
    hand = replace(noisy(motion), interpolant="linear")
    stepped(hand, every_key(hand))
    some = frozenset((k, i) for k, i in every_key(hand) if i % 3 != 1)
    stepped(noisy(motion), some)


def test_a_kept_result_is_the_one_of_its_filter_and_tolerance(motion: Motion) -> None:
    # The stale-data check: a kept result is answered again (a wrong one shows), and only for
    # its own filter and tolerance.
    hand = noisy(motion)
    selected = every_key(hand)
    plan = filters.FilterPlan(hand, selected)
    expected = reference_filters.decimate_keys(hand, selected, 0.5)
    same(plan.decimate(0.5), expected)
    packed = plan._packed
    assert packed is not None
    same(plan.clean(0.5), reference_filters.clean_keys(hand, selected, 0.5))
    same(plan.decimate(0.7), reference_filters.decimate_keys(hand, selected, 0.7))
    stale = np.ones_like(packed.results[(False, 0.5)])
    stale.setflags(write=False)
    packed.results[(False, 0.5)] = stale
    assert plan.decimate(0.5).count == 0 != expected.count
    same(plan.clean(0.5), reference_filters.clean_keys(hand, selected, 0.5))


def test_the_kept_results_are_bounded(motion: Motion) -> None:
    hand = noisy(motion)
    selected = every_key(hand)
    plan = filters.FilterPlan(hand, selected)
    for i in range(filters.RESULTS_KEPT + 5):
        plan.clean(0.01 * i)
    packed = plan._packed
    assert packed is not None and len(packed.results) == filters.RESULTS_KEPT
    assert (True, 0.0) not in packed.results  # the oldest went first
    same(plan.clean(0.0), reference_filters.clean_keys(hand, selected, 0.0))


def test_the_first_batch_errors_are_the_plans_own(motion: Motion) -> None:
    # The stale-data check for the first batch's removal errors (evaluated once per plan, the
    # same at every tolerance and for both filters): wrong ones change what a step removes.
    hand = noisy(motion)
    selected = every_key(hand)
    plan = filters.FilterPlan(hand, selected)
    expected = reference_filters.clean_keys(hand, selected, 2.0)
    same(plan.decimate(0.5), reference_filters.decimate_keys(hand, selected, 0.5))
    packed = plan._packed
    assert packed is not None and packed.opening is not None
    opening = packed.opening
    same(plan.clean(2.0), expected)
    assert packed.opening is opening  # not evaluated again
    packed.results.clear()
    packed.opening = np.where(np.isnan(opening), np.nan, np.inf)
    assert plan.clean(2.0).count < expected.count


@pytest.mark.parametrize("modes", [False, True])
def test_the_removal_memo_stepped_through_tolerances_equals_the_reference(motion: Motion,
                                                                         modes: bool) -> None:
    hand = noisy(motion, modes)
    plan = stepped(hand, every_key(hand), memo=True)
    packed = plan._packed
    assert packed is not None
    # Keys were met in more than one neighbourhood (a memo keyed by the key alone would have
    # answered with another neighbourhood's error).
    assert int((packed._memo_low >= 0).sum(axis=1).max()) >= 2
    some = frozenset((k, i) for k, i in every_key(hand) if i % 3 != 1)
    stepped(hand, some, memo=True)


def test_the_memo_is_on_where_windows_are_long(motion: Motion) -> None:
    hand = noisy(motion)
    sparse = motion.with_channel("waist", "x", Channel.make(np.arange(0.0, 400.0, 20.0),
                                                            np.sin(np.arange(20.0)) * 10.0))
    for m, on in ((hand, False), (sparse, True)):
        plan = filters.FilterPlan(m, every_key(m))
        plan.decimate(0.5)
        assert plan._packed is not None and plan._packed._memo_on is on


def test_a_remembered_error_is_the_one_of_its_neighbourhood(motion: Motion) -> None:
    # The stale-data check: wrong remembered errors (every stored one 0, as if another
    # neighbourhood's had been kept) change what a later step removes.
    hand = noisy(motion)
    selected = every_key(hand)
    plan = stepped(hand, selected, memo=True)
    packed = plan._packed
    assert packed is not None
    expected = reference_filters.decimate_keys(hand, selected, 0.35)
    packed._memo_bound[...] = 0.0
    packed._memo_exact[...] = True
    assert plan.decimate(0.35).count != expected.count
