"""The channels' pre and post infinity in the motion file (version 6): written only when a
channel does not hold its end values, read back equal; older files read as constant; bad
fields are refused with their place."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from engine.demos import load_demo
from engine.errors import MotionFileError
from engine.formats.motion_json import (
    EXTRAPOLATION_FORMAT_VERSION,
    load_motion_json,
    motion_from_document,
    motion_to_document,
    save_motion_json,
)

WAIST = ("waist", "x")


def _cyclic():  # type: ignore[no-untyped-def]
    motion = load_demo("arch-and-spread")
    return motion.with_channel(*WAIST, motion.rotations[WAIST].with_extrapolation(("linear", "cycle_offset")))


def test_round_trip_and_version(tmp_path: Path) -> None:
    plain = load_demo("arch-and-spread")
    assert motion_to_document(plain)["version"] < EXTRAPOLATION_FORMAT_VERSION
    motion = _cyclic()
    doc = motion_to_document(motion)
    assert doc["version"] == EXTRAPOLATION_FORMAT_VERSION == 6
    waist = next(o for o in doc["objects"] if o["name"] == "waist")
    assert waist["extrapolation"] == {"x": ["linear", "cycle_offset"]}
    assert "translation_extrapolation" not in waist
    path = tmp_path / "cyclic.json"
    save_motion_json(motion, path)
    back = load_motion_json(path)
    assert back.rotations[WAIST].extrapolation == (1, 3)
    assert back.rotations == motion.rotations


def test_older_files_read_as_constant_and_may_not_carry_it() -> None:
    doc = motion_to_document(load_demo("arch-and-spread"))
    assert all(c.extrapolation == (0, 0) for c in motion_from_document(doc).rotations.values())
    bad = copy.deepcopy(motion_to_document(_cyclic()))
    bad["version"] = 5
    with pytest.raises(MotionFileError) as caught:
        motion_from_document(json.loads(json.dumps(bad)), "m.json")
    assert "extrapolation needs version 6" in str(caught.value)


@pytest.mark.parametrize(("value", "problem"), [
    ({"x": ["cycle"]}, "expected [pre, post]"),
    ({"x": ["cycle", "bounce"]}, "expected [pre, post]"),
    ({"w": ["cycle", "cycle"]}, "w"),
    ({"y": ["cycle", "cycle"]}, "no keys on this axis"),
])
def test_bad_extrapolation_names_its_place(value: object, problem: str) -> None:
    doc = motion_to_document(_cyclic())
    waist = next(o for o in doc["objects"] if o["name"] == "waist")
    waist["extrapolation"] = value
    with pytest.raises(MotionFileError) as caught:
        motion_from_document(doc, "m.json")
    assert problem in str(caught.value) and "extrapolation" in str(caught.value)
