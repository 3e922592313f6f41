"""Feet on any rig, from the motion alone (engine.capture.contacts): bipeds, quadrupeds, a
crab, a rest pose lying along one axis, hands that touch the ground only sometimes, fingers
that hang lowest in the rest pose only. The poses are built from world positions (what the
contacts read: joints and far ends), the rigs from offsets (what the limb chains read)."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import numpy as np
import pytest

from engine.capture.contacts import detect_contacts, figure, foot_effectors, limb_chain
from engine.formats.bvh import load_bvh
from engine.model.skeleton import Pose, Segment, Skeleton, SkeletonObject, forward_kinematics
from tests.engine.bvh_samples import End, Joint, bvh_text

Vec = tuple[float, float, float]
Node = tuple[str, str | None, Vec]
FPS = 60.0


def rig(nodes: Sequence[Node]) -> Skeleton:
    """A skeleton from ``(name, parent, offset)``; each segment reaches its first child."""
    first_child: dict[str, Vec] = {}
    for _name, parent, offset in nodes:
        if parent is not None and parent not in first_child:
            first_child[parent] = offset
    objects = []
    for name, parent, offset in nodes:
        tip = first_child.get(name, (0.0, 0.0, 1.0))
        length = float(np.linalg.norm(tip))
        axis = tuple(float(x) / length for x in tip) if length > 0 else (0.0, 1.0, 0.0)
        objects.append(
            SkeletonObject(
                name,
                parent,
                offset,
                Segment(length, 1.0, 1.0, axis),  # type: ignore[arg-type]
                "ZXY",
            )
        )
    return Skeleton.build(objects)


def posed(skeleton: Skeleton, joints: Mapping[str, np.ndarray], tips: Mapping[str, np.ndarray]) -> Pose:
    """A pose from world joint positions ``(F, 3)`` of every object and the far ends of the
    leaves (a parent's far end is its first child's joint)."""
    f = next(iter(joints.values())).shape[0]
    n = len(skeleton)
    joint = np.stack([joints[name] for name in skeleton.names], axis=1)
    far = joint.copy()
    seen: set[int] = set()
    for i, p in enumerate(skeleton.parent_index):
        if p >= 0 and p not in seen:
            far[:, p] = joint[:, i]
            seen.add(p)
    for name, tip in tips.items():
        far[:, skeleton.index(name)] = tip
    return Pose(np.broadcast_to(np.eye(3), (f, n, 3, 3)).copy(), joint, far, np.ones((f, n)))


def step(
    frames: int, period: float, phase: float, stance: float, speed: float, offset: float, lift: float
) -> tuple[np.ndarray, np.ndarray]:
    """Travel (along the walking direction) and lift of a foot planted for ``stance`` of each
    ``period`` seconds, the body moving at ``speed``; the foot passes under its hip (at
    ``offset`` along the travel) at mid-stance."""
    u = np.arange(frames) / FPS / period + phase
    k = np.floor(u)
    p = u - k
    stride = speed * period
    plant = stride * (k + stance / 2.0 - phase) + offset
    swing = np.clip((p - stance) / (1.0 - stance), 0.0, 1.0)
    return plant + swing * stride, lift * np.sin(np.pi * swing)


def leg(
    joints: dict[str, np.ndarray],
    tips: dict[str, np.ndarray],
    names: Sequence[str],
    hip: np.ndarray,
    foot: np.ndarray,
    forward: np.ndarray,
    ankle: float,
    toe: float,
) -> None:
    """Hip, knee, ankle and toe of one leg standing on ``foot`` (the toe tip's ground point)."""
    up = np.array([0.0, 1.0, 0.0])
    upper, lower, end, leaf = names
    a = foot + ankle * up - toe * forward
    joints[upper], joints[end] = hip, a
    joints[lower] = (hip + a) / 2.0 + 0.1 * toe * forward
    joints[leaf] = foot + 0.3 * ankle * up - 0.5 * toe * forward
    tips[leaf] = foot


# -- a biped ---------------------------------------------------------------------------------------


def biped_nodes(
    legs_sideways: bool = False, long_fingers: bool = False, long_spine: bool = False
) -> list[Node]:
    """A biped in centimetres (Y up, facing +Z). ``legs_sideways``: the rest pose's legs point
    out to the sides; ``long_fingers``: arms and fingers hang below the feet in the rest pose;
    ``long_spine``: two long spine bones make a chain (Hips, Spine, Chest) above the arms."""
    nodes: list[Node] = [
        ("Hips", None, (0, 95, 0)),
        ("Spine", "Hips", (0, 20 if long_spine else 15, 0)),
        ("Chest", "Spine", (0, 25, 0)),
        ("Neck", "Chest", (0, 15, 0)),
        ("Head", "Neck", (0, 10, 0)),
        ("HeadTop", "Head", (0, 20, 0)),
    ]
    for side, s in (("Left", 1.0), ("Right", -1.0)):
        finger = -60.0 if long_fingers else -10.0
        nodes += [
            (f"{side}Shoulder", "Chest", (8 * s, 10, 0)),
            (f"{side}Arm", f"{side}Shoulder", (10 * s, 0, 0)),
            (f"{side}ForeArm", f"{side}Arm", (0, -28, 0)),
            (f"{side}Hand", f"{side}ForeArm", (0, -26, 0)),
            (f"{side}Finger", f"{side}Hand", (0, finger, 0)),
        ]
        thigh, shin = ((44 * s, 0, 0), (42 * s, 0, 0)) if legs_sideways else ((0, -44, 0), (0, -42, 0))
        nodes += [
            (f"{side}UpLeg", "Hips", (9 * s, -5, 0)),
            (f"{side}Leg", f"{side}UpLeg", thigh),
            (f"{side}Foot", f"{side}Leg", shin),
            (f"{side}Toe", f"{side}Foot", (0, -6, 12)),
        ]
    return nodes


def biped_motion(
    skeleton: Skeleton,
    frames: int,
    speed: float = 120.0,
    hands_down: Callable[[np.ndarray], np.ndarray] | None = None,
    in_place: bool = False,
) -> Pose:
    """A walk along +Z (``speed`` 0: standing still, feet down); ``hands_down(t)`` in [0, 1] brings the
    hands from hanging at the hips to the ground in front of the feet; ``in_place``: the root
    stays and the planted feet slide back (a treadmill)."""
    t = np.arange(frames) / FPS
    z, up, forward = np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])
    root = np.zeros((frames, 3))
    root[:, 1] = 95.0 + 2.0 * np.sin(4 * np.pi * t)
    root[:, 2] = 0.0 if in_place else speed * t
    joints: dict[str, np.ndarray] = {"Hips": root}
    tips: dict[str, np.ndarray] = {}
    spine = [("Spine", 15.0), ("Chest", 40.0), ("Neck", 55.0), ("Head", 65.0), ("HeadTop", 85.0)]
    for name, h in spine:
        joints[name] = root + h * up
    tips["HeadTop"] = root + 90.0 * up
    reach = np.zeros(frames) if hands_down is None else hands_down(t)
    for side, s in (("Left", 1.0), ("Right", -1.0)):
        lateral = np.array([s, 0.0, 0.0])
        hip = root + 9.0 * lateral - 5.0 * up
        travel, lift = step(frames, 1.0, 0.0 if s > 0 else 0.5, 0.6, speed, 0.0, 12.0 if speed else 0.0)
        foot = np.stack([np.full(frames, 9.0 * s), lift, travel - (speed * t if in_place else 0.0)], axis=1)
        leg(
            joints,
            tips,
            [f"{side}UpLeg", f"{side}Leg", f"{side}Foot", f"{side}Toe"],
            hip,
            foot,
            forward,
            8.0,
            14.0,
        )
        shoulder = root + 50.0 * up + 18.0 * lateral
        joints[f"{side}Shoulder"] = root + 50.0 * up + 8.0 * lateral
        joints[f"{side}Arm"] = shoulder
        swing = 12.0 * np.sin(2 * np.pi * t + (0.0 if s > 0 else np.pi))[:, None] * z
        hanging = shoulder - 54.0 * up + swing
        ground = np.stack([np.full(frames, 22.0 * s), np.full(frames, 8.0), root[:, 2] + 35.0], axis=1)
        hand = hanging + reach[:, None] * (ground - hanging)
        joints[f"{side}ForeArm"] = (shoulder + hand) / 2.0 + 3.0 * z
        joints[f"{side}Hand"] = hand
        finger = hand - 8.0 * up + reach[:, None] * 6.0 * z  # on the ground: the fingers reach forward
        joints[f"{side}Finger"] = hand - (8.0 - 2.0 * reach)[:, None] * up
        tips[f"{side}Finger"] = finger - (1.0 - reach)[:, None] * 4.0 * up
    return posed(skeleton, joints, tips)


