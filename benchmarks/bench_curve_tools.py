"""Tween and curve tools in the studio on ``../shared/data/cmu-01_01.bvh`` (issue 26), under Xvfb
with Mesa's llvmpipe, beside a key drag measured in the same process as the baseline.

The capture is imported with each keys mode of :data:`KEYS` (``poses``: the import default;
``every:8``: a dense keying), shape rate 0.01, three objects selected
(:data:`benchmarks.bench_studio.CAPTURE_SELECTED`, 9 curves shown), window 1600x1000, as
``bench_studio``'s gesture rows. Each step is timed from its Qt event until the curve editor
and the viewport have repainted and GL has finished, in wall time and in CPU time
(``time.process_time``: every thread of the process, llvmpipe's included); each row is the
median over the steps, and its note gives the ratio of the CPU medians against the key drag's.

- key drag step: a mouse move on a dragged key handle (the baseline; as ``bench_studio``);
- tween slider step, per tool: a mouse move on the tween bar's slider held down, every other key
  of the shown channels selected (each selected key between two unselected ones);
- filter preview step, per filter: a parameter value not shown before in its dialog (all keys of the shown
  channels selected), the dialog previewing the filtered keys;
- each rule alone (``engine.edits``), CPU time, as a step calls it (the selection planned once
  per gesture: ``plan_tween(...).apply``, ``FilterPlan``) and from scratch, including the Euler
  filter (which changes nothing on this capture, so it is not drawn).

Runs in child processes (under ``xvfb-run`` when no DISPLAY is set).
"""

from __future__ import annotations

import json
import os
import shutil
import statistics
import subprocess
import sys
import time
from typing import Any

from benchmarks.common import Row, distinct_values

TITLE = "Studio: tween and curve tools on CMU 01_01 (llvmpipe, beside a key drag)"
COMMAND = ".venv/bin/python -m benchmarks.run bench_curve_tools"
BUDGET_MS = 16.0
KEYS = ("poses", "every:8")
STEPS = 30
FILTER_STEPS = 12
WARMUP = 3
#: The range of parameter values a filter dialog steps through (:func:`distinct_values`: each
#: step a value not shown before).
FILTER_VALUES = {
    "gaussian": (1.0, 1.5, 2.0, 3.0, 4.0, 2.5),
    "butterworth": (3.0, 4.0, 6.0, 8.0, 10.0, 5.0),
    "decimate": (0.2, 0.5, 1.0, 2.0, 3.0, 1.5),
    "clean": (0.5, 1.0, 2.0, 3.0, 5.0, 4.0),
}


def _child(keys: str) -> dict[str, Any]:
    from benchmarks.bench_studio import ROOT, XVFB_SCREEN, _environment

    command = [sys.executable, "-m", "benchmarks.bench_curve_tools", "--measure", keys]
    if not os.environ.get("DISPLAY"):
        if shutil.which("xvfb-run") is None:
            raise RuntimeError("no DISPLAY and no xvfb-run (run `make system-deps`)")
        command = ["xvfb-run", "-a", "-s", XVFB_SCREEN, *command]
    done = subprocess.run(command, capture_output=True, text=True, cwd=ROOT, env=_environment(), timeout=900)
    if done.returncode != 0:
        raise RuntimeError(f"curve tools benchmark failed: {done.stderr.strip().splitlines()[-1:]}")
    result: dict[str, Any] = json.loads([ln for ln in done.stdout.splitlines() if ln.startswith("{")][-1])
    return result


def _tween_rule_ms(base: Any, keys: Any, tool: Any, amounts: list[float]) -> tuple[float, float]:
    """Median CPU ms of a tween step's rule as the tween bar calls it (``plan_tween`` once, then
    ``apply``) and of ``tween_keys`` from scratch."""
    from engine.edits.tween import plan_tween, tween_keys

    plan = plan_tween(base, keys)
    planned, full = [], []
    for amount in amounts:
        t0 = time.process_time()
        plan.apply(tool, amount)
        planned.append(time.process_time() - t0)
        t0 = time.process_time()
        tween_keys(base, keys, tool, amount)
        full.append(time.process_time() - t0)
    return statistics.median(planned) * 1e3, statistics.median(full) * 1e3


