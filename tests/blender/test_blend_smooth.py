"""Butterworth smooth and Ease (Blender) against Blender's own operators (``bpy``, in
``.venv-blender``): ``graph.butterworth_smooth`` (blend 1, the Blend entry at 100 %) and
``graph.ease`` run in a Graph Editor on an object's F-curve with a run of keys selected, compared
with :func:`engine.edits.butterworth_blend.butterworth_target` and the ``ease_blender`` Blend
entry on the same keys (Blender keeps float32 values: 2e-6 of the curve's scale, 12; seen: 1.9e-6 at most)."""

from __future__ import annotations

from typing import Any

import pytest

bpy = pytest.importorskip("bpy", reason="bpy (Blender as a module) is in .venv-blender: make test runs these")

import numpy as np  # noqa: E402

from engine.edits.blend_tools import blend_keys  # noqa: E402
from engine.edits.butterworth_blend import butterworth_target  # noqa: E402
from engine.model.curves import LINEAR, Channel  # noqa: E402
from engine.model.motion import Motion  # noqa: E402
from engine.model.skeleton import Segment, Skeleton, SkeletonObject  # noqa: E402

FPS = 24
W = ("waist", "x")


def _keys(seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    t = np.arange(0, 41, dtype=np.float64)
    v = 10.0 * np.sin(t / 6.0) + rng.uniform(-2.0, 2.0, t.size)
    return t, v.astype(np.float32).astype(np.float64)


def _blender(times: np.ndarray, values: np.ndarray, selected: Any, operator: str,
             **kwargs: Any) -> np.ndarray:
    """The values after Blender's ``graph.<operator>`` on these linear keys, ``selected`` picked."""
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = FPS, 1.0
    for other in list(scene.objects):
        other.select_set(False)
    obj = bpy.data.objects.new("keys", None)
    scene.collection.objects.link(obj)
    for frame, value in zip(times, values, strict=True):
        obj.rotation_euler[0] = float(value)
        obj.keyframe_insert("rotation_euler", index=0, frame=float(frame))
    fc = obj.animation_data.action.fcurves[0] if hasattr(obj.animation_data.action, "fcurves") else next(
        c for c in _fcurves(obj) if c.array_index == 0)
    for i, kp in enumerate(fc.keyframe_points):
        kp.interpolation = "LINEAR"
        kp.select_control_point = kp.select_left_handle = kp.select_right_handle = i in selected
    fc.update()
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    window = bpy.context.window_manager.windows[0]
    area = window.screen.areas[0]
    area.type = "GRAPH_EDITOR"
    region = next(r for r in area.regions if r.type == "WINDOW")
    with bpy.context.temp_override(window=window, area=area, region=region):
        assert getattr(bpy.ops.graph, operator)(**kwargs) == {"FINISHED"}
    out = np.array([kp.co[1] for kp in fc.keyframe_points])
    bpy.data.objects.remove(obj)
    return out


def _fcurves(obj: Any) -> Any:
    action = obj.animation_data.action
    slot = obj.animation_data.action_slot
    return action.layers[0].strips[0].channelbag(slot).fcurves


def _ours(times: np.ndarray, values: np.ndarray) -> Motion:
    skeleton = Skeleton.build([SkeletonObject("waist", None, (0, 0, 0), Segment(1.0))])
    channel = Channel.make(times, values, np.full(times.size, LINEAR))
    return Motion(skeleton, {W: channel}, fps=FPS)


@pytest.mark.parametrize(("cutoff", "order", "blend_in_out"), [(3.0, 4, 1), (5.0, 2, 0), (2.0, 3, 3)])
def test_butterworth_as_blender(cutoff: float, order: int, blend_in_out: int) -> None:
    times, values = _keys(1)
    selected = range(8, 31)
    blender = _blender(times, values, selected, "butterworth_smooth", cutoff_frequency=cutoff,
                       filter_order=order, samples_per_frame=1, blend=1.0, blend_in_out=blend_in_out)
    ours = butterworth_target(_ours(times, values), {(W, i) for i in selected}, cutoff=cutoff, order=order,
                              blend_in_out=blend_in_out).rotations[W].values
    np.testing.assert_allclose(ours, blender, rtol=0, atol=2e-6 * 12.0)
    assert not np.allclose(blender[9:30], values[9:30], atol=0.1)  # it did smooth


@pytest.mark.parametrize(("factor", "sharpness", "selected"), [
    (0.0, 2.0, list(range(5, 13)) + list(range(20, 34))),  # two runs
    (0.7, 2.0, list(range(5, 13)) + list(range(20, 34))),
    (-0.4, 5.0, list(range(0, 6)) + list(range(36, 41))),  # runs at the channel's ends
])
def test_ease_as_blender(factor: float, sharpness: float, selected: list[int]) -> None:
    times, values = _keys(2)
    blender = _blender(times, values, _Picked(selected), "ease", factor=factor, sharpness=sharpness)
    motion = _ours(times, values)
    ours = blend_keys(motion, {(W, i) for i in selected}, "ease_blender", factor,
                      sharpness=sharpness).motion.rotations[W].values
    np.testing.assert_allclose(ours, blender, rtol=0, atol=2e-6 * 12.0)


class _Picked:
    """A selection of key indices that ``in`` tests (as a range does)."""

    def __init__(self, indices: list[int]) -> None:
        self.indices = set(indices)

    def __contains__(self, i: object) -> bool:
        return i in self.indices
