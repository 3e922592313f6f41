"""Key poses from the body's beats: footfalls, lift-offs and the limbs' extremes (issue 19)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest

from engine.capture.key_extraction import KeySpec
from engine.capture.key_poses import (
    BEAT_RATE_FACTOR,
    MAX_RATE,
    contact_events,
    key_pose_frames,
    limb_ends_relative_to_root,
    max_rate,
)
from engine.capture.keying import CaptureKeys, key_capture
from engine.errors import EmphasisError
from engine.model.motion import Capture
from engine.model.skeleton import Segment, Skeleton, SkeletonObject, forward_kinematics

FloatArray = npt.NDArray[np.float64]
DENSITIES = np.linspace(0.0, 1.0, 11)
DATA = Path(__file__).resolve().parents[3].parent / "shared" / "data"
FPS = 60.0
THIGH, SHIN = 42.0, 40.0


def biped() -> Skeleton:
    """A small biped in centimetres, Y up, facing +Z: legs, arms, a head."""
    nodes: list[tuple[str, str | None, tuple[float, float, float]]] = [
        ("Hips", None, (0.0, 92.0, 0.0)), ("Chest", "Hips", (0.0, 40.0, 0.0)),
        ("Head", "Chest", (0.0, 20.0, 0.0)),
    ]
    for side, sign in (("L", 1.0), ("R", -1.0)):
        nodes += [
            (f"{side}Thigh", "Hips", (9 * sign, -6.0, 0.0)),
            (f"{side}Shin", f"{side}Thigh", (0.0, -THIGH, 0.0)),
            (f"{side}Foot", f"{side}Shin", (0.0, -SHIN, 0.0)),
            (f"{side}Toe", f"{side}Foot", (0.0, -8.0, 11.0)),
            (f"{side}Arm", "Chest", (18 * sign, 0.0, 0.0)),
            (f"{side}ForeArm", f"{side}Arm", (0.0, -28.0, 0.0)),
            (f"{side}Hand", f"{side}ForeArm", (0.0, -26.0, 0.0)),
        ]
    children = {parent: offset for _, parent, offset in reversed(nodes) if parent is not None}
    objects = []
    for name, parent, offset in nodes:
        tip = np.array(children.get(name, (0.0, 0.0, 8.0) if "Toe" in name else (0.0, -8.0, 0.0)))
        length = float(np.linalg.norm(tip))
        axis = tuple(float(x) for x in tip / length)
        objects.append(SkeletonObject(name, parent, offset, Segment(length, 1.0, 1.0, axis), "ZXY"))  # type: ignore[arg-type]
    return Skeleton.build(objects)


def _leg_angles(hip: FloatArray, ankle: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Thigh, shin and foot x rotations (degrees) putting the ankle at ``ankle``, knee forward, foot flat.

    ``hip`` and ``ankle`` are ``(F, 2)`` (y, z); a bone at x rotation ``a`` points along (-cos a, -sin a).
    """
    d = ankle - hip
    dist = np.minimum(np.hypot(d[:, 0], d[:, 1]), THIGH + SHIN - 1e-6)
    toward = np.arctan2(-d[:, 1], -d[:, 0])
    at_hip = np.arccos((THIGH**2 + dist**2 - SHIN**2) / (2 * THIGH * dist))
    at_ankle = np.arccos((SHIN**2 + dist**2 - THIGH**2) / (2 * SHIN * dist))
    thigh, shin = toward - at_hip, toward + at_ankle
    return np.degrees(thigh), np.degrees(shin - thigh), np.degrees(-shin)


Channels = dict[tuple[str, str], FloatArray]