def runs(column: np.ndarray) -> int:
    edges = np.diff(np.concatenate([[0], column.astype(np.int8), [0]]))
    return int((edges == 1).sum())


def test_a_walking_biped_plants_both_feet_on_every_step_and_not_its_swinging_hands() -> None:
    sk = rig(biped_nodes())
    pose = biped_motion(sk, 240)
    fig = figure(sk, pose, FPS)
    assert (fig.up_axis, fig.up_sign) == (1, 1.0)
    assert fig.body_height == pytest.approx(180.0, abs=6.0)  # toe tips to the head's top, animated
    assert foot_effectors(sk, pose, FPS) == ("LeftToe", "RightToe")
    chains = [limb_chain(sk, name) for name in ("LeftToe", "RightToe", "LeftFinger")]
    contacts = detect_contacts(sk, chains, pose, FPS)
    assert runs(contacts[:, 0]) >= 4 and runs(contacts[:, 1]) >= 4  # one contact per step
    assert 0.5 < contacts[:, 0].mean() < 0.7  # the stance share, 0.6
    assert not contacts[:, 2].any()


# -- a rest pose lying along one axis --------------------------------------------------------------


def along_x(nodes: Sequence[Node]) -> list[Node]:
    """The same rig with every offset turned onto +X (same lengths): a rest pose that is a line."""
    return [(name, parent, (float(np.linalg.norm(offset)), 0.0, 0.0)) for name, parent, offset in nodes]


