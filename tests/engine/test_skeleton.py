"""Skeletons and forward kinematics, checked against scipy.spatial.transform.Rotation."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from engine.skeleton import (
    ROTATION_ORDERS,
    Segment,
    Skeleton,
    SkeletonError,
    SkeletonObject,
    axis_rotation,
    forward_kinematics,
    interior_angles,
    local_rotations,
    ordered_names,
)

RNG = np.random.default_rng(7)


@pytest.mark.parametrize("frames", [1, 20, 100, 3000])  # both code paths, and several blocks
@pytest.mark.parametrize("order", ROTATION_ORDERS)
def test_local_rotation_matches_scipy_intrinsic_euler(order: str, frames: int) -> None:
    sk = Skeleton.build([SkeletonObject("o", None, rotation_order=order)])
    angles = RNG.uniform(-180, 180, (frames, 1, 3))  # x, y, z
    pose = forward_kinematics(sk, angles)
    xyz = "XYZ"
    in_order = np.stack([angles[:, 0, xyz.index(a)] for a in order], axis=1)
    expected = Rotation.from_euler(order, in_order, degrees=True).as_matrix()  # upper case: intrinsic
    np.testing.assert_allclose(pose.rotation[:, 0], expected, atol=1e-12)


@pytest.mark.parametrize("order", ROTATION_ORDERS)
def test_mixed_orders_over_many_frames_match_scipy(order: str) -> None:
    other = "ZYX" if order != "ZYX" else "XYZ"
    sk = Skeleton.build([SkeletonObject("a", None, rotation_order=order),
                         SkeletonObject("b", "a", (0, 1, 0), rotation_order=other),
                         SkeletonObject("c", "a", (1, 0, 0), rotation_order=order)])
    angles = RNG.uniform(-180, 180, (64, 3, 3))
    local = local_rotations(sk, angles)
    for i, o in enumerate(sk.objects):
        in_order = np.stack([angles[:, i, "XYZ".index(a)] for a in o.rotation_order], axis=1)
        expected = Rotation.from_euler(o.rotation_order, in_order, degrees=True).as_matrix()
        np.testing.assert_allclose(local[:, i], expected, atol=1e-12)


@pytest.mark.parametrize("frames", [6, 64])
@pytest.mark.parametrize("order", ROTATION_ORDERS)
def test_chain_positions_match_scipy(order: str, frames: int) -> None:
    sk = Skeleton.build([
        SkeletonObject("root", None, (1, 2, 3), Segment(0.5), rotation_order=order),
        SkeletonObject("mid", "root", (0, 0.5, 0), Segment(0.4, bone_axis=(1, 0, 0)), rotation_order=order),
        SkeletonObject("tip", "mid", (0.4, 0, 0), Segment(0.3), rotation_order=order),
    ])
    angles = RNG.uniform(-90, 90, (frames, 3, 3))
    translation = np.zeros((frames, 3, 3))
    translation[:, 0] = RNG.normal(size=(frames, 3))
    pose = forward_kinematics(sk, angles, translation)
    xyz = "XYZ"
    for f in range(frames):
        rots = [Rotation.from_euler(order, [angles[f, i, xyz.index(a)] for a in order], degrees=True)
                for i in range(3)]
        world = [rots[0], rots[0] * rots[1], rots[0] * rots[1] * rots[2]]
        root = np.array([1, 2, 3]) + translation[f, 0]
        mid = root + world[0].apply([0, 0.5, 0])
        tip = mid + world[1].apply([0.4, 0, 0])
        np.testing.assert_allclose(pose.joint[f], [root, mid, tip], atol=1e-12)
        np.testing.assert_allclose(pose.far_end[f, 2], tip + world[2].apply([0, 0.3, 0]), atol=1e-12)
        for i in range(3):
            np.testing.assert_allclose(pose.rotation[f, i], world[i].as_matrix(), atol=1e-12)


def test_axis_rotation_is_right_handed() -> None:
    np.testing.assert_allclose(axis_rotation("z", 90.0) @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(axis_rotation("x", 90.0) @ [0, 1, 0], [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(axis_rotation("y", 90.0) @ [0, 0, 1], [1, 0, 0], atol=1e-15)
    assert axis_rotation("x", np.zeros((4, 2))).shape == (4, 2, 3, 3)


def arm() -> Skeleton:
    return Skeleton.build([
        SkeletonObject("upper", None, (0, 0, 0), Segment(2.0, bone_axis=(0, -1, 0))),
        SkeletonObject("lower", "upper", (0, -2, 0), Segment(1.5, bone_axis=(0, -1, 0))),
        SkeletonObject("hand", "lower", (0, -1.5, 0), Segment(0.5, bone_axis=(0, -1, 0))),
    ])


def test_size_scales_own_geometry_and_children_stay_attached_at_the_scaled_far_end() -> None:
    sk = arm()
    angles = np.zeros((3, 3, 3))
    angles[:, 1, 0] = [0.0, 40.0, -75.0]  # bend the elbow
    size = np.array([[1.5, 1.0, 1.0], [0.5, 2.0, 1.0], [1.0, 0.3, 1.0]])
    pose = forward_kinematics(sk, angles, size=size)
    plain = forward_kinematics(sk, angles)
    # every child's joint sits exactly on its parent's (scaled) far end
    np.testing.assert_allclose(pose.joint[:, 1], pose.far_end[:, 0], atol=1e-12)
    np.testing.assert_allclose(pose.joint[:, 2], pose.far_end[:, 1], atol=1e-12)
    # the scaled segment is size times as long; the child's own geometry is not scaled
    lengths = np.linalg.norm(pose.far_end - pose.joint, axis=-1)
    np.testing.assert_allclose(lengths, size * [2.0, 1.5, 0.5], atol=1e-12)
    np.testing.assert_allclose(pose.rotation, plain.rotation)
    # the upper arm scaled by 1.5 about its joint: its far end at 3 below the shoulder
    np.testing.assert_allclose(pose.far_end[0, 0], [0, -3.0, 0], atol=1e-12)
    np.testing.assert_array_equal(pose.size, size)


def test_interior_angles_straight_and_bent() -> None:
    sk = arm()
    angles = np.zeros((2, 3, 3))
    angles[1, 1, 0] = 90.0
    inner = interior_angles(sk, forward_kinematics(sk, angles))
    assert np.isnan(inner[:, 0]).all()  # the root has no parent segment
    assert inner[:, 1].tolist() == pytest.approx([180.0, 90.0])  # straight chain: fully open
    assert inner[:, 2].tolist() == pytest.approx([180.0, 180.0])


def test_forward_kinematics_checks_the_shape_of_angles() -> None:
    with pytest.raises(ValueError, match=r"angles must be \(F, 3, 3\)"):
        forward_kinematics(arm(), np.zeros((2, 2, 3)))


def test_build_orders_parents_first() -> None:
    sk = Skeleton.build([
        SkeletonObject("hand", "lower"), SkeletonObject("upper", None), SkeletonObject("lower", "upper"),
        SkeletonObject("other", None),
    ])
    assert sk.names == ("upper", "lower", "other", "hand")
    assert sk.parent_index == (-1, 0, -1, 1)
    assert sk.children("upper") == ("lower",)
    assert ordered_names(sk, ["hand", "upper"]) == ["upper", "hand"]
    with pytest.raises(KeyError, match="no object 'nope'; known: upper, lower, other, hand"):
        sk.index("nope")


@pytest.mark.parametrize(
    ("objects", "message"),
    [
        ([], "at least one object"),
        ([SkeletonObject("", None)], "must not be empty"),
        ([SkeletonObject("a", None), SkeletonObject("a", None)], "duplicate object name 'a'"),
        ([SkeletonObject("a", "ghost")], "object 'a': unknown parent 'ghost'"),
        ([SkeletonObject("a", "b"), SkeletonObject("b", "a")], "cycle in the hierarchy: a -> b -> a"),
        ([SkeletonObject("a", None, rotation_order="XXY")], "rotation order 'XXY' is not one of"),
        ([SkeletonObject("a", None, check=2)], "check must be 1, -1 or null"),
        ([SkeletonObject("a", None, check=True)], "check must be 1, -1 or null"),  # type: ignore[arg-type]
    ],
)
def test_build_rejects_malformed_trees(objects: list[SkeletonObject], message: str) -> None:
    with pytest.raises(SkeletonError, match=message):
        Skeleton.build(objects)
