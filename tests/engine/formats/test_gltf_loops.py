"""glTF clips that loop: a sparse one whose last key pose is its first, a dense one whose last
frame is one frame short of its first (closed on import), and the loop argument."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from engine.formats.gltf_import import load_gltf
from tests.engine.formats.gltf_helpers import Scene, Track, chain, quat_about, write

FPS = 30.0


def _sparse(angles: list[float]) -> Scene:
    t = np.array([0.0, 10.0, 20.0, 30.0]) / FPS
    return Scene(chain(), {"swing": [Track(2, "rotation", t, quat_about([1, 0, 0], np.array(angles)))]})


def test_a_sparse_clip_loops_when_its_last_key_pose_is_its_first(tmp_path: Path) -> None:
    assert load_gltf(write(_sparse([0.0, 40.0, -20.0, 0.5]), tmp_path / "loop")).loop
    assert not load_gltf(write(_sparse([0.0, 40.0, -20.0, 10.0]), tmp_path / "once")).loop
    assert not load_gltf(write(_sparse([0.0, 40.0, -20.0, 0.5]), tmp_path / "told"), loop=False).loop


def test_a_dense_clip_one_frame_short_of_its_first_is_closed_on_import(tmp_path: Path) -> None:
    frames = 24  # a cycle of 24 frames, the 25th (the first again) not in the file
    t = np.arange(frames) / FPS
    swing = quat_about([1, 0, 0], 35.0 * np.sin(2.0 * np.pi * np.arange(frames) / frames))
    bob = np.column_stack([np.zeros(frames), 1.0 + 0.02 * np.cos(4.0 * np.pi * np.arange(frames) / frames),
                           np.zeros(frames)])
    scene = Scene(chain(), {"walk": [Track(2, "rotation", t, swing), Track(0, "translation", t, bob)]})
    path = write(scene, tmp_path / "walk")
    motion = load_gltf(path)
    assert motion.loop and motion.capture is not None
    assert motion.capture.frames.size == frames + 1
    arm = motion.capture.rotations[("arm", "x")]
    np.testing.assert_allclose(arm[-1], arm[0], atol=1e-9)
    once = load_gltf(path, loop=False)
    assert not once.loop and once.capture is not None and once.capture.frames.size == frames
