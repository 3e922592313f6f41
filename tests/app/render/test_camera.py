from __future__ import annotations

import numpy as np
import pytest

from app.render.camera import MAX_PITCH, Camera


def project(camera: Camera, points: np.ndarray, aspect: float) -> np.ndarray:
    h = np.c_[points, np.ones(len(points))] @ camera.view_projection(aspect).T
    return h[:, :3] / h[:, 3:4]


def test_the_target_sits_in_the_middle_of_the_view_at_its_distance() -> None:
    cam = Camera(yaw=30.0, pitch=20.0, distance=5.0, target=(1.0, 2.0, 3.0))
    view = cam.view_matrix()
    target_in_view = view @ np.array([1.0, 2.0, 3.0, 1.0])
    np.testing.assert_allclose(target_in_view[:3], [0.0, 0.0, -5.0], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(cam.eye() - np.array([1.0, 2.0, 3.0])), 5.0)
    # The rotation part is orthonormal.
    np.testing.assert_allclose(view[:3, :3] @ view[:3, :3].T, np.eye(3), atol=1e-12)


def test_yaw_zero_looks_at_the_front_of_the_figure() -> None:
    cam = Camera(yaw=0.0, pitch=0.0, distance=2.0, target=(0.0, 0.0, 0.0))
    np.testing.assert_allclose(cam.eye(), [0.0, 0.0, 2.0], atol=1e-12)
    right, up, forward = cam.basis()
    np.testing.assert_allclose(right, [1.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(up, [0.0, 1.0, 0.0], atol=1e-12)


def test_framing_keeps_every_point_inside_the_view_with_a_margin() -> None:
    rng = np.random.default_rng(3)
    points = rng.normal(size=(200, 3)) * [0.5, 1.0, 0.3] + [2.0, 1.0, -1.0]
    for aspect in (0.5, 1.0, 2.0):
        cam = Camera.framing(points, aspect=aspect, yaw=25.0, pitch=15.0, margin=0.1)
        ndc = project(cam, points, aspect)
        assert np.abs(ndc[:, :2]).max() <= 0.8 + 1e-9
        # ... and it is tight: some point reaches the margin on one of the axes.
        assert np.abs(ndc[:, :2]).max() > 0.78


def test_framing_nothing_gives_the_default_camera() -> None:
    assert Camera.framing(np.zeros((0, 3))) == Camera()


def test_orbit_clamps_pitch_and_wraps_yaw() -> None:
    cam = Camera(yaw=350.0, pitch=80.0)
    moved = cam.orbited(20.0, 30.0)
    assert moved.yaw == pytest.approx(10.0)
    assert moved.pitch == MAX_PITCH
    assert cam.orbited(0.0, -500.0).pitch == -MAX_PITCH
    assert cam.yaw == 350.0  # cameras are values


def test_zoom_divides_the_distance_and_rejects_nonsense() -> None:
    cam = Camera(distance=4.0)
    assert cam.zoomed(2.0).distance == pytest.approx(2.0)
    with pytest.raises(ValueError, match="zoom"):
        cam.zoomed(0.0)
    with pytest.raises(ValueError, match="distance"):
        Camera(distance=-1.0)


def test_pan_moves_the_target_across_the_view_by_fractions_of_its_height() -> None:
    cam = Camera(yaw=40.0, pitch=10.0, distance=3.0, target=(0.0, 1.0, 0.0), fov=30.0)
    panned = cam.panned(0.5, 0.0)
    delta = np.asarray(panned.target) - np.asarray(cam.target)
    right, _, forward = cam.basis()
    visible = 2 * 3.0 * np.tan(np.radians(15.0))
    np.testing.assert_allclose(delta, right * 0.5 * visible, atol=1e-12)
    assert abs(delta @ forward) < 1e-12
