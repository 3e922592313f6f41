"""The renderer sends a uniform only when its value changes (app.render.figure_renderer._set and
_write): the value a program holds is always the last one asked for, so a frame drawn after a
ghost, an onion skin or another figure is the frame a fresh renderer draws."""

from __future__ import annotations

from pathlib import Path

import moderngl
import numpy as np
import pytest

import app.render.figure_renderer as figure_renderer
from app.render.camera import Camera
from app.render.character import load_character
from app.render.figure_renderer import FigureRenderer
from app.render.headless import Offscreen
from app.render.poses import poses_at
from app.render.shaders import load_program
from engine.formats.gltf_import import load_gltf
from engine.method.emphasis import EmphasisResult, emphasize
from tests.engine.formats.skinned_gltf import write_skinned_gltf

SIZE = (320, 180)


@pytest.mark.gl
def test_a_uniform_is_sent_only_when_its_value_changes(gl_context: moderngl.Context,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    program = load_program(gl_context, "mesh")
    sent: list[str] = []
    lookup = figure_renderer._uniform

    def counting(p: moderngl.Program, name: str) -> moderngl.Uniform:
        sent.append(name)
        return lookup(p, name)

    monkeypatch.setattr(figure_renderer, "_uniform", counting)
    try:
        figure_renderer._set(program, "alpha", 0.5)
        figure_renderer._set(program, "alpha", 0.5)
        assert sent == ["alpha"]
        figure_renderer._set(program, "alpha", 0.25)
        assert sent == ["alpha", "alpha"]
        assert program["alpha"].value == pytest.approx(0.25)  # type: ignore[union-attr]
        matrix = np.eye(4, dtype=np.float32)
        figure_renderer._write(program, "view_projection", matrix.tobytes())
        figure_renderer._write(program, "view_projection", matrix.tobytes())
        figure_renderer._write(program, "view_projection", (2 * matrix).tobytes())
        assert sent.count("view_projection") == 2
        assert np.allclose(np.asarray(program["view_projection"].value).reshape(4, 4),  # type: ignore[union-attr]
                           2 * np.eye(4))
    finally:
        program.release()


def _draw(renderer: FigureRenderer, target: Offscreen, result: EmphasisResult, frame: float, camera: Camera,
          overlay: bool = False) -> np.ndarray:
    left, right = poses_at(result, [frame])
    renderer.render(target.framebuffer, *SIZE, left, right, camera, f"{frame:g}", overlay=overlay)
    return target.read()


@pytest.mark.gl
@pytest.mark.parametrize("mesh", [False, True])
def test_a_frame_after_ghosts_and_onion_skins_is_a_fresh_renderers_frame(gl_context: moderngl.Context,
                                                                       tmp_path: Path, mesh: bool) -> None:
    path = write_skinned_gltf(tmp_path / "tube.glb")
    motion = load_gltf(path)
    character = load_character(path, motion).character
    assert character is not None
    result = emphasize(motion)
    target = Offscreen(gl_context, *SIZE)
    renderers = []

    def renderer() -> FigureRenderer:
        r = FigureRenderer(gl_context, samples=0)
        r.set_skeleton(motion.skeleton)
        r.set_character(character if mesh else None)
        renderers.append(r)
        return r

    try:
        used = renderer()
        left, right = poses_at(result, np.linspace(0.0, 12.0, 13))
        points = used.bounds_points(left, right)
        used.set_motion_bounds(points)
        camera = Camera.framing(points, aspect=SIZE[0] / 2 / SIZE[1])
        onion = poses_at(result, [2.0, 4.0, 8.0])
        # Tints, alphas, joint rows and the label's rectangle change from step to step and go back:
        # each frame of the one renderer is the frame a fresh renderer draws.
        for frame, overlay, with_onion in ((6.0, True, False), (6.0, False, True), (3.0, False, False),
                                           (6.0, False, False), (3.0, True, False)):
            pictures = []
            for r in (used, renderer()):
                r.set_motion_bounds(points)
                if with_onion:
                    r.set_onion(*onion, before=2)
                else:
                    r.set_onion(None, None)
                pictures.append(_draw(r, target, result, frame, camera, overlay))
            assert np.array_equal(*pictures), (frame, overlay, with_onion)
    finally:
        for r in renderers:
            r.release()
        target.release()
