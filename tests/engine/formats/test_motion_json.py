"""The JSON motion format: round trips, and every kind of bad file gets an error that
names the file, the place in the document and the problem. Saving is atomic."""

from __future__ import annotations

import copy
import json
import os
import stat
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from engine.demos import demo_names, demo_path, load_demo
from engine.errors import MotionFileError
from engine.formats.bvh import FRAME_TIME_RANGE, load_bvh, save_bvh
from engine.formats.gltf import export_frames, write_glb
from engine.formats.io import load_motion
from engine.formats.motion_json import (
    FPS_RANGE,
    load_motion_json,
    motion_from_document,
    motion_to_document,
    save_motion_json,
    write_atomic,
)
from engine.method.emphasis import emphasize

BASE: dict[str, Any] = {
    "format": "emphasis-motion",
    "version": 1,
    "fps": 24,
    "settings": {"t_rate": 0.5, "a_rate": 0.5, "shape_rate": 0.02},
    "objects": [
        {"name": "waist", "parent": None, "segment": {"length": 0.2},
         "translation": {"y": [[0, 0.9], [10, 1.0]]}},
        {"name": "chest", "parent": "waist", "offset": [0, 0.2, 0], "segment": {"length": 0.3},
         "keys": {"x": [[0, 0], [8, -20], [16, 0]]}},
        {"name": "arm", "parent": "chest", "offset": [0.2, 0.3, 0], "rotation_order": "ZXY",
         "segment": {"length": 0.3, "bone_axis": [0, -1, 0]}, "check": -1,
         "settings": {"a_rate": 0.9, "effects": {"turn": False}}},
        {"name": "hand", "parent": "arm", "offset": [0, -0.3, 0],
         "keys": {"z": [[0, 0], [4, 10], [8, 10], [12, 0]]}},
    ],
}


def write(tmp_path: Path, doc: Any, name: str = "motion.json") -> Path:
    path = tmp_path / name
    path.write_text(doc if isinstance(doc, str) else json.dumps(doc), encoding="utf-8")
    return path


def mutated(change: Callable[[dict[str, Any]], None]) -> dict[str, Any]:
    doc = copy.deepcopy(BASE)
    change(doc)
    return doc


def test_base_document_loads_with_everything_in_it(tmp_path: Path) -> None:
    motion = load_motion(write(tmp_path, BASE))
    assert motion.skeleton.names == ("waist", "chest", "arm", "hand")
    assert motion.skeleton.object("arm").rotation_order == "ZXY" and motion.skeleton.object("arm").check == -1
    assert motion.rotations[("hand", "z")].times.tolist() == [0, 4, 8, 12]
    assert motion.translations[("waist", "y")].values.tolist() == [0.9, 1.0]
    assert motion.settings.shape_rate == 0.02
    assert motion.settings_for("arm").a_rate == 0.9 and not motion.settings_for("arm").turn
    assert motion.settings_for("arm").t_rate == 0.5  # overrides start from the global settings


@pytest.mark.parametrize("name", demo_names())
def test_every_demo_round_trips(name: str, tmp_path: Path) -> None:
    motion = load_demo(name)
    save_motion_json(motion, tmp_path / "copy.json")
    again = load_motion_json(tmp_path / "copy.json")
    assert again == motion
    assert motion_to_document(again) == motion_to_document(motion)
    assert json.loads(demo_path(name).read_text(encoding="utf-8")) == motion_to_document(motion)