def walk(seconds: float = 6.0, step_seconds: float = 0.5, step_length: float = 40.0
         ) -> tuple[Skeleton, FloatArray, Channels, Channels]:
    """A steady walk: the root travels at a constant speed, the feet alternate stance
    (planted on the ground) and swing (an arc to the next footfall), the arms swing
    against the legs. Returns the rig, the frames and the dense channels."""
    sk = biped()
    t = np.arange(int(seconds * FPS)) / FPS
    speed = step_length / step_seconds
    cycle = 2 * step_seconds
    stance = 0.6 * cycle
    root_z = speed * t
    root_y = 1.5 * np.cos(2 * np.pi * t / step_seconds)  # the hips bob once a step
    rotations: dict[tuple[str, str], FloatArray] = {}
    for side, phase in (("L", 0.0), ("R", 0.5)):
        local = (t / cycle + phase) % 1.0 * cycle  # time since this foot's footfall
        footfall = t - local
        # On stance the ankle rests where the foot fell, ahead of the hip by half the stance travel.
        planted = speed * (footfall + stance / 2)
        swing = np.clip((local - stance) / (cycle - stance), 0.0, 1.0)
        ankle_z = planted + (speed * cycle) * (1 - np.cos(np.pi * swing)) / 2
        ankle_y = 12.0 + 8.0 * np.sin(np.pi * swing)
        hip = np.stack([92.0 + root_y - 6.0, root_z], axis=1)
        thigh, shin, foot = _leg_angles(hip, np.stack([ankle_y, ankle_z], axis=1))
        rotations[(f"{side}Thigh", "x")] = thigh
        rotations[(f"{side}Shin", "x")] = shin
        rotations[(f"{side}Foot", "x")] = foot
        swing_arm = 25.0 * np.cos(2 * np.pi * (t / cycle + phase))  # against the same side's leg
        rotations[(f"{side}Arm", "x")] = swing_arm
        rotations[(f"{side}ForeArm", "x")] = -10.0 - 0.4 * swing_arm
    for name in sk.names:
        for axis in "xyz":
            rotations.setdefault((name, axis), np.zeros(t.size))
    translations = {("Hips", "x"): np.zeros(t.size), ("Hips", "y"): root_y, ("Hips", "z"): root_z}
    return sk, np.arange(t.size, dtype=np.float64), rotations, translations


def footfalls(capture: Capture) -> list[int]:
    """Frames where a contact starts after the first frame: the steps."""
    first = float(capture.frames[capture.calibration_frames])
    return sorted(int(start) for spans in capture.contacts.values() for start, _ in spans if start > first)


def keyed(sk: Skeleton, frames: FloatArray, rotations: dict[tuple[str, str], FloatArray],
          translations: dict[tuple[str, str], FloatArray], density: float = 0.5) -> CaptureKeys:
    return key_capture(sk, frames, rotations, translations, FPS, KeySpec("poses", density=density))


def key_frames(result: CaptureKeys) -> npt.NDArray[np.intp]:
    return next(iter(result.rotations.values())).times.astype(np.intp)


def assert_a_key_on_every_step(keys: npt.NDArray[np.intp], steps: list[int], within: int) -> None:
    assert steps, "no footfalls detected"
    for step in steps:
        assert np.abs(keys - step).min() <= within, (step, keys.tolist())
    assert keys.size >= len(steps)


def test_a_steady_walk_gets_a_key_pose_on_every_step_at_the_default_density() -> None:
    sk, frames, rotations, translations = walk()
    result = keyed(sk, frames, rotations, translations)
    steps = footfalls(result.capture)
    assert len(steps) >= 10  # two feet, a footfall every 0.5 s
    keys = key_frames(result)
    assert_a_key_on_every_step(keys, steps, within=round(0.1 * FPS))
    assert (keys.size - 1) / ((frames.size - 1) / FPS) <= MAX_RATE
    # The whole-body speed alone, travel included, dips too little between the steps.
    pose = forward_kinematics(sk, _angles(sk, rotations, frames.size), _root(sk, translations, frames.size))
    flat = np.array(list(rotations.values())).T
    assert key_pose_frames(pose.joint, flat, FPS).size < len(steps) / 2


def _angles(sk: Skeleton, rotations: dict[tuple[str, str], FloatArray], f: int) -> FloatArray:
    out = np.zeros((f, len(sk), 3))
    for (name, axis), series in rotations.items():
        out[:, sk.index(name), "xyz".index(axis)] = series
    return out


def _root(sk: Skeleton, translations: dict[tuple[str, str], FloatArray], f: int) -> FloatArray:
    out = np.zeros((f, len(sk), 3))
    for (name, axis), series in translations.items():
        out[:, sk.index(name), "xyz".index(axis)] = series
    return out


def test_a_walk_keys_every_step_at_every_density_from_the_default_on_and_fewer_below() -> None:
    sk, frames, rotations, translations = walk()
    steps = footfalls(keyed(sk, frames, rotations, translations).capture)
    counts = [key_frames(keyed(sk, frames, rotations, translations, float(d))).size for d in (0.0, 0.5, 1.0)]
    assert counts[0] < len(steps) <= counts[1] <= counts[2]


