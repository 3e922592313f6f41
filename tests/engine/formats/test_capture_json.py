"""The motion file's ``capture`` section (version 2, binary arrays from version 4): a
capture-backed motion saved as JSON reads back with the same dense data bit for bit, older
files with arrays of numbers still read, the commands read it back equal, and a bad section
gets an error naming its place."""

from __future__ import annotations

import base64
import copy
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from app.cli.main import main
from engine.errors import MotionFileError
from engine.formats.capture_json import BINARY_CAPTURE_VERSION, binary_array, captures_equal
from engine.formats.io import load_motion
from engine.formats.motion_json import (
    load_motion_json,
    motion_from_document,
    motion_to_document,
    save_motion_json,
)
from engine.method.emphasis import emphasize, sample
from tests.app.capture_motion import captured_jump


def test_a_capture_round_trips_exactly(tmp_path: Path) -> None:
    motion = captured_jump()
    path = tmp_path / "jump.json"
    save_motion_json(motion, path)
    doc = json.loads(path.read_text(encoding="utf-8"))
    assert doc["version"] == BINARY_CAPTURE_VERSION == 4 and set(doc["capture"]) == {
        "frames", "calibration_frames", "rotations", "translations", "baseline", "contacts"}
    assert set(doc["capture"]["frames"]) == {"float64le"}  # binary, not a list of numbers
    again = load_motion_json(path)
    assert again == motion
    assert again.capture is not None and captures_equal(again.capture, motion.capture)
    frames = motion.baked_frames()
    a, b = sample(emphasize(motion), frames), sample(emphasize(again), frames)
    for part in ("original", "emphasised", "size", "translation"):
        assert np.array_equal(getattr(a, part), getattr(b, part)), part


def _listed(doc: dict[str, Any], version: int = 2) -> dict[str, Any]:
    """``doc`` as versions 2 and 3 wrote it: the capture's arrays as arrays of numbers."""
    out = copy.deepcopy(doc)
    out["version"] = version

    def plain(value: Any) -> Any:
        if isinstance(value, dict) and set(value) == {"float64le"}:
            return np.frombuffer(base64.b64decode(value["float64le"]), "<f8").tolist()
        if isinstance(value, dict):
            return {k: plain(v) for k, v in value.items()}
        return value

    out["capture"] = plain(out["capture"])
    return out


def test_an_older_file_with_arrays_of_numbers_reads_the_same(tmp_path: Path) -> None:
    motion = captured_jump()
    old = _listed(motion_to_document(motion))
    assert isinstance(old["capture"]["frames"], list)
    again = motion_from_document(old)
    assert again == motion and captures_equal(again.capture, motion.capture)
    assert captures_equal(motion_from_document(_listed(motion_to_document(motion), 4)).capture,
                          motion.capture)  # lists stay valid in version 4


def test_binary_arrays_keep_every_bit() -> None:
    values = np.array([0.0, -0.0, 1e-310, np.nextafter(1.0, 2.0), -123.456, 1e9])
    text = binary_array(values)["float64le"]
    back = np.frombuffer(base64.b64decode(text), "<f8")
    assert back.tobytes() == values.astype("<f8").tobytes()


def test_without_a_capture_the_file_stays_version_1(tmp_path: Path) -> None:
    motion = captured_jump()
    doc = motion_to_document(motion, capture=False)
    assert doc["version"] == 1 and "capture" not in doc
    assert motion_from_document(doc).capture is None


def test_captures_equal_sees_each_part() -> None:
    motion = captured_jump()
    cap = motion.capture
    assert cap is not None and captures_equal(cap, cap) and not captures_equal(cap, None)
    from dataclasses import replace

    key = next(iter(cap.rotations))
    changed = dict(cap.rotations)
    changed[key] = changed[key] + 1e-9
    assert not captures_equal(cap, replace(cap, rotations=changed))
    assert not captures_equal(cap, replace(cap, calibration_frames=1))
    assert not captures_equal(cap, replace(cap, contacts={}))
    assert not captures_equal(cap, replace(cap, baseline={}))