BAD: list[tuple[str, Any, str, str]] = [
    # (what, document or text, place, problem)
    ("not JSON", '{"format": "emphasis-motion",\n "version": 1,,}', "line 2 column 15", "not valid JSON"),
    ("not an object", "[1, 2]", "document", "expected an object, found an array"),
    ("NaN", json.dumps(BASE).replace("-20", "NaN"), "objects[1].keys.x[1][1]",
     "expected a finite number, found NaN"),
    ("Infinity", json.dumps(BASE).replace("[16, 0]", "[Infinity, 0]"), "objects[1].keys.x[2][0]",
     "expected a finite number, found Infinity"),
    ("-Infinity", json.dumps(BASE).replace('"fps": 24', '"fps": -Infinity'), "fps",
     "expected a finite number, found -Infinity"),
    ("huge number", json.dumps(BASE).replace("0.9]", "1e999]"), "objects[0].translation.y[0][1]",
     "found Infinity"),
    ("angle that overflows", json.dumps(BASE).replace("-20", "-1e300"), "objects[1].keys.x[1][1]",
     "-1e+300 is too large (the limit is 1e+09 in magnitude)"),
    ("integer too large for a double", json.dumps(BASE).replace("-20", "-1" + "0" * 400),
     "objects[1].keys.x[1][1]", "a 401-digit integer is too large"),
    # Python refuses to convert integer literals past 4300 digits: the reader never tries.
    ("fps beyond Python's integer digits", json.dumps(BASE).replace('"fps": 24', '"fps": 1' + "0" * 5000),
     "fps", "a 5001-digit integer is too large (the limit is 1e+09 in magnitude)"),
    ("key beyond Python's integer digits", json.dumps(BASE).replace("-20", "-" + "9" * 4301),
     "objects[1].keys.x[1][1]", "a 4301-digit integer is too large"),
    ("version beyond Python's integer digits",
     json.dumps(BASE).replace('"version": 1', '"version": 1' + "0" * 4400),
     "version",
     "this program reads versions 1, 2, 3, 4, 5 and 6, the file's version is a 4401-digit integer"),
    ("check beyond Python's integer digits",
     json.dumps(mutated(lambda d: d["objects"][1].update(check=12345))).replace("12345", "1" * 4400),
     "objects[1].check", "expected 1, -1 or null, found a 4400-digit integer"),
    ("name beyond Python's integer digits",
     json.dumps(mutated(lambda d: d["objects"][1].update(name=12345))).replace("12345", "1" * 4400),
     "objects[1].name", "expected a non-empty string"),
    ("effect beyond Python's integer digits",
     json.dumps(mutated(lambda d: d["settings"].update(effects={"turn": 12345})))
     .replace("12345", "1" * 4400),
     "settings.effects.turn", "expected true or false, found a number"),
    ("duplicate key time", mutated(lambda d: d["objects"][3]["keys"].update(z=[[0, 0], [4, 1], [4, 2]])),
     "objects[3].keys.z[2]", "key time 4 repeats the previous key's time 4"),
    ("decreasing key time", mutated(lambda d: d["objects"][3]["keys"].update(z=[[0, 0], [4, 1], [2, 2]])),
     "objects[3].keys.z[2]", "key time 2 comes before the previous key's time 4"),
    ("unknown parent", mutated(lambda d: d["objects"][2].update(parent="torso")),
     "objects[2].parent", "unknown parent 'torso'"),
    ("cycle", mutated(lambda d: d["objects"][1].update(parent="hand")),
     "objects[1].parent", "cycle in the hierarchy: chest -> hand -> arm -> chest"),
    ("duplicate name", mutated(lambda d: d["objects"][3].update(name="chest")),
     "objects[3].name", "duplicate object name 'chest' (also objects[1])"),
    ("unknown top-level field", mutated(lambda d: d.update(speed=2)), "speed", "unknown field 'speed'"),
    ("unknown object field", mutated(lambda d: d["objects"][0].update(colour="red")),
     "objects[0].colour", "unknown field 'colour'"),
    ("unknown axis", mutated(lambda d: d["objects"][1]["keys"].update(w=[[0, 1]])),
     "objects[1].keys.w", "unknown field 'w'; allowed: x, y, z"),
    ("unknown segment field", mutated(lambda d: d["objects"][0]["segment"].update(height=1)),
     "objects[0].segment.height", "unknown field 'height'"),
    ("unknown effect", mutated(lambda d: d["settings"].update(effects={"wobble": True})),
     "settings.effects.wobble", "unknown field 'wobble'"),
    ("repeated field", '{"format": "emphasis-motion", "version": 1, "version": 1, "objects": []}',
     "version", "field 'version' appears more than once"),
    ("fps is a string", mutated(lambda d: d.update(fps="24")), "fps", "expected a number, found a string"),
    ("fps not positive", mutated(lambda d: d.update(fps=0)), "fps",
     "expected a frame rate from 1e-06 to 1e+06 frames per second, found 0"),
    ("fps negative", mutated(lambda d: d.update(fps=-24)), "fps", "found -24"),
    ("fps too small", mutated(lambda d: d.update(fps=1e-300)), "fps",
     "expected a frame rate from 1e-06 to 1e+06 frames per second, found 1e-300"),
    ("fps just too small", mutated(lambda d: d.update(fps=9.99e-7)), "fps", "found 9.99e-07"),
    ("fps too large", mutated(lambda d: d.update(fps=1.5e6)), "fps",
     "expected a frame rate from 1e-06 to 1e+06 frames per second, found 1.5e+06"),
    ("name is a number", mutated(lambda d: d["objects"][2].update(name=7)),
     "objects[2].name", "expected a non-empty string"),
    ("parent is a number", mutated(lambda d: d["objects"][2].update(parent=1)),
     "objects[2].parent", "expected a name or null, found a number"),
    ("keys not an array", mutated(lambda d: d["objects"][1]["keys"].update(x={"0": 1})),
     "objects[1].keys.x", "expected a non-empty array of [time, value] pairs"),
    ("empty key list", mutated(lambda d: d["objects"][1]["keys"].update(x=[])),
     "objects[1].keys.x", "expected a non-empty array"),
    ("pair of three", mutated(lambda d: d["objects"][1]["keys"].update(x=[[0, 1, 2]])),
     "objects[1].keys.x[0]", "expected a [time, value] pair"),
    ("angle is a string", mutated(lambda d: d["objects"][1]["keys"].update(x=[[0, "ten"]])),
     "objects[1].keys.x[0][1]", "expected a number, found a string"),
    ("angle is a boolean", mutated(lambda d: d["objects"][1]["keys"].update(x=[[0, True]])),
     "objects[1].keys.x[0][1]", "expected a number, found a boolean"),
    ("offset of two", mutated(lambda d: d["objects"][1].update(offset=[0, 1])),
     "objects[1].offset", "expected an array of 3 numbers, found an array of length 2"),
    ("negative length", mutated(lambda d: d["objects"][1]["segment"].update(length=-1)),
     "objects[1].segment.length", "expected >= 0"),
    ("zero bone axis", mutated(lambda d: d["objects"][1]["segment"].update(bone_axis=[0, 0, 0])),
     "objects[1].segment.bone_axis", "expected a non-zero direction"),
    ("bad rotation order", mutated(lambda d: d["objects"][1].update(rotation_order="XYX")),
     "objects[1].rotation_order", "expected one of XYZ, XZY, YXZ, YZX, ZXY, ZYX"),
    ("bad check", mutated(lambda d: d["objects"][1].update(check=2)), "objects[1].check",
     "expected 1, -1 or null, found 2"),
    ("check as float", mutated(lambda d: d["objects"][1].update(check=1.0)), "objects[1].check",
     "expected 1, -1 or null"),
    ("bad interpolant", mutated(lambda d: d.update(interpolant="cubic")), "interpolant",
     "expected one of pchip, linear"),
    ("t_rate out of range", mutated(lambda d: d["settings"].update(t_rate=1.5)), "settings",
     "t_rate must lie in [0, 1], got 1.5"),
    ("override out of range", mutated(lambda d: d["objects"][2]["settings"].update(a_rate=-0.1)),
     "objects[2].settings", "a_rate must lie in [0, 1], got -0.1"),
    ("negative shape rate", mutated(lambda d: d["settings"].update(shape_rate=-1)), "settings",
     "shape_rate must be >= 0"),
    ("effect not a boolean", mutated(lambda d: d["settings"].update(effects={"turn": 1})),
     "settings.effects.turn", "expected true or false, found a number"),
    ("bad version", mutated(lambda d: d.update(version=7)), "version",
     "this program reads versions 1, 2, 3, 4, 5 and 6, the file is version 7"),
    ("version as a string", mutated(lambda d: d.update(version="1")), "version",
     "expected an integer, found a string"),
    ("version as a boolean", mutated(lambda d: d.update(version=True)), "version",
     "expected an integer, found a boolean"),
    ("wrong format", mutated(lambda d: d.update(format="bvh")), "format", "expected 'emphasis-motion'"),
    ("missing objects", mutated(lambda d: d.pop("objects")), "document", "missing required field 'objects'"),
    ("empty objects", mutated(lambda d: d.update(objects=[])), "objects", "expected a non-empty array"),
    ("object not an object", mutated(lambda d: d["objects"].append(3)), "objects[4]",
     "expected an object, found a number"),
    ("description a number", mutated(lambda d: d.update(description=3)), "description",
     "expected a string, found a number"),
]


