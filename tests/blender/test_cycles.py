"""Pre and post infinity through the Blender add-on and cycle-aware Bézier end handles, against
Blender's own F-curves (``bpy``, in ``.venv-blender``).

- The add-on writes an engine channel's keys with its infinity (``write_extrapolation``: the
  F-curve's extrapolation, a Cycles modifier for a repeating side), Blender evaluates the
  F-curve beyond the keys (``fcurve.evaluate``) and the engine's channel agrees (1e-6 of the
  magnitudes, float32 keys); reading the F-curve back (``_keys``) gives the same modes.
- With a Cycles modifier repeating both sides, Blender computes the automatic handles of the
  first and last key across the seam (``BKE_fcurve_handles_recalc``); the engine's
  ``Channel.handle_points`` match them (1e-6), random keys included.
- What the engine cannot represent (a restricted range or count, Repeat Mirrored, a Noise
  modifier) gives a note, never silence.
"""

from __future__ import annotations

from typing import Any

import pytest

bpy = pytest.importorskip("bpy", reason="bpy (Blender as a module) is in .venv-blender: make test runs these")

import numpy as np  # noqa: E402

import app.blender.emphasis_studio as addon  # noqa: E402
from engine.model.curves import BEZIER, LINEAR, Channel  # noqa: E402
from tests.blender.test_bezier import _fcurve, blender_curve  # noqa: E402

TIMES = np.array([0.0, 6.0, 14.0, 20.0])
VALUES = np.array([10.0, 48.0, -30.0, 25.0])  # degrees; the ends differ (offset cycles show it)
MODES = [("constant", "constant"), ("linear", "linear"), ("cycle", "cycle"), ("cycle_offset", "cycle_offset"),
         ("cycle", "cycle_offset"), ("cycle_offset", "constant"), ("linear", "cycle"), ("constant", "cycle")]
QUERIES = np.concatenate([np.linspace(-45.0, -0.25, 60), np.linspace(0.5, 19.5, 20),
                          np.linspace(20.25, 65.0, 60), np.array([-40.0, -20.0, 40.0, 60.0])])


def _written(channel: Channel) -> Any:
    fc = _fcurve()
    notes: list[str] = []
    addon._set_control_keys(fc, channel, notes)
    assert notes == []
    return fc


@pytest.mark.parametrize("kind", [BEZIER, LINEAR])
@pytest.mark.parametrize("modes", MODES)
def test_the_addon_writes_and_reads_back_each_infinity(kind: int, modes: tuple[str, str]) -> None:
    channel = Channel.make(TIMES, VALUES, np.full(TIMES.size, kind), extrapolation=modes)
    fc = _written(channel)
    cycles = [m for m in fc.modifiers if m.type == "CYCLES"]
    assert len(cycles) == (1 if "cycle" in modes[0] or "cycle" in modes[1] else 0)
    blender = np.degrees([fc.evaluate(float(q)) for q in QUERIES])
    scale = max(1.0, float(np.abs(VALUES).max()) * 4.0, float(np.abs(QUERIES).max()))
    np.testing.assert_allclose(channel.evaluate(QUERIES), blender, rtol=0, atol=1e-6 * scale * 4)
    notes: list[str] = []
    back = addon.core._channel(addon._keys(fc, notes), 180.0 / np.pi)
    assert notes == []
    assert back.extrapolation == channel.extrapolation
    np.testing.assert_allclose(back.evaluate(QUERIES), channel.evaluate(QUERIES), rtol=0,
                               atol=1e-6 * scale * 4)


def test_mixed_linear_and_constant_is_said() -> None:
    channel = Channel.make(TIMES, VALUES, np.full(TIMES.size, BEZIER), extrapolation=("linear", "constant"))
    notes: list[str] = []
    addon._set_control_keys(_fcurve(), channel, notes)
    assert len(notes) == 1 and "one extrapolation per F-curve" in notes[0]


