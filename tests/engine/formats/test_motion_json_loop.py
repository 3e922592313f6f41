"""The motion file's ``loop`` field: additive, written only when set, older files do not loop."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from engine.errors import MotionFileError
from engine.formats.io import load_motion
from engine.formats.motion_json import load_motion_json, motion_to_document, save_motion_json
from tests.engine.formats.test_motion_json import BASE, write


def test_a_file_without_the_field_does_not_loop_and_one_with_it_round_trips(tmp_path: Path) -> None:
    motion = load_motion_json(write(tmp_path, BASE))
    assert not motion.loop
    assert "loop" not in motion_to_document(motion)  # a clip that plays once writes what it always did
    looped = motion.with_loop(True)
    save_motion_json(looped, tmp_path / "looped.json")
    doc = json.loads((tmp_path / "looped.json").read_text(encoding="utf-8"))
    assert doc["loop"] is True and doc["version"] == 4  # a version-3 reader would refuse the field
    again = load_motion_json(tmp_path / "looped.json")
    assert again.loop and again == looped and again != motion


def test_loop_false_reads_as_not_looping(tmp_path: Path) -> None:
    doc = copy.deepcopy(BASE)
    doc["loop"] = False
    assert not load_motion_json(write(tmp_path, doc)).loop


@pytest.mark.parametrize("value", [1, "yes", None, [True]])
def test_a_loop_that_is_not_true_or_false_is_one_clear_error(tmp_path: Path, value: object) -> None:
    doc = copy.deepcopy(BASE)
    doc["loop"] = value
    path = write(tmp_path, doc)
    with pytest.raises(MotionFileError) as info:
        load_motion_json(path)
    message = str(info.value)
    assert str(path) in message and "loop" in message and "true or false" in message


def test_the_loop_argument_overrides_a_motion_file(tmp_path: Path) -> None:
    doc = copy.deepcopy(BASE)
    doc["loop"] = True
    path = write(tmp_path, doc)
    assert load_motion(path).loop
    assert not load_motion(path, loop=False).loop
    assert load_motion(write(tmp_path, BASE, "plain.json"), loop=True).loop