@pytest.mark.parametrize(("what", "doc", "place", "problem"), BAD, ids=[b[0] for b in BAD])
def test_bad_files_name_file_place_and_problem(tmp_path: Path, what: str, doc: Any, place: str,
                                               problem: str) -> None:
    path = write(tmp_path, doc)
    with pytest.raises(MotionFileError) as caught:
        load_motion(path)
    error = caught.value
    assert (error.path, error.place) == (str(path), place)
    assert problem in error.problem
    assert str(error).startswith(f"{path}: {place}: ")
    assert "\n" not in str(error)


def test_not_utf8_and_missing_and_unknown_type(tmp_path: Path) -> None:
    bad = tmp_path / "latin1.json"
    bad.write_bytes(b'{"name": "caf\xe9"}')
    with pytest.raises(MotionFileError, match=r"latin1.json: byte 13: not UTF-8 text"):
        load_motion(bad)
    with pytest.raises(MotionFileError, match=r"missing.json: cannot read the file"):
        load_motion(tmp_path / "missing.json")
    with pytest.raises(MotionFileError, match=r"x.txt: unknown file type '.txt'"):
        load_motion(tmp_path / "x.txt")
    with pytest.raises(MotionFileError, match=r"<document>: document: expected an object"):
        motion_from_document(None)