def test_a_rest_pose_lying_along_x_gets_its_feet_from_the_motion() -> None:
    sk = rig(along_x(biped_nodes()))
    pose = biped_motion(sk, 240)
    fig = figure(sk, pose, FPS)
    assert (fig.up_axis, fig.up_sign) == (1, 1.0)
    assert foot_effectors(sk, pose, FPS) == ("LeftToe", "RightToe")
    contacts = detect_contacts(sk, [limb_chain(sk, "LeftToe"), limb_chain(sk, "RightToe")], pose, FPS)
    assert runs(contacts[:, 0]) >= 4 and runs(contacts[:, 1]) >= 4


def test_a_bvh_whose_offsets_all_lie_along_x_stood_up_by_its_rotations_is_planted(tmp_path: Path) -> None:
    """End to end: offsets along +X; the root's 90 degrees about Z turns the body up (+Y), the
    thighs' 180 degrees turn the legs down; a hop between two stands."""
    rot = ("Zrotation", "Xrotation", "Yrotation")

    def limb(side: str, first: float) -> Joint:
        return Joint(
            f"{side}UpLeg",
            (first, 0, 0),
            rot,
            [
                Joint(
                    f"{side}Leg",
                    (44, 0, 0),
                    rot,
                    [
                        Joint(
                            f"{side}Foot",
                            (42, 0, 0),
                            rot,
                            [Joint(f"{side}Toe", (13, 0, 0), rot, [End((6, 0, 0))])],
                        )
                    ],
                )
            ],
        )

    root = Joint(
        "Hips",
        (0, 0, 0),
        ("Xposition", "Yposition", "Zposition") + rot,
        [
            Joint("Spine", (15, 0, 0), rot, [Joint("Neck", (40, 0, 0), rot, [End((30, 0, 0))])]),
            limb("Left", 5),
            limb("Right", 5),
        ],
    )
    frames = 90
    values = np.zeros((frames, 6 + 3 * 10))
    t = np.arange(frames)
    hop = np.clip((t - 30) / 30.0, 0.0, 1.0)
    values[:, 1] = 102.0 + 30.0 * np.sin(np.pi * hop)  # the root's height over the toes' ground
    values[:, 2] = 40.0 * hop
    values[:, 3] = 90.0  # root Zrotation: local +X is world +Y
    for first, splay in ((12, 8.0), (24, -8.0)):  # each thigh's Z (after Hips 6, Spine 3, Neck 3, a leg 12)
        values[:, first] = 180.0
        values[:, first + 1] = splay  # the legs splay a little (X)
    path = tmp_path / "along_x.bvh"
    path.write_text(bvh_text([root], values, frame_time="0.0333333"))
    motion = load_bvh(path)
    assert motion.capture is not None
    contacts = motion.capture.contacts
    assert set(contacts) == {"LeftToe", "RightToe"}
    for spans in contacts.values():
        assert spans[0][0] == 0.0 and spans[-1][1] == frames - 1
        assert not any(a <= 45 <= b for a, b in spans)  # in the air at the top of the hop


