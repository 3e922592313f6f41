"""app.render.half_cache through the renderer: the in-place frame's left (unemphasised) half of a
character is kept once drawn twice alike and put back while nothing it is drawn from changes;
after any change (the left pose, the camera, the floor, the character) the frame must show what
a fresh renderer draws (pixel for pixel: the same in-place path without the copy)."""

from __future__ import annotations

from pathlib import Path

import moderngl
import numpy as np

from app.render.camera import Camera
from app.render.character import Character, load_character
from app.render.figure_renderer import FigureRenderer
from app.render.poses import poses_at
from engine.formats.gltf_import import load_gltf
from engine.method.emphasis import EmphasisResult, emphasize
from engine.model.motion import Motion
from tests.engine.formats.skinned_gltf import write_skinned_gltf

WIDTH, HEIGHT = 480, 240
HALF = WIDTH // 2


class _Window:
    """A single-sampled target with its own depth buffer, as the studio's window is."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.color = ctx.renderbuffer((WIDTH, HEIGHT), 4)
        self.depth = ctx.depth_renderbuffer((WIDTH, HEIGHT))
        self.fbo = ctx.framebuffer(color_attachments=[self.color], depth_attachment=self.depth)

    def draw(self, renderer: FigureRenderer, result: EmphasisResult, frame: float, camera: Camera,
             right_frame: float | None = None) -> np.ndarray:
        """The frame of ``result`` (its right figure at ``right_frame`` when given: an edit that
        moves only the emphasised figure)."""
        left, right = poses_at(result, [frame])
        if right_frame is not None:
            right = poses_at(result, [right_frame])[1]
        row = renderer.start(self.fbo, WIDTH, HEIGHT, lambda: (left, right), camera, "7",
                             target_depth=True)
        assert row.in_place
        renderer.finish(row)
        raw = self.fbo.read(components=3, alignment=1)
        return np.frombuffer(raw, dtype=np.uint8).reshape(HEIGHT, WIDTH, 3)[::-1].copy()

    def release(self) -> None:
        for obj in (self.fbo, self.depth, self.color):
            obj.release()


def _tube(tmp_path: Path) -> tuple[Motion, Character]:
    path = write_skinned_gltf(tmp_path / "tube.glb")
    motion = load_gltf(path)
    character = load_character(path, motion).character
    assert character is not None
    return motion, character


def _renderer(ctx: moderngl.Context, motion: Motion, character: Character | None) -> FigureRenderer:
    renderer = FigureRenderer(ctx, samples=0)
    renderer.keep_left_half = True  # as the studio's viewport
    renderer.set_skeleton(motion.skeleton)
    renderer.set_character(character)
    return renderer


def _fresh(ctx: moderngl.Context, motion: Motion, character: Character, result: EmphasisResult,
           frame: float, camera: Camera, right_frame: float | None = None) -> np.ndarray:
    """The frame drawn by a new renderer into a new window (nothing kept from before)."""
    renderer, window = _renderer(ctx, motion, character), _Window(ctx)
    try:
        return window.draw(renderer, result, frame, camera, right_frame)
    finally:
        window.release()
        renderer.release()


def _hits(renderer: FigureRenderer) -> int:
    cache = renderer._half_cache
    assert cache is not None, "this context has glBlitFramebuffer"
    return cache.hits


def test_an_unchanged_left_half_is_put_back_and_any_change_draws_it_again(gl_context, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    motion, character = _tube(tmp_path)
    a = emphasize(motion)
    renderer, window = _renderer(gl_context, motion, character), _Window(gl_context)
    try:
        left, right = poses_at(a, [6.0])
        camera = Camera.framing(renderer.bounds_points(left, right), aspect=HALF / HEIGHT)
        first = window.draw(renderer, a, 6.0, camera)
        window.draw(renderer, a, 6.0, camera, right_frame=4.0)  # the left drawn alike twice: kept
        assert _hits(renderer) == 0
        # A rate step: only the right figure moves; the left half is the kept copy.
        stepped = window.draw(renderer, a, 6.0, camera)
        assert _hits(renderer) == 1
        assert np.array_equal(stepped, first)
        assert np.array_equal(stepped, _fresh(gl_context, motion, character, a, 6.0, camera))
        stepped = window.draw(renderer, a, 6.0, camera, right_frame=4.0)
        assert _hits(renderer) == 2
        assert np.array_equal(stepped, _fresh(gl_context, motion, character, a, 6.0, camera, right_frame=4.0))
        assert not np.array_equal(stepped[:, HALF:], first[:, HALF:])  # the right figure did change
        # The left pose changes (another frame): drawn, not the stale copy.
        moved = window.draw(renderer, a, 3.0, camera)
        assert _hits(renderer) == 2
        assert not np.array_equal(moved[:, :HALF], first[:, :HALF])
        assert np.array_equal(moved, _fresh(gl_context, motion, character, a, 3.0, camera))
        # The camera changes with the pose kept: drawn again too.
        turned = camera.orbited(25.0, 0.0)
        window.draw(renderer, a, 3.0, camera)  # drawn alike twice: frame 3 kept now
        assert np.array_equal(window.draw(renderer, a, 3.0, turned),
                              _fresh(gl_context, motion, character, a, 3.0, turned))
        assert _hits(renderer) == 2
        # The floor moves (new motion bounds, only its height): drawn again.
        bounds = renderer.bounds_points(*poses_at(a, [0.0, 3.0, 6.0]))
        renderer.set_motion_bounds(bounds)
        window.draw(renderer, a, 3.0, turned)
        window.draw(renderer, a, 3.0, turned)  # kept over this floor
        hits = _hits(renderer)
        assert np.array_equal(window.draw(renderer, a, 3.0, turned), window.draw(renderer, a, 3.0, turned))
        assert _hits(renderer) == hits + 2
        renderer.set_motion_bounds(bounds - [0.0, 0.3, 0.0])
        lowered = window.draw(renderer, a, 3.0, turned)
        assert _hits(renderer) == hits + 2
        fresh = _renderer(gl_context, motion, character)
        fresh.set_motion_bounds(bounds - [0.0, 0.3, 0.0])
        other = _Window(gl_context)
        try:
            assert np.array_equal(lowered, other.draw(fresh, a, 3.0, turned))
        finally:
            other.release()
            fresh.release()
    finally:
        window.release()
        renderer.release()


def test_a_new_character_or_the_boxes_are_drawn_not_the_kept_half(gl_context, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    motion, character = _tube(tmp_path)
    a = emphasize(motion)
    renderer, window = _renderer(gl_context, motion, character), _Window(gl_context)
    try:
        left, right = poses_at(a, [6.0])
        camera = Camera.framing(renderer.bounds_points(left, right), aspect=HALF / HEIGHT)
        for _ in range(3):
            window.draw(renderer, a, 6.0, camera)
        assert _hits(renderer) == 1
        renderer.show_mesh = False  # the boxes: drawn every time (cheaper than the copy)
        boxes = [window.draw(renderer, a, 6.0, camera) for _ in range(3)]
        assert _hits(renderer) == 1
        assert np.array_equal(boxes[-1], boxes[0]) and not np.array_equal(boxes[0][:, :HALF], _fresh(
            gl_context, motion, character, a, 6.0, camera)[:, :HALF])
        renderer.show_mesh = True
        _other_motion, other = _tube(tmp_path / "..")  # the same file read again: another character
        renderer.set_character(other)
        window.draw(renderer, a, 6.0, camera)
        assert _hits(renderer) == 1
    finally:
        window.release()
        renderer.release()


def test_off_by_default_every_frame_is_drawn_in_full(gl_context, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """A renderer that is not the studio's (exports, the frame benchmarks) draws every frame."""
    motion, character = _tube(tmp_path)
    a = emphasize(motion)
    renderer, window = FigureRenderer(gl_context, samples=0), _Window(gl_context)
    try:
        renderer.set_skeleton(motion.skeleton)
        renderer.set_character(character)
        camera = Camera.framing(renderer.bounds_points(*poses_at(a, [6.0])), aspect=HALF / HEIGHT)
        frames = [window.draw(renderer, a, 6.0, camera) for _ in range(4)]
        assert _hits(renderer) == 0
        assert all(np.array_equal(f, frames[0]) for f in frames)
    finally:
        window.release()
        renderer.release()