def measure(keys: str) -> dict[str, Any]:
    """In a process with a display: the gestures on the capture imported with ``keys``."""
    import numpy as np
    from PySide6.QtCore import QEvent, QPointF, Qt
    from PySide6.QtGui import QMouseEvent
    from PySide6.QtWidgets import QApplication, QStyle, QStyleOptionSlider

    from app.studio.curves.curve_tools import FILTERS
    from benchmarks.bench_studio import CAPTURE_SELECTED, CMU, StepClock, _open_studio
    from engine.edits import filters
    from engine.edits.tween import TOOL_NAMES
    from engine.formats.bvh import load_bvh

    motion = load_bvh(CMU, keys)
    motion = motion.with_settings(motion.settings.updated(shape_rate=0.01))
    app, window, counter, finish_gl = _open_studio(motion, CMU.name, CAPTURE_SELECTED)
    document, viewport, editor = window.document, window.viewport, window.curve_editor
    editor_view = editor.plot.viewport()
    figures: dict[str, Any] = {}

    clock = StepClock(app, viewport, counter, finish_gl)
    settle = clock.settle
    bar = editor.curve_tools.tween_bar

    def timed(step: Any) -> tuple[float, float]:
        return clock.timed(step, (editor_view,))

    def record(name: str, steps: list[Any]) -> None:
        clock.record(figures, name, steps, (editor_view,), WARMUP)

    def send(widget: Any, kind: Any, pos: Any, button: Any, buttons: Any) -> None:
        event = QMouseEvent(kind, pos, QPointF(widget.mapToGlobal(pos.toPoint())), button, buttons,
                            Qt.KeyboardModifier.NoModifier)
        QApplication.sendEvent(widget, event)

    left, none = Qt.MouseButton.LeftButton, Qt.MouseButton.NoButton
    press, move, release = QEvent.Type.MouseButtonPress, QEvent.Type.MouseMove, QEvent.Type.MouseButtonRelease

    # The baseline: a key drag on the first shown curve, as bench_studio measures it.
    key = editor.shown_channels()[0]
    channel = document.motion.rotations[key]
    lo, hi = document.motion.frame_range()
    index = int(np.argmin(np.abs(channel.times - (lo + 0.55 * (hi - lo)))))
    scene = editor.plot.getViewBox().mapViewToScene(QPointF(float(channel.times[index]),
                                                            float(channel.values[index])))
    start = QPointF(editor.plot.mapFromScene(scene))
    send(editor_view, press, start, left, left)
    send(editor_view, move, QPointF(start.x(), start.y() - 12.0), none, left)
    settle()
    if not editor.dragging():
        raise RuntimeError("the key drag did not start")
    moves = [QPointF(start.x(), start.y() - 14.0 - 3.0 * (i % 9)) for i in range(STEPS + WARMUP)]
    record("key_drag", [lambda p=p: send(editor_view, move, p, none, left) for p in moves])
    send(editor_view, release, moves[-1], left, none)
    settle()
    document.undo_stack.undo()
    settle()
    base = document.motion

    # Tween slider steps: every other key of the shown channels selected.
    shown = editor.editable_channels()
    chosen = {(k, i) for k in shown for i in range(1, len(base.rotations[k]) - 1, 2)}
    editor.set_key_selection(chosen)
    keys_selected = len(editor.selected_keys)
    bar = editor.curve_tools.tween_bar
    slider = bar.slider
    option = QStyleOptionSlider()
    slider.initStyleOption(option)
    handle = slider.style().subControlRect(QStyle.ComplexControl.CC_Slider, option,
                                           QStyle.SubControl.SC_SliderHandle, slider)
    centre = QPointF(handle.center())
    cycle = [*range(1, 11), *range(9, 1, -1)]  # consecutive positions always differ
    rule_ms: dict[str, float] = {}  # a step's rule as the studio calls it (planned once per gesture)
    full_ms: dict[str, float] = {}  # the same rule from scratch (engine.edits' function)
    for tool in TOOL_NAMES:
        bar.set_tool(tool)
        send(slider, press, centre, left, left)
        if not bar.gesture_open():
            raise RuntimeError("the tween gesture did not open")
        pixels = slider.width() / 100.0  # about 2 % a step: every step a new value
        positions = [QPointF(centre.x() + pixels * cycle[i % len(cycle)], centre.y())
                     for i in range(STEPS + WARMUP)]
        record(f"tween_{tool}", [lambda p=p: send(slider, move, p, none, left) for p in positions])
        send(slider, release, positions[-1], left, none)
        settle()
        document.undo_stack.undo()
        settle()
        amounts = [0.05 * c for c in cycle]
        rule_ms[f"tween_{tool}"], full_ms[f"tween_{tool}"] = _tween_rule_ms(base, editor.selected_keys, tool,
                                                                            amounts)
    # The same with one channel's keys only (a key drag moves one channel's key).
    first = shown[0]
    editor.set_key_selection({(first, i) for i in range(1, len(base.rotations[first]) - 1, 2)})
    one_channel = len(editor.selected_keys)
    bar.set_tool("blend")
    send(slider, press, centre, left, left)
    positions = [QPointF(centre.x() + pixels * cycle[i % len(cycle)], centre.y())
                 for i in range(STEPS + WARMUP)]
    record("tween_one_channel", [lambda p=p: send(slider, move, p, none, left) for p in positions])
    send(slider, release, positions[-1], left, none)
    settle()
    document.undo_stack.undo()
    settle()
    rule_ms["tween_one_channel"], full_ms["tween_one_channel"] = _tween_rule_ms(
        base, editor.selected_keys, "blend", [0.05 * c for c in cycle])

    # Filter previews: all keys of the shown channels selected.
    editor.select_all()
    all_selected = frozenset(editor.selected_keys)
    for kind in FILTERS:
        dialog = editor.curve_tools.open_filter(kind)
        if dialog is None:
            raise RuntimeError(f"the {kind} dialog did not open")
        settle()
        values = FILTER_VALUES[kind]
        box = dialog.box
        sequence = distinct_values(values, FILTER_STEPS + WARMUP)
        steps = [lambda v=v, box=box: box.setValue(v) for v in sequence]
        record(f"filter_{kind}", steps)
        dialog.reject()
        settle()
        cpu, full = [], []
        plan = filters.FilterPlan(base, all_selected)
        FILTERS[kind].planned(plan, values[-1])  # the dialog's opening preview builds the plan
        for v in distinct_values(values, len(values)):  # each a value not planned before
            t0 = time.process_time()
            FILTERS[kind].planned(plan, v)
            cpu.append(time.process_time() - t0)
            t0 = time.process_time()
            FILTERS[kind].rule(base, all_selected, v)
            full.append(time.process_time() - t0)
        rule_ms[f"filter_{kind}"] = statistics.median(cpu) * 1e3
        full_ms[f"filter_{kind}"] = statistics.median(full) * 1e3
    cpu = []
    for _ in range(6):
        t0 = time.process_time()
        filters.euler_filter(base, all_selected)
        cpu.append(time.process_time() - t0)
    rule_ms["euler"] = statistics.median(cpu) * 1e3
    figures["rule_ms"] = rule_ms
    figures["rule_full_ms"] = full_ms
    figures["counts"] = {"keys": sum(len(c) for c in base.rotations.values()), "tween_keys": keys_selected,
                         "one_channel_keys": one_channel,
                         "filter_keys": len(all_selected), "channels": len(shown)}
    document.undo_stack.setClean()
    window.close()
    return figures


