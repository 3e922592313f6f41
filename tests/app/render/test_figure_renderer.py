"""The renderer, headless: sizes, non-blank pictures, identical halves where no emphasis acts,
different halves where it does, the frame label."""

from __future__ import annotations

import moderngl
import numpy as np
import pytest

from app.render.camera import Camera
from app.render.figure_renderer import FigureRenderer, Style, box_corners, box_geometry, instance_matrices
from app.render.headless import MotionFrames, Offscreen, render_image
from app.render.poses import pose_frame, poses_at
from engine.method.emphasis import EmphasisResult
from engine.model.skeleton import Segment, Skeleton, SkeletonObject, forward_kinematics
from tests.app.halves import assert_same_picture, halves_mismatch

pytestmark = pytest.mark.gl
WIDTH, HEIGHT = 480, 240
BACKGROUND = np.round(np.asarray(Style().background) * 255)


@pytest.fixture(scope="module")
def arch_frames(gl_session: moderngl.Context, arch: EmphasisResult):  # type: ignore[no-untyped-def]
    frames = MotionFrames(arch, WIDTH, HEIGHT, ctx=gl_session)
    yield frames
    frames.release()


@pytest.fixture(scope="module")
def punch_frames(gl_session: moderngl.Context, punch: EmphasisResult):  # type: ignore[no-untyped-def]
    frames = MotionFrames(punch, WIDTH, HEIGHT, ctx=gl_session)
    yield frames
    frames.release()