def test_a_failed_load_leaves_a_loaded_motion_untouched(tmp_path: Path) -> None:
    good = write(tmp_path, BASE, "good.json")
    motion = load_motion(good)
    before = motion_to_document(motion)
    good.write_text(json.dumps(BASE).replace("-20", "NaN"), encoding="utf-8")  # the same file, now bad
    with pytest.raises(MotionFileError):
        load_motion(good)
    assert motion_to_document(motion) == before
    assert motion == motion_from_document(BASE)


def test_atomic_write_leaves_no_file_when_the_writer_fails(tmp_path: Path) -> None:
    target = tmp_path / "out.json"

    def failing(tmp: Path) -> None:
        tmp.write_text("half", encoding="utf-8")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError, match="disk full"):
        write_atomic(target, failing)
    assert list(tmp_path.iterdir()) == []  # neither the target nor a temporary file
    target.write_text("old", encoding="utf-8")
    with pytest.raises(RuntimeError):
        write_atomic(target, failing)
    assert target.read_text(encoding="utf-8") == "old"  # an existing file is untouched
    assert list(tmp_path.iterdir()) == [target]


def test_atomic_write_replaces_and_gets_ordinary_permissions(tmp_path: Path) -> None:
    target = tmp_path / "out.json"
    target.write_text("old", encoding="utf-8")
    write_atomic(target, lambda tmp: tmp.write_text("new", encoding="utf-8"))
    assert target.read_text(encoding="utf-8") == "new"
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~umask
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]


def _new(tmp: Path) -> None:
    tmp.write_text("new", encoding="utf-8")


@pytest.mark.parametrize("umask", [0o022, 0o027, 0o077, 0o002, 0o000])
def test_a_new_file_gets_0666_less_the_umask(tmp_path: Path, umask: int) -> None:
    old = os.umask(umask)
    try:
        write_atomic(tmp_path / "new.json", _new)
        save_motion_json(motion_from_document(BASE), tmp_path / "saved.json")
    finally:
        os.umask(old)
    for name in ("new.json", "saved.json"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o666 & ~umask, name


@pytest.mark.parametrize("mode", [0o640, 0o600, 0o604, 0o755, 0o444])
def test_an_existing_file_keeps_its_permissions(tmp_path: Path, mode: int) -> None:
    target = tmp_path / "out.json"
    target.write_text("old", encoding="utf-8")
    target.chmod(mode)
    write_atomic(target, _new)
    assert target.read_text(encoding="utf-8") == "new"
    assert stat.S_IMODE(target.stat().st_mode) == mode
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]


