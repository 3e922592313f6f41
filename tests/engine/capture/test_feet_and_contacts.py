"""feet_and_contacts is foot_effectors and detect_contacts from one analysis (the same values);
orders_farthest_from_lock's own margins from the middle angles pick the orders the matrices pick."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from engine.capture import euler
from engine.capture.contacts import detect_contacts, feet_and_contacts, foot_effectors, limb_chain
from engine.formats.bvh import load_bvh
from engine.model.skeleton import ROTATION_ORDERS, forward_kinematics


@pytest.mark.parametrize("start", [0, 7, 10**6])
def test_the_feet_and_their_contacts_are_those_of_the_two_functions(cmu_bvh: Path, start: int) -> None:
    motion = load_bvh(cmu_bvh, "every:8")
    capture = motion.capture
    assert capture is not None
    sk = motion.skeleton
    angles = np.zeros((capture.frames.size, len(sk), 3))
    for (name, axis), values in capture.rotations.items():
        angles[:, sk.index(name), "xyz".index(axis)] = values
    translation = np.zeros_like(angles)
    for (name, axis), values in capture.translations.items():
        translation[:, sk.index(name), "xyz".index(axis)] = values
    pose = forward_kinematics(sk, angles, translation)
    feet = foot_effectors(sk, pose, motion.fps, start)
    expected = detect_contacts(sk, [limb_chain(sk, name) for name in feet], pose, motion.fps, start)
    got_feet, got = feet_and_contacts(sk, pose, motion.fps, start)
    assert got_feet == feet
    assert got.shape == expected.shape and np.array_equal(got, expected)
    if start == 0:
        assert feet and got.any()


def _orders_from_matrices(angles: np.ndarray, orders: list[str], enough: float) -> tuple[str, ...]:
    """Every joint's margins from its matrices in every order (the computation replaced)."""
    matrices = euler.matrices_from_euler_many(angles, orders)
    margins = np.empty((len(ROTATION_ORDERS), angles.shape[1]))
    for r, candidate in enumerate(ROTATION_ORDERS):
        i, _, k = euler._axes_of(candidate)
        margins[r] = np.degrees(np.arccos(np.minimum(1.0, np.abs(matrices[..., i, k])))).min(axis=0)
    best = margins.argmax(axis=0)
    own = [margins[ROTATION_ORDERS.index(o), j] for j, o in enumerate(orders)]
    return tuple(o if own[j] >= enough else ROTATION_ORDERS[int(best[j])] for j, o in enumerate(orders))


def test_the_orders_are_those_the_matrices_give() -> None:
    rng = np.random.default_rng(23)
    for _ in range(300):
        frames, joints = int(rng.integers(1, 40)), int(rng.integers(1, 7))
        angles = rng.normal(0.0, float(rng.choice([5.0, 60.0, 200.0])), (frames, joints, 3))
        if rng.random() < 0.4:  # middle angles at and near the lock, and at the margins' edges
            angles[..., int(rng.integers(0, 3))] = float(rng.choice([90.0, -90.0, 89.9999, 60.0, 30.0]))
        orders = [ROTATION_ORDERS[int(i)] for i in rng.integers(0, 6, joints)]
        for enough in (0.0, 30.0, 60.0, 90.0):
            assert euler.orders_farthest_from_lock(angles, orders, enough) == _orders_from_matrices(
                angles, orders, enough)
