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
  draws), against the constant-extrapolation frame; 60 frames/s leaves 16.7 ms a frame; and one
  frame a period beyond the CMU capture itself with every rotation channel cyclic (the capture's
  frames one period on, planting included), against a frame inside it;
- a handle drag step in the studio, end to end (a child process under ``xvfb-run``, as
  ``bench_studio``): from a mouse move on a handle end until the curve editor and the viewport
  have repainted (wall time, medians of three child processes' medians), every key Bézier,
  three objects selected
  (``bench_studio.CAPTURE_SELECTED``), against a key drag step measured the same way.
"""

from __future__ import annotations

import json
import os
import shutil
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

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
#: Studio child processes measured (each figure the median of their medians).
STUDIO_ROUNDS = 3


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


def _studio_steps() -> dict[str, float]:
    """In a process with a display: median milliseconds of a handle drag step and a key drag
    step, from the mouse move until the curve editor and the viewport have repainted."""
    from PySide6.QtCore import QEvent, QPointF, Qt
    from PySide6.QtGui import QMouseEvent
    from PySide6.QtWidgets import QApplication

    from benchmarks.bench_studio import CAPTURE_SELECTED, STEP_REPEATS, WARMUP, _open_studio

    app, window, counter, finish_gl = _open_studio(all_bezier(keyed_motion()), CMU.name, CAPTURE_SELECTED)
    editor, viewport = window.curve_editor, window.viewport
    view = editor.plot.viewport()
    plot = editor.plot
    key = editor.shown_channels()[0]
    channel = window.document.motion.rotations[key]
    lo, hi = window.document.motion.frame_range()
    index = int(np.argmin(np.abs(channel.times - (lo + 0.55 * (hi - lo)))))
    editor.view_box.setXRange(float(channel.times[max(index - 2, 0)]),
                              float(channel.times[min(index + 2, len(channel) - 1)]), padding=0.1)
    editor.set_key_selection({(key, index)})

    def pixel(x: float, y: float) -> QPointF:
        return QPointF(plot.mapFromScene(plot.getViewBox().mapViewToScene(QPointF(x, y))))

    def send(kind: Any, pos: QPointF, button: Any, buttons: Any) -> None:
        event = QMouseEvent(kind, pos, QPointF(view.mapToGlobal(pos.toPoint())), button, buttons,
                            Qt.KeyboardModifier.NoModifier)
        QApplication.sendEvent(view, event)

    def settle() -> None:
        for _ in range(3):
            app.processEvents()
        finish_gl()

    def step(pos: QPointF) -> float:
        before, before_gl = counter.counts.get(view, 0), viewport.paint_count
        start = time.perf_counter()
        send(QEvent.Type.MouseMove, pos, Qt.MouseButton.NoButton, Qt.MouseButton.LeftButton)
        while time.perf_counter() < start + 5.0:
            app.processEvents()
            if counter.counts.get(view, 0) > before and viewport.paint_count > before_gl:
                finish_gl()
                return time.perf_counter() - start
        raise RuntimeError("the studio did not repaint within 5 s")

    def gesture(start: QPointF, dragging: Any) -> float:
        left = Qt.MouseButton.LeftButton
        settle()
        send(QEvent.Type.MouseButtonPress, start, left, left)
        send(QEvent.Type.MouseMove, QPointF(start.x(), start.y() - 12.0), Qt.MouseButton.NoButton, left)
        settle()
        if not dragging():
            raise RuntimeError("the drag did not start")
        times = [step(QPointF(start.x(), start.y() - 14.0 - 3.0 * (i % 9)))
                 for i in range(STEP_REPEATS + WARMUP)]
        send(QEvent.Type.MouseButtonRelease, QPointF(start.x(), start.y() - 14.0), left,
             Qt.MouseButton.NoButton)
        settle()
        return statistics.median(times[WARMUP:]) * 1e3

    settle()
    end = pixel(*editor.bezier_handles.end_point((key, index), "right"))
    handle_ms = gesture(end, lambda: editor.bezier_handles.drag is not None)
    window.document.undo_stack.undo()
    editor.set_key_selection({(key, index)})
    at = window.document.motion.rotations[key]
    key_ms = gesture(pixel(float(at.times[index]), float(at.values[index])), editor.dragging)
    return {"handle_ms": handle_ms, "key_ms": key_ms}


def _studio_figures() -> dict[str, float]:
    command = [sys.executable, "-m", "benchmarks.bench_handles", "--studio"]
    env = dict(os.environ)
    env.pop("QT_QPA_PLATFORM", None)  # never the offscreen platform for GL
    if not env.get("DISPLAY"):
        if shutil.which("xvfb-run") is None:
            raise RuntimeError("no DISPLAY and no xvfb-run (run `make system-deps`)")
        command = ["xvfb-run", "-a", "-s", "-screen 0 1920x1200x24", *command]
    rounds: list[dict[str, float]] = []
    for _round in range(STUDIO_ROUNDS):  # separate processes: a burst of load moves one round
        done = subprocess.run(command, capture_output=True, text=True,
                              cwd=Path(__file__).resolve().parent.parent, env=env, timeout=900)
        if done.returncode != 0:
            tail = done.stderr.strip().splitlines()[-3:]
            raise RuntimeError(f"studio handle drag benchmark failed: {tail}")
        rounds.append(json.loads([ln for ln in done.stdout.splitlines() if ln.startswith("{")][-1]))
    return {name: statistics.median(r[name] for r in rounds) for name in rounds[0]}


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
    capture_beyond, capture_inside = cyclic_capture_frames()
    cold_ratio, warm_ratio = bezier_cold / pchip_cold, bezier_warm / pchip_warm
    studio = _studio_figures()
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
        Row("handle drag step in the studio: mouse move to curves + viewport repainted", studio["handle_ms"],
            "ms", f"< {STEP_BUDGET_MS:g} ms", studio["handle_ms"] < STEP_BUDGET_MS,
            "wall time under xvfb-run (llvmpipe), every key Bézier, three objects shown"),
        Row("key drag step in the studio, the same way (baseline)", studio["key_ms"], "ms"),
        Row("one playback frame past the keys, every channel cyclic with offset (poses_at)",
            frame_cyclic * 1e3, "ms", f"< {FRAME_BUDGET_MS:.1f} ms (60 frames/s)",
            frame_cyclic * 1e3 < FRAME_BUDGET_MS, "sampling with the extrapolation and forward kinematics"),
        Row("one playback frame inside the keys, constant extrapolation (baseline)", frame_plain * 1e3, "ms"),
        Row("one playback frame beyond the CMU capture, every rotation channel cyclic (poses_at)",
            capture_beyond * 1e3, "ms", f"< {FRAME_BUDGET_MS:.1f} ms (60 frames/s)",
            capture_beyond * 1e3 < FRAME_BUDGET_MS,
            "the capture's frames one period on (engine.method.infinity.CaptureCycle), planting included"),
        Row("one playback frame inside the capture, the same motion (baseline)", capture_inside * 1e3, "ms"),
    ]


def cyclic_capture_frames(repeats: int = 61) -> tuple[float, float]:
    """Median CPU seconds of one :func:`poses_at` frame one period beyond the CMU capture with
    every rotation channel cyclic (Make Cyclic), and of one frame inside it (each measured on
    its own, as the frames past the keys above: a frame alternated with the other would find
    its curves' values kept from it)."""
    capture = motion_from_bvh(read_bvh(CMU))
    cyclic = set_extrapolation(capture, list(capture.rotations), "make_cyclic").motion
    result = emphasize(cyclic)
    assert cyclic.capture is not None
    first, last = float(cyclic.capture.frames[0]), float(cyclic.capture.frames[-1])
    inside = first + np.arange(240.0) % max(last - first, 1.0)
    beyond = iter(np.tile(inside + (last - first) + 1.0, 1000))  # one period on, past the end
    within = iter(np.tile(inside, 1000))
    frame_beyond = median_seconds(lambda: poses_at(result, [float(next(beyond))]), repeats=repeats, warmup=5,
                                  clock=CPU)
    frame_inside = median_seconds(lambda: poses_at(result, [float(next(within))]), repeats=repeats, warmup=5,
                                  clock=CPU)
    return frame_beyond, frame_inside


if __name__ == "__main__":
    if sys.argv[1:] == ["--studio"]:
        print(json.dumps(_studio_steps()), flush=True)
    else:
        for row in run():
            print(f"{row.name}: {row.value:.3g} {row.unit} (budget {row.budget}) {row.note}")
