"""Planting that never pops (issue 19): the knee keeps the capture's bend side through a
contact, the planted ankle stays within its bound of the capture's, and a strong hip
turn planted with blends sized by the rule adds no speed spike (engine.capture.ik)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from engine.capture import ik
from engine.capture.euler import rotation_angles_between, rotation_steps
from engine.capture.ik import bend_sides, plant_limbs, plant_one_frame, plant_targets, two_joint_ik
from engine.model.planting import blend_seconds_for, plant_weights
from engine.model.skeleton import forward_kinematics
from tests.engine.capture.test_contacts import PREFIX
from tests.engine.capture.test_ik import rig, walk


def _leg(bend_degrees: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A leg in the y-z plane, the knee ``bend_degrees`` forward (+z; negative: backward);
    its bend axis is +x when bent forward."""
    a = np.radians(bend_degrees / 2.0)
    hip = np.zeros(3)
    knee = np.array([0.0, -np.cos(a), np.sin(a)])
    return hip, knee, knee + np.array([0.0, -np.cos(a), -np.sin(a)])


def test_a_knee_passing_straight_keeps_the_hinges_side() -> None:
    """The flip of pymo-walk's frame 686, reduced: the emphasised knee goes from 1 degree
    backward to 1 degree forward while the target needs a bent knee."""
    target = np.array([0.0, -1.8, 0.0])
    hinge = np.array([1.0, 0.0, 0.0])
    knees = []
    for bend in (-1.0, -0.2, 0.2, 1.0):
        hip, knee, ankle = _leg(bend)
        solved = two_joint_ik(hip, knee, ankle, target, hinge)
        np.testing.assert_allclose(solved.ankle, target, atol=1e-9)
        knees.append(solved.knee)
        without = two_joint_ik(hip, knee, ankle, target)
        assert np.sign(without.knee[2]) == np.sign(bend)  # the old rule: the knee's own side
    knees_array = np.array(knees)
    assert np.all(knees_array[:, 2] > 0.3)  # forward, bent (about 51 degrees)
    assert np.abs(np.diff(knees_array, axis=0)).max() < 0.02  # no jump between frames


