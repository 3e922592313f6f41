"""A glTF node's animated scale that moves differently on each axis, carried through unchanged:
the engine's forward kinematics poses every joint as the file does (its whole world transform,
scale axes included, at the file's key times: 0.01 degrees and 1e-4 of the figure's size, by the
independent evaluator of ``gltf_helpers``), the rates-0 export gives it back, and the shape
emphasis multiplies on top."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from engine.formats.gltf import export_frames, write_glb
from engine.formats.gltf_import import load_gltf
from engine.formats.gltf_keep import write_kept_gltf
from engine.formats.io import reading_notes
from engine.method.emphasis import EmphasisResult, emphasize, sample, unemphasised_sizes
from engine.method.sampling import axis_scales
from engine.model.motion import Motion
from engine.model.skeleton import forward_kinematics
from tests.engine.formats.gltf_helpers import Scene, Track, chain, quat_about, world_transforms, write

#: The bounds of issue 20's round trip: degrees, and fractions of the figure's size.
DEGREES, SIZE = 0.01, 1e-4


def tracks(t: np.ndarray, interpolation: str = "LINEAR") -> list[Track]:
    """A walk whose spine squashes and stretches differently on each axis while the arm below it
    turns (its frame sheared by the spine's scale), the arm growing uniformly."""
    s = np.linspace(0.0, 1.0, t.size)
    spine = np.stack([np.interp(t, [0.0, 0.5, 1.0], [1.0, 1.7, 0.8]), np.interp(t, [0.0, 1.0], [1.0, 0.5]),
                      np.interp(t, [0.0, 0.4, 1.0], [1.0, 0.6, 1.3])], axis=1)
    return [
        Track(0, "translation", t, np.stack([0.5 * s, 1.0 + 0.1 * np.sin(6 * s), np.zeros(t.size)], axis=1)),
        Track(0, "rotation", t, quat_about([0, 1, 0], 120.0 * s)),
        Track(1, "rotation", t, quat_about([0, 0, 1], 20.0 + 60.0 * np.sin(4 * s))),
        Track(1, "scale", t, spine, interpolation),
        Track(2, "rotation", t, quat_about([0.6, 0.0, 0.8], -90.0 * np.sin(5 * s))),
        Track(2, "scale", t[[0, -1]], np.array([[1.0, 1.0, 1.0], [1.5, 1.5, 1.5]])),
    ]


def stored(t: np.ndarray) -> np.ndarray:
    """The key times as the file stores them (float32): a STEP key holds from there on."""
    return t.astype(np.float32).astype(np.float64)


def still(motion: Motion, **rates: float) -> EmphasisResult:
    settings = motion.settings.updated(**{"t_rate": 0.0, "a_rate": 0.0, "shape_rate": 0.0, **rates})
    return emphasize(motion.with_settings(settings))


def engine_world(result: EmphasisResult, frames: np.ndarray,
                 emphasised: bool = False) -> dict[str, np.ndarray]:
    """Every object's world matrix ``(F, 4, 4)`` by the engine's forward kinematics: its linear
    part the pose's (rotation, rest and axis scales) times its size, its joint the position."""
    s = sample(result, frames)
    size = s.size if emphasised else unemphasised_sizes(result, frames)
    pose = forward_kinematics(result.motion.skeleton, s.emphasised if emphasised else s.original,
                              s.translation, size, axis_scales(result, frames))
    out = {}
    for i, name in enumerate(result.motion.skeleton.names):
        m = np.zeros((frames.size, 4, 4))
        m[:, :3, :3] = pose.rotation[:, i] * size[:, i, None, None]
        m[:, :3, 3] = pose.joint[:, i]
        m[:, 3, 3] = 1.0
        out[name] = m
    return out


def errors(a: dict[str, np.ndarray], b: dict[str, np.ndarray], names: tuple[str, ...]) -> tuple[float, float]:
    """Largest difference of the world matrices' linear parts (as degrees of a unit column: the
    scale axes count as much as the rotation) and of the joints (a fraction of the figure's size)."""
    joints = np.stack([a[n][:, :3, 3] for n in names], axis=1).reshape(-1, 3)
    extent = float(np.ptp(joints, axis=0).max())
    degrees = max(float(np.abs(a[n][:, :3, :3] - b[n][:, :3, :3]).max()) for n in names) * 180 / np.pi
    position = max(float(np.abs(a[n][:, :3, 3] - b[n][:, :3, 3]).max()) for n in names) / extent
    return degrees, position


def directions(world: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The world matrices with a uniform scale divided out (their linear part over the cube root
    of its determinant): what is left of a scale that differs between axes, and the rotation."""
    out = {}
    for name, m in world.items():
        m = m.copy()
        m[:, :3, :3] /= np.cbrt(np.linalg.det(m[:, :3, :3]))[:, None, None]
        out[name] = m
    return out


@pytest.mark.parametrize(("dense", "interpolation"), [(True, "LINEAR"), (False, "LINEAR"), (False, "STEP")])
def test_forward_kinematics_poses_every_joint_as_the_file(dense: bool, interpolation: str,
                                                         tmp_path: Path) -> None:
    t = np.arange(31) / 30.0 if dense else np.array([0.0, 10.0, 17.0, 30.0]) / 30.0
    path = write(Scene(chain(), {"squash": tracks(t, interpolation)}), tmp_path / "squash")
    motion = load_gltf(path)
    assert {k[0] for k in motion.axis_scales} == {"spine"}  # the arm's scale is uniform
    assert any("carried through per axis" in n for n in reading_notes(motion))
    result = still(motion)
    frames = np.round(t * motion.fps)
    file = world_transforms(path, 0, stored(t))
    names = motion.skeleton.names
    degrees, position = errors(file, engine_world(result, frames), names)
    assert degrees < DEGREES and position < SIZE
    # It can fail: the uniform part alone (what the engine did before) is far off.
    s = sample(result, frames)
    uniform = forward_kinematics(motion.skeleton, s.original, s.translation,
                                 unemphasised_sizes(result, frames))
    hand = names.index("hand")
    assert float(np.abs(uniform.joint[:, hand] - file["hand"][:, :3, 3]).max()) > 10 * SIZE


@pytest.mark.parametrize("dense", [True, False])
def test_the_rates_zero_exports_give_the_scale_back_per_axis(dense: bool, tmp_path: Path) -> None:
    t = np.arange(31) / 30.0 if dense else np.array([0.0, 10.0, 17.0, 30.0]) / 30.0
    path = write(Scene(chain(), {"squash": tracks(t)}), tmp_path / "squash")
    motion = load_gltf(path)
    result = still(motion)
    names = motion.skeleton.names
    file = world_transforms(path, 0, t)
    kept = tmp_path / "kept.glb"
    made = write_kept_gltf(result, path, kept)
    assert max(errors(file, world_transforms(kept, made.index, t), names)) < 1e-5
    # The motion alone (boxes, `export --boxes`): the joints where the file has them, in frames
    # scaled per axis as the file's (the uniform sizes go on each joint's box node there).
    boxes = tmp_path / "boxes.glb"
    write_glb(result, export_frames(result), boxes)
    degrees, position = errors(directions(file), directions(world_transforms(boxes, 0, t)), names)
    assert degrees < DEGREES and position < SIZE


def test_the_shape_emphasis_multiplies_on_top(tmp_path: Path) -> None:
    t = np.arange(31) / 30.0
    path = write(Scene(chain(), {"squash": tracks(t)}), tmp_path / "squash")
    motion = load_gltf(path, keys="every:4")  # enough keys for equation 7 to act
    shaped = still(motion, shape_rate=0.05)
    frames = np.round(t * motion.fps)
    size = sample(shaped, frames).size
    base = unemphasised_sizes(shaped, frames)
    spine = motion.skeleton.index("spine")
    assert float(np.abs(size[:, spine] / base[:, spine] - 1.0).max()) > 1e-3  # the emphasis shows
    # The emphasised spine's world linear part: the file's (every axis) times its emphasis.
    file = world_transforms(path, 0, t)["spine"][:, :3, :3]
    ours = engine_world(shaped, frames, emphasised=True)["spine"][:, :3, :3]
    factor = np.linalg.norm(ours, axis=1) / np.linalg.norm(file, axis=1)  # per axis (column)
    np.testing.assert_allclose(factor, np.repeat((size[:, spine] / base[:, spine])[:, None], 3, axis=1),
                               rtol=1e-5)


def test_a_motion_file_keeps_the_axis_scales(tmp_path: Path) -> None:
    from engine.formats.motion_json import load_motion_json, save_motion_json

    t = np.array([0.0, 10.0, 17.0, 30.0]) / 30.0
    motion = load_gltf(write(Scene(chain(), {"squash": tracks(t, "STEP")}), tmp_path / "squash"))
    save_motion_json(motion, tmp_path / "squash.json")
    again = load_motion_json(tmp_path / "squash.json")
    assert again.axis_scales and dict(again.axis_scales) == dict(motion.axis_scales)
    assert again == motion