def test_a_symbolic_link_is_written_through(tmp_path: Path) -> None:
    real_dir, link_dir = tmp_path / "real", tmp_path / "links"
    real_dir.mkdir()
    link_dir.mkdir()
    real = real_dir / "motion.json"
    real.write_text("old", encoding="utf-8")
    real.chmod(0o640)
    link = link_dir / "link.json"
    link.symlink_to(Path("..") / "real" / "motion.json")  # relative, as links often are
    chain = link_dir / "chain.json"
    chain.symlink_to(link)
    save_motion_json(motion_from_document(BASE), chain)
    assert chain.is_symlink() and link.is_symlink()
    assert os.readlink(link) == str(Path("..") / "real" / "motion.json")
    assert load_motion_json(real) == motion_from_document(BASE)
    assert stat.S_IMODE(real.stat().st_mode) == 0o640
    assert sorted(p.name for p in real_dir.iterdir()) == ["motion.json"]
    assert sorted(p.name for p in link_dir.iterdir()) == ["chain.json", "link.json"]

    def failing(tmp: Path) -> None:
        tmp.write_text("half", encoding="utf-8")
        raise RuntimeError("disk full")

    before = real.read_text(encoding="utf-8")
    with pytest.raises(RuntimeError):
        write_atomic(link, failing)
    assert real.read_text(encoding="utf-8") == before and link.is_symlink()
    assert sorted(p.name for p in real_dir.iterdir()) == ["motion.json"]


def test_a_dangling_link_gets_its_file_created(tmp_path: Path) -> None:
    link = tmp_path / "link.json"
    link.symlink_to(tmp_path / "later.json")
    write_atomic(link, _new)
    assert link.is_symlink() and (tmp_path / "later.json").read_text(encoding="utf-8") == "new"