def test_a_slow_held_motion_gets_few_key_poses() -> None:
    """Standing, swaying a little and raising the arms slowly, holding them, lowering them."""
    sk = biped()
    t = np.arange(int(10 * FPS)) / FPS
    raise_arms = 60.0 * np.clip(np.minimum(t - 1.0, 9.0 - t) / 3.0, 0.0, 1.0)  # up over 3 s, 4 s held, down
    rotations = {(name, axis): np.zeros(t.size) for name in sk.names for axis in "xyz"}
    rotations[("LArm", "z")] = raise_arms
    rotations[("RArm", "z")] = -raise_arms
    sway = 1.5 * np.sin(2 * np.pi * t / 4.0)
    translations = {("Hips", "x"): sway, ("Hips", "y"): np.zeros(t.size), ("Hips", "z"): np.zeros(t.size)}
    result = keyed(sk, np.arange(t.size, dtype=np.float64), rotations, translations)
    keys = key_frames(result)
    assert footfalls(result.capture) == []
    # The body is slow enough all along to be one hold (the arms' starts and stops, which
    # the limbs' extremes would key, fall inside it): its ends are the keys.
    assert keys.tolist() == [0, t.size - 1]


def test_limb_extremes_key_an_arm_swing_the_travel_hides() -> None:
    """A bar gliding at 1 body height per second with an arm swinging on it: the whole-body
    speed barely dips, the hand's speed relative to the root stops at every reversal."""
    fps = 60.0
    t = np.arange(int(8 * fps) + 1) / fps
    swing = np.radians(30.0 * np.sin(2 * np.pi * (t - 0.5) / 2.0))  # reversals at 1, 2, ..., 7 s
    body = np.stack([np.zeros((t.size, 4)), np.tile(np.linspace(0.0, 1.0, 4), (t.size, 1)),
                     np.zeros((t.size, 4))], axis=-1)
    shoulder = np.array([0.0, 0.8, 0.0])
    arm = shoulder + np.linspace(0.1, 0.5, 3)[None, :, None] * np.stack(
        [np.zeros_like(swing), -np.cos(swing), np.sin(swing)], axis=-1)[:, None, :]
    positions = np.concatenate([body, arm], axis=1)
    positions[..., 2] += t[:, None]  # the travel
    angles = np.degrees(swing)[:, None]
    hand = positions[:, -1:] - positions[:, :1]
    keys = key_pose_frames(positions, angles, fps, limb_ends=hand)
    reversals = np.arange(1, 8) * fps
    assert all(np.abs(keys - r).min() <= 2 for r in reversals), keys
    assert key_pose_frames(positions, angles, fps).size < reversals.size


def random_beats(seed: int, fps: float, seconds: float) -> tuple[FloatArray, FloatArray, FloatArray,
                                                                   npt.NDArray[np.bool_]]:
    rng = np.random.default_rng(seed)
    f = int(seconds * fps)
    t = np.arange(f) / fps
    tilts = [sum(rng.uniform(5, 30) * np.sin(2 * np.pi * rng.uniform(0.2, 3.0) * t + rng.uniform(0, 6))
                 for _ in range(3)) + rng.normal(0.0, 0.2, f) for _ in range(3)]
    heights = np.arange(1, 5) / 4
    a = np.radians(np.stack(tilts, axis=1))
    positions = np.stack([np.arange(3)[None, :, None] + heights * np.sin(a)[..., None],
                          heights * np.cos(a)[..., None], np.zeros((f, 3, 4))], axis=-1).reshape(f, 12, 3)
    positions[..., 0] += 0.8 * t[:, None]
    contacts = np.zeros((f, 2), dtype=bool)
    for e in range(2):
        edges = np.sort(rng.choice(f, size=2 * int(seconds * 1.5), replace=False))
        for start, stop in edges.reshape(-1, 2):
            contacts[start:stop, e] = True
    limb_ends = positions[:, 3::4] - positions[:, :1]
    return positions, np.degrees(a), limb_ends, contacts


@pytest.mark.parametrize(("seed", "fps"), [(0, 30.0), (1, 60.0), (2, 120.0), (3, 24.0)])
def test_finer_density_keeps_every_coarser_key_with_beats(seed: int, fps: float) -> None:
    positions, angles, limb_ends, contacts = random_beats(seed, fps, 20.0)
    previous: set[int] = set()
    for density in DENSITIES:
        keys = key_pose_frames(positions, angles, fps, float(density), contacts=contacts, limb_ends=limb_ends)
        assert previous <= set(keys.tolist()), density
        previous = set(keys.tolist())
        # Never more than MAX_RATE a second; beats no closer than their own cap, others than max_rate.
        assert np.diff(keys).min() >= fps / min(MAX_RATE, BEAT_RATE_FACTOR * max_rate(float(density))) - 1e-9
        assert (keys.size - 1) / ((positions.shape[0] - 1) / fps) <= MAX_RATE + 1e-9
    assert len(previous) > 20


