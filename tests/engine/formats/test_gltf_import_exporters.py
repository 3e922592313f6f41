"""glTF import of what real exporters write: float32 noise in scales, static non-uniform and
animated scale, key times with float32 jitter or on no rate, sparse accessors, several skins,
files confined to their folder; and the rates-0 export reproducing every joint's world
transform at the file's key times (0.01 degrees, 1e-4 of the figure's size), measured by the
independent evaluator of ``gltf_helpers`` (pygltflib, numpy, scipy; not the project's reader)."""

from __future__ import annotations

import json
import os
import struct
from pathlib import Path

import numpy as np
import pytest

from engine.errors import MotionFileError
from engine.formats.gltf import export_frames, write_glb
from engine.formats.gltf_import import load_gltf
from engine.formats.io import reading_notes
from engine.method.emphasis import emphasize, sample
from engine.model.motion import Motion
from tests.conftest import PROJECT_ROOT
from tests.engine.formats.gltf_helpers import (
    Scene,
    Track,
    _data,
    _load,
    animation_index,
    chain,
    quat_about,
    unscaled,
    world_transforms,
    write,
)

DATA = PROJECT_ROOT.parent / "shared" / "data"
#: The bounds of issue 20's round trip: degrees, and fractions of the figure's size.
DEGREES, SIZE = 0.01, 1e-4


def key_times(path: Path, animation: int = 0) -> np.ndarray:
    """Every key time of ``animation`` as the file stores it (float32 read exactly)."""
    gltf, blob = _load(path)
    anim = gltf.animations[animation]
    return np.unique(np.concatenate([_data(gltf, blob, s.input)[:, 0] for s in anim.samplers]))


def exported(motion: Motion, tmp_path: Path) -> Path:
    """``motion`` exported with every rate 0 (nothing changes)."""
    still = motion.with_settings(motion.settings.updated(t_rate=0.0, a_rate=0.0, shape_rate=0.0))
    result = emphasize(still)
    out = tmp_path / "rates0.glb"
    write_glb(result, export_frames(result), out)
    return out


def joint_errors(source: Path, motion: Motion, out: Path, animation: int = 0,
                 raw: bool = False, snap: bool = True) -> tuple[float, float]:
    """Largest rotation error (degrees) and position error (fraction of the figure's extent) of
    every joint's world transform, the source at its own key times against the export at those
    times snapped to the motion's frames (float32 jitter is not a change), both evaluated
    independently. ``raw``: compare the whole linear part (rest scales), not only its rotation;
    ``snap=False``: times on no rate, the export at the same times."""
    times = key_times(source, animation)
    frames = times * motion.fps
    near = np.round(frames)
    snapped = np.where(np.abs(frames - near) <= 0.01, near, frames) if snap else frames
    a = world_transforms(source, animation, times)
    b = world_transforms(out, animation_index(out, "emphasised"), snapped / motion.fps)
    names = motion.skeleton.names
    joints = np.stack([a[n][:, :3, 3] for n in names], axis=1).reshape(-1, 3)
    extent = float(np.ptp(joints, axis=0).max())
    degrees = position = 0.0
    for n in names:
        ma, mb = (a[n], b[n]) if raw else (unscaled(a[n]), unscaled(b[n]))
        if raw:
            degrees = max(degrees, float(np.abs(ma[:, :3, :3] - mb[:, :3, :3]).max()) * 180 / np.pi)
        else:
            rel = np.einsum("tji,tjk->tik", ma[:, :3, :3], mb[:, :3, :3])
            # The angle of R_a^T R_b from its antisymmetric part (accurate near 0).
            axis = np.stack([rel[:, 2, 1] - rel[:, 1, 2], rel[:, 0, 2] - rel[:, 2, 0],
                             rel[:, 1, 0] - rel[:, 0, 1]], axis=1)
            cosine = (np.trace(rel, axis1=1, axis2=2) - 1.0) / 2.0
            angle = np.degrees(np.arctan2(np.linalg.norm(axis, axis=1) / 2.0, cosine))
            degrees = max(degrees, float(angle.max()))
        position = max(position, float(np.abs(ma[:, :3, 3] - mb[:, :3, 3]).max()) / extent)
    return degrees, position