# -- a quadruped -----------------------------------------------------------------------------------


def quadruped_nodes() -> list[Node]:
    """A dog-like rig in centimetres: spine along +Z at 60 cm, four legs, a neck and a long tail."""
    nodes: list[Node] = [
        ("Pelvis", None, (0, 60, -30)),
        ("Chest", "Pelvis", (0, 0, 60)),
        ("Neck", "Chest", (0, 15, 15)),
        ("Head", "Neck", (0, 10, 20)),
        ("Nose", "Head", (0, 0, 15)),
        ("Tail1", "Pelvis", (0, 0, -5)),
        ("Tail2", "Tail1", (0, 0, -22)),
        ("Tail3", "Tail2", (0, 0, -22)),
    ]
    for end, hip in (("Front", "Chest"), ("Back", "Pelvis")):
        for side, s in (("Left", 1.0), ("Right", -1.0)):
            p = f"{end}{side}"
            nodes += [
                (f"{p}Hip", hip, (10 * s, -5, 0)),
                (f"{p}Knee", f"{p}Hip", (0, -24, 0)),
                (f"{p}Ankle", f"{p}Knee", (0, -23, 0)),
                (f"{p}Paw", f"{p}Ankle", (0, -5, 5)),
            ]
    return nodes


def quadruped_motion(skeleton: Skeleton, frames: int, speed: float = 90.0) -> Pose:
    t = np.arange(frames) / FPS
    up, z = np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])
    pelvis = np.stack([np.zeros(frames), 60.0 + np.sin(4 * np.pi * t), speed * t - 30.0], axis=1)
    chest = pelvis + 60.0 * z
    joints = {
        "Pelvis": pelvis,
        "Chest": chest,
        "Neck": chest + 15 * up + 15 * z,
        "Head": chest + 25 * up + 35 * z,
        "Nose": chest + 25 * up + 50 * z,
    }
    wag = 10.0 * np.sin(6 * np.pi * t)[:, None] * np.array([1.0, 0.0, 0.0])
    joints |= {
        "Tail1": pelvis - 5 * z,
        "Tail2": pelvis - 27 * z + 5 * up + wag,
        "Tail3": pelvis - 49 * z + 12 * up + wag,
    }
    tips = {"Nose": chest + 25 * up + 52 * z, "Tail3": pelvis - 70 * z + 15 * up + wag}
    phases = {"BackLeft": 0.0, "FrontLeft": 0.25, "BackRight": 0.5, "FrontRight": 0.75}
    for p, phase in phases.items():
        s = 1.0 if "Left" in p else -1.0
        base = chest if p.startswith("Front") else pelvis
        offset = 30.0 if p.startswith("Front") else -30.0
        travel, lift = step(frames, 0.8, phase, 0.7, speed, offset, 8.0)
        foot = np.stack([np.full(frames, 10.0 * s), lift, travel], axis=1)
        leg(
            joints,
            tips,
            [f"{p}Hip", f"{p}Knee", f"{p}Ankle", f"{p}Paw"],
            base + 10 * s * np.array([1.0, 0, 0]) - 5 * up,
            foot,
            z,
            5.0,
            7.0,
        )
    return posed(skeleton, joints, tips)


def test_a_walking_quadruped_plants_its_four_paws_and_not_its_tail_or_nose() -> None:
    sk = rig(quadruped_nodes())
    pose = quadruped_motion(sk, 240)
    fig = figure(sk, pose, FPS)
    assert (fig.up_axis, fig.up_sign) == (1, 1.0)
    paws = ("FrontLeftPaw", "FrontRightPaw", "BackLeftPaw", "BackRightPaw")
    assert set(foot_effectors(sk, pose, FPS)) == set(paws)
    contacts = detect_contacts(sk, [limb_chain(sk, name) for name in paws], pose, FPS)
    for column in contacts.T:
        assert runs(column) >= 4 and 0.6 < column.mean() < 0.8  # stance share 0.7


# -- an eight-legged crab --------------------------------------------------------------------------


