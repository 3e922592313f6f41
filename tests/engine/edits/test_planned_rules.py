"""The planned, flat-array curve tools (engine.edits.tween.plan_tween, engine.edits.filters.FilterPlan)
give the results of the per-channel rules they replaced (kept in ``reference_tween`` and
``reference_filters`` beside this file), bit for bit: on small hand cases and on real captures."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from engine.edits import filters
from engine.edits.keys import EditResult
from engine.edits.selection import KeyRef
from engine.edits.tween import TOOL_NAMES, plan_tween, tween_keys
from engine.model.curves import Channel
from engine.model.motion import Motion
from engine.model.site_controls import SiteControl
from tests.engine.edits import reference_filters, reference_tween

DATA = Path(__file__).resolve().parents[3].parent / "shared" / "data"


def same(a: EditResult, b: EditResult) -> None:
    """Two results equal bit for bit: every channel's arrays, the selection, the note, the count."""
    assert a.selection == b.selection
    assert a.note == b.note and a.count == b.count
    assert (a.motion is None) == (b.motion is None)
    assert a.motion.rotations.keys() == b.motion.rotations.keys()
    for key, channel in a.motion.rotations.items():
        other = b.motion.rotations[key]
        assert channel.times.tobytes() == other.times.tobytes(), key
        assert channel.values.tobytes() == other.values.tobytes(), key
        assert (channel.modes is None) == (other.modes is None), key
        assert channel.modes is None or np.array_equal(channel.modes, other.modes), key
        assert (channel.handles is None) == (other.handles is None), key
        assert channel.handles is None or channel.handles.tobytes() == other.handles.tobytes(), key
        assert channel.extrapolation == other.extrapolation, key
    assert dict(a.motion.site_controls) == dict(b.motion.site_controls)


def hand_motion(motion: Motion) -> Motion:
    """The conftest motion with a wavy, flat-run, mixed-mode, Bézier and extrapolated channel."""
    t = np.arange(0.0, 41.0, 2.0)
    wavy = 10.0 * np.sin(t / 5.0) + np.where(t > 20, 3.0, 0.0)
    wavy[5:9] = wavy[5]  # a flat run
    modes = np.zeros(t.size, dtype=np.int8)
    modes[3], modes[12], modes[16] = 2, 3, 4  # linear, constant, Bézier
    out = motion.with_channel("waist", "x", Channel.make(t, wavy, modes))
    out = out.with_channel("arm", "x", Channel.make(t[::2] + 0.5, np.cos(t[::2] / 4.0) * 30.0,
                                                    extrapolation=("linear", "cycle")))
    return out.with_channel("arm", "z", Channel.make([4, 16], [1, 2]))


def selections(motion: Motion) -> list[frozenset[KeyRef]]:
    every = frozenset((k, i) for k, c in motion.rotations.items() for i in range(len(c)))
    other = frozenset((k, i) for k, c in motion.rotations.items() for i in range(1, len(c) - 1, 2))
    first = next(iter(motion.rotations))
    one = frozenset((first, i) for i in range(len(motion.rotations[first])) if i % 3)
    return [every, other, one]


def check_all(motion: Motion, tween_amounts: tuple[float, ...], values: dict[str, tuple[float, ...]]) -> None:
    for selected in selections(motion):
        plan = plan_tween(motion, selected)
        for tool in TOOL_NAMES:
            for amount in tween_amounts:
                old = reference_tween.tween_keys(motion, selected, tool, amount)
                same(tween_keys(motion, selected, tool, amount), old)
                same(plan.apply(tool, amount), old)
        same(filters.euler_filter(motion, selected), reference_filters.euler_filter(motion, selected))
        fplan = filters.FilterPlan(motion, selected)
        rules = {"gaussian": (filters.smooth_gaussian, reference_filters.smooth_gaussian, fplan.gaussian),
                 "butterworth": (filters.smooth_butterworth, reference_filters.smooth_butterworth,
                                 fplan.butterworth),
                 "decimate": (filters.decimate_keys, reference_filters.decimate_keys, fplan.decimate),
                 "clean": (filters.clean_keys, reference_filters.clean_keys, fplan.clean)}
        for kind, (new, old, planned) in rules.items():
            for value in values[kind]:
                expected = old(motion, selected, value)
                same(new(motion, selected, value), expected)
                same(planned(value), expected)  # the same plan, value after value


HAND_VALUES = {"gaussian": (0.5, 2.0, 7.0), "butterworth": (1.0, 4.0, 11.0),
               "decimate": (0.0, 0.3, 2.0, 50.0), "clean": (0.0, 0.5, 3.0, 50.0)}


def test_hand_cases_equal_the_per_channel_rules(motion: Motion) -> None:
    check_all(hand_motion(motion), (-1.0, -0.35, 0.0, 0.6, 1.0), HAND_VALUES)