def walk_tracks(t: np.ndarray) -> list[Track]:
    s = np.linspace(0.0, 1.0, t.size)
    return [
        Track(0, "translation", t, np.stack([0.5 * s, 1.0 + 0.1 * np.sin(6 * s), np.zeros(t.size)], axis=1)),
        Track(0, "rotation", t, quat_about([0, 1, 0], 120.0 * s)),
        Track(1, "rotation", t, quat_about([0, 0, 1], 20.0 + 60.0 * np.sin(4 * s))),
        Track(2, "rotation", t, quat_about([0.6, 0.0, 0.8], -90.0 * np.sin(5 * s))),
    ]


# ---------------------------------------------------------------------------
# Scales


def test_scale_noise_reads_as_uniform_and_constant_with_one_note(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    nodes = chain()
    nodes[0]["scale"] = [0.01 * (1 + 4e-5), 0.01 * (1 - 3e-5), 0.01]  # float noise about a uniform 0.01
    nodes[1]["scale"] = [1.0 + 6e-5, 1.0, 1.0 - 2e-5]
    t = np.arange(30) / 30.0
    noise = np.clip(1.0 + 3e-5 * rng.standard_normal((t.size, 3)), 1 - 6e-5, 1 + 6e-5)
    tracks = [*walk_tracks(t), Track(2, "scale", t, noise), Track(3, "scale", t[[0, -1]], np.ones((2, 3)))]
    path = write(Scene(nodes, {"walk": tracks}), tmp_path / "noisy")
    motion = load_gltf(path)
    notes = reading_notes(motion)
    assert len(notes) == 1 and "3 node scales within 0.0001 (relative) of uniform or constant" in notes[0]
    assert not motion.base_scales
    assert {o.scale for o in motion.skeleton.objects} == {(1.0, 1.0, 1.0)}
    np.testing.assert_allclose(motion.skeleton.object("spine").offset, (0.0, 0.003, 0.0), rtol=1e-4)
    degrees, position = joint_errors(path, motion, exported(motion, tmp_path))
    assert degrees < DEGREES and position < SIZE


def test_scale_beyond_the_tolerance_is_not_noise(tmp_path: Path) -> None:
    nodes = chain()
    nodes[1]["scale"] = [1.0 + 3e-4, 1.0, 1.0]
    path = write(Scene(nodes, {"walk": walk_tracks(np.arange(10) / 30.0)}), tmp_path / "stretched")
    motion = load_gltf(path)
    assert motion.skeleton.object("spine").scale == pytest.approx((1.0003, 1.0, 1.0))
    assert reading_notes(motion) == ()


@pytest.mark.parametrize("dense", [True, False])
def test_static_non_uniform_scale_is_kept_as_the_rest_scale(dense: bool, tmp_path: Path) -> None:
    nodes = chain()
    nodes[1]["scale"] = [1.0, 2.0, 0.5]  # the spine stretched: the arm below turns in a sheared frame
    nodes[2]["scale"] = [0.5, 1.0, 1.5]
    t = np.arange(30) / 30.0 if dense else np.array([0.0, 10.0, 17.0, 29.0]) / 30.0
    path = write(Scene(nodes, {"walk": walk_tracks(t)}), tmp_path / "stretched")
    motion = load_gltf(path)
    assert (motion.capture is not None) == dense
    assert motion.skeleton.object("spine").scale == (1.0, 2.0, 0.5)
    assert motion.skeleton.object("hand").scale == (1.0, 1.0, 1.0)
    out = exported(motion, tmp_path)
    degrees, position = joint_errors(path, motion, out, raw=True)
    assert degrees < 1e-4 and position < 1e-6
    # The export's own reading keeps the rest scales: the same skeleton.
    again = load_gltf(out, animation="original")
    assert again.skeleton.object("arm").scale == (0.5, 1.0, 1.5)


@pytest.mark.parametrize("dense", [True, False])
def test_animated_scale_is_carried_through(dense: bool, tmp_path: Path) -> None:
    t = np.arange(31) / 30.0 if dense else np.array([0.0, 10.0, 17.0, 30.0]) / 30.0
    grow = np.interp(t, [0.0, 0.5, 1.0], [1.0, 1.6, 0.7])
    tracks = [*walk_tracks(t), Track(1, "scale", t, np.repeat(grow[:, None], 3, axis=1)),
              Track(2, "scale", t[[0, -1]], np.array([[1.0, 1.0, 1.0], [2.0, 2.0, 2.0]]))]
    path = write(Scene(chain(), {"walk": tracks}), tmp_path / "growing")
    motion = load_gltf(path)
    assert set(motion.base_scales) == {"spine", "arm", "hand"}  # glTF scales what lies below
    out = exported(motion, tmp_path)
    degrees, position = joint_errors(path, motion, out)
    assert degrees < 1e-4 and position < 1e-6
    # The sampled sizes are the file's scales (rates 0); shape emphasis multiplies on top.
    frames = np.round(key_times(path) * 30.0)
    still = emphasize(motion.with_settings(motion.settings.updated(t_rate=0.0, a_rate=0.0, shape_rate=0.0)))
    sizes = sample(still, frames).size
    arm_scale = np.interp(frames / 30.0, [0.0, 1.0], [1.0, 2.0])
    np.testing.assert_allclose(sizes[:, motion.skeleton.index("arm")],
                               np.interp(frames / 30.0, t, grow) * arm_scale, rtol=1e-6)
    shaped = emphasize(motion.with_settings(motion.settings.updated(shape_rate=0.05)))
    ratio = sample(shaped, frames).size / sizes
    own = sample(emphasize(Motion(motion.skeleton, motion.rotations, motion.fps,
                                  settings=shaped.motion.settings, translations=motion.translations,
                                  capture=motion.capture)), frames).size
    np.testing.assert_allclose(ratio, own, rtol=1e-9)
    # One frame (the viewport's path) is the same as many.
    one = sample(still, frames[2:3]).size
    np.testing.assert_array_equal(one[0], sizes[2])


def test_animated_non_uniform_scale_reads_its_uniform_part_with_a_note(tmp_path: Path) -> None:
    t = np.array([0.0, 1.0])
    tracks = [*walk_tracks(t), Track(1, "scale", t, np.array([[1.0, 1.0, 1.0], [2.0, 1.0, 0.5]]))]
    motion = load_gltf(write(Scene(chain(), {"walk": tracks}), tmp_path / "squash"))
    assert any("differs between axes" in n for n in reading_notes(motion))
    np.testing.assert_allclose(motion.base_scales["spine"].values, [1.0, 1.0], atol=1e-12)


def test_zero_or_mirroring_scale_is_one_clear_error(tmp_path: Path) -> None:
    nodes = chain()
    nodes[2]["scale"] = [1.0, -1.0, 1.0]
    path = write(Scene(nodes, {"walk": walk_tracks(np.arange(4) / 30.0)}), tmp_path / "mirror")
    with pytest.raises(MotionFileError, match=r"mirror\.glb: nodes\[2\]\.scale: .*only positive scales"):
        load_gltf(path)


# ---------------------------------------------------------------------------
# Key rate


def jittered_scene(fps: float = 37.5, frames: int = 60, jitter: float = 1.4e-3) -> Scene:
    rng = np.random.default_rng(7)
    t = (np.arange(frames) + rng.uniform(-jitter, jitter, frames)) / fps
    t[0] = 0.0
    return Scene(chain(), {"take": walk_tracks(t.astype(np.float32).astype(np.float64))})


def test_jittered_times_at_37_5_fps_find_the_rate(tmp_path: Path) -> None:
    path = write(jittered_scene(), tmp_path / "jitter")
    motion = load_gltf(path)
    assert motion.fps == 37.5
    assert motion.capture is not None
    np.testing.assert_array_equal(motion.capture.frames, np.arange(60.0))
    assert any("frames off 37.5 fps" in n for n in reading_notes(motion))
    degrees, position = joint_errors(path, motion, exported(motion, tmp_path))
    assert degrees < DEGREES and position < SIZE


@pytest.mark.parametrize("fps", [24.0, 25.0, 30.0, 60.0, 120.0, 240.0])
def test_common_rates_are_found_with_jitter(fps: float, tmp_path: Path) -> None:
    assert load_gltf(write(jittered_scene(fps, 40, 3e-3), tmp_path / "j")).fps == fps


def test_few_keys_at_24_fps_are_not_23_976(tmp_path: Path) -> None:
    t = np.arange(6) / 24.0
    assert load_gltf(write(Scene(chain(), {"a": walk_tracks(t)}), tmp_path / "short")).fps == 24.0


def test_times_on_no_rate_are_keys_at_their_own_times(tmp_path: Path) -> None:
    rng = np.random.default_rng(11)
    t = np.cumsum(rng.uniform(0.011, 0.09, 20))
    path = write(Scene(chain(), {"a": walk_tracks(t)}), tmp_path / "irregular")
    motion = load_gltf(path)
    assert motion.capture is None and motion.fps == 24.0
    stored = t.astype(np.float32).astype(np.float64)
    np.testing.assert_allclose(motion.rotations[("arm", "x")].times, stored * 24.0, rtol=1e-12)
    assert any("fit no frame rate" in n for n in reading_notes(motion))
    degrees, position = joint_errors(path, motion, exported(motion, tmp_path), snap=False)
    assert degrees < 1e-4 and position < 1e-6


# ---------------------------------------------------------------------------
# Accessors, skins


def _sparse_glb(tmp_path: Path, without_view: bool) -> tuple[Path, Path]:
    """A file whose arm rotations are a sparse accessor, and the same file written densely."""
    t = np.array([0.0, 10.0, 20.0, 30.0]) / 30.0
    q = quat_about([1, 0, 0], np.array([0.0, 50.0, -30.0, 0.0]))
    dense = write(Scene(chain(), {"a": [Track(2, "rotation", t, q)]}), tmp_path / "dense")
    data = dense.read_bytes()
    (n,) = struct.unpack_from("<I", data, 12)
    doc = json.loads(data[20:20 + n])
    (m,) = struct.unpack_from("<I", data, 20 + n)
    blob = bytearray(data[28 + n:28 + n + m])
    out = doc["animations"][0]["samplers"][0]["output"]
    acc = doc["accessors"][out]
    # Keys 1 and 2 substituted; the base keeps 0 and 3 (identity quaternions), or zeros then...
    base = np.tile(np.array([0.0, 0.0, 0.0, 1.0], "<f4"), (4, 1))
    changed = [1, 2]
    if without_view:  # ...no base at all: every key is a sparse value
        changed = [0, 1, 2, 3]
    for payload in (base.tobytes(), np.array(changed, "<u2").tobytes() + b"\0" * (len(changed) % 2 * 2),
                    q[changed].astype("<f4").tobytes()):
        doc["bufferViews"].append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(payload)})
        blob.extend(payload)
    views = len(doc["bufferViews"])
    acc["sparse"] = {"count": len(changed), "indices": {"bufferView": views - 2, "componentType": 5123},
                     "values": {"bufferView": views - 1}}
    acc["bufferView"] = views - 3
    if without_view:
        del acc["bufferView"]
    doc["buffers"][0]["byteLength"] = len(blob)
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    blob.extend(b"\0" * (-len(blob) % 4))
    glb = (struct.pack("<III", 0x46546C67, 2, 28 + len(text) + len(blob))
           + struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(blob), 0x004E4942)
           + bytes(blob))
    path = tmp_path / ("sparse-noview.glb" if without_view else "sparse.glb")
    path.write_bytes(glb)
    return path, dense


