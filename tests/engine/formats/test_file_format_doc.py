"""docs/file-format.md: its complete example is a valid file that uses every field
(the test reads the example out of the markdown, so the page cannot rot)."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

from engine.formats import capture_json, motion_json
from engine.formats.motion_json import motion_from_document, motion_to_document
from engine.method.emphasis import emphasize

DOC = Path(__file__).resolve().parents[3] / "docs" / "file-format.md"


def examples() -> list[Any]:
    text = DOC.read_text(encoding="utf-8")
    blocks = re.findall(r"```json\n(.*?)```", text, flags=re.S)
    assert len(blocks) == 2, "docs/file-format.md must hold two json examples: a file and a capture section"
    return [json.loads(b) for b in blocks]


def example() -> Any:
    return examples()[0]


def with_capture() -> Any:
    """The complete example with the capture section example in it (version 2)."""
    doc, capture = examples()
    return {**doc, "version": max(doc["version"], 2), "capture": capture}


def test_the_example_loads_and_means_what_the_text_says() -> None:
    motion = motion_from_document(example(), "docs/file-format.md")
    assert motion.skeleton.names == ("waist", "chest")
    chest = motion.skeleton.object("chest")
    assert (chest.rotation_order, chest.check, chest.parent) == ("ZXY", -1, "waist")
    assert motion.translations[("waist", "y")].values.tolist() == [0.0, -0.05, 0.0]
    assert motion.settings_for("chest").a_rate == 0.8 and not motion.settings_for("chest").reaction
    assert motion.settings_for("chest").t_rate == 0.5
    assert motion.rotations[("chest", "x")].mode_codes().tolist() == [0, 2, 0]  # [12, 35.0, "linear"]
    z = motion.rotations[("chest", "z")]
    assert z.mode_codes().tolist() == [0, 4, 0, 0]  # [6, 0.0, "bezier", {...}]
    assert z.handle_points()[1, 2:].tolist() == [10.0, 0.0]  # its free right handle
    assert motion.rotations[("chest", "x")].extrapolation == (1, 3)  # linear, cycle_offset
    assert motion.translations[("waist", "y")].extrapolation == (0, 2)  # constant, cycle
    result = emphasize(motion)
    assert {s.kind for s in result.sites} == {"anticipation", "turn"}  # the reaction is switched off
    assert result.shapes["chest"].keys[1].check == -1


def test_the_capture_example_loads_as_the_text_says() -> None:
    motion = motion_from_document(with_capture(), "docs/file-format.md")
    capture = motion.capture
    assert capture is not None and capture.frames.tolist() == [0.0, 1.0, 2.0]
    assert capture.rotations[("chest", "x")].tolist() == [0.0, 2.5, 5.25]
    assert capture.translations[("waist", "y")].tolist() == [0.0, -0.01, -0.02]
    assert capture.baseline[("chest", "z")].values.tolist() == [0.0, 0.5]
    assert dict(capture.contacts) == {"waist": ((0.0, 1.0),)} and capture.calibration_frames == 0
    assert set(examples()[1]) == capture_json._CAPTURE_FIELDS


def test_the_example_uses_every_field_of_the_format() -> None:
    doc = with_capture()
    fields = set(doc)
    for obj in doc["objects"]:
        fields |= {f"objects.{k}" for k in obj}
        fields |= {f"segment.{k}" for k in obj.get("segment", {})}
        fields |= {f"settings.{k}" for k in obj.get("settings", {})}
    fields |= {f"settings.{k}" for k in doc["settings"]}
    expected = (set(motion_json._TOP_FIELDS) | {f"objects.{k}" for k in motion_json._OBJECT_FIELDS}
                | {f"segment.{k}" for k in motion_json._SEGMENT_FIELDS}
                | {f"settings.{k}" for k in motion_json._SETTINGS_FIELDS})
    assert fields == expected


def test_saving_the_example_writes_the_same_motion() -> None:
    motion = motion_from_document(example())
    assert motion_from_document(motion_to_document(motion)) == motion
