"""Emphasis inside Blender on a capture imported by Blender's own BVH importer (issue 22).

Runs in the Blender venv (``.venv-blender``: bpy with numpy and no scipy, as in real
Blender): ``.venv-blender/bin/python -m benchmarks.blender_capture FILE.bvh`` prints one JSON
object; :mod:`benchmarks.bench_blender` runs it from ``make bench`` and writes the rows.

The add-on is installed from the zip ``make blender-addon`` builds, the file imported with
``bpy.ops.import_anim.bvh`` at its defaults, **Emphasize** run at the panel's defaults.
Figures, all from Blender's own evaluation (F-curves and the evaluated pose):

- ``p95``: the 95th percentile over bones x frames of the geodesic angle between the
  original and the emphasised pose-bone rotations (the emphasis shows);
- ``speed_ratio``: the 99.9th percentile of per-frame bone angular speed, emphasised /
  original (no new pops);
- ``slide``: the mean horizontal speed, during the contacts the add-on found, of the
  feet's world positions (the pose bone's tail, through ``matrix_world``) emphasised minus
  original, in body heights per second of the scene's frame rate; ``slide_unplanted`` the
  same with planting off, for scale;
- ``original_unchanged``: the original action's keys are bit for bit those before;
- ``emphasize_seconds`` and ``live_seconds`` (the median of three live updates, a rate
  changed each time).
"""

from __future__ import annotations

import json
import statistics
import sys
import tempfile
import time
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _install_addon() -> Any:
    sys.path.insert(0, str(ROOT))
    from app.blender.build import build

    folder = Path(tempfile.mkdtemp(prefix="emphasis-addon-"))
    zipfile.ZipFile(build(folder / "emphasis_studio_blender.zip")).extractall(folder / "addons")
    sys.path.insert(0, str(folder / "addons"))
    import emphasis_studio

    return emphasis_studio


def _keys(action: Any) -> dict[tuple[str, int], np.ndarray]:
    out = {}
    for fc in _curves(action):
        co = np.empty(2 * len(fc.keyframe_points))
        fc.keyframe_points.foreach_get("co", co)
        out[(fc.data_path, fc.array_index)] = co.reshape(-1, 2)
    return out


def _curves(action: Any) -> list[Any]:
    legacy = getattr(action, "fcurves", None)
    if legacy is not None:
        return list(legacy)
    return [fc for layer in action.layers for strip in layer.strips for bag in strip.channelbags
            for fc in bag.fcurves]


def _local_rotations(obj: Any, action: Any, frames: np.ndarray) -> np.ndarray:
    """``(F, B, 3, 3)`` pose-bone rotations of ``action`` at ``frames`` (Euler or quaternion bones)."""
    from mathutils import Euler, Quaternion

    keys = _keys(action)
    out = np.zeros((frames.size, len(obj.pose.bones), 3, 3))
    for b, pb in enumerate(obj.pose.bones):
        path = f'pose.bones["{pb.name}"]'
        if pb.rotation_mode == "QUATERNION":
            values = [np.interp(frames, *keys[(f"{path}.rotation_quaternion", k)].T)
                      if (f"{path}.rotation_quaternion", k) in keys else np.full(frames.size, float(k == 0))
                      for k in range(4)]
            out[:, b] = [np.array(Quaternion(q).normalized().to_matrix()) for q in zip(*values, strict=True)]
        else:
            values = [np.interp(frames, *keys[(f"{path}.rotation_euler", k)].T)
                      if (f"{path}.rotation_euler", k) in keys else np.zeros(frames.size) for k in range(3)]
            out[:, b] = [np.array(Euler(e, pb.rotation_mode).to_matrix()) for e in zip(*values, strict=True)]
    return out