@pytest.mark.parametrize("without_view", [False, True])
def test_sparse_accessors_read_as_their_dense_equal(without_view: bool, tmp_path: Path) -> None:
    path, dense = _sparse_glb(tmp_path, without_view)
    sparse_motion, dense_motion = load_gltf(path), load_gltf(dense)
    for key, channel in dense_motion.rotations.items():
        np.testing.assert_allclose(sparse_motion.rotations[key].values, channel.values, atol=1e-9)
    degrees, position = joint_errors(path, sparse_motion, exported(sparse_motion, tmp_path))
    assert degrees < 1e-4 and position < 1e-6


def test_every_skin_brings_its_joints(tmp_path: Path) -> None:
    nodes = [*chain(), {"name": "tail", "translation": [0.0, -0.2, 0.0]}]
    nodes[0]["children"] = [1, 4]
    path = write(Scene(nodes, {"a": walk_tracks(np.arange(4) / 30.0)}, skin=[0, 1, 2]), tmp_path / "two")
    gltf, blob = _load(path)
    gltf.skins.append(type(gltf.skins[0])(joints=[0, 3, 4]))
    gltf.set_binary_blob(blob)
    gltf.save_binary(str(path))
    assert set(load_gltf(path).skeleton.names) == {"hips", "spine", "arm", "hand", "tail"}


