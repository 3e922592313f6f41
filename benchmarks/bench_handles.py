"""Bézier keys, handle drags and pre/post infinity on ``../shared/data/cmu-01_01.bvh`` (issue 26).

The motion is the CMU capture's keyed motion (``motion_from_bvh``'s key poses, the capture
section dropped: the keys alone, as an animator edits them; 93 rotation channels). Engine CPU
time (``time.process_time``: every thread of the process), medians, each figure against its
baseline measured in the same run:

- sampling every rotation channel at every frame (``PackedCurves.evaluate``) with every key
  Bézier (auto-clamped handles) against the same keys pchip: cold (new curves each call, the
  handles and the pieces computed) and warm (the same curves again: a playback, a second
  grid; the setup is kept on the curves);
- a handle drag step's engine share: the handle moved (``HandleDrag.moved``), the emphasis
  redone incrementally (``EditSession.emphasize``) and the dragged channel's emphasised curve
  sampled on a 1,000-sample grid (what the curve editor draws), against the 16 ms budget;
- one playback frame beyond the keys with every channel cyclic (``poses_at`` at one frame:
  sampling with the extrapolation and forward kinematics, the viewport's share before it
  draws), against the constant-extrapolation frame; 60 frames/s leaves 16.7 ms a frame.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np

from app.render.poses import poses_at
from benchmarks.common import Row, median_seconds
from engine.edits.extrapolation import set_extrapolation
from engine.edits.handles import HandleDrag
from engine.edits.interpolation import set_interpolation
from engine.formats.bvh import motion_from_bvh, read_bvh
from engine.incremental.session import EditSession
from engine.method.emphasis import emphasize
from engine.model.curves import PackedCurves
from engine.model.motion import Motion

TITLE = "Bézier keys, handle drags and pre/post infinity (CMU 01_01 keyed)"
COMMAND = ".venv/bin/python -m benchmarks.run bench_handles"
CMU = Path(__file__).resolve().parent.parent.parent / "shared" / "data" / "cmu-01_01.bvh"
RATIO_BUDGET = 2.0
STEP_BUDGET_MS = 16.0
FRAME_BUDGET_MS = 1000.0 / 60.0
CPU = time.process_time


def keyed_motion() -> Motion:
    """The CMU capture's key poses without the capture section."""
    if not CMU.is_file():
        raise RuntimeError(f"the CMU capture is not at {CMU} (see ../shared/data/README.md)")
    return replace(motion_from_bvh(read_bvh(CMU)), capture=None)


def all_bezier(motion: Motion) -> Motion:
    """Every rotation key Bézier (auto-clamped handles)."""
    keys = {(key, i) for key, channel in motion.rotations.items() for i in range(len(channel))}
    return set_interpolation(motion, keys, "bezier").motion


def _paired(a: Callable[[], object], b: Callable[[], object], repeats: int = 61,
            warmup: int = 5) -> tuple[float, float]:
    """Median CPU times of ``a()`` and ``b()`` called alternately (both see the same moments of
    this shared machine)."""
    times: tuple[list[float], list[float]] = ([], [])
    for i in range(warmup + repeats):
        for fn, out in ((a, times[0]), (b, times[1])):
            start = CPU()
            fn()
            if i >= warmup:
                out.append(CPU() - start)
    return statistics.median(times[0]), statistics.median(times[1])


def run() -> list[Row]:
    motion = keyed_motion()
    bezier = all_bezier(motion)
    lo, hi = motion.frame_range()
    frames = np.arange(lo, hi + 1.0)
    pchip_channels = list(motion.rotations.values())
    bezier_channels = list(bezier.rotations.values())
    values = sum(len(frames) for _ in pchip_channels)
    pchip_cold, bezier_cold = _paired(lambda: PackedCurves.from_channels(pchip_channels).evaluate(frames),
                                      lambda: PackedCurves.from_channels(bezier_channels).evaluate(frames))
    packed_pchip = PackedCurves.from_channels(pchip_channels)
    packed_bezier = PackedCurves.from_channels(bezier_channels)
    pchip_warm, bezier_warm = _paired(lambda: packed_pchip.evaluate(frames),
                                      lambda: packed_bezier.evaluate(frames))
    size = f"{len(pchip_channels)} channels x {len(frames):,} frames ({values:,} values)"

    # A handle drag step: the middle key of a busy channel, all keys Bézier.
    key = max(bezier.rotations, key=lambda k: len(bezier.rotations[k]))
    index = len(bezier.rotations[key]) // 2
    session = EditSession()
    session.emphasize(bezier)
    drag = HandleDrag.start(bezier, (key, index), "right")
    grid = np.linspace(lo, hi, 1000)
    offsets = iter(np.tile(np.linspace(-5.0, 5.0, 16), 1000))

    def drag_step() -> None:
        moved = drag.moved(0.0, float(next(offsets)))
        result = session.emphasize(moved)
        result.channel(*key).emphasised.evaluate(grid, moved.interpolant)

    step = median_seconds(drag_step, repeats=41, warmup=5, clock=CPU)

    # Playback beyond the keys: every channel cyclic (with offset), one frame at a time.
    cyclic = set_extrapolation(motion, list(motion.rotations), "make_cyclic_offset").motion
    plain_result, cyclic_result = emphasize(motion), emphasize(cyclic)
    beyond = iter(np.tile(hi + 1.0 + np.arange(240.0), 1000))
    inside = iter(np.tile(lo + np.arange(240.0) % max(hi - lo, 1.0), 1000))
    frame_cyclic = median_seconds(lambda: poses_at(cyclic_result, [float(next(beyond))]), repeats=61,
                                  warmup=5, clock=CPU)
    frame_plain = median_seconds(lambda: poses_at(plain_result, [float(next(inside))]), repeats=61,
                                 warmup=5, clock=CPU)
    cold_ratio, warm_ratio = bezier_cold / pchip_cold, bezier_warm / pchip_warm
    return [
        Row("sample every channel, all keys pchip (baseline), cold", pchip_cold * 1e3, "ms", note=size),
        Row("sample every channel, all keys Bézier, cold", bezier_cold * 1e3, "ms",
            note="new curves each call: handles, pieces and the per-shape table computed"),
        Row("Bézier / pchip, cold", cold_ratio, "x", f"<= {RATIO_BUDGET:g}x", cold_ratio <= RATIO_BUDGET),
        Row("sample every channel, all keys pchip (baseline), warm", pchip_warm * 1e3, "ms"),
        Row("sample every channel, all keys Bézier, warm", bezier_warm * 1e3, "ms",
            note="the same curves again (playback, a second grid): their Bézier setup kept"),
        Row("Bézier / pchip, warm", warm_ratio, "x", f"<= {RATIO_BUDGET:g}x", warm_ratio <= RATIO_BUDGET),
        Row("handle drag step, engine share (HandleDrag.moved + EditSession.emphasize + the curve)",
            step * 1e3, "ms", f"< {STEP_BUDGET_MS:g} ms", step * 1e3 < STEP_BUDGET_MS,
            f"{key[0]}.{key[1]} key {index} of {len(bezier.rotations[key])}, every key Bézier; "
            "the curve on a 1,000-sample grid"),
        Row("one playback frame past the keys, every channel cyclic with offset (poses_at)",
            frame_cyclic * 1e3, "ms", f"< {FRAME_BUDGET_MS:.1f} ms (60 frames/s)",
            frame_cyclic * 1e3 < FRAME_BUDGET_MS, "sampling with the extrapolation and forward kinematics"),
        Row("one playback frame inside the keys, constant extrapolation (baseline)", frame_plain * 1e3, "ms"),
    ]