def test_beats_are_ignored_before_first_and_contacts_at_the_ends_are_not_beats() -> None:
    fps = 30.0
    positions = np.zeros((90, 2, 3))
    positions[:, 1, 1] = 1.0  # a still body of height 1: all hold, no extremes
    still = np.zeros((90, 1))
    on = np.ones((90, 1), dtype=bool)
    assert key_pose_frames(positions, still, fps, contacts=on).tolist() == [0, 89]
    lifted = on.copy()
    lifted[40:60] = False  # a lift-off at 40, a footfall at 60
    positions[:, :, 2] = np.linspace(0.0, 3.0, 90)[:, None]  # travel, so the body does not hold
    assert key_pose_frames(positions, still, fps, contacts=lifted).tolist() == [0, 40, 60, 89]
    assert key_pose_frames(positions, still, fps, first=50, contacts=lifted).tolist() == [50, 60, 89]


def test_bad_beat_input_is_one_clear_error() -> None:
    positions = np.zeros((10, 2, 3))
    angles = np.zeros((10, 1))
    cases = [
        ({"contacts": np.zeros((9, 2), dtype=bool)}, r"contacts must be \(F, E\) booleans with F = 10"),
        ({"contacts": np.zeros((10, 2))}, r"contacts must be \(F, E\) booleans"),
        ({"limb_ends": np.zeros((10, 2))}, r"limb ends must be \(F, L, 3\) with F = 10"),
        ({"limb_ends": np.full((10, 1, 3), np.nan)}, "limb ends must be finite"),
    ]
    for kwargs, message in cases:
        with pytest.raises(EmphasisError, match=message):
            key_pose_frames(positions, angles, 30.0, **kwargs)  # type: ignore[arg-type]


def test_limb_ends_are_the_leaves_relative_to_the_root() -> None:
    sk = biped()
    travel = _root(sk, {("Hips", "z"): np.array([0.0, 5.0])}, 2)
    pose = forward_kinematics(sk, np.zeros((2, len(sk), 3)), travel)
    ends = limb_ends_relative_to_root(sk, pose.joint)
    leaves = [name for name in sk.names if not sk.children(name)]
    assert ends.shape == (2, len(leaves), 3)
    np.testing.assert_allclose(ends[0], ends[1])  # the travel is removed
    np.testing.assert_allclose(ends[0, leaves.index("Head")], [0.0, 60.0, 0.0])
    lone = Skeleton.build([SkeletonObject("Root", None)])
    assert limb_ends_relative_to_root(lone, np.zeros((3, 1, 3))).shape == (3, 0, 3)


@pytest.mark.parametrize("name", ["pymo-walk.bvh", "xia-neutral-walk.bvh"])
def test_real_walks_get_a_key_pose_on_every_step(name: str) -> None:
    path = DATA / name
    if not path.is_file():
        pytest.skip(f"motion capture not found at {path} (see ../shared/data/README.md)")
    from engine.formats.bvh import load_bvh

    motion = load_bvh(path)
    assert motion.capture is not None
    steps = footfalls(motion.capture)
    keys = next(iter(motion.rotations.values())).times.astype(np.intp)
    assert len(steps) >= 3
    assert_a_key_on_every_step(keys, steps, within=math.ceil(0.1 * motion.fps))
    assert (keys.size - 1) / ((motion.capture.frames.size - 1) / motion.fps) <= MAX_RATE


def test_rekey_finds_the_same_steps_from_the_stored_contacts() -> None:
    from engine.capture.keying import rekey
    from engine.model.motion import Motion

    sk, frames, rotations, translations = walk(seconds=4.0)
    fine = keyed(sk, frames, rotations, translations, 1.0)
    motion = Motion(sk, fine.rotations, FPS, translations=fine.translations, capture=fine.capture)
    again = rekey(motion, KeySpec("poses"))
    expected = key_frames(keyed(sk, frames, rotations, translations))
    assert np.array_equal(next(iter(again.rotations.values())).times.astype(np.intp), expected)
    assert footfalls(again.capture) == footfalls(fine.capture)


def test_contact_events_are_footfalls_and_lift_offs_inside_the_capture() -> None:
    contacts = np.zeros((10, 2), dtype=bool)
    contacts[:3, 0] = contacts[6:, 0] = True  # on at the start (no footfall), on at the end (no lift-off)
    contacts[4:6, 1] = True
    footfalls, lift_offs = contact_events(contacts)
    assert footfalls.tolist() == [4, 6] and lift_offs.tolist() == [3, 6]
    assert [a.size for a in contact_events(np.zeros((5, 0), dtype=bool))] == [0, 0]