def test_the_turn_back_to_the_hinges_side_is_continuous_in_the_weight() -> None:
    hip, knee, ankle = _leg(-6.0)
    target = np.array([0.0, -1.9, 0.0])
    turns = np.linspace(0.0, 1.0, 201)
    solved = two_joint_ik(np.broadcast_to(hip, (201, 3)), np.broadcast_to(knee, (201, 3)),
                          np.broadcast_to(ankle, (201, 3)), np.broadcast_to(target, (201, 3)),
                          np.array([1.0, 0.0, 0.0]), turns)
    np.testing.assert_allclose(solved.ankle, np.broadcast_to(target, (201, 3)), atol=1e-9)
    assert solved.knee[0, 2] < 0.0 < solved.knee[-1, 2]  # from the knee's own side to the hinge's
    step = np.linalg.norm(np.diff(solved.knee, axis=0), axis=1)
    assert step.max() < 0.02
    for r in (solved.upper, solved.lower):  # rotations, no twist jumps
        relative = np.einsum("fji,fjk->fik", r[:-1], r[1:])
        angle = np.degrees(np.arccos(np.clip((np.trace(relative, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)))
        assert angle.max() < 2.0


def _straight_knee_contact(frames: int = 8) -> tuple:  # type: ignore[type-arg]
    """The rig with its right knee bent 40 degrees in the capture while the emphasis
    carries it from 1.5 degrees one way to 1.5 the other, through straight: planting must
    bend it again, always to the capture's side."""
    sk, chains = rig()
    angles, translation = walk(frames)
    knee = sk.index(PREFIX + "RightLeg")
    angles[:, knee] = [40.0, 0.0, 0.0]
    moved = angles.copy()
    moved[:, knee, 0] = np.linspace(-1.5, 1.5, frames)
    return sk, chains, angles, translation, moved, knee


def test_a_straight_knee_contact_never_flips_batched_and_one_frame() -> None:
    sk, chains, angles, translation, moved, knee = _straight_knee_contact()
    pose = forward_kinematics(sk, angles, translation)
    sides = bend_sides(chains, pose)
    targets = plant_targets(chains, pose, angles, sides)
    weights = np.ones((angles.shape[0], 2))
    out = plant_limbs(sk, chains, moved, translation, None, targets, weights)
    bend = out.angles[:, knee, 0]
    np.testing.assert_allclose(bend, 40.0, atol=1.0)  # the capture's side, no flip
    # Without a hinge (the old rule), the knee follows the emphasised side and flips.
    no_hinge = replace(targets, hinge=0.0 * targets.hinge)
    old = plant_limbs(sk, chains, moved, translation, None, no_hinge, weights)
    assert old.angles[:, knee, 0].min() < -30.0 < 30.0 < old.angles[:, knee, 0].max()
    # The viewport's one-frame solve in Python floats agrees on every frame.
    for f in range(angles.shape[0]):
        one_targets = plant_targets(chains, forward_kinematics(sk, angles[f:f + 1], translation[f:f + 1]),
                                    angles[f:f + 1], sides)
        one = plant_one_frame(sk, chains, moved[f:f + 1].copy(), translation[f:f + 1],
                               np.ones((1, len(sk))), one_targets, weights[f:f + 1])
        assert one is not None
        np.testing.assert_allclose(one.angles[0], out.angles[f], atol=1e-9, rtol=0)


def _turn_with_anticipation(frames: int = 121) -> tuple:  # type: ignore[type-arg]
    """A 180 degree turn of the hips about the vertical over the middle of the clip; the
    emphasis swings them 70 degrees the other way first (the anticipation) and carries the
    turn on (a follow-through), while the right foot stays planted throughout the capture."""
    sk, chains = rig()
    angles, translation = walk(frames)
    translation[:, 0] = 0.0
    t = np.linspace(0.0, 1.0, frames)
    x = np.clip((t - 0.35) / 0.3, 0.0, 1.0)
    turn = 180.0 * x * x * (3.0 - 2.0 * x)
    up = 1  # the rig is Y up
    angles[:, 0, up] = turn
    moved = angles.copy()
    moved[:, 0, up] += -70.0 * np.exp(-(((t - 0.3) / 0.08) ** 2)) + 25.0 * np.exp(-(((t - 0.72) / 0.08) ** 2))
    return sk, chains, angles, translation, moved


def _planted_turn(sk, chains, angles, translation, moved, blend_frames: np.ndarray,  # type: ignore[no-untyped-def]
                  contact: tuple[float, float] = (20.0, 100.0)):
    frames = np.arange(angles.shape[0], dtype=np.float64)
    weights = np.stack([np.zeros(frames.size), plant_weights([contact], frames, blend_frames)], axis=1)
    pose = forward_kinematics(sk, angles, translation)
    targets = plant_targets(chains, pose, angles, bend_sides(chains, pose))
    return plant_limbs(sk, chains, moved, translation, None, targets, weights), targets


def test_a_strong_turn_keeps_the_planted_ankle_within_its_bound() -> None:
    sk, chains, angles, translation, moved = _turn_with_anticipation()
    chain = chains[1]
    out, targets = _planted_turn(sk, chains, angles, translation, moved, np.array([[12.0, 12.0]]))
    order = [sk.objects[chain.end].rotation_order]
    deviation = rotation_angles_between(out.angles[:, [chain.end]], angles[:, [chain.end]], order)[:, 0]
    assert deviation.max() <= ik.ANKLE_BOUND_DEGREES + 1e-9
    assert deviation.max() > ik.ANKLE_EASE_DEGREES  # the turn does press on the bound
    planted = forward_kinematics(sk, out.angles, translation)
    reach = np.linalg.norm(targets.ankle[:, 1] - planted.joint[:, chain.upper], axis=-1)
    length = (np.linalg.norm(planted.joint[:, chain.lower] - planted.joint[:, chain.upper], axis=-1)
              + np.linalg.norm(planted.joint[:, chain.end] - planted.joint[:, chain.lower], axis=-1))
    inside = np.zeros(angles.shape[0], dtype=bool)
    inside[20:101] = True
    held = inside & (reach < length - 1e-9)
    assert held.sum() > 60
    # The ankle's position is still held where the orientation gives way.
    np.testing.assert_allclose(planted.joint[held, chain.end], targets.ankle[held, 1], atol=1e-9)


def test_without_the_bound_the_same_turn_twists_the_ankle_past_it(monkeypatch: pytest.MonkeyPatch) -> None:
    sk, chains, angles, translation, moved = _turn_with_anticipation()
    monkeypatch.setattr(ik, "ANKLE_EASE_DEGREES", 360.0)
    monkeypatch.setattr(ik, "ANKLE_BOUND_DEGREES", 720.0)
    out, _ = _planted_turn(sk, chains, angles, translation, moved, np.array([[12.0, 12.0]]))
    chain = chains[1]
    order = [sk.objects[chain.end].rotation_order]
    assert rotation_angles_between(out.angles[:, [chain.end]], angles[:, [chain.end]], order).max() > 40.0


def _held_anticipation(frames: int = 481, away: float = 12.0) -> tuple:  # type: ignore[type-arg]
    """Four seconds at 120 fps; the emphasis holds the hips ``away`` degrees about the
    vertical from 0.6 s to 3.4 s (eased in and out before that), and the right foot is
    planted from frame 240 to 300."""
    sk, chains = rig()
    angles, translation = walk(frames)
    translation[:, 0] = 0.0
    seconds = np.arange(frames) / 120.0
    ease = np.clip(np.minimum((seconds - 0.3) / 0.3, (3.7 - seconds) / 0.3), 0.0, 1.0)
    moved = angles.copy()
    moved[:, 0, 1] -= away * ease * ease * (3.0 - 2.0 * ease)
    return sk, chains, angles, translation, moved


def test_blends_sized_by_the_rule_add_no_speed_spike() -> None:
    """Planting while the hips are held 12 degrees away: over 0.1 s (12 frames at 120 fps)
    the correction is a spike of the planted joints' speed; over the rule's blend the speed
    it adds stays below a quarter of the capture's own p99 speed of that leg."""
    sk, chains, angles, translation, moved = _held_anticipation()
    chain = chains[1]
    objects = [chain.upper, chain.lower, chain.end]
    orders = [sk.objects[i].rotation_order for i in objects]
    fps = 120.0
    speed = float(np.percentile(rotation_steps(angles[:, objects], orders), 99.0)) * fps
    pose = forward_kinematics(sk, angles, translation)
    targets = plant_targets(chains, pose, angles, bend_sides(chains, pose))
    full = plant_limbs(sk, chains, moved, translation, None, targets, np.ones((angles.shape[0], 2)))
    correction = rotation_angles_between(full.angles[:, objects], moved[:, objects], orders).max(axis=1)
    contact = (240.0, 300.0)
    rule = blend_seconds_for(correction[[239, 301]], speed, 0.1) * fps
    assert np.all(rule > 24.0)  # a large correction needs well over 0.1 s
    smaller = blend_seconds_for(0.25 * correction[[239, 301]], speed, 0.1) * fps
    assert np.all(smaller < rule)  # and a smaller one less
    fixed, _ = _planted_turn(sk, chains, angles, translation, moved, np.array([[12.0, 12.0]]), contact)
    sized, _ = _planted_turn(sk, chains, angles, translation, moved, rule.reshape(1, 2), contact)
    unplanted = rotation_steps(moved[:, objects], orders).max(axis=1)
    added_fixed = rotation_steps(fixed.angles[:, objects], orders).max(axis=1) - unplanted
    added_sized = rotation_steps(sized.angles[:, objects], orders).max(axis=1) - unplanted
    bound = 0.25 * speed / fps  # degrees per frame
    assert added_fixed.max() > 2.0 * bound  # the fixed blend pops
    assert added_sized.max() <= 1.1 * bound, (added_sized.max(), bound)