LABELS = {
    "tween_tween": "tween slider step: tween between neighbours",
    "tween_blend": "tween slider step: blend to neighbour",
    "tween_push": "tween slider step: push / pull from the line",
    "tween_ease": "tween slider step: ease in / out",
    "tween_one_channel": "tween slider step: blend to neighbour, one channel's keys",
    "filter_gaussian": "filter preview step: smooth (Gaussian)",
    "filter_butterworth": "filter preview step: smooth (Butterworth)",
    "filter_decimate": "filter preview step: decimate",
    "filter_clean": "filter preview step: clean keys",
}


def rows_for(keys: str, f: dict[str, Any]) -> list[Row]:
    """The rows of one keys mode's figures."""
    where = f"CMU 01_01, keys {keys}"
    counts = f["counts"]
    base = f["key_drag"]
    rows = [Row(f"key drag step, the baseline ({where})", base["ms"], "ms", f"< {BUDGET_MS:g} ms",
                base["ms"] < BUDGET_MS,
                f"a mouse move on a dragged key handle, until the curve editor and the viewport repainted; "
                f"median of {base['samples']} steps; CPU {base['cpu_ms']:.1f} ms; {counts['keys']:,} keys, "
                f"{counts['channels']} curves shown, window 1600x1000")]
    for name, label in LABELS.items():
        g = f[name]
        selected = (counts["one_channel_keys"] if name == "tween_one_channel"
                    else counts["tween_keys"] if name.startswith("tween") else counts["filter_keys"])
        what = ("a mouse move on the tween slider held down" if name.startswith("tween")
                else "a new value in the filter's dialog (live preview)")
        rows.append(Row(
            f"{label} ({where})", g["ms"], "ms", f"< {BUDGET_MS:g} ms", g["ms"] < BUDGET_MS,
            f"{what}, {selected:,} keys selected; median of {g['samples']} steps; CPU {g['cpu_ms']:.1f} ms, "
            f"{g['cpu_ms'] / base['cpu_ms']:.2f}x the key drag's (wall {g['ms'] / base['ms']:.2f}x); "
            f"of it the rule alone (engine.edits, planned once per gesture as the studio calls it) "
            f"{f['rule_ms'][name]:.2f} ms CPU ({f['rule_full_ms'][name]:.2f} ms from scratch)"))
    rows.append(Row(f"Euler filter, the rule alone ({where})", f["rule_ms"]["euler"], "ms", "", None,
                    f"engine.edits.filters.euler_filter on {counts['filter_keys']:,} selected keys "
                    "(3 objects), CPU time; it changes nothing on this capture (already continuous), so "
                    "nothing is redrawn"))
    return rows


def run() -> list[Row]:
    """Measure each keys mode in a child process; the rows for docs/benchmarks.md."""
    from benchmarks.bench_studio import CMU

    if not CMU.is_file():
        raise RuntimeError(f"{CMU} is not there")
    rows: list[Row] = []
    for keys in KEYS:
        rows += rows_for(keys, _child(keys))
    return rows


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) == 2 and args[0] == "--measure":
        print(json.dumps(measure(args[1])), flush=True)
        return 0
    for row in run():
        print(f"{row.name}: {row.value:.3g} {row.unit} (budget {row.budget}) {row.note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
