"""``MotionFrames.frames_raw`` reads each picture back while the next one is drawn (two targets
in turn): the pictures must be exactly those drawn one at a time, in order, never a later one."""

from __future__ import annotations

import moderngl
import numpy as np

from app.render.headless import MotionFrames, rgb_image
from app.render.poses import pose_frame, poses_at
from app.render.trails import TrailSettings
from engine.method.emphasis import EmphasisResult

WIDTH, HEIGHT = 240, 120


def _one_at_a_time(frames: MotionFrames, times: list[float]) -> list[np.ndarray]:
    return [frames.frame(t) for t in times]


def test_read_ahead_pictures_are_the_frames_drawn_one_at_a_time(gl_context: moderngl.Context,
                                                                 punch: EmphasisResult) -> None:
    times = [0.0, 8.0, 16.0, 8.0, 12.5]  # distinct pictures, one repeated, one between frames
    with MotionFrames(punch, WIDTH, HEIGHT, ctx=gl_context) as frames:
        raws = list(frames.frames_raw(times))  # every picture held while the later ones render
        expected = _one_at_a_time(frames, times)
    assert len(raws) == len(times)
    pictures = [rgb_image(raw, WIDTH, HEIGHT) for raw in raws]
    for t, got, want in zip(times, pictures, expected, strict=True):
        assert np.array_equal(got, want), f"frame {t}"
    assert not np.array_equal(pictures[0], pictures[1])  # the frames do differ


def test_read_ahead_with_trails_and_a_single_frame(gl_context: moderngl.Context,
                                                   punch: EmphasisResult) -> None:
    with MotionFrames(punch, WIDTH, HEIGHT, ctx=gl_context) as frames:
        frames.set_trails(TrailSettings(enabled=True))
        times = [10.0, 14.0, 20.0]
        raws = list(frames.frames_raw(times))
        expected = _one_at_a_time(frames, times)
        single = list(frames.frames_raw([14.0]))
    for got, want in zip(raws, expected, strict=True):
        assert np.array_equal(rgb_image(got, WIDTH, HEIGHT), want)
    assert np.array_equal(rgb_image(single[0], WIDTH, HEIGHT), expected[1])


def test_start_leaves_the_target_untouched_until_finish(gl_context: moderngl.Context,
                                                        punch: EmphasisResult) -> None:
    """What the read-ahead relies on: through the panels, ``start`` queues only the panels."""
    with MotionFrames(punch, WIDTH, HEIGHT, ctx=gl_context) as frames:
        before = frames.frame(0.0)
        left, right = poses_at(punch, [16.0])
        with frames.current():
            row = frames.renderer.start(frames.target.framebuffer, WIDTH, HEIGHT,
                                        lambda: (pose_frame(left, 0), pose_frame(right, 0)), frames.camera,
                                        "16")
            assert not row.in_place
            between = frames.target.read()
            frames.renderer.finish(row)
            after = frames.target.read()
        expected = frames.frame(16.0)
    assert np.array_equal(between, before)
    assert np.array_equal(after, expected)
    assert not np.array_equal(after, before)

