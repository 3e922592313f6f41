"""Bézier keys in the motion file (version 5, docs/file-format.md): written and read back,
older versions refuse them, bad handles name their place."""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import pytest

from engine.formats.motion_json import (
    BEZIER_FORMAT_VERSION,
    MotionFileError,
    motion_from_document,
    motion_to_document,
)
from engine.model.bezier import ALIGNED, AUTO, FREE, VECTOR, handle_rows
from engine.model.curves import BEZIER, LINEAR, Channel
from engine.model.motion import Motion
from engine.model.skeleton import Segment, Skeleton, SkeletonObject

TIMES = [0.0, 10.0, 20.0, 30.0]
VALUES = [0.0, 12.0, 40.0, 35.0]


def _motion() -> Motion:
    left = [(-3.0, 0.0), (7.5, 9.0), (17.0, 41.0), (27.0, 35.0)]
    right = [(3.0, 0.0), (13.0, 16.0), (22.0, 38.0), (33.0, 35.0)]
    types = [(0, AUTO), (FREE, ALIGNED), (ALIGNED, FREE), (VECTOR, 0)]
    lt, rt = zip(*types, strict=True)
    rows = handle_rows(left, right, lt, rt, TIMES, VALUES)
    channel = Channel.make(TIMES, VALUES, [BEZIER, BEZIER, LINEAR, 0], rows)
    sk = Skeleton.build([SkeletonObject("arm", None, (0.0, 0.0, 0.0), Segment(0.5))])
    return Motion(sk, {("arm", "x"): channel, ("arm", "y"): Channel.make(TIMES, VALUES)})


def test_bezier_keys_round_trip_in_version_5() -> None:
    motion = _motion()
    doc = motion_to_document(motion)
    assert doc["version"] == BEZIER_FORMAT_VERSION == 5
    keys = doc["objects"][0]["keys"]
    assert keys["x"][1] == [10.0, 12.0, "bezier", {"left": [7.5, 9.0], "right": [13.0, 16.0],
                                                   "left_type": "free", "right_type": "aligned"}]
    assert keys["x"][3][2]["left_type"] == "vector" and len(keys["x"][3]) == 3  # inherits: no name
    assert all(len(k) == 2 for k in keys["y"])  # a channel without Bézier keys is written as before
    back = motion_from_document(doc)
    ours, theirs = motion.rotations[("arm", "x")], back.rotations[("arm", "x")]
    np.testing.assert_array_equal(theirs.modes, ours.modes)
    np.testing.assert_allclose(theirs.handle_rows(), ours.handle_rows(), rtol=0, atol=1e-12)
    q = np.linspace(-1.0, 31.0, 129)
    np.testing.assert_allclose(theirs.evaluate(q), ours.evaluate(q), rtol=0, atol=1e-12)
    assert motion_to_document(back) == doc


def test_files_without_bezier_keys_keep_their_versions() -> None:
    plain = _motion().with_channel("arm", "x", Channel.make(TIMES, VALUES, [0, LINEAR, 0, 0]))
    assert motion_to_document(plain)["version"] == 3


def _broken(change: Any) -> Any:
    doc = copy.deepcopy(motion_to_document(_motion()))
    change(doc["objects"][0]["keys"]["x"])
    return doc


@pytest.mark.parametrize(("change", "place", "problem"), [
    (lambda k: k[1][3].update(left=[11.0, 9.0]), r"keys\.x\[1\]\[3\]\.left\[0\]",
     "the left handle at frame 11 is after its key at frame 10; a handle stays on its own side"),
    (lambda k: k[1][3].update(right=[9.0, 9.0]), r"keys\.x\[1\]\[3\]\.right\[0\]", "is before its key"),
    (lambda k: k[1][3].update(right_type="smooth"), r"keys\.x\[1\]\[3\]\.right_type",
     "expected one of auto_clamped, auto, vector, aligned, free, found 'smooth'"),
    (lambda k: k[1][3].update(left=[7.5]), r"keys\.x\[1\]\[3\]\.left", "expected a \\[time, value\\] point"),
    (lambda k: k[1][3].update(left=[7.5, float("nan")]), r"keys\.x\[1\]\[3\]\.left\[1\]", "finite"),
    (lambda k: k[1][3].update(tension=1), r"keys\.x\[1\]\[3\]\.tension", "unknown field 'tension'"),
    (lambda k: k[1].__setitem__(3, [1, 2]), r"keys\.x\[1\]", "expected a \\[time, value\\] pair"),
])
def test_bad_handles_name_their_place(change: Any, place: str, problem: str) -> None:
    with pytest.raises(MotionFileError, match=place + ": .*" + problem):
        motion_from_document(_broken(change), "arm.json")


def test_older_versions_refuse_bezier_keys_and_handles() -> None:
    doc = motion_to_document(_motion())
    doc["version"] = 4
    with pytest.raises(MotionFileError, match=r"keys\.x\[0\]\[3\]: a key's handles need version 5; "
                                              "the file is version 4"):
        motion_from_document(doc)
    doc = _broken(lambda k: [key.pop() for key in k])
    doc["version"] = 4
    with pytest.raises(MotionFileError, match=r"keys\.x\[0\]\[2\]: a Bézier key needs version 5"):
        motion_from_document(doc)