def test_save_is_atomic_through_write_atomic(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "m.json"

    def broken_dumps(*args: object, **kwargs: object) -> str:
        raise KeyboardInterrupt

    motion = load_demo("punch")
    monkeypatch.setattr(Path, "write_text", lambda self, *a, **k: broken_dumps())
    with pytest.raises(KeyboardInterrupt):
        save_motion_json(motion, target)
    assert list(tmp_path.iterdir()) == []


def test_the_fps_range_is_the_bvh_frame_time_range_inverted() -> None:
    assert FPS_RANGE == (1.0 / FRAME_TIME_RANGE[1], 1.0 / FRAME_TIME_RANGE[0])


@pytest.mark.parametrize("fps", [1e-6, 0.5, 1e6])
def test_every_accepted_fps_bakes_to_bvh_that_reads_back(tmp_path: Path, fps: float) -> None:
    motion = load_motion(write(tmp_path, mutated(lambda d: d.update(fps=fps))))
    assert motion.fps == fps
    out = tmp_path / "out.bvh"
    save_bvh(motion, out, emphasised=True)
    assert load_bvh(out).fps == pytest.approx(fps, rel=1e-6)
    write_glb(emphasize(motion), export_frames(emphasize(motion)), tmp_path / "out.glb")


def test_a_huge_python_integer_in_a_document_is_reported_by_its_digits() -> None:
    doc = mutated(lambda d: d.update(fps=10 ** 6000))
    with pytest.raises(MotionFileError, match=r"^<document>: fps: a 6001-digit integer is too large"):
        motion_from_document(doc)


def test_errors_quote_at_most_40_characters_of_the_file(tmp_path: Path) -> None:
    long = "q" * 5000
    for change, place, problem in [
        (lambda d: d.update(format=long), "format", f"expected 'emphasis-motion', found {long[:40]!r}..."),
        (lambda d: d.update(format=[1] * 1000), "format",
         "found " + repr([1] * 1000)[:40] + "..."),
        (lambda d: d.update(interpolant=long), "interpolant", f"found {long[:40]!r}..."),
        (lambda d: d["objects"][2].update(parent=long), "objects[2].parent",
         f"unknown parent {long[:40]!r}..."),
    ]:
        with pytest.raises(MotionFileError) as caught:
            load_motion(write(tmp_path, mutated(change)))
        assert caught.value.place == place
        assert caught.value.problem.endswith(problem), caught.value.problem
        assert len(str(caught.value)) < 200


def test_a_byte_order_mark_is_allowed(tmp_path: Path) -> None:
    path = tmp_path / "bom.json"
    path.write_bytes(b"\xef\xbb\xbf" + json.dumps(BASE).encode("utf-8"))
    assert load_motion(path) == motion_from_document(BASE)
    path.write_bytes(b'\xef\xbb\xbf{"name": "caf\xe9"}')
    with pytest.raises(MotionFileError, match=r"bom.json: byte 16: not UTF-8 text"):  # bytes of the file
        load_motion(path)


def test_a_baked_output_is_named_as_such(tmp_path: Path) -> None:
    baked = {"format": "emphasis-bake", "version": 1, "fps": 24.0, "settings": {}, "frames": [0.0],
             "objects": {}}
    with pytest.raises(MotionFileError) as caught:
        load_motion(write(tmp_path, baked))
    assert caught.value.place == "format"
    assert caught.value.problem == ("this is a baked output ('emphasis-bake', written by emphasis bake), "
                                    "not a motion file: use the motion file it was baked from")
    # Any other format is named before its fields are checked.
    with pytest.raises(MotionFileError, match=r": format: expected 'emphasis-motion', found 'gltf'$"):
        load_motion(write(tmp_path, {"format": "gltf", "asset": {}}))


def test_bound_heading_is_written_only_when_off_and_older_files_read_it_on() -> None:
    motion = motion_from_document(copy.deepcopy(BASE))
    assert motion.settings.bound_heading and motion.settings_for("waist").bound_heading
    assert "bound_heading" not in motion_to_document(motion)["settings"]
    free_root = motion.with_override("waist", motion.settings.updated(bound_heading=False))
    doc = motion_to_document(free_root)
    # A version-3 reader refuses an unknown settings field: the file says version 4.
    assert doc["version"] == 4 and BASE["version"] < 4
    waist = next(o for o in doc["objects"] if o["name"] == "waist")
    assert waist["settings"]["bound_heading"] is False
    again = motion_from_document(doc)
    assert again == free_root and not again.settings_for("waist").bound_heading
    free = motion.with_settings(motion.settings.updated(bound_heading=False))
    assert motion_to_document(free)["settings"]["bound_heading"] is False
    assert motion_from_document(motion_to_document(free)) == free
    bad = mutated(lambda d: d["settings"].update(bound_heading="no"))
    with pytest.raises(MotionFileError, match=r"settings\.bound_heading.*true or false"):
        motion_from_document(bad, "m.json")


def test_the_file_text_is_indented_json_with_each_key_list_on_one_line() -> None:
    # Issue 23: the C encoder per value (indent=1 forced the pure-Python one, seconds on a long take).
    from engine.formats import motion_json
    from engine.formats.motion_json import document_pieces, document_text

    doc = motion_to_document(load_demo("bow"))
    doc["objects"][0]["keys"]["x"] = [[float(i), 0.5 * i] for i in range(1300)]  # longer than a piece
    text = document_text(doc)
    assert json.loads(text) == json.loads(json.dumps(doc, indent=1))
    assert text.startswith('{\n "format": "emphasis-motion",\n') and text.endswith("\n}\n")
    assert sum(line.strip().startswith('"x": [[0.0, 0.0], [1.0, 0.5]') for line in text.splitlines()) == 1
    pieces = document_pieces(doc)
    assert "".join(pieces) == text and len(pieces) > 3
    assert max(len(p) for p in pieces) < len(json.dumps(doc["objects"][0]["keys"]["x"]))
    one_piece = motion_json.PIECE_ITEMS
    try:
        motion_json.PIECE_ITEMS = 10**9
        assert document_text(doc) == text  # the pieces join to what one call writes
    finally:
        motion_json.PIECE_ITEMS = one_piece


@pytest.mark.parametrize("text", ["", "  \n\t", "\ufeff"], ids=["empty", "white space", "a BOM only"])
def test_an_empty_json_file_is_reported_as_empty(text: str, tmp_path: Path) -> None:
    path = tmp_path / "empty.json"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(MotionFileError) as caught:
        load_motion_json(path)
    assert str(caught.value) == f"{path}: empty file (no JSON document)"
