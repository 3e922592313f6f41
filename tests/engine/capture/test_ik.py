"""Analytic two-joint IK and planted limbs (engine.capture.ik)."""

from __future__ import annotations

import numpy as np
import pytest

from engine.capture.contacts import LimbChain, LimbChainError, limb_chain
from engine.capture.ik import PlantTargets, plant_limbs, plant_targets, two_joint_ik
from engine.model.skeleton import forward_kinematics
from tests.engine.capture.test_contacts import PREFIX, biped

RNG = np.random.default_rng(11)


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def legs(count: int, rng: np.random.Generator = RNG) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Random bent legs: hip, knee, ankle ``(count, 3)``, bone lengths 0.5 to 1.5."""
    hip = rng.normal(size=(count, 3))
    knee = hip + unit(rng.normal(size=(count, 3))) * rng.uniform(0.5, 1.5, (count, 1))
    ankle = knee + unit(rng.normal(size=(count, 3))) * rng.uniform(0.5, 1.5, (count, 1))
    return hip, knee, ankle


def reachable_targets(hip: np.ndarray, knee: np.ndarray, ankle: np.ndarray,
                      rng: np.random.Generator = RNG) -> np.ndarray:
    l1, l2 = np.linalg.norm(knee - hip, axis=-1), np.linalg.norm(ankle - knee, axis=-1)
    d = rng.uniform(np.abs(l1 - l2) + 0.01, l1 + l2 - 0.01)
    return hip + unit(rng.normal(size=hip.shape)) * d[:, None]


def check_rotations(r: np.ndarray) -> None:
    np.testing.assert_allclose(r @ np.swapaxes(r, -1, -2), np.broadcast_to(np.eye(3), r.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(r), 1.0, atol=1e-12)


def test_ankle_on_target_lengths_kept_and_rotations_carry_the_bones() -> None:
    hip, knee, ankle = legs(500)
    target = reachable_targets(hip, knee, ankle)
    ik = two_joint_ik(hip, knee, ankle, target)
    np.testing.assert_allclose(ik.ankle, target, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(ik.knee - hip, axis=-1), np.linalg.norm(knee - hip, axis=-1),
                               atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(ik.ankle - ik.knee, axis=-1),
                               np.linalg.norm(ankle - knee, axis=-1), atol=1e-9)
    check_rotations(ik.upper)
    check_rotations(ik.lower)
    np.testing.assert_allclose(np.einsum("kij,kj->ki", ik.upper, knee - hip), ik.knee - hip, atol=1e-9)
    np.testing.assert_allclose(np.einsum("kij,kj->ki", ik.lower, ankle - knee), ik.ankle - ik.knee, atol=1e-9)


def test_a_target_in_the_limbs_plane_keeps_the_knee_in_that_plane_on_the_same_side() -> None:
    hip, knee, ankle = legs(300)
    normal = unit(np.cross(knee - hip, ankle - knee))
    across = unit(np.cross(normal, knee - hip))
    spread = np.linalg.norm(reachable_targets(hip, knee, ankle) - hip, axis=-1)[:, None]
    turn = RNG.uniform(0, 2 * np.pi, (300, 1))
    in_plane = hip + spread * (np.cos(turn) * unit(knee - hip) + np.sin(turn) * across)
    ik = two_joint_ik(hip, knee, ankle, in_plane)
    np.testing.assert_allclose(ik.ankle, in_plane, atol=1e-9)
    np.testing.assert_allclose(np.einsum("ki,ki->k", ik.knee - hip, normal), 0.0, atol=1e-9)
    bend = np.cross(ik.knee - hip, ik.ankle - ik.knee)
    assert np.all(np.einsum("ki,ki->k", bend, normal) > 0)  # bends the same way
    # The knee's hinge is the limb's normal before and after: the lower rotation
    # relative to the upper one turns about it only.
    np.testing.assert_allclose(np.einsum("kij,kj->ki", ik.upper, normal), normal, atol=1e-9)
    np.testing.assert_allclose(np.einsum("kij,kj->ki", ik.lower, normal), normal, atol=1e-9)


def test_any_target_puts_the_knee_in_the_plane_through_the_hip_target_line_nearest_the_old_one() -> None:
    hip, knee, ankle = legs(300)
    target = reachable_targets(hip, knee, ankle)
    ik = two_joint_ik(hip, knee, ankle, target)
    old = unit(np.cross(knee - hip, ankle - knee))
    u = unit(target - hip)
    new = unit(old - np.einsum("ki,ki->k", old, u)[:, None] * u)
    np.testing.assert_allclose(np.einsum("ki,ki->k", ik.knee - hip, new), 0.0, atol=1e-9)
    assert np.all(np.einsum("ki,ki->k", np.cross(ik.knee - hip, ik.ankle - ik.knee), new) > 0)


def test_target_at_the_current_ankle_is_the_identity() -> None:
    hip, knee, ankle = legs(400)
    ik = two_joint_ik(hip, knee, ankle, ankle)
    np.testing.assert_allclose(ik.upper, np.broadcast_to(np.eye(3), ik.upper.shape), atol=1e-12)
    np.testing.assert_allclose(ik.lower, np.broadcast_to(np.eye(3), ik.lower.shape), atol=1e-12)
    np.testing.assert_allclose(ik.knee, knee, atol=1e-12)


@pytest.mark.parametrize("bend", [1e-6, 1e-8, 3e-9])
def test_identity_holds_on_nearly_straight_legs(bend: float) -> None:
    hip = np.zeros((1, 3))
    knee = np.array([[0.0, -7.0, 0.0]])
    ankle = knee + 7.5 * np.array([[np.sin(bend), -np.cos(bend), 0.0]])
    ik = two_joint_ik(hip, knee, ankle, ankle)
    np.testing.assert_allclose(ik.upper[0], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(ik.lower[0], np.eye(3), atol=1e-12)


def test_unreachable_targets_clamp_along_the_line_from_the_hip() -> None:
    hip, knee, ankle = legs(200)
    l1, l2 = np.linalg.norm(knee - hip, axis=-1), np.linalg.norm(ankle - knee, axis=-1)
    direction = unit(RNG.normal(size=hip.shape))
    far = hip + direction * (l1 + l2 + 1.0)[:, None]
    ik = two_joint_ik(hip, knee, ankle, far)
    np.testing.assert_allclose(ik.ankle, hip + direction * (l1 + l2)[:, None], atol=1e-9)
    near = hip + direction * (np.abs(l1 - l2) * 0.5)[:, None]
    ik = two_joint_ik(hip, knee, ankle, near)
    np.testing.assert_allclose(ik.ankle, hip + direction * np.abs(l1 - l2)[:, None], atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(ik.knee - hip, axis=-1), l1, atol=1e-9)


def test_degenerate_inputs_never_give_nan() -> None:
    hip = np.zeros((6, 3))
    knee = np.array([[0, -1, 0], [0, -1, 0], [0, -1, 0], [0, 0, 0], [0, -1, 0], [0, -1, 0]], float)
    ankle = np.array([[0, -2, 0], [0, -2, 0], [0, 0, 0], [0, 0, 0], [0, -1, 0], [0, -2, 0]], float)
    target = np.array([[0, -1.5, 0], [0, 0, 0], [1, 0, 0], [1, 1, 1], [0, 0, 0], [0, 5, 0]], float)
    ik = two_joint_ik(hip, knee, ankle, target)
    for a in (ik.upper, ik.lower, ik.knee, ik.ankle):
        assert np.all(np.isfinite(a))
    # A straight leg asked to shorten bends (in some plane) and reaches.
    np.testing.assert_allclose(ik.ankle[0], target[0], atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(ik.knee[0]), 1.0, atol=1e-12)


def test_a_straight_leg_bends_about_the_given_hinge() -> None:
    hip = np.zeros((2, 3))
    knee = np.array([[0.0, -1.0, 0.0]] * 2)
    ankle = np.array([[0.0, -2.0, 0.0]] * 2)
    target = np.array([[0.0, -1.5, 0.0]] * 2)
    hinge = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    ik = two_joint_ik(hip, knee, ankle, target, hinge)
    np.testing.assert_allclose(ik.ankle, target, atol=1e-12)
    assert abs(ik.knee[0, 0]) < 1e-12 and abs(ik.knee[1, 0]) < 1e-12  # in the plane normal to x
    bend = np.cross(ik.knee - hip, ik.ankle - ik.knee)
    assert np.all(np.einsum("ki,ki->k", bend, hinge) > 0)
    assert ik.knee[0, 2] * ik.knee[1, 2] < 0  # opposite hinges, opposite knees


def test_vectorised_over_frames_and_limbs() -> None:
    hip, knee, ankle = legs(24)
    target = reachable_targets(hip, knee, ankle)
    flat = two_joint_ik(hip, knee, ankle, target)
    shaped = two_joint_ik(*(x.reshape(4, 6, 3) for x in (hip, knee, ankle, target)))
    assert shaped.upper.shape == (4, 6, 3, 3)
    np.testing.assert_array_equal(shaped.upper.reshape(24, 3, 3), flat.upper)


# -- planting ------------------------------------------------------------------------------------


def rig() -> tuple:  # type: ignore[type-arg]
    sk = biped(order="ZYX")
    chains = [limb_chain(sk, PREFIX + "LeftToe_End"), limb_chain(sk, PREFIX + "RightToe_End")]
    return sk, chains


def walk(frames: int, seed: int = 5) -> tuple[np.ndarray, np.ndarray]:
    """Smooth random angles (knees bent) and a root path."""
    sk, _ = rig()
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, frames)[:, None, None]
    shape = (1, len(sk), 3)
    angles = 15.0 * np.sin(2 * np.pi * (t * rng.uniform(0.5, 1.5, shape) + rng.uniform(0, 1, shape)))
    for knee in ("LeftLeg", "RightLeg"):
        angles[:, sk.index(PREFIX + knee), 0] += 30.0
    translation = np.zeros((frames, len(sk), 3))
    translation[:, 0, 2] = np.linspace(0.0, 50.0, frames)
    return angles, translation


def targets_for(sk, chains, angles, translation) -> PlantTargets:  # type: ignore[no-untyped-def]
    return plant_targets(chains, forward_kinematics(sk, angles, translation), angles)


def test_unemphasised_angles_come_back_unchanged() -> None:
    sk, chains = rig()
    angles, translation = walk(40)
    weights = RNG.uniform(0.0, 1.0, (40, 2))
    targets = targets_for(sk, chains, angles, translation)
    out = plant_limbs(sk, chains, angles, translation, None, targets, weights)
    np.testing.assert_allclose(out.angles, angles, atol=1e-9, rtol=0)
    np.testing.assert_array_equal(out.size, np.ones((40, len(sk))))


def emphasised(angles: np.ndarray, amount: float = 6.0, seed: int = 9) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return angles + amount * np.sin(np.linspace(0, 3, angles.shape[0])[:, None, None]
                                    + rng.uniform(0, 6, (1, *angles.shape[1:])))


def test_fully_planted_limbs_put_foot_and_toe_where_the_unemphasised_pose_has_them() -> None:
    sk, chains = rig()
    angles, translation = walk(30)
    moved = emphasised(angles)
    size = 1.0 + 0.2 * RNG.uniform(-1, 1, (30, len(sk)))
    moved_before, size_before = moved.copy(), size.copy()
    targets = targets_for(sk, chains, angles, translation)
    weights = np.ones((30, 2))
    out = plant_limbs(sk, chains, moved, translation, size, targets, weights)
    np.testing.assert_array_equal(moved, moved_before)  # inputs untouched
    np.testing.assert_array_equal(size, size_before)
    reference = forward_kinematics(sk, angles, translation)
    planted = forward_kinematics(sk, out.angles, translation, out.size)
    for chain in chains:
        reach = np.linalg.norm(reference.joint[:, chain.end] - planted.joint[:, chain.upper], axis=-1)
        length = (np.linalg.norm(planted.joint[:, chain.lower] - planted.joint[:, chain.upper], axis=-1)
                  + np.linalg.norm(planted.joint[:, chain.end] - planted.joint[:, chain.lower], axis=-1))
        ok = reach < length - 1e-9
        assert ok.mean() > 0.8
        np.testing.assert_allclose(planted.joint[ok, chain.end], reference.joint[ok, chain.end], atol=1e-9)
        np.testing.assert_allclose(planted.far_end[ok, chain.effector], reference.far_end[ok, chain.effector],
                                   atol=1e-9)
        # Out of reach, the straightened leg points at the target.
        aim = unit(reference.joint[~ok, chain.end] - planted.joint[~ok, chain.upper])
        leg = unit(planted.joint[~ok, chain.end] - planted.joint[~ok, chain.upper])
        np.testing.assert_allclose(leg, aim, atol=1e-6)
        np.testing.assert_allclose(planted.rotation[:, chain.end], reference.rotation[:, chain.end],
                                   atol=1e-9)
        for obj in (chain.upper, chain.lower, chain.end, chain.effector):
            np.testing.assert_array_equal(out.size[:, obj], 1.0)
    # Everything else keeps its emphasis, and the angles stay near the uncorrected ones.
    spine = sk.index(PREFIX + "Spine")
    np.testing.assert_array_equal(out.angles[:, spine], moved[:, spine])
    np.testing.assert_array_equal(out.size[:, spine], size[:, spine])
    assert np.abs(out.angles - moved).max() < 90.0


def test_part_weights_blend_the_ankle_and_zero_weights_leave_frames_alone() -> None:
    sk, chains = rig()
    angles, translation = walk(20)
    moved = emphasised(angles, 4.0)
    targets = targets_for(sk, chains, angles, translation)
    weights = np.zeros((20, 2))
    weights[5:10, 0] = 0.5
    weights[8:12, 1] = 1.0
    out = plant_limbs(sk, chains, moved, translation, None, targets, weights)
    untouched = np.r_[0:5, 12:20]
    np.testing.assert_array_equal(out.angles[untouched], moved[untouched])
    right_only = np.r_[10:12]
    left = [chains[0].upper, chains[0].lower, chains[0].end, sk.index(PREFIX + "LeftToeBase")]
    np.testing.assert_array_equal(out.angles[right_only][:, left], moved[right_only][:, left])
    free = forward_kinematics(sk, moved, translation)
    planted = forward_kinematics(sk, out.angles, translation)
    end = chains[0].end
    midway = 0.5 * (free.joint[5:10, end] + targets.ankle[5:10, 0])
    np.testing.assert_allclose(planted.joint[5:10, end], midway, atol=1e-9)


def test_planting_one_frame_matches_planting_it_among_many() -> None:
    sk, chains = rig()
    angles, translation = walk(12)
    moved = emphasised(angles)
    targets = targets_for(sk, chains, angles, translation)
    weights = np.linspace(0.0, 1.0, 24).reshape(12, 2)
    many = plant_limbs(sk, chains, moved, translation, None, targets, weights)
    one = plant_limbs(sk, chains, moved[7:8], translation[7:8], None,
                      targets_for(sk, chains, angles[7:8], translation[7:8]), weights[7:8])
    np.testing.assert_allclose(one.angles[0], many.angles[7], atol=1e-12)


def test_no_chains_or_no_weight_returns_copies() -> None:
    sk, chains = rig()
    angles, translation = walk(5)
    empty = plant_limbs(sk, [], angles, translation, None, targets_for(sk, [], angles, translation),
                        np.zeros((5, 0)))
    np.testing.assert_array_equal(empty.angles, angles)
    assert empty.angles is not angles
    still = targets_for(sk, chains, angles, None)
    none = plant_limbs(sk, chains, angles, None, None, still, np.zeros((5, 2)))
    np.testing.assert_array_equal(none.angles, angles)


def test_overlapping_chains_and_bad_shapes_are_clear_errors() -> None:
    sk, chains = rig()
    angles, translation = walk(4)
    targets = targets_for(sk, chains + [chains[0]], angles, translation)
    with pytest.raises(LimbChainError, match="must not overlap"):
        plant_limbs(sk, chains + [chains[0]], angles, translation, None, targets, np.ones((4, 3)))
    hand = limb_chain(sk, PREFIX + "LeftHandIndex2")
    nested = LimbChain(hand.upper, hand.lower, hand.end, hand.effector, "a", "b", "c", "d")
    spine = LimbChain(sk.index(PREFIX + "Spine"), sk.index(PREFIX + "Spine1"), sk.index(PREFIX + "Spine2"),
                      sk.index(PREFIX + "Spine2"), "Spine", "Spine1", "Spine2", "Spine2")
    with pytest.raises(LimbChainError, match="hangs below"):
        plant_limbs(sk, [spine, nested], angles, translation, None,
                    targets_for(sk, [spine, nested], angles, translation), np.ones((4, 2)))
    with pytest.raises(ValueError, match="weights must be"):
        plant_limbs(sk, chains, angles, translation, None, targets_for(sk, chains, angles, translation),
                    np.ones((4, 1)))


def test_a_marked_hand_is_held_like_a_foot() -> None:
    sk, legs_ = rig()
    chains = [*legs_, limb_chain(sk, PREFIX + "LeftHandIndex2")]
    angles, translation = walk(16, seed=2)
    for arm in ("LeftForeArm", "RightForeArm"):
        angles[:, sk.index(PREFIX + arm), 1] += 70.0  # elbows well bent: in reach
    moved = emphasised(angles, 3.0)
    out = plant_limbs(sk, chains, moved, translation, None, targets_for(sk, chains, angles, translation),
                      np.ones((16, 3)))
    reference = forward_kinematics(sk, angles, translation)
    planted = forward_kinematics(sk, out.angles, translation, out.size)
    tip = chains[2].effector
    np.testing.assert_allclose(planted.far_end[:, tip], reference.far_end[:, tip], atol=1e-9)
    free = forward_kinematics(sk, moved, translation)
    assert np.abs(free.far_end[:, tip] - reference.far_end[:, tip]).max() > 1.0  # the emphasis did move it


@pytest.mark.parametrize("order", ["ZYX", "XZY", "YXZ", "ZXY"])
def test_one_frame_in_python_floats_matches_the_batched_planting(order: str) -> None:
    from engine.capture.ik import plant_one_frame

    sk = biped(order=order)
    chains = [limb_chain(sk, PREFIX + "LeftToe_End"), limb_chain(sk, PREFIX + "RightToe_End")]
    angles, translation = walk(40, seed=3)
    moved = emphasised(angles, 8.0)
    size = 1.0 + 0.2 * RNG.uniform(-1, 1, (40, len(sk)))
    targets = targets_for(sk, chains, angles, translation)
    weights = RNG.uniform(-0.3, 1.3, (40, 2))  # clipped: 0 (left alone), partial and 1
    weights[::7] = 0.0
    many = plant_limbs(sk, chains, moved, translation, size, targets, weights)
    floats = 0
    for f in range(40):
        one_targets = targets_for(sk, chains, angles[f:f + 1], translation[f:f + 1])
        w = np.clip(weights[f:f + 1], 0.0, 1.0)
        direct = plant_one_frame(sk, chains, moved[f:f + 1].copy(), translation[f:f + 1],
                                  size[f:f + 1].copy(), one_targets, w)
        floats += direct is not None
        one = plant_limbs(sk, chains, moved[f:f + 1], translation[f:f + 1], size[f:f + 1], one_targets,
                          weights[f:f + 1])
        np.testing.assert_allclose(one.angles[0], many.angles[f], atol=1e-9, rtol=0)
        np.testing.assert_array_equal(one.size[0], many.size[f])
        left = [i for chain, wf in zip(chains, weights[f], strict=True) if wf <= 0.0
                for i in (chain.upper, chain.lower, chain.end)]
        np.testing.assert_array_equal(one.angles[0, left], moved[f, left])  # weight 0: bit for bit
    assert floats >= 30  # the Python-float path, not its fallback


def test_one_frame_falls_back_to_the_batched_code_on_a_straight_leg() -> None:
    from engine.capture.ik import plant_one_frame

    sk, chains = rig()
    angles, translation = walk(1)
    for chain in chains:  # straight legs: the knee and ankle angles of a stretched limb
        angles[:, [chain.lower, chain.end]] = 0.0
        angles[:, chain.upper] = 0.0
    moved = emphasised(angles, 5.0)
    for chain in chains:
        moved[:, chain.lower] = 0.0
    targets = targets_for(sk, chains, angles, translation)
    weights = np.ones((1, 2))
    ones = np.ones((1, len(sk)))
    assert plant_one_frame(sk, chains, moved.copy(), translation, ones, targets, weights) is None
    one = plant_limbs(sk, chains, moved, translation, None, targets, weights)
    two = plant_limbs(sk, chains, np.repeat(moved, 2, axis=0), np.repeat(translation, 2, axis=0), None,
                      PlantTargets(*(np.repeat(x, 2, axis=0) for x in (targets.ankle, targets.end_rotation,
                                                                       targets.hinge, targets.angles,
                                                                       targets.end_local))),
                      np.ones((2, 2)))
    np.testing.assert_allclose(one.angles[0], two.angles[0], atol=1e-9, rtol=0)
