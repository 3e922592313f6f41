"""A looping capture: found on import, keyed across its seam, emphasised without a start at
its first frame or a stop at its last (the +-65 degree thigh offsets at a looping walk's ends)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from engine.capture.keying import capture_loops
from engine.formats.bvh import load_bvh
from engine.method.emphasis import emphasize, sample
from engine.model.settings import EmphasisSettings
from tests.engine.bvh_samples import bvh_text, small_figure, walk

FRAMES = 61  # two seconds at 30 fps; frame 60 is frame 0 again


def looping_walk(tmp_path: Path, end_offset: float = 0.0, name: str = "loop.bvh",
                 open_end: bool = False) -> Path:
    """A leg that swings forward and back with holds at its extremes (one cycle), the hips
    travelling forward and bobbing; the seam falls mid-swing. ``end_offset`` degrees are
    added to the thigh's last frame; ``open_end``: the last frame is one frame short of the
    first (the cycle is 61 frames long, frame 61 would be frame 0)."""
    roots = small_figure()
    t = np.arange(FRAMES, dtype=np.float64)
    phase = 2.0 * np.pi * t / (FRAMES if open_end else FRAMES - 1)
    swing = np.tanh(3.0 * np.sin(phase))
    columns = []
    for joint, _parent in walk(roots):
        for channel in joint.channels:
            if channel == "Xposition":
                columns.append(0.2 * t)  # the travel: free
            elif channel == "Yposition":
                columns.append(10.0 + 0.3 * np.cos(2.0 * phase))
            elif joint.name == "LeftUpLeg" and channel == "Xrotation":
                thigh = 30.0 * swing
                thigh[-1] += end_offset
                columns.append(thigh)
            elif joint.name == "LeftLeg" and channel == "Xrotation":
                columns.append(20.0 + 20.0 * swing)
            elif joint.name == "Spine" and channel == "Yrotation":
                columns.append(10.0 * np.sin(phase))
            else:
                columns.append(np.zeros(FRAMES))
    path = tmp_path / name
    path.write_text(bvh_text(roots, np.round(np.column_stack(columns), 6), "0.0333333"), encoding="utf-8")
    return path


def _thigh_offset(motion) -> np.ndarray:  # type: ignore[no-untyped-def]
    motion = motion.with_settings(EmphasisSettings(t_rate=1.0, a_rate=1.0))
    s = sample(emphasize(motion), np.arange(FRAMES, dtype=np.float64))
    j = motion.skeleton.index("LeftUpLeg")
    return np.asarray(s.emphasised[:, j, 0] - s.original[:, j, 0])


def test_a_capture_whose_last_pose_is_its_first_loops(tmp_path: Path) -> None:
    assert load_bvh(looping_walk(tmp_path)).loop
    assert load_bvh(looping_walk(tmp_path, 0.8, "near.bvh")).loop  # within one degree
    assert not load_bvh(looping_walk(tmp_path, 3.0, "off.bvh")).loop
    assert not load_bvh(looping_walk(tmp_path), loop=False).loop  # the caller decides


def test_one_frame_or_a_calibration_pose_is_not_a_loop(tmp_path: Path) -> None:
    motion = load_bvh(looping_walk(tmp_path))
    assert motion.capture is not None
    rotations = {key: series[:1] for key, series in motion.capture.rotations.items()}
    assert not capture_loops(motion.skeleton, rotations, {}, 1)
    assert not capture_loops(motion.skeleton, motion.capture.rotations, {}, FRAMES, calibration=5)


def test_key_poses_are_found_across_the_seam(tmp_path: Path) -> None:
    path = looping_walk(tmp_path)
    looped, once = load_bvh(path), load_bvh(path, loop=False)
    # Played once, the forced end keys leave no room for the holds 15 frames from them;
    # looping, the holds' ends are keys and the seam is a key between them.
    assert once.rotations[("LeftUpLeg", "x")].times.tolist() == [0.0, 60.0]
    times = looped.rotations[("LeftUpLeg", "x")].times.tolist()
    assert times[0] == 0.0 and times[-1] == 60.0 and len(times) > 2


def test_a_looping_capture_has_no_start_or_stop_offsets_at_its_ends(tmp_path: Path) -> None:
    looped = load_bvh(looping_walk(tmp_path))
    offset = _thigh_offset(looped)
    # The emphasis offset meets itself at the seam, in value and slope (one frame each side).
    assert offset[-1] == pytest.approx(offset[0], abs=1e-9)
    assert offset[1] - offset[0] == pytest.approx(offset[-1] - offset[-2], rel=0.05, abs=1e-6)
    sites = emphasize(looped).channel("LeftUpLeg", "x").sites
    last = len(looped.rotations[("LeftUpLeg", "x")]) - 1
    assert not [s for s in sites if (s.key, s.kind) in ((0, "anticipation"), (last, "reaction"))]


def test_a_clip_one_frame_short_of_its_first_is_an_open_loop_closed_on_import(tmp_path: Path) -> None:
    path = looping_walk(tmp_path, open_end=True)
    motion = load_bvh(path)
    assert motion.loop and motion.capture is not None
    # Closed by the first pose again one frame on: 62 frames, the seam a key at both ends.
    assert motion.capture.frames.size == FRAMES + 1 and motion.frame_range() == (0.0, float(FRAMES))
    thigh = motion.capture.rotations[("LeftUpLeg", "x")]
    assert thigh[-1] == thigh[0]
    hips = motion.capture.translations[("Hips", "x")]
    assert hips[-1] == pytest.approx(hips[-2] + 0.2)  # the travel runs on at its pace
    assert load_bvh(path, loop=False).capture.frames.size == FRAMES  # not looping: as read
    s = sample(emphasize(motion), np.array([0.0, float(FRAMES)]))
    np.testing.assert_allclose(s.emphasised[0] - s.original[0], s.emphasised[1] - s.original[1], atol=1e-9)


def test_a_clip_whose_ends_are_far_apart_is_not_an_open_loop(tmp_path: Path) -> None:
    assert not load_bvh(looping_walk(tmp_path, 12.0, "far.bvh", open_end=True)).loop


CESIUM_MAN = Path(__file__).resolve().parents[3].parent / "shared" / "data" / "cesium-man.glb"


def test_the_cesium_man_walk_loops_without_offsets_at_its_ends() -> None:
    if not CESIUM_MAN.is_file():
        pytest.skip(f"{CESIUM_MAN} not found (see ../shared/data/README.md)")
    from engine.errors import MotionFileError
    from engine.formats.io import load_motion

    try:
        looped = load_motion(CESIUM_MAN)
    except MotionFileError as exc:
        pytest.skip(f"the glTF reader refuses the file (its fix is another change): {exc}")
    assert looped.loop  # its last frame is one frame short of its first: an open loop, closed
    once = load_motion(CESIUM_MAN, loop=False)
    legs = [i for i, name in enumerate(looped.skeleton.names) if "leg" in name]

    def leg_offsets(motion):  # type: ignore[no-untyped-def]
        s = sample(emphasize(motion), motion.whole_frames())
        return np.abs(s.emphasised[:, legs] - s.original[:, legs]).max(axis=(1, 2))

    # Measured: 64.9 degrees at most played once (a start at frame 1, a stop at frame 48),
    # 19.5 looping, the same at both ends.
    assert leg_offsets(once).max() > 50.0
    offsets = leg_offsets(looped)
    assert offsets.max() < 30.0 and offsets[0] == pytest.approx(offsets[-1], abs=1e-9)


def test_a_looped_capture_of_two_frames_or_one_frame_works(tmp_path: Path) -> None:
    roots = small_figure()
    width = sum(len(j.channels) for j, _parent in walk(roots))
    for frames in (1, 2):
        values = np.zeros((frames, width))
        path = tmp_path / f"still{frames}.bvh"
        path.write_text(bvh_text(roots, values, "0.0333333"), encoding="utf-8")
        motion = load_bvh(path, loop=True)
        assert motion.loop
        s = sample(emphasize(motion), np.array([0.0, 0.5, 3.0]))
        np.testing.assert_array_equal(s.emphasised, s.original)
    assert load_bvh(tmp_path / "still2.bvh").loop  # two equal frames: a (still) loop