def halves(image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    half = image.shape[1] // 2
    return image[:, :half], image[:, image.shape[1] - half :]


def changed_pixels(a: np.ndarray, b: np.ndarray) -> int:
    return int(np.any(a != b, axis=-1).sum())


def test_the_picture_has_the_requested_size_and_is_not_blank(arch_frames: MotionFrames) -> None:
    image = arch_frames.frame(16.0)
    assert image.shape == (HEIGHT, WIDTH, 3)
    assert image.dtype == np.uint8
    off_background = np.any(np.abs(image.astype(int) - BACKGROUND) > 12, axis=-1)
    # The figure covers a good part of each panel, and not all of it.
    assert 0.03 < off_background.mean() < 0.6
    left, right = halves(off_background)
    assert left.mean() > 0.03 and right.mean() > 0.03
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 50, "shaded, not flat"


def test_halves_are_pixel_identical_where_no_emphasis_acts(arch_frames: MotionFrames,
                                                           punch_frames: MotionFrames) -> None:
    for frames in (arch_frames, punch_frames):
        left, right = halves(frames.frame(0.0, label=None))
        assert changed_pixels(left, right) == 0


def test_halves_match_outside_the_label_when_labelled(arch_frames: MotionFrames) -> None:
    image = arch_frames.frame(0.0)
    x, y, w, h = arch_frames.renderer.label_rect(WIDTH, HEIGHT, "0")
    left, right = (p.copy() for p in halves(image))
    left[y : y + h, x : x + w] = 0
    right[y : y + h, x : x + w] = 0
    assert changed_pixels(left, right) == 0


@pytest.mark.parametrize("frame", [4.0, 16.0, 28.0])
def test_arch_and_spread_halves_differ_at_emphasised_frames(arch_frames: MotionFrames, frame: float) -> None:
    left, right = halves(arch_frames.frame(frame, label=None))
    assert changed_pixels(left, right) > 0.02 * left.shape[0] * left.shape[1]


@pytest.mark.parametrize("frame", [8.0, 16.0])
def test_punch_halves_differ_where_the_arm_stretches_and_squashes(punch_frames: MotionFrames,
                                                                  frame: float) -> None:
    left, right = halves(punch_frames.frame(frame, label=None))
    assert changed_pixels(left, right) > 0.005 * left.shape[0] * left.shape[1]


def test_the_frame_label_is_drawn_and_shows_its_text(arch_frames: MotionFrames) -> None:
    renderer = arch_frames.renderer
    plain = arch_frames.frame(12.0, label=None)
    four = arch_frames.frame(12.0, label="4")
    twenty = arch_frames.frame(12.0, label="28")
    x, y, w, h = renderer.label_rect(WIDTH, HEIGHT, "28")
    assert w > 5 and h > 5
    box = (slice(y, y + h), slice(x, x + w))
    assert changed_pixels(plain[box], twenty[box]) > 10, "label pixels differ from the background"
    assert changed_pixels(four[box], twenty[box]) > 10, "two labels differ"
    # Dark text: the darkest pixel of the label box is far darker than the background.
    assert twenty[box].min() < 90
    # Outside the label box nothing changed.
    outside = np.ones(plain.shape[:2], dtype=bool)
    outside[box] = False
    x4, y4, w4, h4 = renderer.label_rect(WIDTH, HEIGHT, "4")
    outside[y4 : y4 + h4, x4 : x4 + w4] = False
    assert changed_pixels(plain[outside], twenty[outside]) == 0


def test_odd_width_keeps_the_halves_identical(gl_context: moderngl.Context, arch: EmphasisResult) -> None:
    with MotionFrames(arch, 301, 150, ctx=gl_context) as frames:
        image = frames.frame(0.0, label=None)
        assert image.shape == (150, 301, 3)
        left, right = halves(image)
        assert changed_pixels(left, right) == 0


def test_overlay_draws_one_panel_with_the_ghost(gl_context: moderngl.Context, arch: EmphasisResult) -> None:
    with MotionFrames(arch, WIDTH, HEIGHT, ctx=gl_context, overlay=True) as frames:
        at_rest = frames.frame(0.0, label=None)
        moving = frames.frame(16.0, label=None)
    left, right = halves(at_rest)
    assert changed_pixels(left, right) > 0, "one full-width panel, not two copies"
    with MotionFrames(arch, WIDTH, HEIGHT, ctx=gl_context, camera=frames.camera) as side_by_side:
        assert changed_pixels(moving, side_by_side.frame(16.0, label=None)) > 0


def test_the_same_frame_renders_the_same_pixels_twice(arch_frames: MotionFrames) -> None:
    assert np.array_equal(arch_frames.frame(9.5), arch_frames.frame(9.5))


def test_render_wants_one_frame_poses_and_a_skeleton(gl_context: moderngl.Context,
                                                     arch: EmphasisResult) -> None:
    renderer = FigureRenderer(gl_context, samples=0)
    target = Offscreen(gl_context, 64, 32)
    left, right = poses_at(arch, [0.0, 1.0])
    try:
        with pytest.raises(RuntimeError, match="set_skeleton"):
            render_image(renderer, target, pose_frame(left, 0), pose_frame(right, 0), Camera(), None)
        renderer.set_skeleton(arch.motion.skeleton)
        with pytest.raises(ValueError, match="exactly one frame"):
            render_image(renderer, target, left, pose_frame(right, 0), Camera(), None)
        image = render_image(renderer, target, pose_frame(left, 0), pose_frame(right, 0), Camera(), "0")
        assert image.shape == (32, 64, 3)
    finally:
        target.release()
        renderer.release()


def test_boxes_run_from_the_joint_to_the_far_end_and_scale_with_size() -> None:
    sk = Skeleton.build([
        SkeletonObject("root", None, (0.0, 1.0, 0.0), Segment(0.5, 0.2, 0.1)),
        SkeletonObject("marker", "root", (0.0, 0.5, 0.0), Segment(0.0)),  # no geometry: skipped
        SkeletonObject("arm", "root", (0.2, 0.4, 0.0), Segment(0.3, 0.1, 0.1, (1.0, 0.0, 0.0))),
        SkeletonObject("foot", "root", (0.0, 0.0, 0.0), Segment(0.2, 0.1, 0.05, (0.0, 0.0, 1.0))),
    ])
    geometry = box_geometry(sk)
    assert [sk.names[i] for i in geometry.indices] == ["root", "arm", "foot"]
    angles = np.zeros((2, len(sk), 3))
    angles[1, :, 2] = 30.0
    size = np.ones((2, len(sk)))
    size[1, sk.index("arm")] = 1.5
    pose = forward_kinematics(sk, angles, size=size)
    m = instance_matrices(geometry, pose)
    bone_end = m @ np.array([0.0, 1.0, 0.0, 1.0])
    np.testing.assert_allclose(bone_end[..., :3], pose.far_end[:, geometry.indices], atol=1e-12)
    start = m @ np.array([0.0, 0.0, 0.0, 1.0])
    np.testing.assert_allclose(start[..., :3], pose.joint[:, geometry.indices], atol=1e-12)
    # Box frames are right-handed (culling relies on it) and sized width x length x depth.
    assert np.all(np.linalg.det(m[..., :3, :3]) > 0)
    arm = list(geometry.indices).index(sk.index("arm"))
    np.testing.assert_allclose(np.linalg.norm(m[0, arm, :3, :3], axis=0), [0.1, 0.3, 0.1], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(m[1, arm, :3, :3], axis=0), [0.15, 0.45, 0.15], atol=1e-12)
    corners = box_corners(geometry, pose)
    assert corners.shape == (2 * 3 * 8, 3)


def test_the_floor_goes_under_the_lowest_box(gl_context: moderngl.Context, arch: EmphasisResult) -> None:
    renderer = FigureRenderer(gl_context, samples=0)
    try:
        renderer.set_skeleton(arch.motion.skeleton)
        rest_floor = renderer.floor
        left, right = poses_at(arch, arch.motion.whole_frames())
        points = renderer.bounds_points(left, right)
        renderer.set_motion_bounds(points)
        assert renderer.floor == pytest.approx(points[:, 1].min())
        assert renderer.floor <= rest_floor + 1e-9
        assert 0.0 <= renderer.floor < 0.1  # the demo figure stands on y = 0.02
    finally:
        renderer.release()


def test_viewport_samples_skip_msaa_on_a_cpu_rasteriser(gl_context: moderngl.Context) -> None:
    from app.render.figure_renderer import SOFTWARE_RENDERERS, auto_samples

    name = gl_context.info["GL_RENDERER"].lower()
    expected = 0 if any(s in name for s in SOFTWARE_RENDERERS) else 4
    assert auto_samples(gl_context) == expected
    renderer = FigureRenderer(gl_context)
    try:
        assert renderer.samples == (min(expected, gl_context.max_samples) if expected else 0)
    finally:
        renderer.release()


def _drawn_in_place(ctx: moderngl.Context, result: EmphasisResult, frame: float,
                    overlay: bool = False, size: tuple[int, int] = (WIDTH, HEIGHT)) -> np.ndarray:
    """``frame`` drawn straight into a target with its own depth buffer (the studio's path)."""
    width, height = size
    renderer = FigureRenderer(ctx, samples=0)
    renderer.set_skeleton(result.motion.skeleton)
    color = ctx.renderbuffer((width, height), 4)
    depth = ctx.depth_renderbuffer((width, height))
    fbo = ctx.framebuffer(color_attachments=[color], depth_attachment=depth)
    try:
        left, right = poses_at(result, [frame])
        camera = Camera.framing(renderer.bounds_points(left, right), aspect=(width / 2) / height)
        row = renderer.start(fbo, width, height, lambda: (left, right), camera, None, overlay,
                             target_depth=True)
        assert row.in_place, "a single-sampled target with depth is drawn into directly"
        renderer.finish(row)
        raw = fbo.read(components=3, alignment=1)
    finally:
        for obj in (fbo, depth, color):
            obj.release()
        renderer.release()
    return np.frombuffer(raw, dtype=np.uint8).reshape(height, width, 3)[::-1]


@pytest.mark.parametrize("frame", [0.0, 4.0, 16.0])
def test_drawing_straight_into_the_target_keeps_the_halves_alike(
        gl_session: moderngl.Context, arch: EmphasisResult, frame: float) -> None:
    with gl_session:
        image = _drawn_in_place(gl_session, arch, frame)
    left, right = halves(image)
    if frame == 0.0:
        # Each half rasterised at its own offset: alike within the stated tolerance, not bit for bit.
        assert_same_picture(left, right)
    else:
        assert halves_mismatch(left, right) is not None
        assert changed_pixels(left, right) > 100, "the emphasis shows on the right"
    off_background = np.any(np.abs(left.astype(int) - BACKGROUND) > 12, axis=-1)
    assert 0.02 < off_background.mean() < 0.6, "a figure on a floor"


def test_drawing_straight_into_an_odd_width_keeps_the_halves_alike_and_the_middle_clear(
        gl_session: moderngl.Context, arch: EmphasisResult) -> None:
    # Width 301: the right half starts at 151, an offset the floor's lines rasterise differently
    # at (it is copied there, not redrawn); column 150 belongs to no panel.
    with gl_session:
        image = _drawn_in_place(gl_session, arch, 0.0, size=(301, 150))
    assert image.shape == (150, 301, 3)
    left, right = halves(image)
    assert_same_picture(left, right)
    assert np.all(image[:, 150] == BACKGROUND)


def test_drawing_straight_into_the_target_matches_the_offscreen_panels(
        gl_session: moderngl.Context, arch: EmphasisResult) -> None:
    # The two drawing paths of the renderer give the same picture: the left halves (both
    # rasterised at the lower-left corner) pixel for pixel, the right ones within the tolerance.
    with gl_session:
        direct = _drawn_in_place(gl_session, arch, 16.0).astype(int)
        renderer = FigureRenderer(gl_session, samples=0)
        renderer.set_skeleton(arch.motion.skeleton)
        target = Offscreen(gl_session, WIDTH, HEIGHT)
        left, right = poses_at(arch, [16.0])
        camera = Camera.framing(renderer.bounds_points(left, right), aspect=(WIDTH / 2) / HEIGHT)
        panels = render_image(renderer, target, left, right, camera, None).astype(int)
        target.release()
        renderer.release()
    (direct_left, direct_right), (panels_left, panels_right) = halves(direct), halves(panels)
    assert np.array_equal(direct_left, panels_left)
    assert_same_picture(direct_right, panels_right)
    assert not np.array_equal(direct_left, direct_right), "frame 16 is emphasised"


def test_the_overlay_is_the_same_drawn_either_way_and_shows_the_ghost(
        gl_session: moderngl.Context, arch: EmphasisResult) -> None:
    left, right = poses_at(arch, [4.0])

    def offscreen(style: Style) -> np.ndarray:
        renderer = FigureRenderer(gl_session, samples=0, style=style)
        renderer.set_skeleton(arch.motion.skeleton)
        target = Offscreen(gl_session, WIDTH, HEIGHT)
        camera = Camera.framing(renderer.bounds_points(left, right), aspect=(WIDTH / 2) / HEIGHT)
        try:
            return render_image(renderer, target, left, right, camera, None, overlay=True)
        finally:
            target.release()
            renderer.release()

    with gl_session:
        direct = _drawn_in_place(gl_session, arch, 4.0, overlay=True)
        panels = offscreen(Style())
        no_ghost = offscreen(Style(ghost_alpha=0.0))
    assert np.array_equal(direct, panels)
    # The anticipation at frame 4 moves the figure off its original: the ghost shows.
    assert changed_pixels(panels, no_ghost) > 100
    off_background = np.any(np.abs(direct.astype(int) - BACKGROUND) > 12, axis=-1)
    assert 0.02 < off_background.mean() < 0.6


def test_a_panel_too_large_for_the_buffers_is_one_clear_error(needs_gl: None) -> None:
    from app.render import figure_renderer
    from app.render.figure_renderer import MAX_PANEL_BYTES, Panel, RenderTooLargeError, panel_bytes
    from app.render.headless import create_headless_context

    ctx = create_headless_context()
    try:
        # Multisampling goes first: 4 samples at this size would pass the cap, 1 does not.
        side = int((MAX_PANEL_BYTES / panel_bytes(1, 1, 1)) ** 0.5) - 16
        assert panel_bytes(side, side, 4) > MAX_PANEL_BYTES >= panel_bytes(side, side, 1)
        assert figure_renderer.panel_bytes(16384, 16384, 1) > MAX_PANEL_BYTES
        with pytest.raises(RenderTooLargeError, match=r"a 16384x16384 frame needs 4\.0 GiB of OpenGL"):
            Panel(ctx, 16384, 16384, 4)
        with pytest.raises(RenderTooLargeError, match="larger than this OpenGL's"):
            Panel(ctx, 10**6, 16, 1)
    finally:
        ctx.release()