def test_what_the_engine_cannot_represent_gives_a_note() -> None:
    channel = Channel.make(TIMES, VALUES, np.full(TIMES.size, BEZIER), extrapolation=("cycle", "cycle"))
    fc = _written(channel)
    cycles = fc.modifiers[0]
    cycles.use_restricted_range = True
    cycles.cycles_after = 2
    cycles.mode_before = "MIRROR"
    fc.modifiers.new("NOISE")
    notes: list[str] = []
    keys = addon._keys(fc, notes)
    assert keys.extrapolation == (0, 2)  # mirrored: the F-curve's own (constant); after: repeat
    said = " | ".join(notes)
    for words in ("restricted frame range", "count (0 before, 2 after)", "Repeat Mirrored", "Noise modifier"):
        assert words in said, said
    assert all(n.startswith("location[0]: ") for n in notes)
    muted = _written(channel)
    muted.modifiers[0].mute = True
    notes = []
    assert addon._keys(muted, notes).extrapolation == (0, 0) and "muted" in notes[0]


def _cyclic_curve(times: Any, values: Any, types: Any, before: str, after: str) -> Any:
    points = np.column_stack([times, values])
    fc = blender_curve(times, values, np.full(len(times), BEZIER), types, points, points)
    modifier = fc.modifiers.new("CYCLES")
    modifier.mode_before, modifier.mode_after = before, after
    fc.update()
    return fc


_OURS = {"REPEAT": "cycle", "REPEAT_OFFSET": "cycle_offset"}


@pytest.mark.parametrize(("before", "after"), [("REPEAT", "REPEAT"), ("REPEAT_OFFSET", "REPEAT_OFFSET"),
                                               ("REPEAT", "REPEAT_OFFSET")])
@pytest.mark.parametrize("seed", range(6))
def test_cyclic_end_handles_as_blender(before: str, after: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 8))
    times = np.asarray(np.cumsum(rng.uniform(1.0, 8.0, n)), dtype=np.float32).astype(np.float64)
    values = np.asarray(rng.uniform(-20.0, 20.0, n), dtype=np.float32).astype(np.float64)
    if seed % 3 == 1:
        values[-1] = values[0]  # a closed cycle
    types = rng.integers(0, 2, (n, 2))  # auto-clamped or auto: the end keys are automatic
    fc = _cyclic_curve(times, values, types, before, after)
    rows = np.zeros((n, 6))
    rows[:, 4:] = types
    channel = Channel.make(times, values, np.full(n, BEZIER), rows, (_OURS[before], _OURS[after]))
    blender = np.array([[*kp.handle_left, *kp.handle_right] for kp in fc.keyframe_points])
    scale = max(1.0, float(np.abs(values).max()), float(times.max()))
    np.testing.assert_allclose(channel.handle_points(), blender, rtol=0, atol=1e-6 * scale * 4)
    # Cycle-Aware Keying (a tool setting) changes where keys are inserted, not the handles.
    tools = bpy.context.scene.tool_settings
    tools.use_keyframe_cycle_aware = not tools.use_keyframe_cycle_aware
    fc.update()
    again = np.array([[*kp.handle_left, *kp.handle_right] for kp in fc.keyframe_points])
    tools.use_keyframe_cycle_aware = not tools.use_keyframe_cycle_aware
    np.testing.assert_array_equal(again, blender)
    period = times[-1] - times[0]
    q = np.linspace(times[0] - 2.5 * period, times[-1] + 2.5 * period, 301)
    # Off the period boundaries: there a cycle whose ends differ jumps, and float32 rounding
    # of the time decides the side (whole-frame boundaries: the test above).
    phase = (q - times[0]) / period
    q = q[np.abs(phase - np.round(phase)) > 1e-4]
    expected = np.array([fc.evaluate(float(x)) for x in q])
    width = 1.0 + float(np.abs(np.diff(values)).max()) * 6.0
    np.testing.assert_allclose(channel.evaluate(q), expected, rtol=0, atol=1e-6 * max(scale, width) * 8)


