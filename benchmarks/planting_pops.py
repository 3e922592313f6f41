"""Planting that never pops (issue 19), measured on BVH captures.

``python -m benchmarks.planting_pops FILE.bvh ...`` prints, per file, the figures of
:func:`benchmarks.quality_capture.measure` (p95 rotation change, p99.9 angular speed
ratio of the whole body, foot slide added) and, for the planted limbs specifically
(each contact limb's hip, knee and ankle, sampled at every capture frame), the largest
p99.9 angular speed ratio emphasised / capture, and the largest angle between a
planted ankle's local rotation and the capture's inside the contacts (bound 30 deg).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

from benchmarks.quality_capture import measure
from engine.capture.contacts import limb_chain
from engine.capture.euler import rotation_angles_between, rotation_steps
from engine.formats.bvh import motion_from_bvh, read_bvh
from engine.method.emphasis import emphasize, sample


@dataclass(frozen=True)
class PlantedFigures:
    """The planted limbs' figures of one capture (see the module notes)."""

    speed_ratio: float
    ankle_deviation: float


def planted_figures(path: str) -> PlantedFigures:
    """The planted limbs' speed ratio and largest ankle deviation in contacts for ``path``."""
    motion = motion_from_bvh(read_bvh(path))
    capture = motion.capture
    if capture is None or not capture.contacts:
        return PlantedFigures(1.0, 0.0)
    frames = capture.frames.astype(np.float64)
    s = sample(emphasize(motion), frames)
    ratio, deviation = 0.0, 0.0
    for effector, spans in capture.contacts.items():
        chain = limb_chain(motion.skeleton, effector)
        objects = [chain.upper, chain.lower, chain.end]
        orders = [motion.skeleton.objects[i].rotation_order for i in objects]
        source = np.percentile(rotation_steps(s.original[:, objects], orders), 99.9)
        ratio = max(ratio, float(np.percentile(rotation_steps(s.emphasised[:, objects], orders), 99.9)
                                 / max(source, 1e-12)))
        inside = np.zeros(frames.size, dtype=bool)
        for a, b in spans:
            inside[int(a): int(b) + 1] = True
        angle = rotation_angles_between(s.emphasised[:, [chain.end]], s.original[:, [chain.end]], orders[2:])
        deviation = max(deviation, float(angle[inside].max()) if inside.any() else 0.0)
    return PlantedFigures(ratio, deviation)


def main(argv: list[str]) -> int:
    for path in argv:
        q = measure(read_bvh(path))
        p = planted_figures(path)
        print(f"{path}: p95 {q.shown_p95:.1f} deg, speed ratio {q.speed_ratio:.2f}, slide {q.slide:.2g} "
              f"body heights/s; planted limbs: speed ratio {p.speed_ratio:.2f}, "
              f"ankle deviation in contacts {p.ankle_deviation:.1f} deg", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
