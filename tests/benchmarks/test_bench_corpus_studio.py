"""benchmarks.bench_corpus_studio: the rows it writes from its children's figures (every file
named in its rows; a file or gesture that failed is a row saying so), its rounds combined, the
files it finds and the objects it selects on each rig (no studio run here)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest

from benchmarks import bench_corpus_studio as bench
from benchmarks.bench_corpus_studio import GESTURES, combine_file_rounds, rows_for, selected_objects
from engine.model.curves import Channel
from engine.model.motion import Motion
from engine.model.skeleton import Skeleton, SkeletonObject


def _file(name: str, ms: float = 12.0, fps: float = 120.0, playback: float = 70.0) -> dict[str, Any]:
    step = {"ms": ms, "cpu_ms": ms - 1.0, "samples": 20}
    boxes = {"a_rate_boxes": {"ms": ms / 2, "cpu_ms": ms / 2, "samples": 20}} if name.endswith(".glb") else {}
    return {"file": name, "read_s": 0.2, "objects": 31, "keys": 2976, "frames": 2752, "fps": fps,
            "selected": ["LeftArm", "LeftForeArm", "RightUpLeg"], "shown_channels": 9, "shown_keys": 288,
            "rates": [0.5, 0.5, 0.0], "character": name.endswith(".glb"), "gl_renderer": "llvmpipe",
            "counts": {"modal_grab": 288, "tween_bar": 135},
            "steps": {**{key: dict(step) for key, *_rest in GESTURES}, **boxes},
            "playback": {"playback_fps": playback, "status_fps": playback, "motion_fps": fps,
                         "prefetch_ahead": 48}}


def test_every_file_gets_its_opened_row_a_row_per_gesture_and_playback() -> None:
    fast = _file("cmu-01_01.bvh")
    slow = _file("fox.glb", ms=30.0, fps=25.0, playback=24.5)
    rows = rows_for({"cmu": fast, "fox": slow})
    per_file = 1 + len(GESTURES) + 1
    assert len(rows) == 2 * per_file + 1  # the glTF file's character: one more row, with boxes
    assert rows[0].name.startswith("cmu-01_01.bvh: as opened") and rows[0].value == 288
    assert "selected LeftArm, LeftForeArm, RightUpLeg" in rows[0].note and "boxes drawn" in rows[0].note
    assert rows[per_file].note.count("character mesh drawn") == 1
    for _key, label, _what in GESTURES:
        row = next(r for r in rows if r.name == f"{label} (cmu-01_01.bvh)")
        assert row.value == 12.0 and row.passed is True and "CPU 11.0 ms" in row.note
        assert next(r for r in rows if r.name == f"{label} (fox.glb)").passed is False
    grab = next(r for r in rows if r.name.startswith("modal grab") and "cmu" in r.name)
    assert "288 keys selected" in grab.note and "median of 20 steps" in grab.note
    assert rows[per_file - 1].name == "playback: distinct frames shown per second (cmu-01_01.bvh)"
    assert rows[per_file - 1].budget == ">= 60" and rows[per_file - 1].passed is True
    boxes = rows[-2]
    assert boxes.name == "a_rate slider step, boxes instead of the character (fox.glb; for comparison)"
    assert boxes.value == 15.0 and boxes.passed is None and boxes.budget == ""
    assert "with the character 29.0 ms CPU: it costs +14.0 ms a step" in boxes.note
    # A 25 fps file cannot show 60 distinct frames a second: its budget is 95 % of its own rate.
    assert rows[-1].budget == ">= 23.8" and rows[-1].passed is True


def test_a_file_that_did_not_open_or_a_gesture_that_failed_is_a_row_saying_so() -> None:
    broken = {"file": "bad.glb", "error": "cannot open: MotionFileError: bad.glb: no animation"}
    odd = _file("xia-neutral-walk.bvh")
    odd["steps"]["tween_bar"] = {"skipped": "no shown channel has a key between two others to tween"}
    odd["steps"]["modal_grab"] = {"error": "RuntimeError: G did not start the modal grab"}
    del odd["steps"]["key_drag"]
    odd["playback"] = {"error": "RuntimeError: no paint"}
    rows = rows_for({"bad": broken, "xia": odd})
    assert rows[0].name == "bad.glb: not measured" and rows[0].passed is False
    assert math.isnan(rows[0].value) and "no animation" in rows[0].note
    by_name = {r.name: r for r in rows[1:]}
    tween = by_name["tween bar slider step (tween, every other shown key) (xia-neutral-walk.bvh)"]
    assert math.isnan(tween.value) and tween.passed is None and "not measured: no shown" in tween.note
    grab = by_name["modal grab step (A, G: every shown key) (xia-neutral-walk.bvh)"]
    assert grab.passed is False and "failed: RuntimeError: G did not start" in grab.note
    assert by_name["key drag step: one key (xia-neutral-walk.bvh)"].note == "failed: not run"
    assert by_name["playback: distinct frames shown per second (xia-neutral-walk.bvh)"].passed is False


def test_rounds_combine_to_medians_and_keep_each_rounds_figure() -> None:
    rounds = [_file("pymo-walk.bvh", ms=ms, playback=fps) for ms, fps in ((10.0, 80.0), (20.0, 50.0),
                                                                          (12.0, 75.0))]
    rounds[1]["steps"]["tween_bar"] = {"error": "RuntimeError: the studio did not repaint within 5 s"}
    combined = combine_file_rounds(rounds)
    drag = combined["steps"]["key_drag"]
    assert drag["ms"] == 12.0 and drag["cpu_ms"] == 11.0 and drag["round_ms"] == [10.0, 20.0, 12.0]
    assert combined["steps"]["tween_bar"] == rounds[1]["steps"]["tween_bar"]  # failed once: reported
    playback = combined["playback"]
    assert playback["playback_fps"] == 75.0 and playback["round_fps"] == [80.0, 50.0, 75.0]
    rows = rows_for({"pymo": combined})
    row = next(r for r in rows if r.name.startswith("key drag"))
    assert "median of 3 rounds" in row.note and "20.0" in row.note
    assert "(80.0, 50.0, 75.0 frames/s)" in rows[-1].note
    assert combine_file_rounds([{"file": "x.bvh", "error": "boom"}])["error"] == "boom"


def test_the_corpus_is_every_bvh_and_gltf_file_of_the_folders(tmp_path: Path,
                                                               monkeypatch: pytest.MonkeyPatch) -> None:
    import benchmarks.corpus_steps as corpus_steps

    for name in ("b.bvh", "a.GLB", "c.gltf", "notes.txt", "d.json"):
        (tmp_path / name).write_text("", encoding="utf-8")
    monkeypatch.setattr(corpus_steps, "CORPUS", tmp_path / "absent")
    assert [p.name for p in bench.corpus_files([tmp_path])] == ["a.GLB", "b.bvh", "c.gltf"]
    monkeypatch.setattr(corpus_steps, "CORPUS", tmp_path)
    assert len(bench.corpus_files([tmp_path])) == 3  # a folder given twice: each file once


def _motion(names: tuple[str, ...], still: frozenset[str] = frozenset()) -> Motion:
    skeleton = Skeleton.build(SkeletonObject(n, None if i == 0 else names[0]) for i, n in enumerate(names))
    rotations = {(n, "x"): Channel.make([0.0, 10.0], [0.0, 0.0 if n in still else 10.0 + i])
                 for i, n in enumerate(names)}
    return Motion(skeleton, rotations, 30.0)


def test_the_selection_is_the_left_upper_arm_and_forearm_and_the_right_upper_leg_on_any_rig() -> None:
    cmu = ("Hips", "LHipJoint", "LeftUpLeg", "RHipJoint", "RightUpLeg", "LeftShoulder", "LeftArm",
           "LeftForeArm", "LeftHand")
    assert selected_objects(_motion(cmu)) == ("LeftArm", "LeftForeArm", "RightUpLeg")
    fox = ("Armature", "b_Root", "b_Hip", "b_RightUpperArm", "b_LeftUpperArm", "b_LeftForeArm",
           "b_LeftLeg01", "b_RightLeg01")
    assert selected_objects(_motion(fox)) == ("b_LeftUpperArm", "b_LeftForeArm", "b_RightLeg01")
    cesium = ("Skeleton_torso_joint_1", "Skeleton_arm_joint_L__4_", "Skeleton_arm_joint_L__3_",
              "leg_joint_L_1", "leg_joint_R_1")
    assert selected_objects(_motion(cesium)) == ("Skeleton_arm_joint_L__4_", "Skeleton_arm_joint_L__3_",
                                                 "leg_joint_R_1")
    # Objects whose keys do not move are passed over; names that say nothing: the most moving.
    assert selected_objects(_motion(cmu, still=frozenset({"LeftArm"}))) == ("LeftForeArm", "LeftHand",
                                                                             "RightUpLeg")
    assert selected_objects(_motion(("a", "b", "c", "d"))) == ("d", "c", "b")
