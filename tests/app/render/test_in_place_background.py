"""The in-place frame's cached background (FigureRenderer._place_background): the floor a
framebuffer object drawn into in place starts from is drawn once per camera and floor, copied
into both halves, and the target's depth buffer cleared; a frame after a change of camera or
floor, or into a target whose depth buffer holds anything, must show what a fresh renderer's
offscreen panels show (the left halves pixel for pixel, the right ones within the halves'
tolerance, as tests/app/render/test_figure_renderer.py holds the two paths)."""

from __future__ import annotations

from dataclasses import replace

import moderngl
import numpy as np

from app.render.camera import Camera
from app.render.figure_renderer import FigureRenderer
from app.render.headless import Offscreen, render_image
from app.render.poses import poses_at
from engine.method.emphasis import EmphasisResult
from tests.app.halves import assert_same_picture

WIDTH, HEIGHT = 480, 240


class _Window:
    """A single-sampled target with its own depth buffer, as the studio's window is."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.color = ctx.renderbuffer((WIDTH, HEIGHT), 4)
        self.depth = ctx.depth_renderbuffer((WIDTH, HEIGHT))
        self.fbo = ctx.framebuffer(color_attachments=[self.color], depth_attachment=self.depth)

    def draw(self, renderer: FigureRenderer, result: EmphasisResult, frame: float,
             camera: Camera) -> np.ndarray:
        left, right = poses_at(result, [frame])
        row = renderer.start(self.fbo, WIDTH, HEIGHT, lambda: (left, right), camera, None,
                             target_depth=True)
        assert row.in_place
        renderer.finish(row)
        raw = self.fbo.read(components=3, alignment=1)
        return np.frombuffer(raw, dtype=np.uint8).reshape(HEIGHT, WIDTH, 3)[::-1].copy()

    def release(self) -> None:
        for obj in (self.fbo, self.depth, self.color):
            obj.release()


def _renderer(ctx: moderngl.Context, result: EmphasisResult) -> FigureRenderer:
    renderer = FigureRenderer(ctx, samples=0)
    renderer.set_skeleton(result.motion.skeleton)
    return renderer


def _camera(renderer: FigureRenderer, result: EmphasisResult, frame: float) -> Camera:
    left, right = poses_at(result, [frame])
    return Camera.framing(renderer.bounds_points(left, right), aspect=(WIDTH / 2) / HEIGHT)


def _fresh(ctx: moderngl.Context, result: EmphasisResult, frame: float, camera: Camera,
           bounds: np.ndarray | None = None) -> np.ndarray:
    """``frame`` through a fresh renderer's offscreen panels (no in-place cache)."""
    renderer = _renderer(ctx, result)
    target = Offscreen(ctx, WIDTH, HEIGHT)
    try:
        if bounds is not None:
            renderer.set_motion_bounds(bounds)
        left, right = poses_at(result, [frame])
        return render_image(renderer, target, left, right, camera, None)
    finally:
        target.release()
        renderer.release()


def _assert_alike(in_place: np.ndarray, panels: np.ndarray) -> None:
    half = WIDTH // 2
    assert np.array_equal(in_place[:, :half], panels[:, :half])
    assert_same_picture(in_place[:, half:], panels[:, half:])


def test_a_new_camera_draws_its_own_floor_and_a_cleared_depth(
        gl_session: moderngl.Context, arch: EmphasisResult) -> None:
    with gl_session:
        renderer = _renderer(gl_session, arch)
        window = _Window(gl_session)
        try:
            far = _camera(renderer, arch, 4.0)
            # Close up first: its floor (larger grid cells) and its nearer depths must not stay.
            close = replace(far, distance=far.distance * 0.5, yaw=far.yaw + 40.0)
            first = window.draw(renderer, arch, 4.0, close)
            # Whatever the window's depth buffer holds (here: nearest everywhere) is cleared.
            window.fbo.clear(depth=0.0)
            again = window.draw(renderer, arch, 16.0, far)
        finally:
            window.release()
            renderer.release()
        expected = _fresh(gl_session, arch, 16.0, far)
        expected_close = _fresh(gl_session, arch, 4.0, close)
    _assert_alike(first, expected_close)
    assert not np.array_equal(first, again)
    _assert_alike(again, expected)


def test_a_new_floor_is_drawn_under_the_same_camera(
        gl_session: moderngl.Context, arch: EmphasisResult) -> None:
    with gl_session:
        renderer = _renderer(gl_session, arch)
        window = _Window(gl_session)
        try:
            camera = _camera(renderer, arch, 0.0)
            before = window.draw(renderer, arch, 0.0, camera)
            points = renderer.bounds_points(*poses_at(arch, [0.0]))
            lower = points - np.array([0.0, 0.3, 0.0])
            renderer.set_motion_bounds(lower)
            after = window.draw(renderer, arch, 0.0, camera)
        finally:
            window.release()
            renderer.release()
        expected = _fresh(gl_session, arch, 0.0, camera, bounds=lower)
    assert not np.array_equal(before, after), "the floor moved down"
    _assert_alike(after, expected)
