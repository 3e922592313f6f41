"""Planting that never pops, on real captures (issue 19): the knee keeps its side through
pymo-walk's contacts, blends grow with the emphasis, and the planted joints move no
faster than the capture's own (CMU, Xia); figures in docs/method.md section 7."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from engine.capture.contacts import limb_chain
from engine.capture.euler import rotation_steps
from engine.formats.bvh import load_bvh
from engine.method import planting
from engine.method.emphasis import emphasize, sample
from engine.method.sampling import unplanted
from engine.model.planting import MIN_BLEND_FRAMES
from tests.conftest import PROJECT_ROOT

DATA = PROJECT_ROOT.parent / "shared" / "data"


def _capture(name: str) -> Path:
    path = DATA / name
    if not path.is_file():
        pytest.skip(f"motion capture not found at {path} (see ../shared/data/README.md)")
    return path


def _planted_speed_ratio(path: Path) -> float:
    """p99.9 per-frame angular speed of the planted chains' joints, emphasised / capture."""
    motion = load_bvh(path)
    assert motion.capture is not None
    frames = motion.capture.frames.astype(np.float64)
    s = sample(emphasize(motion), frames)
    ratios = []
    for effector in motion.capture.contacts:
        chain = limb_chain(motion.skeleton, effector)
        objects = [chain.upper, chain.lower, chain.end]
        orders = [motion.skeleton.objects[i].rotation_order for i in objects]
        ratios.append(np.percentile(rotation_steps(s.emphasised[:, objects], orders), 99.9)
                      / np.percentile(rotation_steps(s.original[:, objects], orders), 99.9))
    return float(max(ratios))


def test_pymo_walks_right_knee_keeps_its_side_at_frame_686() -> None:
    motion = load_bvh(_capture("pymo-walk.bvh"))
    knee = motion.skeleton.index("RightLeg")
    frames = np.arange(670.0, 700.0)
    bend = sample(emphasize(motion), frames).emphasised[:, knee, 0]
    assert np.all(bend > 0.0), bend  # the capture's side (it was -24.8 then +25.0)
    assert np.abs(np.diff(bend)).max() < 2.0


@pytest.mark.parametrize("name", ["cmu-01_01.bvh", "xia-neutral-walk.bvh"])
def test_planted_joints_move_no_faster_than_the_budget(name: str) -> None:
    assert _planted_speed_ratio(_capture(name)) <= 1.3


def test_blends_grow_with_the_emphasis() -> None:
    motion = load_bvh(_capture("pymo-walk.bvh"))
    frames = motion.capture.frames.astype(np.float64) if motion.capture is not None else None
    assert frames is not None
    lengths = []
    for rate in (0.2, 0.9):
        result = emphasize(motion.with_settings(motion.settings.updated(a_rate=rate, t_rate=rate)))
        blends = planting.plant_blends(result.motion, lambda q, r=result: unplanted(r, q), frames)
        assert blends is not None
        every = np.concatenate([b.reshape(-1) for b in blends])
        assert every.min() >= MIN_BLEND_FRAMES
        lengths.append(float(np.mean(every)))
    assert lengths[1] > lengths[0] + 12.0  # longer by over 0.1 s on average