# ---------------------------------------------------------------------------
# Confinement (issue 24.1): buffers only from the file's own folder


def _external(tmp_path: Path, uri: str) -> Path:
    folder = tmp_path / "motion"
    folder.mkdir(exist_ok=True)
    path = write(Scene(chain(), {"a": walk_tracks(np.arange(4) / 30.0)}), folder / "walk", "external")
    doc = json.loads(path.read_text())
    doc["buffers"][0]["uri"] = uri
    path.write_text(json.dumps(doc))
    return path


SECRET = b"SECRETBYTES:x:0:0\n" * 64


@pytest.mark.parametrize("uri", ["../secret.bin", "%2e%2e/secret.bin", "sub/../../secret.bin",
                                 "link.bin", "linkdir/secret.bin", "file:///etc/passwd", "/etc/passwd",
                                 "http://example.com/walk.bin", "walk.bin%00.png", "%2Fetc%2Fpasswd",
                                 "devlink", "pipe", "missing.bin", "."])
def test_buffers_outside_the_folder_are_refused(uri: str, tmp_path: Path) -> None:
    (tmp_path / "secret.bin").write_bytes(SECRET)
    path = _external(tmp_path, uri)
    os.symlink(tmp_path / "secret.bin", path.parent / "link.bin")
    os.symlink(tmp_path, path.parent / "linkdir")
    os.symlink("/dev/zero", path.parent / "devlink")
    os.mkfifo(path.parent / "pipe")  # inside the folder, but not a regular file (never opened)
    with pytest.raises(MotionFileError) as caught:
        load_gltf(path)
    message = str(caught.value)
    assert message.startswith(f"{path}: buffers[0].uri: "), message
    assert "\n" not in message and "SECRETBYTES" not in message and "e+" not in message, message
    shown = uri.replace("%00", "\\x00")
    assert repr(uri)[1:-1] in message or shown in message or "walk.bin" in message, message


