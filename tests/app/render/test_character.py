"""app.render.character: a glTF file's skinned mesh bound to its motion's skeleton, and the
renderer drawing it (screenshots compared with the boxes' joints)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from app.render.character import (
    Character,
    decode_texture,
    joint_matrices,
    load_character,
    mesh_corners,
    skinned_points,
)
from app.render.figure_renderer import FigureRenderer
from app.render.headless import MotionFrames
from app.render.methods import Figures, frames_source
from app.render.poses import poses_at
from engine.errors import MotionFileError
from engine.formats.gltf_import import load_gltf
from engine.formats.gltf_mesh import MeshTexture
from engine.method.emphasis import emphasize, sample
from engine.model.motion import Motion
from engine.model.skeleton import Pose, forward_kinematics
from tests.conftest import PROJECT_ROOT
from tests.engine.formats.skinned_gltf import png_bytes, tube, write_skinned_gltf

DATA = PROJECT_ROOT.parent / "shared" / "data"
SIZE = (640, 360)


def _character(path: Path) -> tuple[Motion, Character]:
    motion = load_gltf(path)
    found = load_character(path, motion)
    assert found.character is not None, found.notes
    return motion, found.character


def _rest_pose(motion: Motion, size: np.ndarray | None = None, cross: np.ndarray | None = None) -> Pose:
    n = len(motion.skeleton)
    pose = forward_kinematics(motion.skeleton, np.zeros((1, n, 3)), None,
                              None if size is None else size[None])
    return Pose(pose.rotation, pose.joint, pose.far_end, pose.size, None if cross is None else cross[None])


@pytest.mark.parametrize("hip_scale", [1.0, 2.0])
def test_at_the_bind_pose_the_skinned_mesh_is_the_mesh(tmp_path: Path, hip_scale: float) -> None:
    motion, character = _character(write_skinned_gltf(tmp_path / "tube.glb", hip_scale=hip_scale))
    assert [motion.skeleton.names[i] for i in character.objects] == ["hip", "knee", "tip"]
    m = joint_matrices(character, _rest_pose(motion))
    np.testing.assert_allclose(m[0], np.repeat(np.eye(4)[None], 3, axis=0), atol=1e-6)
    np.testing.assert_allclose(skinned_points(character, m), tube()[0], atol=1e-6)


def test_shape_emphasis_scales_each_bone_about_its_joint(tmp_path: Path) -> None:
    motion, character = _character(write_skinned_gltf(tmp_path / "tube.glb"))
    size = np.array([2.0, 1.0, 1.0])
    # Uniform (the paper): the hip's vertices twice as far from the hip joint in every direction.
    m = joint_matrices(character, _rest_pose(motion, size))[0]
    np.testing.assert_allclose(m[0] @ [0.15, 0.5, 0.0, 1.0], [0.3, 1.0, 0.0, 1.0], atol=1e-9)
    # The knee moved to the end of the longer thigh; its own geometry keeps its size.
    np.testing.assert_allclose(m[1] @ [0.15, 1.5, 0.0, 1.0], [0.15, 2.5, 0.0, 1.0], atol=1e-9)
    # Volume preserving: across the bone by the cross-section instead.
    cross = 1.0 / np.sqrt(size)
    m = joint_matrices(character, _rest_pose(motion, size, cross))[0]
    np.testing.assert_allclose(m[0] @ [0.15, 0.5, 0.0, 1.0], [0.15 / np.sqrt(2.0), 1.0, 0.0, 1.0], atol=1e-9)


def test_the_corner_bound_holds_every_skinned_vertex(tmp_path: Path) -> None:
    motion, character = _character(write_skinned_gltf(tmp_path / "tube.glb"))
    left, right = poses_at(emphasize(motion), np.linspace(0.0, 12.0, 7))
    for pose in (left, right):
        m = joint_matrices(character, pose)
        corners = mesh_corners(character, m)[:, :3]
        points = skinned_points(character, m)
        assert np.all(points.min(axis=0) >= corners.min(axis=0) - 1e-9)
        assert np.all(points.max(axis=0) <= corners.max(axis=0) + 1e-9)


def test_a_motion_file_that_is_not_gltf_has_no_character(tmp_path: Path) -> None:
    motion = load_gltf(write_skinned_gltf(tmp_path / "tube.glb"))
    assert load_character(tmp_path / "walk.bvh", motion).character is None
    assert load_character(None, motion).notes == ()


def test_a_mesh_that_cannot_be_read_is_a_note_not_an_error(tmp_path: Path) -> None:
    good = load_gltf(write_skinned_gltf(tmp_path / "tube.glb"))
    found = load_character(write_skinned_gltf(tmp_path / "bad.glb", bad_joint=True), good)
    assert found.character is None
    (note,) = found.notes
    assert note.startswith("the mesh cannot be read: ") and "does not list" in note
    assert found.summary().startswith("no character mesh drawn (boxes); the mesh cannot be read")


def test_a_mesh_whose_joints_the_skeleton_lacks_is_left_out(tmp_path: Path) -> None:
    import json

    other = load_gltf(write_skinned_gltf(tmp_path / "tube.glb"))
    path = write_skinned_gltf(tmp_path / "shin.gltf")
    doc = json.loads(path.read_text(encoding="utf-8"))
    doc["nodes"][1]["name"] = "shin"
    path.write_text(json.dumps(doc), encoding="utf-8")
    unrecorded = Motion(other.skeleton, other.rotations, other.fps)  # no record of its nodes: by name
    found = load_character(path, unrecorded)
    assert found.character is None
    assert found.notes == ("mesh 'tube': its skin's joint 'shin' is not in the motion's skeleton (another "
                           "skin's?); not drawn",)


def test_a_texture_that_cannot_be_decoded_is_a_note_and_the_base_colour(tmp_path: Path) -> None:
    path = write_skinned_gltf(tmp_path / "tube.glb", texture=b"\x89PNG not really")
    found = load_character(path, load_gltf(path))
    assert found.character is not None
    (part,) = found.character.parts
    assert part.texture is None and part.base_color == pytest.approx((0.9, 0.1, 0.1, 1.0), abs=1e-6)
    (note,) = found.notes
    assert note.startswith("images[0]: the image cannot be decoded") and "base colour" in note


def test_a_texture_is_decoded_to_rgba_rows_from_the_top() -> None:
    from io import BytesIO

    image = Image.new("RGB", (2, 2), (0, 0, 255))
    image.putpixel((0, 0), (255, 0, 0))
    out = BytesIO()
    image.save(out, format="PNG")
    rgba = decode_texture(MeshTexture(out.getvalue(), "image/png", "images[0]"))
    assert rgba.shape == (2, 2, 4)
    assert tuple(rgba[0, 0]) == (255, 0, 0, 255) and tuple(rgba[1, 1]) == (0, 0, 255, 255)


# ---------------------------------------------------------------------------
# Screenshots


def _red(image: np.ndarray) -> np.ndarray:
    """The tube's pixels (its base colour is red; nothing else in the scene is)."""
    r, g, b = (image[..., c].astype(int) for c in range(3))
    return (r > 90) & (r > 2.5 * g) & (r > 2.5 * b)


