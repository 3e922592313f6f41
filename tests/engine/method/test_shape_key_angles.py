"""The shape work's angles at an object's key times: a channel keyed at every one of them
is read from its keys, the others evaluated, and the angles equal the packed evaluation of
every channel bit for bit (zero signs too), with either interpolant and any key modes."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from engine.method import shape_emphasis
from engine.model.curves import BEZIER, CONSTANT, INHERIT, LINEAR, Channel, PackedCurves
from engine.model.motion import Motion
from engine.model.skeleton import AXES, Segment, Skeleton, SkeletonObject


def _evaluated(motion: Motion, obj: str, times: np.ndarray) -> np.ndarray:
    """Every channel evaluated at ``times`` (the former computation)."""
    channels = [motion.rotations.get((obj, axis)) for axis in AXES]
    present = [c for c in channels if c is not None]
    values = PackedCurves.from_channels(present).evaluate(times, motion.interpolant)
    theta = np.zeros((times.size, 3))
    row = 0
    for a, channel in enumerate(channels):
        if channel is not None:
            theta[:, a] = values[row]
            row += 1
    return theta


def _motion(seed: int, interpolant: str) -> Motion:
    rng = np.random.default_rng(seed)
    sk = Skeleton.build([SkeletonObject("hips", None, (0.0, 1.0, 0.0), Segment(0.5)),
                         SkeletonObject("arm", "hips", (0.2, 0.3, 0.0),
                                        Segment(0.5, bone_axis=(1.0, 0.0, 0.0)))])
    shared = np.unique(rng.choice(np.arange(0.0, 60.0), size=int(rng.integers(2, 20)), replace=False))
    rotations = {}
    for name in sk.names:
        for axis in AXES:
            if name == "arm" and axis == "y" and rng.random() < 0.5:
                continue  # an axis without keys reads 0
            own = rng.random() < 0.3
            times = (np.unique(rng.choice(np.arange(0.0, 60.0), size=int(rng.integers(2, 20)), replace=False))
                     if own else shared)
            values = rng.choice([-30.0, -0.0, 0.0, 12.0, 1e-3, 170.0, 1e120], size=times.size)
            values = values + np.where(rng.random(times.size) < 0.5, rng.normal(size=times.size), 0.0)
            modes = None
            if rng.random() < 0.3:
                modes = rng.choice([INHERIT, LINEAR, CONSTANT, BEZIER], size=times.size).astype(np.int8)
            rotations[(name, axis)] = Channel.make(times, values, modes)
    return Motion(sk, rotations, interpolant=interpolant)  # type: ignore[arg-type]


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from(["pchip", "linear"]))
def test_key_angles_equal_the_evaluation_bit_for_bit(seed: int, interpolant: str) -> None:
    motion = _motion(seed, interpolant)
    for obj in ("hips", "arm"):
        times = shape_emphasis._key_times(motion, obj)
        assert times is not None
        got = shape_emphasis._key_angles(motion, obj, times)
        assert got.tobytes() == _evaluated(motion, obj, times).tobytes()


def test_a_channel_keyed_together_is_read_from_its_keys(monkeypatch: pytest.MonkeyPatch) -> None:
    """Keyed together (a capture's channels): nothing is evaluated; a zero key value is."""
    sk = Skeleton.build([SkeletonObject("hips", None, (0.0, 1.0, 0.0), Segment(0.5)),
                         SkeletonObject("arm", "hips", (0.2, 0.3, 0.0), Segment(0.5))])
    times = np.array([0.0, 5.0, 9.0, 20.0])
    motion = Motion(sk, {("arm", a): Channel.make(times, [1.0 + i, 2.0, -3.0, 4.5])
                         for i, a in enumerate(AXES)})
    calls: list[int] = []
    real = PackedCurves.evaluate

    def counted(self: PackedCurves, *args: object, **kwargs: object) -> np.ndarray:
        calls.append(self.count)
        return real(self, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(PackedCurves, "evaluate", counted)
    got = shape_emphasis._key_angles(motion, "arm", times)
    assert calls == []
    assert got.tobytes() == np.stack([motion.rotations[("arm", a)].values for a in AXES], axis=1).tobytes()
    zero = motion.with_channel("arm", "y", Channel.make(times, [0.0, 2.0, -3.0, 4.5]))
    shape_emphasis._key_angles(zero, "arm", times)
    assert calls == [1]  # the channel with a zero key value is evaluated (its zero's sign)