def test_buffer_in_a_sub_folder_or_escaped_name_is_read(tmp_path: Path) -> None:
    path = _external(tmp_path, "data%20files/walk.bin")
    (path.parent / "data files").mkdir()
    os.replace(path.parent / "walk.bin", path.parent / "data files" / "walk.bin")
    os.symlink("data files/walk.bin", path.parent / "inside.bin")
    assert load_gltf(path).skeleton.names == ("hips", "spine", "arm", "hand")
    doc = json.loads(path.read_text())
    doc["buffers"][0]["uri"] = "inside.bin"  # a link that stays in the folder
    path.write_text(json.dumps(doc))
    assert load_gltf(path).skeleton.names == ("hips", "spine", "arm", "hand")


# ---------------------------------------------------------------------------
# The real files


@pytest.mark.parametrize("name", ["cesium-man.glb", "fox.glb"])
def test_real_exporters_files_import_and_round_trip(name: str, tmp_path: Path) -> None:
    path = DATA / name
    if not path.exists():
        pytest.skip(f"{path} is absent (the shared data folder)")
    motion = load_gltf(path)
    notes = reading_notes(motion)
    assert len(notes) == 1 and "of uniform or constant read as such" in notes[0], notes
    degrees, position = joint_errors(path, motion, exported(motion, tmp_path))
    assert degrees < DEGREES and position < SIZE, (degrees, position)


