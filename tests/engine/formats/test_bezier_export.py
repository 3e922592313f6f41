"""Export samples Bézier curves (BVH and glTF go through ``sample``, which evaluates the
channels with their handles): the values written are the Bézier curve's."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pygltflib
from scipy.spatial.transform import Rotation

from engine.formats.bvh import baked_bvh_text
from engine.formats.gltf import write_glb
from engine.method.emphasis import EmphasisResult, emphasize
from engine.model.bezier import FREE, handle_rows
from engine.model.curves import BEZIER, Channel
from engine.model.motion import Motion
from engine.model.settings import EmphasisSettings
from engine.model.skeleton import Segment, Skeleton, SkeletonObject
from tests.engine.formats.test_gltf import accessor_data

TIMES = [0.0, 10.0, 20.0]
VALUES = [0.0, 30.0, 10.0]
FRAMES = np.arange(0.0, 21.0)


def _channel() -> Channel:
    rows = handle_rows([(-2, 0), (6, 40), (17, 10)], [(4, -10), (14, 20), (22, 10)], [FREE] * 3, [FREE] * 3,
                       TIMES, VALUES)
    return Channel.make(TIMES, VALUES, [BEZIER] * 3, rows)


def _result(a_rate: float = 0.0) -> EmphasisResult:
    sk = Skeleton.build([SkeletonObject("arm", None, (0.0, 0.0, 0.0), Segment(0.5)),
                         SkeletonObject("hand", "arm", (0.0, 0.5, 0.0), Segment(0.2))])
    return emphasize(Motion(sk, {("hand", "x"): _channel()},
                            settings=EmphasisSettings(t_rate=0.5 if a_rate else 0.0, a_rate=a_rate)))


def test_baked_bvh_holds_the_bezier_curve() -> None:
    text = baked_bvh_text(_result(), FRAMES)
    rows = text.split("Frame Time:")[1].strip().splitlines()[1:]
    hand_x = np.array([float(r.split()[3]) for r in rows])
    np.testing.assert_allclose(hand_x, _channel().evaluate(FRAMES), rtol=0, atol=1e-6)  # printed to 6 places
    # Not the PCHIP curve through the same keys.
    assert np.abs(hand_x - Channel.make(TIMES, VALUES).evaluate(FRAMES)).max() > 1.0


def test_gltf_rotations_hold_the_emphasised_bezier_curve(tmp_path: Path) -> None:
    result = _result(a_rate=0.6)
    path = tmp_path / "out.glb"
    write_glb(result, FRAMES, path)
    gltf = pygltflib.GLTF2().load(str(path))
    assert gltf is not None
    blob = gltf.binary_blob()
    emphasised = next(a for a in gltf.animations if a.name == "emphasised")
    channel = next(c for c in emphasised.channels
                   if c.target.path == "rotation" and gltf.nodes[c.target.node].name == "hand")
    quaternions = accessor_data(gltf, blob, emphasised.samplers[channel.sampler].output).astype(float)
    angles = Rotation.from_quat(quaternions).as_euler("xyz", degrees=True)[:, 0]
    want = result.channel("hand", "x").emphasised.evaluate(FRAMES)
    np.testing.assert_allclose(angles, want, rtol=0, atol=1e-3)  # float32 quaternions
