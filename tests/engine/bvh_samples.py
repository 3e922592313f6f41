"""Build BVH text for tests, and an independent forward-kinematics reference (scipy Rotation).

A hierarchy is nested tuples::

    Joint(name, offset, channels, children)      # the first is the ROOT
    End(offset, name=None)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation


@dataclass
class End:
    offset: tuple[float, float, float]
    name: str | None = None


@dataclass
class Joint:
    name: str
    offset: tuple[float, float, float]
    channels: tuple[str, ...]
    children: list[Joint | End] = field(default_factory=list)


def walk(roots: Sequence[Joint]) -> list[tuple[Joint, Joint | None]]:
    """Every joint with its parent, in file order."""
    out: list[tuple[Joint, Joint | None]] = []

    def visit(j: Joint, parent: Joint | None) -> None:
        out.append((j, parent))
        for c in j.children:
            if isinstance(c, Joint):
                visit(c, j)

    for r in roots:
        visit(r, None)
    return out


def channel_count(roots: Sequence[Joint]) -> int:
    return sum(len(j.channels) for j, _ in walk(roots))


def bvh_text(roots: Sequence[Joint], values: np.ndarray, frame_time: str = "0.0333333",
             newline: str = "\n", indent: str = "\t", number: str = "{:.6f}", trailing: str = "",
             end_site_word: str = "End Site") -> str:
    lines = ["HIERARCHY"]

    def fmt(v: float) -> str:
        return number.format(v)

    def emit(node: Joint | End, depth: int, root: bool) -> None:
        pad = indent * depth
        if isinstance(node, End):
            lines.append(pad + end_site_word + (f" {node.name}" if node.name else "") + trailing)
            lines.append(pad + "{")
            lines.append(pad + indent + "OFFSET " + " ".join(fmt(v) for v in node.offset) + trailing)
            lines.append(pad + "}")
            return
        lines.append(pad + ("ROOT " if root else "JOINT ") + node.name + trailing)
        lines.append(pad + "{" + trailing)
        lines.append(pad + indent + "OFFSET " + " ".join(fmt(v) for v in node.offset) + trailing)
        lines.append(pad + indent + f"CHANNELS {len(node.channels)} " + " ".join(node.channels) + trailing)
        for c in node.children:
            emit(c, depth + 1, False)
        lines.append(pad + "}")

    for r in roots:
        emit(r, 0, True)
    lines += ["MOTION", f"Frames: {values.shape[0]}", f"Frame Time: {frame_time}"]
    for row in values:
        lines.append(" ".join(fmt(v) for v in row) + trailing)
    return newline.join(lines) + newline


def reference_positions(roots: Sequence[Joint], values: np.ndarray) -> dict[str, np.ndarray]:
    """World joint positions ``(F, 3)`` per joint name, straight from the BVH definition.

    Rotation channels compose in listed order as intrinsic rotations (scipy's
    upper-case sequences); position channels give the joint's local position
    (replacing the offset on the axes they list).
    """
    out: dict[str, np.ndarray] = {}
    world: dict[str, tuple[Rotation, np.ndarray]] = {}
    col = 0
    f = values.shape[0]
    for j, parent in walk(roots):
        pos = np.tile(np.asarray(j.offset, dtype=float), (f, 1))
        order = ""
        angles = []
        for ch in j.channels:
            v = values[:, col]
            col += 1
            if ch.lower().endswith("position"):
                pos[:, "xyz".index(ch[0].lower())] = v
            else:
                order += ch[0].upper()
                angles.append(v)
        local = (Rotation.from_euler(order, np.array(angles).T, degrees=True) if order
                 else Rotation.identity(f))
        if parent is None:
            world[j.name] = (local, pos)
        else:
            prot, ppos = world[parent.name]
            world[j.name] = (prot * local, ppos + prot.apply(pos))
        out[j.name] = world[j.name][1]
    return out


def random_values(roots: Sequence[Joint], frames: int, seed: int = 0, spread: float = 170.0) -> np.ndarray:
    """Random channel values: angles in (-spread, spread), positions near the offsets."""
    rng = np.random.default_rng(seed)
    cols = []
    for j, _ in walk(roots):
        for ch in j.channels:
            if ch.lower().endswith("position"):
                base = j.offset["xyz".index(ch[0].lower())]
                cols.append(base + rng.normal(0.0, 2.0, frames))
            else:
                cols.append(rng.uniform(-spread, spread, frames))
    # Rounded to what the text holds, so references and files agree exactly.
    return np.round(np.column_stack(cols), 6) if cols else np.zeros((frames, 0))


ZXY = ("Zrotation", "Xrotation", "Yrotation")
ROOT6 = ("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")


def small_figure(rot: tuple[str, ...] = ZXY, root: tuple[str, ...] = ROOT6) -> list[Joint]:
    """A hip with a two-joint leg and a spine, End Sites on the leaves."""
    return [Joint("Hips", (0.0, 10.0, 0.0), root, [
        Joint("LeftUpLeg", (1.0, -1.0, 0.0), rot, [
            Joint("LeftLeg", (0.0, -4.0, 0.5), rot, [End((0.0, -4.0, 0.0))]),
        ]),
        Joint("Spine", (0.0, 1.0, 0.0), rot, [End((0.0, 3.0, 0.0), "Head_End")]),
    ])]
