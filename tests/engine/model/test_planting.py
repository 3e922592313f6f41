"""Planting records, their weights and their place in the motion file."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from engine.demos import load_demo
from engine.errors import MotionFileError, SettingsError
from engine.formats.motion_json import load_motion_json, motion_to_document, save_motion_json
from engine.model.planting import Hold, Planting, intervals_from_mask, plant_weights


def test_weights_are_one_inside_and_ease_out_over_the_blend() -> None:
    w = plant_weights([(10.0, 20.0)], [5.0, 7.5, 10.0, 15.0, 20.0, 22.5, 25.0, 40.0], blend=5.0)
    # smoothstep(0.5) = 0.5; the interval's own frames are fully planted.
    np.testing.assert_allclose(w, [0.0, 0.5, 1.0, 1.0, 1.0, 0.5, 0.0, 0.0])


def test_weights_take_the_nearest_of_several_intervals_and_none_gives_zero() -> None:
    w = plant_weights([(30.0, 31.0), (0.0, 2.0)], [3.0, 29.0], blend=2.0)
    np.testing.assert_allclose(w, [0.5, 0.5])
    assert plant_weights([], [1.0, 2.0], blend=2.0).tolist() == [0.0, 0.0]


def test_intervals_from_mask_are_inclusive_runs() -> None:
    frames = np.arange(10.0) + 100
    mask = np.array([1, 1, 0, 0, 1, 0, 1, 1, 1, 1], dtype=bool)
    assert intervals_from_mask(mask, frames) == ((100.0, 101.0), (104.0, 104.0), (106.0, 109.0))
    assert intervals_from_mask(np.zeros(3, bool), frames[:3]) == ()


def test_intervals_keep_switched_on_contacts_and_add_holds() -> None:
    contacts = {"LeftToe": ((1.0, 5.0),), "RightToe": ((2.0, 3.0),)}
    p = Planting(off=frozenset({"RightToe"}), holds=(Hold("Hand", 7, 9),))
    assert p.intervals(contacts) == {"LeftToe": ((1.0, 5.0),), "Hand": ((7.0, 9.0),)}
    assert p.with_limb("RightToe", True).intervals(contacts)["RightToe"] == ((2.0, 3.0),)
    assert p.with_enabled(False).intervals(contacts) == {}


@pytest.mark.parametrize("make", [
    lambda: Hold("", 0, 1), lambda: Hold("a", 2, 1), lambda: Hold("a", float("nan"), 1),
    lambda: Planting(enabled=1), lambda: Planting(blend_seconds=-1.0),  # type: ignore[arg-type]
])
def test_bad_records_raise(make: object) -> None:
    with pytest.raises(SettingsError):
        make()  # type: ignore[operator]


def test_planting_round_trips_through_the_motion_file(tmp_path: Path) -> None:
    motion = load_demo("punch")
    hand = motion.skeleton.names[-1]
    planted = motion.with_planting(Planting(False, frozenset({hand}), (Hold(hand, 2, 6),), 0.2))
    path = tmp_path / "p.json"
    save_motion_json(planted, path)
    again = load_motion_json(path)
    assert again.planting == planted.planting
    assert again == planted
    # The default is not written, so files without plants stay as they were.
    assert "planting" not in motion_to_document(motion)


@pytest.mark.parametrize(("planting", "place"), [
    ({"enabled": "yes"}, "planting.enabled"),
    ({"off": ["nobody"]}, "planting.off[0]"),
    ({"holds": [{"object": "nobody", "from": 0, "to": 1}]}, "planting.holds[0].object"),
    ({"holds": [{"from": 0, "to": 1}]}, "planting.holds[0]"),
    ({"holds": [{"object": "OBJ", "from": 3, "to": 1}]}, "planting.holds[0]"),
    ({"holds": [{"object": "ROOT", "from": 1, "to": 3}]}, "planting.holds[0].object"),  # no limb above it
    ({"blend_seconds": 99}, "planting"),
    ({"colour": 1}, "planting"),
])
def test_bad_planting_names_the_place(tmp_path: Path, planting: dict[str, object], place: str) -> None:
    motion = load_demo("punch")
    doc = motion_to_document(motion)
    names = motion.skeleton.names
    text = json.dumps(planting).replace("OBJ", names[-1]).replace("ROOT", names[0])
    doc["planting"] = json.loads(text)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    with pytest.raises(MotionFileError) as info:
        load_motion_json(path)
    assert f"{path}: {place}" in str(info.value) or f"{place}:" in str(info.value)


def test_a_hold_on_an_unknown_object_is_refused_by_the_motion() -> None:
    motion = load_demo("punch")
    with pytest.raises(KeyError):
        replace(motion, planting=Planting(holds=(Hold("nobody", 0, 1),)))


# -- blends per plant end (issue 19) -----------------------------------------------------------

from engine.model.planting import (  # noqa: E402
    BLEND_SPEED_FRACTION,
    MAX_BLEND_SECONDS,
    SMOOTHSTEP_SLOPE,
    blend_seconds_for,
)


def test_the_blend_grows_with_the_correction_between_the_minimum_and_the_maximum() -> None:
    corrections = np.array([0.0, 1.0, 5.0, 10.0, 20.0, 80.0, 400.0])
    seconds = blend_seconds_for(corrections, 300.0, 0.1)
    assert np.all(np.diff(seconds) >= 0.0)
    assert seconds[0] == 0.1 and seconds[-1] == MAX_BLEND_SECONDS
    free = (seconds > 0.1) & (seconds < MAX_BLEND_SECONDS)
    assert free.any()
    # Where neither bound holds, the added speed is exactly the stated fraction of the limb's.
    np.testing.assert_allclose(SMOOTHSTEP_SLOPE * corrections[free] / seconds[free],
                               BLEND_SPEED_FRACTION * 300.0)
    assert blend_seconds_for(10.0, 0.0, 0.1) == MAX_BLEND_SECONDS  # a limb that never moves
    assert blend_seconds_for(0.0, 300.0, 2.0) == 2.0  # the user's minimum wins


def test_per_end_blends_equal_one_blend_when_they_agree() -> None:
    spans = [(10.0, 20.0), (26.0, 30.0), (50.0, 55.0)]
    frames = np.linspace(0.0, 70.0, 701)
    np.testing.assert_array_equal(plant_weights(spans, frames, np.full((3, 2), 4.0)),
                                  plant_weights(spans, frames, 4.0))


def test_per_end_blends_ease_in_and_out_on_their_own_lengths() -> None:
    w = plant_weights([(10.0, 20.0)], np.array([3.0, 6.0, 9.0, 21.0, 22.0, 30.0]), np.array([[8.0, 2.0]]))
    assert 0.0 < w[0] < w[1] < w[2] < 1.0  # eight frames in
    assert 0.0 < w[3] < 1.0 and w[4] == 0.0 and w[5] == 0.0  # two frames out


def test_overlapping_blends_of_neighbours_take_the_larger_and_stay_continuous() -> None:
    spans = [(10.0, 20.0), (30.0, 40.0)]
    blends = np.array([[3.0, 12.0], [9.0, 3.0]])  # out of the first and into the second overlap
    frames = np.linspace(0.0, 50.0, 5001)
    w = plant_weights(spans, frames, blends)
    each = np.stack([plant_weights([s], frames, b.reshape(1, 2)) for s, b in zip(spans, blends, strict=True)])
    np.testing.assert_array_equal(w, each.max(axis=0))
    between = (frames > 20.0) & (frames < 30.0)
    assert w[between].min() > 0.0  # never drops to 0 between them
    assert np.abs(np.diff(w)).max() < 0.01  # no jump
