"""The tighter bound of a skinned character (app.render.character.influence_bound, mesh_bound):
every skinned vertex of every pose lies within it, and it is no larger than the joints' boxes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from app.render.character import (
    Character,
    influence_bound,
    joint_matrices,
    load_character,
    mesh_bound,
    mesh_corners,
)
from app.render.poses import poses_at
from engine.formats.gltf_import import load_gltf
from engine.method.emphasis import emphasize
from tests.conftest import PROJECT_ROOT
from tests.engine.formats.skinned_gltf import write_skinned_gltf

DATA = PROJECT_ROOT.parent / "shared" / "data"


def _skinned(character: Character, matrices: np.ndarray) -> np.ndarray:
    """Every vertex of every part skinned by ``matrices`` ``(F, J, 4, 4)``: ``(F, V, 3)``."""
    vertices = np.concatenate([p.vertices for p in character.parts]).astype(np.float64)
    joints = np.rint(vertices[:, 8:12]).astype(np.intp)
    weights = vertices[:, 12:16]
    homogeneous = np.concatenate([vertices[:, :3], np.ones((vertices.shape[0], 1))], axis=1)
    blended = np.einsum("vk,fvkab->fvab", weights, matrices[:, joints])
    out: np.ndarray = np.einsum("fvab,vb->fva", blended, homogeneous)[..., :3]
    return out


def _characters(tmp_path: Path) -> list[tuple[str, Path]]:
    found = [("tube", write_skinned_gltf(tmp_path / "tube.glb", bend=80.0)),
             ("tube, 8 influences", write_skinned_gltf(tmp_path / "tube8.glb", influences=8))]
    found += [(name, DATA / name) for name in ("cesium-man.glb", "fox.glb") if (DATA / name).is_file()]
    return found


def test_every_skinned_vertex_lies_within_the_bound(tmp_path: Path) -> None:
    for name, path in _characters(tmp_path):
        motion = load_gltf(path)
        character = load_character(path, motion).character
        assert character is not None and character.bound is not None, name
        lo_frame, hi_frame = motion.frame_range()
        left, right = poses_at(emphasize(motion), np.linspace(lo_frame, hi_frame, 9))
        for pose in (left, right):
            m = joint_matrices(character, pose)
            points = _skinned(character, m)
            bound = mesh_bound(character, m)[:, :3].reshape(m.shape[0], -1, 3)
            boxes = mesh_corners(character, m)[:, :3].reshape(m.shape[0], -1, 3)
            tol = 1e-6 * float(np.ptp(points))
            # Within the bound's extent along any direction (here the axes and two diagonals)...
            for axis in (np.eye(3), np.array([[1.0, 1.0, 0.0], [0.0, 1.0, -1.0]]) / np.sqrt(2.0)):
                for d in axis:
                    p, b = points @ d, bound @ d
                    assert np.all(p.min(axis=1) >= b.min(axis=1) - tol), name
                    assert np.all(p.max(axis=1) <= b.max(axis=1) + tol), name
            # ... and the bound never reaches past the joints' boxes.
            assert np.all(bound.min(axis=1) >= boxes.min(axis=1) - tol), name
            assert np.all(bound.max(axis=1) <= boxes.max(axis=1) + tol), name


def test_the_bound_gives_up_past_its_size() -> None:
    rng = np.random.default_rng(3)
    positions = rng.normal(size=(50, 3))
    joints = rng.integers(0, 20, size=(50, 4))
    weights = np.full((50, 4), 0.25)
    assert influence_bound(positions, joints, weights, max_points=8) is None
    joint, points = influence_bound(positions, joints, weights)  # type: ignore[misc]
    assert joint.shape[0] == points.shape[0] and points.shape[1] == 4
    assert np.all(points[:, 3] == 1.0)


@pytest.mark.parametrize("weights", [np.array([[1.0, 0.0, 0.0, 0.0]]), np.array([[0.5, 0.5, 0.0, 0.0]])])
def test_a_vertex_is_bounded_by_the_joints_it_blends_only(weights: np.ndarray) -> None:
    joint, points = influence_bound(np.array([[1.0, 2.0, 3.0]]), np.array([[4, 7, 9, 11]]),  # type: ignore[misc]
                                    weights)
    assert set(joint.tolist()) == ({4} if weights[0, 1] == 0.0 else {4, 7})
    assert np.allclose(points[:, :3], [1.0, 2.0, 3.0])