def test_an_extreme_at_the_seam_flattens_both_ends() -> None:
    # The first key is a minimum across the seam: its auto-clamped handles go flat, and
    # Blender then flattens the last key too (a symmetric seam).
    times = np.array([0.0, 5.0, 12.0, 20.0])
    values = np.array([-10.0, 4.0, 9.0, 2.0])
    types = np.zeros((4, 2), dtype=int)
    fc = _cyclic_curve(times, values, types, "REPEAT", "REPEAT")
    channel = Channel.make(times, values, np.full(4, BEZIER), extrapolation=("cycle", "cycle"))
    points = channel.handle_points()
    assert points[0, 1] == points[0, 3] == -10.0 and points[-1, 1] == points[-1, 3] == 2.0
    blender = np.array([[*kp.handle_left, *kp.handle_right] for kp in fc.keyframe_points])
    np.testing.assert_allclose(points, blender, rtol=0, atol=1e-5)
    # Without the Cycles modifier on one side the ends follow the F-curve's extrapolation.
    one = Channel.make(times, values, np.full(4, BEZIER), extrapolation=("cycle", "constant"))
    fc.modifiers[0].mode_after = "NONE"
    fc.update()
    blender = np.array([[*kp.handle_left, *kp.handle_right] for kp in fc.keyframe_points])
    np.testing.assert_allclose(one.handle_points(), blender, rtol=0, atol=1e-5)


@pytest.mark.parametrize("insert_keys", [True, False])  # the control points as keys / a key per frame
def test_emphasize_keeps_each_curves_infinity(insert_keys: bool) -> None:
    from engine.method.emphasis import emphasize, sample
    from engine.model.settings import EmphasisSettings
    from tests.blender.test_addon import _action_fcurves, emphasis_studio, engine_result, rig

    bpy.ops.wm.read_factory_settings(use_empty=True)
    # (A test module before this one may leave the add-on registered: use it as it is then.)
    here = not hasattr(bpy.types.Scene, "emphasis")
    if here:
        emphasis_studio.register()
    try:
        obj = rig()
        fc = next(f for f in _action_fcurves(obj) if f.data_path == 'pose.bones["upper"].rotation_euler'
                  and f.array_index == 0)
        addon.write_extrapolation(fc, (3, 3))  # cycle with offset, both sides
        fc.update()
        bpy.context.scene.emphasis.insert_keys = insert_keys
        assert bpy.ops.emphasis.emphasize() == {"FINISHED"}
        out = next(f for f in _action_fcurves(obj) if f.data_path == 'pose.bones["upper"].rotation_euler'
                   and f.array_index == 0)
        modes = [(m.type, m.mode_before, m.mode_after) for m in out.modifiers]
        assert modes == [("CYCLES", "REPEAT_OFFSET", "REPEAT_OFFSET")]
        motion, _ = engine_result(EmphasisSettings())
        key = ("upper", "x")
        motion = motion.with_channel(*key, motion.rotations[key].with_extrapolation(("cycle_offset",) * 2))
        result = emphasize(motion)
        q = np.concatenate([np.arange(41.0, 90.0, 3.0), np.arange(-30.0, 0.0, 3.0)])
        expected = np.radians(sample(result, q).emphasised[:, 0, 0])
        np.testing.assert_allclose([out.evaluate(float(x)) for x in q], expected, atol=2e-5)
        others = [f for f in _action_fcurves(obj)
                  if (f.data_path, f.array_index) != ('pose.bones["upper"].rotation_euler', 0)]
        assert all(len(f.modifiers) == 0 for f in others)
    finally:
        if here:
            emphasis_studio.unregister()


def test_a_quaternion_curves_infinity_is_said_not_carried() -> None:
    from tests.blender.test_addon import _action_fcurves, rig

    bpy.ops.wm.read_factory_settings(use_empty=True)
    obj = rig(quaternion_lower=True)
    fc = next(f for f in _action_fcurves(obj) if f.data_path.endswith("rotation_quaternion"))
    fc.modifiers.new("CYCLES")
    notes: list[str] = []
    addon.read_rig(obj, obj.animation_data.action, 24.0, notes)
    assert any("rotation_quaternion curves are not carried" in n for n in notes), notes