def test_a_motion_file_keeps_rest_and_base_scales(tmp_path: Path) -> None:
    from engine.formats.motion_json import load_motion_json, save_motion_json

    nodes = chain()
    nodes[1]["scale"] = [1.0, 2.0, 0.5]
    t = np.array([0.0, 10.0, 20.0]) / 30.0
    tracks = [*walk_tracks(t), Track(2, "scale", t, np.array([[1.0] * 3, [1.5] * 3, [0.8] * 3]))]
    motion = load_gltf(write(Scene(nodes, {"a": tracks}), tmp_path / "scaled"))
    save_motion_json(motion, tmp_path / "scaled.json")
    again = load_motion_json(tmp_path / "scaled.json")
    assert again.skeleton == motion.skeleton and dict(again.base_scales) == dict(motion.base_scales)
    assert again == motion


def test_an_uncommon_rate_is_found_from_the_steps(tmp_path: Path) -> None:
    fps = 1000.0 / 33.0  # 30.303 fps: no candidate, and its rounded value drifts over 600 frames
    t = (np.arange(600) + np.random.default_rng(5).uniform(-2e-3, 2e-3, 600)) / fps
    t[0] = 0.0
    motion = load_gltf(write(Scene(chain(), {"a": walk_tracks(t)}), tmp_path / "odd"))
    assert motion.fps == pytest.approx(fps, rel=1e-6) and motion.capture is not None


# ---------------------------------------------------------------------------
# The kept export (the user's file back) of animated scales and spline keys


def kept(motion: Motion, source: Path, tmp_path: Path, **rates: float) -> tuple[Path, int]:
    """``motion`` (read from ``source``) emphasised at ``rates`` (default all 0), given back as the
    kept export; the path and the new animation's index."""
    from engine.formats.gltf_keep import write_kept_gltf

    settings = motion.settings.updated(**{"t_rate": 0.0, "a_rate": 0.0, "shape_rate": 0.0, **rates})
    out = tmp_path / "kept.glb"
    made = write_kept_gltf(emphasize(motion.with_settings(settings)), source, out)
    return out, made.index


def raw_world_errors(source: Path, out: Path, index: int, seconds: np.ndarray) -> float:
    """Largest difference of any node's whole world matrix (rotation, scale, position) between
    the source's first animation and the export's animation ``index`` at ``seconds``."""
    a = world_transforms(source, 0, seconds)
    b = world_transforms(out, index, seconds)
    return max(float(np.abs(a[n] - b[n]).max()) for n in a)


def squash_tracks(t: np.ndarray) -> list[Track]:
    """The walk with the spine's scale moving differently on each axis, the arm's uniformly."""
    grow = np.interp(t, [0.0, 0.5, 1.0], [1.0, 1.6, 0.7])
    spine = np.stack([grow, np.interp(t, [0.0, 1.0], [1.0, 0.5]), 1.0 / grow], axis=1)
    return [*walk_tracks(t), Track(1, "scale", t, spine),
            Track(2, "scale", t[[0, -1]], np.array([[1.0, 1.0, 1.0], [2.0, 2.0, 2.0]]))]


@pytest.mark.parametrize("dense", [True, False])
def test_an_animated_scale_comes_back_per_axis_and_the_emphasis_multiplies_on_top(dense: bool,
                                                                                  tmp_path: Path) -> None:
    t = np.arange(31) / 30.0 if dense else np.array([0.0, 10.0, 17.0, 30.0]) / 30.0
    path = write(Scene(chain(), {"walk": squash_tracks(t)}), tmp_path / "squash")
    motion = load_gltf(path, keys="every:4")  # enough keys for equation 7 to act
    # Rates 0: every node's whole world transform, scale axes included, as the file has it, at
    # the key times and between them (the file's own samplers are written back).
    out, index = kept(motion, path, tmp_path)
    between = np.linspace(0.0, 1.0, 47)
    assert raw_world_errors(path, out, index, np.concatenate([t, between])) < 1e-6
    # Shape emphasis: each node's exported scale is the file's (per axis) times the object's
    # emphasis over its parent's, the same factor on every axis.
    out, index = kept(motion, path, tmp_path, t_rate=0.5, a_rate=0.5, shape_rate=0.05)
    gltf, blob = _load(out)
    anim = gltf.animations[index]
    written = {c.target.node: anim.samplers[c.sampler] for c in anim.channels if c.target.path == "scale"}
    shown = 0.0
    for tr in squash_tracks(t):
        if tr.path != "scale":
            continue
        sampler = written[tr.node]
        seconds = _data(gltf, blob, sampler.input)[:, 0]
        original = np.stack([np.interp(seconds, tr.times, tr.values[:, k]) for k in range(3)], axis=1)
        factor = _data(gltf, blob, sampler.output) / original
        np.testing.assert_allclose(factor, np.repeat(factor[:, :1], 3, axis=1), rtol=1e-5)
        shown = max(shown, float(np.abs(factor - 1.0).max()))
    assert shown > 1e-3  # the emphasis shows


