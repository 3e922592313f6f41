"""The character's three programs (shaders/mesh.glsl by define: untextured, TEXTURED, SHADOW) and
the cheaper shadow: per-joint clusters that keep their winding, and a single-sided character's
shadow culled to its faces towards the light, drawing the same shadow as all its faces."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import moderngl
import numpy as np
import pytest

from app.render.character import Character, is_closed, load_character, main_joints, shadow_proxy
from app.render.headless import MotionFrames
from app.render.shaders import load_program, program_source
from engine.formats.gltf_import import load_gltf
from engine.method.emphasis import emphasize
from engine.model.motion import Motion
from tests.conftest import PROJECT_ROOT
from tests.engine.formats.skinned_gltf import write_skinned_gltf

DATA = PROJECT_ROOT.parent / "shared" / "data"

SIZE = (480, 360)


def _character(path: Path) -> tuple[Motion, Character]:
    motion = load_gltf(path)
    found = load_character(path, motion)
    assert found.character is not None, found.notes
    return motion, found.character


def test_a_program_variant_is_its_defines_after_the_stage() -> None:
    vertex, fragment = program_source("mesh", ("TEXTURED",))
    for source, stage in ((vertex, "VERTEX_SHADER"), (fragment, "FRAGMENT_SHADER")):
        lines = source.splitlines()
        at = next(i for i, line in enumerate(lines) if line.startswith("#version"))
        assert lines[at + 1:at + 3] == [f"#define {stage}", "#define TEXTURED"]
    with pytest.raises(ValueError, match="not a preprocessor name"):
        program_source("mesh", ("TEXTURED 1",))


@pytest.mark.gl
@pytest.mark.parametrize("defines", [(), ("TEXTURED",), ("SHADOW",)])
def test_every_mesh_program_compiles_and_reads_what_it_needs(gl_context: moderngl.Context,
                                                            defines: tuple[str, ...]) -> None:
    program = load_program(gl_context, "mesh", defines=defines)
    try:
        members = set(program)
        assert {"in_position", "in_joints", "in_weights", "joint_matrices", "view_projection"} <= members
        assert ("in_uv" in members) == (defines == ("TEXTURED",))  # an untextured mesh samples nothing
        assert ("in_normal" in members) == (defines != ("SHADOW",))  # the shadow is one flat colour
        assert ("shadow_matrix" in members) == (defines == ("SHADOW",))
    finally:
        program.release()


def test_the_shadow_proxy_keeps_bones_apart_and_the_winding(tmp_path: Path) -> None:
    _motion, character = _character(write_skinned_gltf(tmp_path / "tube.glb"))
    (part,) = character.parts
    proxy = shadow_proxy(character.parts)
    assert proxy is not None
    # Every merged vertex follows one of the main joints of the vertices merged into it.
    assert set(main_joints(proxy.vertices)) <= set(main_joints(part.vertices))
    # Windings kept: the kept triangles face out of the tube, away from its axis (y), as the
    # fine triangles do.
    p = proxy.vertices[:, :3].astype(float)
    tri = proxy.triangles.astype(int)
    normal = np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]])
    outward = p[tri].mean(axis=1) * np.array([1.0, 0.0, 1.0])
    big = np.linalg.norm(normal, axis=1) > 1e-9
    assert (np.einsum("ij,ij->i", normal[big], outward[big]) > 0.0).mean() > 0.9
    # The tube is open at its ends: seen through them its shadow needs every face (not culled).
    assert proxy.double_sided


def test_a_closed_mesh_is_told_from_an_open_one() -> None:
    corners = np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    box = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))])
    assert is_closed(corners, box)
    assert not is_closed(corners, box[:-2])  # a face missing
    flipped = box.copy()
    flipped[0] = flipped[0, ::-1]
    assert not is_closed(corners, flipped)  # wound inconsistently
    # A seam: the same corner twice (a texture split) still closes.
    seam = np.concatenate([corners, corners[:1]])
    split = box.copy()
    split[split == 0] = 8
    split[:2] = box[:2]
    assert is_closed(seam, split)


@pytest.mark.gl
@pytest.mark.skipif(not (DATA / "cesium-man.glb").is_file(), reason="../shared/data/cesium-man.glb absent")
def test_the_culled_shadow_of_a_closed_character_is_its_whole_shadow(gl_context: moderngl.Context) -> None:
    path = DATA / "cesium-man.glb"
    motion, character = _character(path)
    assert character.shadow is not None and not character.shadow.double_sided  # closed, single-sided
    both = replace(character, shadow=replace(character.shadow, double_sided=True))  # every face drawn
    result = emphasize(motion)
    images = []
    for drawn in (character, both):
        with MotionFrames(result, *SIZE, samples=0, ctx=gl_context, character=drawn) as frames:
            images.append(frames.frame(12.0, label=None).astype(int))
    culled, full = images
    shadow = (np.abs(full - culled).max(axis=2) > 0)
    floor_dark = full.sum(axis=2) < 3 * 225  # the shadow and the figure
    assert floor_dark.sum() > 2000
    assert shadow.sum() <= 0.002 * floor_dark.sum()
