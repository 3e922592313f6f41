"""What planting takes from a whole capture (capture_limbs): the chains' part of the tree gives
the bits the whole skeleton gives; start_capture_limbs computes it on a thread, once, and a
sample meanwhile waits for it rather than computing it again."""

from __future__ import annotations

import threading
from pathlib import Path

import numpy as np
import pytest

from engine.capture.euler import rotation_steps
from engine.capture.ik import bend_sides
from engine.demos import load_demo
from engine.formats.bvh import load_bvh
from engine.method import planting
from engine.method.emphasis import emphasize, sample
from engine.model.motion import Motion
from engine.model.planting import BLEND_SPEED_PERCENTILE
from engine.model.skeleton import forward_kinematics


def _whole_skeleton(motion: Motion, chains: list[planting.LimbChain]) -> tuple[np.ndarray, np.ndarray]:
    """The statistics over the whole skeleton (the computation the chains' part replaces)."""
    capture, sk = motion.capture, motion.skeleton
    assert capture is not None
    f = capture.frames.size
    angles, translation = np.zeros((f, len(sk), 3)), np.zeros((f, len(sk), 3))
    for series, out in ((capture.rotations, angles), (capture.translations, translation)):
        for (name, axis), values in series.items():
            out[:, sk.index(name), "xyz".index(axis)] = values
    start = min(capture.calibration_frames, max(f - 2, 0))
    angles, translation = angles[start:], translation[start:]
    sides = bend_sides(chains, forward_kinematics(sk, angles, translation))
    speed = np.zeros(len(chains))
    for k, c in enumerate(chains):
        objects = [c.upper, c.lower, c.end]
        steps = rotation_steps(angles[:, objects], [sk.objects[i].rotation_order for i in objects])
        speed[k] = float(np.percentile(steps, BLEND_SPEED_PERCENTILE)) * motion.fps
    return sides, speed


def _chains(motion: Motion) -> list[planting.LimbChain]:
    return [chain for chain, _ in planting._planted_chains(motion, planting.PlantMemo())[2]]


@pytest.fixture
def capture(cmu_bvh: Path) -> Motion:
    return load_bvh(cmu_bvh, "every:8")


def test_the_chains_part_of_the_tree_gives_the_whole_skeleton_s_bits(capture: Motion) -> None:
    chains = _chains(capture)
    assert chains
    limbs = planting.capture_limbs(capture, chains)
    assert limbs is not None
    sides, speed = _whole_skeleton(capture, chains)
    assert limbs.sides.tobytes() == sides.tobytes()
    assert limbs.speed.tobytes() == speed.tobytes()


def _counting(monkeypatch: pytest.MonkeyPatch, started: threading.Event | None = None,
              release: threading.Event | None = None) -> list[int]:
    calls: list[int] = []
    original = planting._capture_limbs_afresh

    def counted(*args: object) -> planting.CaptureLimbs:
        calls.append(1)
        if started is not None and release is not None:
            started.set()
            release.wait(30.0)
        return original(*args)  # type: ignore[arg-type]

    monkeypatch.setattr(planting, "_capture_limbs_afresh", counted)
    return calls


def test_the_thread_s_statistics_are_those_a_sample_uses(capture: Motion,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    expected = sample(emphasize(capture), np.arange(100.0, 400.0, 7.0))
    opened = capture.with_settings(capture.settings.updated(a_rate=capture.settings.a_rate))
    calls = _counting(monkeypatch)
    thread = planting.start_capture_limbs(opened)
    assert thread is not None
    got = sample(emphasize(opened), np.arange(100.0, 400.0, 7.0))  # waits for the thread or uses its result
    thread.join()
    for name in ("original", "emphasised", "size", "translation"):
        assert getattr(got, name).tobytes() == getattr(expected, name).tobytes()
    assert len(calls) == 1  # the thread's: the sample took them over
    assert not planting._HANDOFF  # handed over: planting keeps nothing itself


def test_a_caller_asking_while_the_thread_computes_waits_for_it(capture: Motion,
                                                                monkeypatch: pytest.MonkeyPatch) -> None:
    fresh = capture.with_settings(capture.settings.updated(a_rate=0.9))
    chains = _chains(fresh)
    started, release = threading.Event(), threading.Event()
    calls = _counting(monkeypatch, started, release)
    thread = planting.start_capture_limbs(fresh)
    assert thread is not None
    assert started.wait(30.0)
    results: list[object] = []
    asking = threading.Thread(target=lambda: results.append(planting.capture_limbs(fresh, chains)))
    asking.start()
    release.set()
    asking.join()
    thread.join()
    assert len(calls) == 1
    assert results and results[0] is not None
    memo = planting.PlantMemo()
    assert planting.capture_limbs(fresh, chains, memo) is planting.capture_limbs(fresh, chains, memo)
    assert len(calls) == 2  # nothing handed over any more: a new memo computes afresh, once


def test_nothing_to_start_without_a_capture() -> None:
    assert planting.start_capture_limbs(load_demo("jump")) is None