def test_spline_keys_and_holds_come_back_with_their_tangents(tmp_path: Path) -> None:
    t = np.array([0.0, 8.0, 20.0, 30.0]) / 30.0
    q = quat_about([0, 0, 1], np.array([0.0, 50.0, -20.0, 35.0]))
    in_tangent = np.tile([0.0, 0.0, 0.4, 0.0], (t.size, 1))
    out_tangent = np.tile([0.0, 0.0, -0.2, 0.1], (t.size, 1))
    spline = np.stack([in_tangent, q, out_tangent], axis=1).reshape(-1, 4)
    hold = np.array([[0.0, 1.0, 0.0], [0.2, 1.1, 0.0], [0.4, 1.0, 0.1], [0.5, 1.0, 0.0]])
    tracks = [Track(1, "rotation", t, spline, "CUBICSPLINE"), Track(0, "translation", t, hold, "STEP"),
              Track(2, "rotation", t, quat_about([1, 0, 0], np.array([0.0, 30.0, 10.0, 0.0])))]
    path = write(Scene(chain(), {"pose": tracks}), tmp_path / "spline")
    motion = load_gltf(path)
    gltf, blob = _load(path)
    source = {(c.target.node, c.target.path): gltf.animations[0].samplers[c.sampler]
              for c in gltf.animations[0].channels}

    def samplers(out: Path, index: int) -> dict[tuple[int, str], tuple[str, np.ndarray, np.ndarray]]:
        g, b = _load(out)
        anim = g.animations[index]
        return {(c.target.node, c.target.path): (anim.samplers[c.sampler].interpolation,
                                                 _data(g, b, anim.samplers[c.sampler].input),
                                                 _data(g, b, anim.samplers[c.sampler].output))
                for c in anim.channels}

    # Rates 0: every channel's sampler is the input's (interpolation, key times, tangents).
    out, index = kept(motion, path, tmp_path)
    back = samplers(out, index)
    for key, s in source.items():
        interpolation, times, values = back[key]
        assert interpolation == (s.interpolation or "LINEAR")
        np.testing.assert_array_equal(times, _data(gltf, blob, s.input))
        np.testing.assert_array_equal(values, _data(gltf, blob, s.output))
    assert raw_world_errors(path, out, index, np.linspace(0.0, 1.0, 61)) < 1e-6
    # An emphasised rotation is written as samples (LINEAR) at the exported frames.
    out, index = kept(motion, path, tmp_path, t_rate=0.5, a_rate=0.5)
    back = samplers(out, index)
    assert back[(1, "rotation")][0] == "LINEAR" and back[(1, "rotation")][1].size > t.size


@pytest.mark.parametrize("name", ["cesium-man.glb", "fox.glb"])
def test_real_files_kept_export_at_rates_zero_poses_every_node_as_the_file(name: str, tmp_path: Path) -> None:
    path = DATA / name
    if not path.exists():
        pytest.skip(f"{path} is absent (the shared data folder)")
    motion = load_gltf(path)
    out, index = kept(motion, path, tmp_path)
    times = key_times(path)
    seconds = np.concatenate([times, (times[:-1] + times[1:]) / 2.0])  # at the keys and between
    a = world_transforms(path, 0, seconds)
    b = world_transforms(out, index, seconds)
    joints = np.stack([a[n][:, :3, 3] for n in motion.skeleton.names if n in a], axis=1).reshape(-1, 3)
    extent = float(np.ptp(joints, axis=0).max())
    assert max(float(np.abs(a[n][:, :3, :3] - b[n][:, :3, :3]).max()) for n in a) < np.radians(DEGREES)
    assert max(float(np.abs(a[n][:, :3, 3] - b[n][:, :3, 3]).max()) for n in a) < SIZE * extent