def _angles(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    relative = np.einsum("...ji,...jk->...ik", a, b)
    cos = (np.trace(relative, axis1=-2, axis2=-1) - 1.0) / 2.0
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def _tails(obj: Any, action: Any, names: list[str], frames: np.ndarray) -> np.ndarray:
    """World positions ``(F, E, 3)`` of the named pose bones' tails, Blender's evaluated pose."""
    import bpy

    obj.animation_data.action = action
    if hasattr(obj.animation_data, "action_slot") and len(action.slots):
        obj.animation_data.action_slot = action.slots[0]
    scene = bpy.context.scene
    world = np.array(obj.matrix_world)
    out = np.zeros((frames.size, len(names), 3))
    for f, frame in enumerate(frames):
        scene.frame_set(int(frame))
        for e, name in enumerate(names):
            tail = np.append(np.array(obj.pose.bones[name].tail), 1.0)
            out[f, e] = (world @ tail)[:3]
    return out


def measure(path: str) -> dict[str, Any]:
    """The figures of the module notes for one BVH file."""
    import bpy

    addon = _install_addon()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon.register()
    bpy.ops.import_anim.bvh(filepath=str(path))
    obj = bpy.context.active_object
    source = obj.animation_data.action
    before = _keys(source)
    scene = bpy.context.scene
    fps = scene.render.fps / scene.render.fps_base
    start = time.perf_counter()
    result = bpy.ops.emphasis.emphasize()
    emphasize_seconds = time.perf_counter() - start
    if result != {"FINISHED"}:
        raise RuntimeError(f"Emphasize did not finish on {path}: {result}")
    emphasised = obj.animation_data.action
    props = scene.emphasis
    live = []
    for rate in (0.6, 0.4, 0.5):
        props.a_rate = rate
        start = time.perf_counter()
        problem = addon.live_update(bpy.context)
        live.append(time.perf_counter() - start)
        if problem is not None:
            raise RuntimeError(f"live update on {path}: {problem}")
    captured = addon._SESSION.captured
    lo, hi = (int(v) for v in source.frame_range)
    frames = np.arange(lo, hi + 1, dtype=np.float64)
    original = _local_rotations(obj, source, frames)
    changed = _local_rotations(obj, emphasised, frames)
    shown = _angles(original, changed)
    speed_original = _angles(original[1:], original[:-1])
    speed_changed = _angles(changed[1:], changed[:-1])
    contacts = captured.motion.capture.contacts
    feet = sorted(contacts)
    mask = np.zeros((frames.size, len(feet)), dtype=bool)
    for e, name in enumerate(feet):
        for a, b in contacts[name]:
            mask[(frames >= a) & (frames <= b), e] = True
    slide = slide_unplanted = 0.0
    if feet:
        reference = _tails(obj, source, feet, frames)
        moved = _tails(obj, emphasised, feet, frames)
        props.live = False
        still = captured.motion.with_planting(captured.motion.planting.with_enabled(False))
        out = addon.core.capture_output(captured, still.with_settings(addon._settings(props)))
        unplanted = bpy.data.actions.new("unplanted")
        slot = unplanted.slots.new(id_type="OBJECT", name=obj.name)
        from bpy_extras import anim_utils

        addon._fill(anim_utils.action_ensure_channelbag_for_slot(unplanted, slot), out, False)
        loose = _tails(obj, unplanted, feet, frames)
        up = 2  # Blender's world is Z up
        # The body height: the rest pose's extent along up (heads in world space).
        heads = np.array([np.array(obj.matrix_world @ b.head_local) for b in obj.data.bones])
        height = float(np.ptp(heads[:, up]))

        def slide_of(points: np.ndarray) -> float:
            velocity = np.gradient(points - reference, axis=0) * fps
            velocity[..., up] = 0.0
            return float(np.linalg.norm(velocity, axis=-1)[mask].mean() / max(height, 1e-9))

        slide, slide_unplanted = slide_of(moved), slide_of(loose)
    return {
        "file": Path(path).name,
        "frames": int(frames.size),
        "fps": fps,
        "bones": len(obj.pose.bones),
        "key_poses": len({float(t) for c in captured.motion.rotations.values() for t in c.times}),
        "feet": feet,
        "contact_frames": int(mask.sum()),
        "p95": float(np.percentile(shown, 95)),
        "speed_ratio": float(np.percentile(speed_changed, 99.9)
                             / max(np.percentile(speed_original, 99.9), 1e-12)),
        "slide": slide,
        "slide_unplanted": slide_unplanted,
        "original_unchanged": all(np.array_equal(before[k], v) for k, v in _keys(source).items())
        and set(before) == set(_keys(source)),
        "emphasize_seconds": emphasize_seconds,
        "live_seconds": statistics.median(live),
    }


if __name__ == "__main__":
    print(json.dumps(measure(sys.argv[1])))