def crab_nodes() -> list[Node]:
    """A crab: a body 15 cm up, eight legs around it (hip up and out to a knee, then down to a tip)."""
    nodes: list[Node] = [("Body", None, (0, 15, 0))]
    for i, angle in enumerate(np.radians(22.5 + 45.0 * np.arange(8))):
        out = np.array([np.cos(angle), 0.0, np.sin(angle)])
        nodes += [
            (f"Leg{i}", "Body", tuple(10.0 * out)),
            (f"Knee{i}", f"Leg{i}", tuple(15.0 * out + (0, 15, 0))),
            (f"Tip{i}", f"Knee{i}", tuple(15.0 * out + (0, -30, 0))),
        ]  # type: ignore[misc]
    return nodes


def crab_motion(skeleton: Skeleton, frames: int, speed: float = 30.0) -> Pose:
    t = np.arange(frames) / FPS
    up = np.array([0.0, 1.0, 0.0])
    body = np.stack([speed * t, np.full(frames, 15.0), np.zeros(frames)], axis=1)  # sideways along +X
    joints: dict[str, np.ndarray] = {"Body": body}
    tips: dict[str, np.ndarray] = {}
    for i, angle in enumerate(np.radians(22.5 + 45.0 * np.arange(8))):
        out = np.array([np.cos(angle), 0.0, np.sin(angle)])
        hip = body + 10.0 * out
        rest_tip = 40.0 * out
        travel, lift = step(frames, 0.6, 0.5 * (i % 2), 0.6, speed, rest_tip[0], 5.0)
        tip = np.stack([travel, lift, np.full(frames, rest_tip[2])], axis=1)
        joints[f"Leg{i}"], joints[f"Tip{i}"] = hip, tip
        joints[f"Knee{i}"] = (hip + tip) / 2.0 + 15.0 * up
        tips[f"Tip{i}"] = tip + 0.5 * out
    return posed(skeleton, joints, tips)


def test_an_eight_legged_crab_walking_sideways_plants_all_eight_legs() -> None:
    sk = rig(crab_nodes())
    pose = crab_motion(sk, 240)
    fig = figure(sk, pose, FPS)
    assert (fig.up_axis, fig.up_sign) == (1, 1.0)
    tips = tuple(f"Tip{i}" for i in range(8))
    assert foot_effectors(sk, pose, FPS) == tips
    contacts = detect_contacts(sk, [limb_chain(sk, name) for name in tips], pose, FPS)
    for column in contacts.T:
        assert runs(column) >= 5 and 0.5 < column.mean() < 0.7  # stance share 0.6
    assert not (contacts[:, ::2].all(axis=1) & contacts[:, 1::2].all(axis=1)).all()  # alternating tetrapods


# -- hands -----------------------------------------------------------------------------------------


def test_hands_are_planted_only_while_they_rest_on_the_ground() -> None:
    sk = rig(biped_nodes())

    def hands_down(t: np.ndarray) -> np.ndarray:  # down over 1.0-1.5 s, on the ground to 2.5 s, up by 3.0 s
        return np.clip(np.minimum((t - 1.0) / 0.5, (3.0 - t) / 0.5), 0.0, 1.0)

    pose = biped_motion(sk, 240, speed=0.0, hands_down=hands_down)
    names = foot_effectors(sk, pose, FPS)
    assert set(names) == {"LeftToe", "RightToe", "LeftFinger", "RightFinger"}
    contacts = detect_contacts(
        sk, [limb_chain(sk, name) for name in ("LeftFinger", "RightFinger")], pose, FPS
    )
    frames = np.arange(240) / FPS
    on_ground = (frames > 1.55) & (frames < 2.45)
    away = (frames < 0.95) | (frames > 3.05)
    assert contacts[on_ground].all()
    assert not contacts[away].any()
    assert detect_contacts(sk, [limb_chain(sk, "LeftToe")], pose, FPS).all()  # the feet never lift