def test_channels_sampled_at_other_times_equal_the_per_channel_rules(motion: Motion) -> None:
    # Keys at whole frames beside keys at half frames: the shared grid holds samples one channel
    # does not have, which must not count for it.
    rng = np.random.default_rng(7)
    t = np.arange(0.0, 31.0)
    hand = motion.with_channel("waist", "x", Channel.make(t, np.cumsum(rng.normal(0.0, 2.0, t.size))))
    hand = hand.with_channel("arm", "x", Channel.make(t[::3] + 0.5, rng.normal(0.0, 5.0, t[::3].size)))
    check_all(hand, (0.3,), {"gaussian": (1.0,), "butterworth": (3.0,), "decimate": (0.1, 0.5, 1.0, 2.0, 4.0),
                             "clean": (0.5, 2.0, 5.0, 10.0)})
    # A short channel extrapolated linearly beside a long one: past its last key the grid's samples
    # are not its own (a cleaned last key tilts its line there).
    short = hand.with_channel("arm", "z", Channel.make([0, 2, 4, 6, 8, 10], [0, 1, 2, 3, 3.5, 3.9],
                                                       extrapolation=("constant", "linear")))
    check_all(short, (0.3,), {"gaussian": (1.0,), "butterworth": (3.0,), "decimate": (0.5,),
                              "clean": (0.5, 1.0, 2.0)})


def test_linear_interpolant_and_site_controls_equal_the_per_channel_rules(motion: Motion) -> None:
    hand = hand_motion(motion)
    hand = hand.with_site_controls("waist", (SiteControl("x", "anticipation", 10.0, scale=1.5),))
    check_all(hand, (-0.5, 0.7), HAND_VALUES)
    check_all(replace(hand, interpolant="linear"), (0.5,), HAND_VALUES)


@pytest.mark.parametrize("name", ["cmu-01_01.bvh", "pymo-walk.bvh", "xia-neutral-walk.bvh", "cesium-man.glb",
                                  "fox.glb"])
def test_real_captures_equal_the_per_channel_rules(name: str) -> None:
    from engine.formats.io import load_motion

    path = DATA / name
    if not path.is_file():
        pytest.skip(f"{path} is not there")
    motion = load_motion(path)
    # Nine channels of three objects with the most keys (the studio's three-object case).
    keys = sorted(motion.rotations, key=lambda k: -len(motion.rotations[k]))
    objects = list(dict.fromkeys(k[0] for k in keys))[:3]
    nine = [k for k in keys if k[0] in objects][:9]
    small = motion
    for key in list(motion.rotations):
        if key not in nine:
            small = small.with_channel(key[0], key[1], None)
    check_all(small, (-0.6, 0.25), {"gaussian": (2.0,), "butterworth": (min(6.0, small.fps / 2 - 1),),
                                    "decimate": (0.5, 2.0), "clean": (0.5, 3.0)})


def test_by_channel_groups_as_sorting_the_references_did() -> None:
    from engine.edits.selection import by_channel

    rng = np.random.default_rng(3)
    keys = [("arm", "z"), ("waist", "x"), ("arm", "x"), ("leg", "y")]
    refs = [(keys[int(rng.integers(4))], int(rng.integers(50))) for _ in range(300)]
    expected: dict[tuple[str, str], list[int]] = {}
    for key, index in sorted(refs):
        expected.setdefault(key, []).append(index)
    got = by_channel(refs)
    assert got == expected and list(got) == list(expected)  # the same lists, channels in the same order
    assert by_channel([(keys[0], np.int64(3)), (keys[0], 1)]) == {keys[0]: [1, 3]}


def test_a_removal_within_the_tolerance_at_its_own_frame_is_checked_over_its_window(motion: Motion) -> None:
    # Tolerances equal to the first batch's error at a removed key's own frame (every fourth key
    # gone): such a key must still be checked over its whole window, as the per-channel rule does
    # (with this seed key 4's window has a larger error than its own frame: 0.26 against 0.10).
    rng = np.random.default_rng(6)
    t = np.arange(0.0, 81.0, 4.0)
    channel = Channel.make(t, np.cumsum(rng.normal(0.0, 3.0, t.size)))
    hand = motion.with_channel("waist", "x", channel)
    selected = frozenset((("waist", "x"), i) for i in range(len(channel)))
    gone = list(range(4, len(channel) - 1, 4))
    trial = channel.without(gone)
    own = [abs(float(trial.evaluate(np.array([t[i]]))[0] - channel.values[i])) for i in gone]
    plan = filters.FilterPlan(hand, selected)
    for tolerance in own:
        expected = reference_filters.decimate_keys(hand, selected, tolerance)
        same(filters.decimate_keys(hand, selected, tolerance), expected)
        same(plan.decimate(tolerance), expected)
