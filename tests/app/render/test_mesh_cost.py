"""What the character costs a CPU rasteriser, without changing its picture: a closed double-sided
part's back faces culled (:func:`closed_outward`) and its shadow culled to the faces towards the
light; the index buffers in an order that skins each vertex about once (:func:`cache_order`)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import moderngl
import numpy as np
import pytest

import app.render.figure_renderer as figure_renderer
from app.render.character import Character, CharacterPart, cache_order, closed_outward, load_character
from app.render.headless import MotionFrames
from engine.formats.gltf_import import load_gltf
from engine.method.emphasis import emphasize
from tests.conftest import PROJECT_ROOT

DATA = PROJECT_ROOT.parent / "shared" / "data"
SIZE = (480, 360)

_CORNERS = np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)])
#: A unit box wound counter-clockwise seen from outside.
_BOX = np.array([t for a, b, c, d in ((0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4),
                                      (1, 5, 7, 3)) for t in ((a, b, c), (a, c, d))])


def test_a_closed_outward_wound_surface_is_told_from_an_inside_out_or_open_one() -> None:
    assert closed_outward(_CORNERS, _BOX)
    assert closed_outward(_CORNERS + 5.0, _BOX)  # wherever it is
    assert not closed_outward(_CORNERS, _BOX[:, ::-1])  # closed, but wound inside out
    assert not closed_outward(_CORNERS, _BOX[:-2])  # open: a face missing


def test_only_a_closed_double_sided_part_is_culled_beside_the_single_sided_ones() -> None:
    vertices = np.zeros((8, 16), dtype=np.float32)
    triangles = _BOX.astype(np.uint32)
    white = (1.0, 1.0, 1.0, 1.0)
    assert CharacterPart(vertices, triangles, white, None, double_sided=False).culled
    assert CharacterPart(vertices, triangles, white, None, double_sided=True, closed=True).culled
    assert not CharacterPart(vertices, triangles, white, None, double_sided=True).culled  # both sides show


def _fetches(triangles: np.ndarray, cache: int = 256, segment: int = 1024) -> int:
    """Vertex-stage runs of a direct-mapped cache of ``cache`` indices flushed every ``segment``
    fetches (how Mesa's draw module splits an indexed draw)."""
    slots: dict[int, int] = {}
    runs = pending = 0
    for index in triangles.reshape(-1).tolist():
        if slots.get(index % cache) != index:
            slots[index % cache] = index
            runs += 1
            pending += 1
            if pending >= segment:
                slots, pending = {}, 0
    return runs


def _grid(n: int) -> np.ndarray:
    """Triangles of an ``n`` x ``n`` grid of quads over ``(n + 1) ** 2`` vertices."""
    v = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = v[:-1, :-1].ravel(), v[:-1, 1:].ravel(), v[1:, 1:].ravel(), v[1:, :-1].ravel()
    return np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])


def _wound(triangles: np.ndarray) -> set[tuple[int, ...]]:
    """Each triangle rotated to start at its smallest index (its winding kept)."""
    start = np.argmin(triangles, axis=1)
    rows = triangles[np.arange(len(triangles))[:, None], (start[:, None] + np.arange(3)) % 3]
    return {tuple(int(i) for i in row) for row in rows}


def test_the_cache_order_keeps_every_triangle_and_its_winding_and_skins_fewer_vertices() -> None:
    rng = np.random.default_rng(7)
    n = 40
    shuffled = _grid(n)[rng.permutation(2 * n * n)]
    relabel = rng.permutation((n + 1) ** 2)
    triangles = relabel[shuffled]  # the vertices numbered at random too
    coarse = triangles[::3]
    perm, (ordered, ordered_coarse) = cache_order((n + 1) ** 2 + 2, [triangles, coarse])  # 2 unused vertices
    assert sorted(perm.tolist()) == list(range((n + 1) ** 2 + 2))  # a permutation of every vertex
    assert ordered.dtype == np.uint32
    assert _wound(perm[ordered.astype(np.int64)]) == _wound(triangles)  # the same triangles, wound alike
    assert _wound(perm[ordered_coarse.astype(np.int64)]) == _wound(coarse)
    assert _fetches(ordered) < 0.5 * _fetches(triangles)
    assert _fetches(ordered) < 1.5 * (n + 1) ** 2


def _character(path: Path) -> tuple[object, Character]:
    motion = load_gltf(path)
    found = load_character(path, motion)
    assert found.character is not None, found.notes
    return motion, found.character


def _frames(gl_context: moderngl.Context, motion: object, character: Character,
            frames: tuple[float, ...]) -> list[np.ndarray]:
    result = emphasize(motion)  # type: ignore[arg-type]
    with MotionFrames(result, *SIZE, samples=0, ctx=gl_context, character=character) as drawn:
        return [drawn.frame(f, label=None).astype(int) for f in frames]


@pytest.mark.gl
@pytest.mark.skipif(not (DATA / "fox.glb").is_file(), reason="../shared/data/fox.glb absent")
def test_a_closed_double_sided_character_culled_draws_the_picture_of_all_its_faces(
        gl_context: moderngl.Context) -> None:
    motion, character = _character(DATA / "fox.glb")
    (part,) = character.parts
    assert part.double_sided and part.closed and part.culled
    assert character.shadow is not None and not character.shadow.double_sided
    every_face = replace(character, parts=(replace(part, closed=False),),
                         shadow=replace(character.shadow, double_sided=True))
    frames = (0.0, 100.0, 300.0)
    for culled, full in zip(_frames(gl_context, motion, character, frames),
                            _frames(gl_context, motion, every_face, frames), strict=True):
        figure = full.sum(axis=2) < 3 * 235  # the fox and its shadow
        assert figure.sum() > 2000
        assert (np.abs(full - culled).max(axis=2) > 2).sum() <= 0.001 * figure.sum()


@pytest.mark.gl
@pytest.mark.skipif(not (DATA / "cesium-man.glb").is_file(), reason="../shared/data/cesium-man.glb absent")
def test_the_cache_order_draws_the_same_picture(gl_context: moderngl.Context,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    motion, character = _character(DATA / "cesium-man.glb")
    ordered = _frames(gl_context, motion, character, (4.0, 12.0))
    monkeypatch.setattr(figure_renderer, "cache_order", lambda n, sets: (
        np.arange(n), [np.asarray(t, dtype=np.uint32) for t in sets]))
    as_read = _frames(gl_context, motion, character, (4.0, 12.0))
    for a, b in zip(ordered, as_read, strict=True):
        assert (np.abs(a - b).max(axis=2) > 2).sum() <= 20
