"""Shader programs: the ONLY place shader sources are resolved.

Each program is one file ``shaders/<name>.glsl`` at the project root holding both
stages (the folder ships as the package data ``app.render.glsl``, see ``pyproject.toml``,
and is found through :mod:`importlib.resources`; run from a source checkout, the checkout's
own ``shaders/`` is used, so an editable install made from another checkout does not hand it
that checkout's programs), split with ``#if defined VERTEX_SHADER`` /
``#elif defined FRAGMENT_SHADER``.
The ``#version`` line comes first; a ``#define`` naming the stage is inserted right
after it, so one file compiles to either stage, and so are a program's own defines (one file,
several variants: ``load_program(ctx, "mesh", defines=("TEXTURED",))``).
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

import moderngl


def _shader_dir() -> Path:
    checkout = Path(__file__).resolve().parents[2]
    if (checkout / "pyproject.toml").is_file() and (checkout / "shaders" / "__init__.py").is_file():
        return checkout / "shaders"
    return Path(str(files("app.render.glsl")))


SHADER_DIR = _shader_dir()
_STAGES = ("VERTEX_SHADER", "FRAGMENT_SHADER")


def known_programs() -> list[str]:
    """Names of the programs in ``shaders/``, sorted."""
    return sorted(p.stem for p in SHADER_DIR.glob("*.glsl"))


def _with_define(source: str, define: str, path: Path, extra: tuple[str, ...] = ()) -> str:
    lines = source.splitlines()
    for i, line in enumerate(lines):
        if line.strip().startswith("#version"):
            defines = [f"#define {d}" for d in (define, *extra)]
            return "\n".join([*lines[: i + 1], *defines, *lines[i + 1 :]]) + "\n"
    raise ValueError(f"{path}: no #version line (it must precede the stage #define)")


def program_source(name: str, defines: tuple[str, ...] = ()) -> tuple[str, str]:
    """The (vertex, fragment) sources of program ``name``, with ``defines`` (names, each
    ``#define``-d after the stage's) for a variant.

    Raises
    ------
    KeyError
        If there is no ``shaders/<name>.glsl``; the message lists the known names.
    ValueError
        If the file lacks a ``#version`` line or either stage's ``#if defined`` block.
    """
    path = SHADER_DIR / f"{name}.glsl"
    if not path.is_file():
        raise KeyError(f"no shader program {name!r} in {SHADER_DIR}; known: {', '.join(known_programs())}")
    source = path.read_text(encoding="utf-8")
    for stage in _STAGES:
        if f"defined {stage}" not in source:
            raise ValueError(f"{path}: no '#if defined {stage}' block")
    for define in defines:
        if not define.isidentifier():
            raise ValueError(f"{path}: {define!r} is not a preprocessor name")
    return (_with_define(source, _STAGES[0], path, defines),
            _with_define(source, _STAGES[1], path, defines))


def load_program(ctx: moderngl.Context, name: str, varyings: tuple[str, ...] = (),
                 defines: tuple[str, ...] = ()) -> moderngl.Program:
    """Compile and link program ``name`` in ``ctx`` (see :func:`program_source`; ``defines``
    choose a variant).

    ``varyings``: a transform-feedback program: only the vertex stage is linked, and these
    outputs are captured (interleaved) by ``VertexArray.transform``.
    """
    vertex, fragment = program_source(name, defines)
    if varyings:
        return ctx.program(vertex_shader=vertex, varyings=varyings)
    return ctx.program(vertex_shader=vertex, fragment_shader=fragment)
