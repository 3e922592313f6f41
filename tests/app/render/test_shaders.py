from __future__ import annotations

import moderngl
import pytest

from app.render.shaders import SHADER_DIR, known_programs, load_program, program_source


def test_every_shader_file_is_a_known_program() -> None:
    names = known_programs()
    assert names == sorted(p.stem for p in SHADER_DIR.glob("*.glsl"))
    assert {"box", "grid", "blit"} <= set(names)


def test_unknown_program_raises_with_the_known_names() -> None:
    with pytest.raises(KeyError) as info:
        program_source("no-such-program")
    message = str(info.value)
    assert "no-such-program" in message
    for name in known_programs():
        assert name in message


def test_stage_define_follows_the_version_line() -> None:
    vertex, fragment = program_source("box")
    v_lines, f_lines = vertex.splitlines(), fragment.splitlines()
    v_at = next(i for i, line in enumerate(v_lines) if line.startswith("#version"))
    assert v_lines[v_at + 1] == "#define VERTEX_SHADER"
    f_at = next(i for i, line in enumerate(f_lines) if line.startswith("#version"))
    assert f_lines[f_at + 1] == "#define FRAGMENT_SHADER"
    assert "#define FRAGMENT_SHADER" not in vertex


@pytest.mark.gl
@pytest.mark.parametrize("name", known_programs())
def test_every_program_compiles_and_links(gl_context: moderngl.Context, name: str) -> None:
    program = load_program(gl_context, name)
    try:
        assert isinstance(program, moderngl.Program)
    finally:
        program.release()