def test_the_cmu_capture_round_trips_and_the_commands_read_it_equal(
        cmu_bvh: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    motion = load_motion(cmu_bvh)
    saved = tmp_path / "cmu.json"
    save_motion_json(motion, saved)
    again = load_motion_json(saved)
    assert again == motion and captures_equal(again.capture, motion.capture)
    # emphasis keys and bake read the capture back: the same keys, the same baked frames.
    assert main(["keys", str(cmu_bvh), "--json"]) == 0
    keys_bvh = json.loads(capsys.readouterr().out)
    assert main(["keys", str(saved), "--json"]) == 0
    keys_json = json.loads(capsys.readouterr().out)
    assert keys_json == keys_bvh
    outs = []
    for source in (cmu_bvh, saved):
        out = tmp_path / f"bake-{source.suffix[1:]}.json"
        assert main(["bake", str(source), "-o", str(out)]) == 0
        outs.append(json.loads(out.read_text(encoding="utf-8")))
    capsys.readouterr()
    assert len(outs[0]["frames"]) == motion.capture.frames.size  # type: ignore[union-attr]
    outs[0].pop("name", None)
    outs[1].pop("name", None)
    assert outs[0] == outs[1]


def _doc() -> dict[str, Any]:
    return _listed(motion_to_document(captured_jump()))


def _bad(change: Any) -> str:
    doc = copy.deepcopy(_doc())
    change(doc)
    with pytest.raises(MotionFileError) as info:
        motion_from_document(doc, "jump.json")
    return str(info.value)


def _set(path: list[Any], value: Any) -> Any:
    def change(doc: dict[str, Any]) -> None:
        target = doc
        for step in path[:-1]:
            target = target[step]
        target[path[-1]] = value
    return change


C = "jump.json: capture."


@pytest.mark.parametrize(("change", "message"), [
    (_set(["version"], 1), C[:-1] + ": a capture section needs version 2; the file is version 1"),
    (_set(["capture", "colour"], 1), C + "colour: unknown field 'colour'"),
    (_set(["capture", "frames"], []), C + "frames: expected a non-empty array"),
    (_set(["capture", "frames", 3], 1.0), C + "frames[3]: frame 1 does not come after frame 2"),
    (_set(["capture", "frames", 0], "0"), C + "frames[0]: expected a number, found a string"),
    (_set(["capture", "rotations", "waist", "x", 5], float("nan")),
     C + "rotations.waist.x[5]: expected a finite number, found NaN"),
    (_set(["capture", "rotations", "waist", "x", 2], 2e9),
     C + "rotations.waist.x[2]: 2e+09 is too large"),
    (_set(["capture", "rotations", "waist", "x"], [0.0]),
     C + "rotations.waist.x: expected 45 numbers (one per capture frame), found 1"),
    (_set(["capture", "rotations", "waist", "w"], [0.0]), C + "rotations.waist.w: unknown field 'w'"),
    (_set(["capture", "rotations", "tail"], {}), C + "rotations.tail: unknown field 'tail'"),
    (_set(["capture", "translations", "waist", "x", 0], True),
     C + "translations.waist.x[0]: expected a number, found a boolean"),
    (_set(["capture", "calibration_frames"], 99),
     C + "calibration_frames: expected an integer from 0 to 45 (the frame count), found 99"),
    (_set(["capture", "calibration_frames"], 1.5),
     C + "calibration_frames: expected an integer, found a number"),
    (_set(["capture", "baseline", "waist", "x"], [[1, 0], [0, 0]]),
     C + "baseline.waist.x[1]: key time 0 comes before"),
    (_set(["capture", "contacts", "foot_l"], [[10, 2]]), C + "contacts.foot_l[0]: 'from' (10)"),
    (_set(["capture", "contacts", "foot_l"], [[1]]), C + "contacts.foot_l[0]: expected a [from, to]"),
    (_set(["capture", "contacts", "foot_l"], 3), C + "contacts.foot_l: expected an array"),
])
def test_a_bad_capture_section_names_its_place(change: Any, message: str) -> None:
    assert _bad(change).startswith(message)


def _binary_doc() -> dict[str, Any]:
    return motion_to_document(captured_jump())


def _bad_binary(change: Any) -> str:
    doc = _binary_doc()
    change(doc)
    with pytest.raises(MotionFileError) as info:
        motion_from_document(doc, "jump.json")
    return str(info.value)


def _text(path: list[Any], edit: Any) -> Any:
    def change(doc: dict[str, Any]) -> None:
        target = doc
        for step in path:
            target = target[step]
        target["float64le"] = edit(target["float64le"])
    return change


X = ["capture", "rotations", "waist", "x"]


@pytest.mark.parametrize(("change", "message"), [
    (_text(X, lambda t: base64.b64encode(base64.b64decode(t)[:-8]).decode()),
     C + "rotations.waist.x.float64le: holds 44 numbers, expected 45"),
    (_text(X, lambda t: t[:-3]), C + "rotations.waist.x.float64le: not base64"),
    (_text(X, lambda t: t[:12]), C + "rotations.waist.x.float64le: holds 9 bytes, not a whole number"),
    (_text(X, lambda t: "*" + t[1:]), C + "rotations.waist.x.float64le: not base64"),
    (_text(X, lambda t: 3), C + "rotations.waist.x.float64le: expected base64 text, found a number"),
    (_text(X, lambda t: base64.b64encode(np.full(45, np.nan).tobytes()).decode()),
     C + "rotations.waist.x[0]: nan is not a finite number"),
    (_text(["capture", "frames"], lambda t: base64.b64encode(np.zeros(45).tobytes()).decode()),
     C + "frames[1]: frame 0 does not come after frame 0"),
    (_set(X, {"float64le": "", "dtype": "f4"}), C + "rotations.waist.x: a binary array is"),
    (_set(["version"], 3), C + "frames: a binary array needs version 4; the file is version 3"),
])
def test_a_bad_binary_array_names_its_place(change: Any, message: str) -> None:
    assert _bad_binary(change).startswith(message)


def test_a_bad_capture_is_refused_before_the_file_is_used(tmp_path: Path) -> None:
    doc = _doc()
    del doc["capture"]["frames"]
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    with pytest.raises(MotionFileError, match=r"bad\.json: capture: missing required field 'frames'"):
        load_motion_json(path)