def _project(points: np.ndarray, frames: MotionFrames, panel: int) -> np.ndarray:
    """Pixel (column, row from the top) of world ``points`` in panel ``panel`` of the picture."""
    x0, _y, pw, ph = frames.renderer.panel_rects(frames.width, frames.height)[panel]
    vp = frames.camera.view_projection(pw / ph)
    clip = np.concatenate([points, np.ones((points.shape[0], 1))], axis=1) @ vp.T
    ndc = clip[:, :2] / clip[:, 3:]
    return np.stack([x0 + (ndc[:, 0] + 1) / 2 * pw, frames.height - (ndc[:, 1] + 1) / 2 * ph], axis=1)


def _segment_distance(pixels: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    t = np.clip(((pixels - a) @ ab) / max(float(ab @ ab), 1e-12), 0.0, 1.0)
    return np.asarray(np.linalg.norm(pixels - (a + t[:, None] * ab), axis=1))


def test_the_skinned_silhouette_follows_the_boxes_joints(gl_context, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    path = write_skinned_gltf(tmp_path / "tube.glb", bend=80.0)
    motion, character = _character(path)
    result = emphasize(motion)
    frame = 6.0  # the knee bent most
    with MotionFrames(result, *SIZE, samples=0, ctx=gl_context, character=character) as frames:
        image = frames.frame(frame, label=None)
        Image.fromarray(image).save(tmp_path / "tube-mesh.png")
        left, right = poses_at(result, [frame])
        red = _red(image)
        rows, cols = np.nonzero(red)
        for panel, pose in enumerate((left, right)):
            joints = _project(pose.joint[0], frames, panel)
            half = (cols >= frames.width // 2) == bool(panel)
            pixels = np.stack([cols[half], rows[half]], axis=1).astype(float)
            assert pixels.shape[0] > 500
            for c, r in joints:  # every joint lies on the mesh (the tube's axis runs through them)
                near = red[int(r) - 3:int(r) + 4, int(c) - 3:int(c) + 4]
                assert near.any(), f"panel {panel}: no mesh at joint pixel {(c, r)}"
            # ... and every pixel of the mesh lies within the tube's radius of the bones.
            dist = np.minimum(_segment_distance(pixels, joints[0], joints[1]),
                              _segment_distance(pixels, joints[1], joints[2]))
            px_per_unit = float(np.linalg.norm(joints[1] - joints[0]))
            assert dist.max() < 0.15 * px_per_unit * 1.6 + 4.0
        # Drawn as boxes the same frame has no red: the mesh replaced them.
        frames.renderer.show_mesh = False
        boxes = frames.frame(frame, label=None)
        Image.fromarray(boxes).save(tmp_path / "tube-boxes.png")
        assert not _red(boxes).any()


def test_filmstrips_videos_and_compared_frames_draw_the_character(gl_context, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    motion, character = _character(write_skinned_gltf(tmp_path / "tube.glb"))
    result = emphasize(motion)
    for figures in (Figures(character=character), Figures("caf", character=character),
                    Figures("compare", character=character)):
        with frames_source(result, *SIZE, figures, samples=0) as source:
            assert _red(source.frame(6.0)).sum() > 1000, figures.method
    with frames_source(result, *SIZE, Figures(), samples=0) as source:
        assert not _red(source.frame(6.0)).any()


def test_the_texture_colours_the_mesh(gl_context, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    green_png = png_bytes((40, 200, 40))
    path = write_skinned_gltf(tmp_path / "tube.glb", color=(1.0, 1.0, 1.0, 1.0), texture=green_png)
    motion, character = _character(path)
    with MotionFrames(emphasize(motion), *SIZE, samples=0, ctx=gl_context, character=character) as frames:
        image = frames.frame(6.0, label=None).astype(int)
    green = (image[..., 1] > 2 * image[..., 0]) & (image[..., 1] > 2 * image[..., 2])
    assert green.sum() > 1000 and not _red(image.astype(np.uint8)).any()


def test_the_ghost_and_the_onion_skin_draw_the_character(gl_context, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    motion, character = _character(write_skinned_gltf(tmp_path / "tube.glb"))
    result = emphasize(motion)
    renderer = FigureRenderer(gl_context, samples=0)
    try:
        renderer.set_skeleton(motion.skeleton)
        renderer.set_character(character)
        left, right = poses_at(result, np.linspace(0.0, 12.0, 25))
        renderer.set_motion_bounds(renderer.bounds_points(left, right))
        from app.render.camera import Camera
        from app.render.headless import Offscreen

        camera = Camera.framing(renderer.bounds_points(left, right), aspect=SIZE[0] / SIZE[1])
        target = Offscreen(gl_context, *SIZE)
        # The frame where the emphasis moves the figure most: there the ghost must show.
        probe = np.linspace(0.0, 12.0, 49)
        sampled = sample(result, probe)
        frame = float(probe[int(np.abs(sampled.emphasised - sampled.original).max(axis=(1, 2)).argmax())])
        one_l, one_r = poses_at(result, [frame])
        renderer.render(target.framebuffer, *SIZE, one_l, one_r, camera, None, overlay=True)
        ghost = target.read()
        renderer.render(target.framebuffer, *SIZE, one_r, one_r, camera, None, overlay=True)
        alone = target.read()
        onion_l, onion_r = poses_at(result, [2.0, 4.0, 8.0, 10.0])
        renderer.set_onion(onion_l, onion_r, before=2)
        renderer.render(target.framebuffer, *SIZE, one_l, one_r, camera, None)
        onion = target.read()
        renderer.set_onion(None, None)
        renderer.render(target.framebuffer, *SIZE, one_l, one_r, camera, None)
        plain = target.read()
        target.release()
    finally:
        renderer.release()
    Image.fromarray(np.concatenate([ghost, onion], axis=0)).save(tmp_path / "ghost-onion.png")
    assert np.any(ghost != alone)  # the original's ghost shows where it differs
    assert _red(ghost).sum() > 1000
    assert np.count_nonzero(np.any(onion != plain, axis=-1)) > 1000  # the faint frames around it


def _real_motion(name: str) -> Path:
    path = DATA / name
    if not path.is_file():
        pytest.skip(f"{path} not found (see ../shared/data/README.md)")
    try:
        load_gltf(path)
    except MotionFileError as exc:
        pytest.skip(f"the glTF motion reader does not read {name} yet: {exc}")
    return path


@pytest.mark.parametrize("name", ["cesium-man.glb", "fox.glb"])
def test_real_characters_render_over_their_joints(gl_context, tmp_path: Path, name: str) -> None:  # type: ignore[no-untyped-def]
    path = _real_motion(name)
    motion, character = _character(path)
    result = emphasize(motion)
    with MotionFrames(result, *SIZE, samples=0, ctx=gl_context, character=character) as frames:
        frame = float(np.mean(motion.frame_range()))
        image = frames.frame(frame, label=None)
        Image.fromarray(image).save(tmp_path / f"{Path(name).stem}.png")
        background = np.array([round(c * 255) for c in frames.renderer.style.background])
        drawn = np.abs(image.astype(int) - background).sum(axis=-1) > 60
        left, _right = poses_at(result, [frame])
        skin = left.joint[0][character.objects]
        # A joint lies inside its limb, but a shoulder or the neck's base sits at the
        # silhouette's edge: within 8 px (of a 320 px panel) of a drawn pixel.
        inside = [drawn[max(int(r) - 8, 0):int(r) + 9, max(int(c) - 8, 0):int(c) + 9].any()
                  for c, r in _project(skin, frames, 0)]
        assert np.mean(inside) > 0.9


def test_the_shadow_is_drawn_from_a_coarser_copy_of_the_mesh(tmp_path: Path) -> None:
    from app.render.character import shadow_proxy

    _motion, character = _character(write_skinned_gltf(tmp_path / "tube.glb"))
    proxy = character.shadow
    assert proxy is not None and proxy.triangles.shape[0] <= character.triangle_count  # already coarse
    (part,) = character.parts
    lo, hi = part.vertices[:, :3].min(axis=0), part.vertices[:, :3].max(axis=0)
    assert (proxy.vertices[:, :3] >= lo - 1e-6).all() and (proxy.vertices[:, :3] <= hi + 1e-6).all()
    np.testing.assert_allclose(proxy.vertices[:, 12:].sum(axis=1), 1.0, rtol=1e-6)  # weights kept
    assert shadow_proxy(()) is None


def test_coarser_copies_keep_the_winding_and_the_vertices() -> None:
    from app.render.character import cluster_triangles

    # A fine grid of the unit square (counter-clockwise seen from +z), clustered on cells of 1/4.
    n = 17
    x, y = np.meshgrid(np.linspace(0.0, 1.0, n), np.linspace(0.0, 1.0, n))
    positions = np.stack([x.ravel(), y.ravel(), np.zeros(n * n)], axis=1)
    tris = []
    for r in range(n - 1):
        for c in range(n - 1):
            a, b = r * n + c, r * n + c + 1
            tris += [[a, b, b + n], [a, b + n, a + n]]
    triangles = np.asarray(tris)
    coarse = cluster_triangles(positions, triangles, positions.min(axis=0), 0.25)
    assert 0 < coarse.shape[0] < triangles.shape[0] // 4
    corners = positions[coarse]
    normal_z = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])[:, 2]
    assert (normal_z > 0.0).all()  # every kept triangle still faces +z
    assert len({tuple(t) for t in coarse.tolist()}) == coarse.shape[0]  # no repeats


def test_a_figure_far_away_is_drawn_from_a_coarser_copy(tmp_path: Path) -> None:
    from dataclasses import replace

    from app.render.camera import Camera
    from app.render.character import detail_for, detail_levels

    motion, fine = _character(write_skinned_gltf(tmp_path / "tube.glb"))
    character = replace(fine, levels=detail_levels(fine.parts, (16, 8)))  # the test tube is small
    assert len(character.levels) == 2
    assert character.levels[1].triangle_count < character.levels[0].triangle_count < fine.triangle_count
    rest = joint_matrices(character, _rest_pose(motion))
    near = Camera(distance=1.0, target=(0.0, 0.5, 0.0))
    far = Camera(distance=400.0, target=(0.0, 0.5, 0.0))
    assert detail_for(character, rest, near.view_projection(1.0), 720) == 0
    assert detail_for(character, rest, far.view_projection(1.0), 720) == len(character.levels)
    # A cell that spans more than DETAIL_CELL_PIXELS keeps the finer copy.
    assert detail_for(character, rest, far.view_projection(1.0), 720, max_pixels=1e-9) == 0