def test_fingers_lowest_in_the_rest_pose_are_not_feet_when_the_motion_never_puts_them_down() -> None:
    sk = rig(biped_nodes(legs_sideways=True, long_fingers=True))
    rest = forward_kinematics(sk, np.zeros((1, len(sk), 3)))
    lowest = sk.names[int(np.argmin(rest.far_end[0, :, 1]))]
    assert lowest in ("LeftHand", "LeftFinger")  # the rest pose would take the fingers for feet
    assert foot_effectors(sk) == ("LeftFinger", "RightFinger")  # and so does the rest pose alone
    pose = biped_motion(sk, 240)
    assert foot_effectors(sk, pose, FPS) == ("LeftToe", "RightToe")
    hands = detect_contacts(sk, [limb_chain(sk, "LeftFinger"), limb_chain(sk, "RightFinger")], pose, FPS)
    assert not hands.any()


# -- bad input -------------------------------------------------------------------------------------


def test_a_figure_that_never_rests_on_anything_has_no_contacts() -> None:
    sk = rig(biped_nodes())
    pose = biped_motion(sk, 120)
    lifted = Pose(pose.rotation, pose.joint.copy(), pose.far_end.copy(), pose.size)
    for points in (lifted.joint, lifted.far_end):  # the whole figure flies up and away
        points += (np.arange(120) / FPS * 200.0)[:, None, None] * np.array([0.0, 1.0, 0.5])
    assert foot_effectors(sk, lifted, FPS) == ()
    assert not detect_contacts(sk, [limb_chain(sk, "LeftToe")], lifted, FPS).any()
    assert figure(sk, lifted, FPS).body_height > 0


@pytest.mark.parametrize("frames", [1, 2])
def test_one_and_two_frames_give_sensible_feet(frames: int) -> None:
    sk = rig(biped_nodes())
    pose = biped_motion(sk, frames, speed=0.0)
    names = foot_effectors(sk, pose, FPS)
    assert names == ("LeftToe", "RightToe")
    assert detect_contacts(sk, [limb_chain(sk, name) for name in names], pose, FPS).shape == (frames, 2)


def test_a_rig_without_legs_gets_no_feet() -> None:
    nodes = [n for n in biped_nodes() if "Leg" not in n[0] and "Foot" not in n[0] and "Toe" not in n[0]]
    sk = rig(nodes)
    pose = posed(
        sk,
        {
            name: biped_motion(rig(biped_nodes()), 120).joint[:, rig(biped_nodes()).index(name)]
            for name in sk.names
        },
        {},
    )
    assert foot_effectors(sk, pose, FPS) == ()


# -- the real captures -----------------------------------------------------------------------------

DATA = Path(__file__).resolve().parents[3].parent / "shared" / "data"


@pytest.mark.parametrize(
    ("name", "least_frames"), [("cmu-01_01.bvh", 2000), ("pymo-walk.bvh", 450), ("xia-neutral-walk.bvh", 160)]
)
def test_real_captures_plant_both_feet_and_nothing_else(name: str, least_frames: int) -> None:
    path = DATA / name
    if not path.is_file():
        pytest.skip(f"motion capture not found at {path} (see ../shared/data/README.md)")
    motion = load_bvh(path, "every:60")
    assert motion.capture is not None
    contacts = motion.capture.contacts
    assert set(contacts) == {"LeftToeBase", "RightToeBase"}
    for spans in contacts.values():
        assert sum(b - a + 1 for a, b in spans) >= least_frames  # CMU: 2093 and 2060 of 2751
    assert all(limb_chain(motion.skeleton, foot).upper_name.endswith("UpLeg") for foot in contacts)


def test_a_spine_chain_above_the_arms_is_no_limb_and_the_hands_keep_theirs() -> None:
    sk = rig(biped_nodes(long_spine=True))
    assert limb_chain(sk, "HeadTop").end_name == "Chest"  # two long spine bones: a "chain"

    def hands_down(t: np.ndarray) -> np.ndarray:
        return np.clip(np.minimum((t - 1.0) / 0.5, (3.0 - t) / 0.5), 0.0, 1.0)

    pose = biped_motion(sk, 240, speed=0.0, hands_down=hands_down)
    assert set(foot_effectors(sk, pose, FPS)) == {"LeftToe", "RightToe", "LeftFinger", "RightFinger"}


def test_a_walk_animated_in_place_keeps_y_up() -> None:
    """The planted feet slide back (a treadmill): they are not slow, so no axis has support;
    up falls back to the limbs hanging (legs and arms point down)."""
    sk = rig(biped_nodes())
    fig = figure(sk, biped_motion(sk, 240, in_place=True), FPS)
    assert (fig.up_axis, fig.up_sign) == (1, 1.0)
