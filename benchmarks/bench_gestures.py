"""The gestures of issue 26's helper "gestures" on ``../shared/data/cmu-01_01.bvh``, under Xvfb
with Mesa's llvmpipe, each beside a key drag measured in the same process (as
``bench_curve_tools``: keys ``poses``, shape rate 0.01, three objects selected
(:data:`benchmarks.bench_studio.CAPTURE_SELECTED`, 9 curves shown), window 1600x1000). Each step
is timed from its mouse move until the curve editor and the viewport have repainted and GL has
finished, in wall time and in CPU time (``time.process_time``: every thread, llvmpipe's
included); each row is the median over the steps, its note the ratio of the CPU medians against
its baseline's:

- the **modal mouse tween** (``app.studio.curves.modal_tween``: Shift+Alt+1..4), a mouse move with
  no button held, tween and push/pull, on every other key of one shown channel (against a
  one-key drag) and of the 9 shown channels (against a drag of one key on each of them, and the
  tween bar's slider on the same keys); Blender's other Blend entries (Alt+D: Blend offset, Shear
  keys, Time offset; ``engine.edits.blend_tools``) on the 9 shown channels' keys;
- with every key Bézier, the **handle drag** of one handle (against a one-key drag) and of 36
  selected handles on the 9 shown channels (``app.studio.curves.handle_selection``; against a
  drag of one key on each channel), and the engine's share of a step (the drag rule,
  ``EditSession.emphasize``, the dragged channels' emphasised curves on a 1,000-sample grid).

Runs in a child process (under ``xvfb-run`` when no DISPLAY is set).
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

from benchmarks.common import Row

TITLE = "Studio: the modal mouse tween and multi-handle drags on CMU 01_01 (llvmpipe, beside key drags)"
COMMAND = ".venv/bin/python -m benchmarks.run bench_gestures"
BUDGET_MS = 16.0
STEPS, WARMUP = 30, 3


def _child() -> dict[str, Any]:
    from benchmarks.bench_studio import ROOT, XVFB_SCREEN, _environment

    command = [sys.executable, "-m", "benchmarks.bench_gestures", "--measure"]
    if not os.environ.get("DISPLAY"):
        if shutil.which("xvfb-run") is None:
            raise RuntimeError("no DISPLAY and no xvfb-run (run `make system-deps`)")
        command = ["xvfb-run", "-a", "-s", XVFB_SCREEN, *command]
    done = subprocess.run(command, capture_output=True, text=True, cwd=ROOT, env=_environment(), timeout=900)
    if done.returncode != 0:
        raise RuntimeError(f"gestures benchmark failed: {done.stderr.strip().splitlines()[-1:]}")
    result: dict[str, Any] = json.loads([ln for ln in done.stdout.splitlines() if ln.startswith("{")][-1])
    return result


def measure() -> dict[str, Any]:  # noqa: C901, PLR0915 (one scripted session)
    """In a process with a display: every gesture's steps and baselines (module docstring)."""
    import numpy as np
    from PySide6.QtCore import QEvent, QPointF, Qt
    from PySide6.QtGui import QMouseEvent
    from PySide6.QtWidgets import QApplication, QStyle, QStyleOptionSlider

    from benchmarks.bench_handles import all_bezier
    from benchmarks.bench_studio import CAPTURE_SELECTED, CMU, StepClock, _open_studio
    from engine.edits.blend_tools import SPECS, blend_keys
    from engine.edits.drag import DragSession
    from engine.edits.handle_group import HandlesDrag
    from engine.edits.handles import HandleDrag
    from engine.edits.slider import SliderState
    from engine.edits.tween import tween_keys
    from engine.formats.bvh import load_bvh
    from engine.incremental.session import EditSession
    from engine.model.curves import PackedCurves

    motion = load_bvh(CMU, "poses")
    motion = motion.with_settings(motion.settings.updated(shape_rate=0.01))
    app, window, counter, finish_gl = _open_studio(motion, CMU.name, CAPTURE_SELECTED)
    document, viewport, editor = window.document, window.viewport, window.curve_editor
    view = editor.plot.viewport()
    clock = StepClock(app, viewport, counter, finish_gl)
    settle = clock.settle
    figures: dict = {}
    left, none = Qt.MouseButton.LeftButton, Qt.MouseButton.NoButton
    press, move, release = QEvent.Type.MouseButtonPress, QEvent.Type.MouseMove, QEvent.Type.MouseButtonRelease

    def send(kind, pos, button, buttons, widget=view):
        ev = QMouseEvent(kind, pos, QPointF(widget.mapToGlobal(pos.toPoint())), button, buttons,
                         Qt.KeyboardModifier.NoModifier)
        QApplication.sendEvent(widget, ev)

    def pixel(x, y):
        return QPointF(editor.plot.mapFromScene(editor.plot.getViewBox().mapViewToScene(QPointF(x, y))))

    def record(name, steps):
        clock.record(figures, name, steps, (view,), WARMUP)

    def key_drag(name, every_channel=False):
        key = editor.shown_channels()[0]
        channel = document.motion.rotations[key]
        lo, hi = document.motion.frame_range()
        index = int(np.argmin(np.abs(channel.times - (lo + 0.55 * (hi - lo)))))
        keys = {(key, index)}
        if every_channel:  # one key on every shown channel, nearest the grabbed one's frame
            for k in editor.editable_channels():
                ch = document.motion.rotations[k]
                keys.add((k, int(np.argmin(np.abs(ch.times - channel.times[index])))))
        editor.set_key_selection(keys)
        settle()
        start = pixel(float(channel.times[index]), float(channel.values[index]))
        send(press, start, left, left)
        send(move, QPointF(start.x(), start.y() - 12.0), none, left)
        settle()
        if not editor.dragging():
            raise RuntimeError("the key drag did not start")
        moves = [QPointF(start.x(), start.y() - 14.0 - 3.0 * (i % 9)) for i in range(STEPS + WARMUP)]
        record(name, [lambda p=p: send(move, p, none, left) for p in moves])
        send(release, moves[-1], left, none)
        settle()
        document.undo_stack.undo()
        settle()


    cycle = [*range(1, 11), *range(9, 1, -1)]

    # 1. Key drag (baseline) and the modal tween, pchip keys.
    key_drag("key_drag")
    key_drag("key_drag_9_channels", every_channel=True)
    base = document.motion
    shown = editor.editable_channels()
    chosen = {(k, i) for k in shown for i in range(1, len(base.rotations[k]) - 1, 2)}
    first = shown[0]
    one = {(first, i) for i in range(1, len(base.rotations[first]) - 1, 2)}
    rule = {}
    for label, keys in (("all_shown", chosen), ("one_channel", one)):
        for tool in ("tween", "push"):
            editor.set_key_selection(keys)
            settle()
            x0 = view.width() / 2.0
            send(move, QPointF(x0, view.height() / 2.0), none, none)
            if not editor.modal_tween.start(tool):
                raise RuntimeError("the modal tween did not start")
            settle()
            y = view.height() / 2.0
            moves = [QPointF(x0 + 3.0 * cycle[i % len(cycle)], y) for i in range(STEPS + WARMUP)]
            record(f"modal_{tool}_{label}", [lambda p=p: send(move, p, none, none) for p in moves])
            editor.modal_tween.cancel()
            settle()
            if document.motion is not base:
                raise RuntimeError("cancelling the modal tween did not give the motion back")
            cpu = []
            state = SliderState.start(0.0)
            for c in cycle:
                t0 = time.process_time()
                tween_keys(base, keys, tool, state.moved(3.0 * c).amount())
                cpu.append(time.process_time() - t0)
            rule[f"modal_{tool}_{label}"] = statistics.median(cpu) * 1e3
    # Blender's other Blend entries (engine.edits.blend_tools) on the shown channels' keys, same run.
    for tool in BLEND_ROWS:
        spec = SPECS[tool]
        editor.set_key_selection(chosen)
        settle()
        x0 = view.width() / 2.0
        send(move, QPointF(x0, view.height() / 2.0), none, none)
        if not editor.modal_tween.start(tool):
            raise RuntimeError(f"the modal {tool} did not start")
        settle()
        y = view.height() / 2.0
        moves = [QPointF(x0 + 3.0 * cycle[i % len(cycle)], y) for i in range(STEPS + WARMUP)]
        record(f"modal_{tool}_all_shown", [lambda p=p: send(move, p, none, none) for p in moves])
        editor.modal_tween.cancel()
        settle()
        if document.motion is not base:
            raise RuntimeError(f"cancelling the modal {tool} did not give the motion back")
        cpu = []
        state = SliderState.start(0.0, low=spec.low, high=spec.high, at=spec.start, percent=spec.percent)
        for c in cycle:
            t0 = time.process_time()
            blend_keys(base, chosen, tool, state.moved(3.0 * c).amount())
            cpu.append(time.process_time() - t0)
        rule[f"modal_{tool}_all_shown"] = statistics.median(cpu) * 1e3
    # The tween bar's slider on the same keys (the existing gesture), same run.
    bar = editor.curve_tools.tween_bar
    slider = bar.slider
    option = QStyleOptionSlider()
    slider.initStyleOption(option)
    centre = QPointF(slider.style().subControlRect(QStyle.ComplexControl.CC_Slider, option,
                                                   QStyle.SubControl.SC_SliderHandle, slider).center())
    for label, keys in (("all_shown", chosen), ("one_channel", one)):
        editor.set_key_selection(keys)
        settle()
        bar.set_tool("push")
        send(press, centre, left, left, slider)
        if not bar.gesture_open():
            raise RuntimeError("the tween gesture did not open")
        px = slider.width() / 100.0
        moves = [QPointF(centre.x() + px * cycle[i % len(cycle)], centre.y()) for i in range(STEPS + WARMUP)]
        record(f"bar_push_{label}", [lambda p=p: send(move, p, none, left, slider) for p in moves])
        send(release, moves[-1], left, none, slider)
        settle()
        document.undo_stack.undo()
        settle()
    figures["counts"] = {"all_shown": len(chosen), "one_channel": len(one), "channels": len(shown)}

    # 2. All keys Bézier: key drag again, one handle drag, a drag of many selected handles.
    document.apply(all_bezier(base), "all Bézier")
    settle()
    key_drag("key_drag_bezier")
    key_drag("key_drag_bezier_9_channels", every_channel=True)
    bez = document.motion
    key = editor.shown_channels()[0]
    channel = bez.rotations[key]
    lo, hi = bez.frame_range()
    index = int(np.argmin(np.abs(channel.times - (lo + 0.55 * (hi - lo)))))
    t_mid = float(channel.times[index])
    picked = set()
    for k in shown:  # the keys nearest the grabbed one's frame on every shown channel, two each
        ch = bez.rotations[k]
        j = int(np.argmin(np.abs(ch.times - t_mid)))
        picked |= {(k, j), (k, min(j + 1, len(ch) - 1))}
    picked.add((key, index))
    editor.view_box.setXRange(float(channel.times[max(index - 3, 0)]),
                              float(channel.times[min(index + 3, len(channel) - 1)]), padding=0.1)
    settle()

    def handle_drag(name, handles):
        editor.set_key_selection({ref for ref, _s in handles} | {(key, index)})
        settle()
        editor.handle_selection.set_selected(frozenset(handles))
        settle()
        grabbed = ((key, index), "right")
        start = pixel(*editor.bezier_handles.end_point(*grabbed))
        send(press, start, left, left)
        send(move, QPointF(start.x(), start.y() - 12.0), none, left)
        settle()
        drag = editor.bezier_handles.drag
        if drag is None:
            raise RuntimeError("the handle drag did not start")
        moves = [QPointF(start.x(), start.y() - 14.0 - 3.0 * (i % 9)) for i in range(STEPS + WARMUP)]
        record(name, [lambda p=p: send(move, p, none, left) for p in moves])
        send(release, moves[-1], left, none)
        settle()
        n = len(drag.handles)
        document.undo_stack.undo()
        settle()
        return n

    n_one = handle_drag("handle_drag_one", [((key, index), "right")])
    many = [(ref, side) for ref in sorted(picked) for side in ("left", "right")]
    n_many = handle_drag("handle_drag_many", many)
    figures["counts"].update({"handles_one": n_one, "handles_many": n_many,
                              "handle_channels": len({r[0] for r, _s in many})})

    # Engine share, the same run: the drag rule + EditSession.emphasize + the dragged channels' curves.
    grid = np.linspace(lo, hi, 1000)
    session = EditSession()
    session.emphasize(bez)
    offsets = np.tile(np.linspace(-5.0, 5.0, 16), 10)

    def share(make_motion, channels, packed=False):
        cpu = []
        for i, dv in enumerate(offsets[:41 + 5]):
            t0 = time.process_time()
            moved = make_motion(float(dv))
            result = session.emphasize(moved)
            if packed:  # as the curve editor samples them: one packed evaluation
                PackedCurves.from_channels([result.emphasised.channel(result.keys.index(k))
                                            for k in channels]).evaluate(grid, moved.interpolant)
            else:
                for k in channels:
                    result.channel(*k).emphasised.evaluate(grid, moved.interpolant)
            if i >= 5:
                cpu.append(time.process_time() - t0)
        return statistics.median(cpu) * 1e3

    kd = DragSession.start(bez, {(key, index)}, (key, index))
    hd = HandleDrag.start(bez, (key, index), "right")
    gd = HandlesDrag.start(bez, many, ((key, index), "right"))
    chs = sorted({r[0] for r, _s in many})
    engine = {}
    for _round in range(2):  # alternate, keep the second
        engine["key_drag"] = share(lambda dv: kd.moved(0.0, dv), [key])
        engine["handle_one"] = share(lambda dv: hd.moved(0.0, dv), [key])
        engine["handles_many"] = share(lambda dv: gd.moved(0.0, dv), chs)
        engine["handles_many_packed"] = share(lambda dv: gd.moved(0.0, dv), chs, packed=True)
    cpu = []
    for dv in offsets[:46]:
        t0 = time.process_time()
        gd.moved(0.0, float(dv))
        cpu.append(time.process_time() - t0)
    engine["HandlesDrag.moved alone"] = statistics.median(cpu[5:]) * 1e3
    figures["rule_ms"] = rule
    figures["engine_ms"] = engine
    document.undo_stack.setClean()
    window.close()
    return figures


#: Blender's other Blend entries measured as modal gestures (engine.edits.blend_tools).
BLEND_ROWS = ("blend_offset", "shear", "time_offset")
#: The figures' rows: (name, label, baseline, keys or handles count name).
GESTURES = (
    ("modal_tween_one_channel", "modal tween step: tween, one channel's keys", "key_drag", "one_channel"),
    ("modal_push_one_channel", "modal tween step: push / pull, one channel's keys", "key_drag",
     "one_channel"),
    ("modal_tween_all_shown", "modal tween step: tween, the 9 shown channels' keys", "key_drag_9_channels",
     "all_shown"),
    ("modal_push_all_shown", "modal tween step: push / pull, the 9 shown channels' keys",
     "key_drag_9_channels", "all_shown"),
    ("modal_blend_offset_all_shown", "modal Blend offset step (Alt+D), the 9 shown channels' keys",
     "key_drag_9_channels", "all_shown"),
    ("modal_shear_all_shown", "modal Shear keys step (Alt+D), the 9 shown channels' keys",
     "key_drag_9_channels", "all_shown"),
    ("modal_time_offset_all_shown", "modal Time offset step (Alt+D), the 9 shown channels' keys",
     "key_drag_9_channels", "all_shown"),
    ("bar_push_all_shown", "tween bar slider step: push / pull, the same keys (for comparison)",
     "key_drag_9_channels", "all_shown"),
    ("handle_drag_one", "handle drag step: one handle, every key Bézier", "key_drag_bezier", "handles_one"),
    ("handle_drag_many", "handle drag step: 36 selected handles on the 9 shown channels, every key Bézier",
     "key_drag_bezier_9_channels", "handles_many"),
)
BASELINES = {
    "key_drag": "key drag step: one key (baseline)",
    "key_drag_9_channels": "key drag step: one key on each of the 9 shown channels (baseline)",
    "key_drag_bezier": "key drag step: one key, every key Bézier (baseline)",
    "key_drag_bezier_9_channels": "key drag step: one key on each of the 9 shown channels, every key Bézier "
                                  "(baseline)",
}


def rows_for(f: dict[str, Any]) -> list[Row]:
    """The rows of the figures :func:`measure` returns."""
    where = "CMU 01_01, keys poses"
    counts = f["counts"]
    rows = [Row(f"{label} ({where})", f[name]["ms"], "ms", f"< {BUDGET_MS:g} ms",
                f[name]["ms"] < BUDGET_MS,
                f"median of {f[name]['samples']} steps; CPU {f[name]['cpu_ms']:.1f} ms")
            for name, label in BASELINES.items()]
    for name, label, base, count in GESTURES:
        g, b = f[name], f[base]
        what = ("handle" + "s" * (counts[count] != 1) if count.startswith("handles")
                else "key" + "s" * (counts[count] != 1) + " selected")
        note = (f"{counts[count]:,} {what}; median of {g['samples']} steps; CPU {g['cpu_ms']:.1f} ms, "
                f"{g['cpu_ms'] / b['cpu_ms']:.2f}x its baseline's ({base.replace('_', ' ')}; wall "
                f"{g['ms'] / b['ms']:.2f}x)")
        if name in f["rule_ms"]:
            blend = any(name == f"modal_{tool}_all_shown" for tool in BLEND_ROWS)
            module = "blend_tools" if blend else "tween"
            note += f"; of it the rule alone (engine.edits.{module}) {f['rule_ms'][name]:.2f} ms CPU"
        rows.append(Row(f"{label} ({where})", g["ms"], "ms", f"< {BUDGET_MS:g} ms", g["ms"] < BUDGET_MS,
                        note))
    engine = f["engine_ms"]
    for name, label in (("key_drag", "a one-key drag (baseline)"), ("handle_one", "a one-handle drag"),
                        ("handles_many", "a 36-handle drag on 9 channels")):
        rows.append(Row(f"engine share of {label}: the rule + EditSession.emphasize + the curves",
                        engine[name], "ms", f"< {BUDGET_MS:g} ms", engine[name] < BUDGET_MS,
                        "CPU; the dragged channels' emphasised curves on a 1,000-sample grid"))
    if "handles_many_packed" in engine:
        rows.append(Row("engine share of a 36-handle drag on 9 channels, the curves as the curve editor "
                        "samples them", engine["handles_many_packed"], "ms", f"< {BUDGET_MS:g} ms",
                        engine["handles_many_packed"] < BUDGET_MS,
                        "CPU; the same step, the 9 curves in one packed evaluation on the 1,000-sample grid "
                        "(PackedCurves.from_channels of result.emphasised's channels) instead of one "
                        "result.channel(...).emphasised.evaluate each"))
    return rows


def run() -> list[Row]:
    """Measure in a child process; the rows for docs/benchmarks.md."""
    from benchmarks.bench_studio import CMU

    if not CMU.is_file():
        raise RuntimeError(f"{CMU} is not there")
    return rows_for(_child())


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if args == ["--measure"]:
        print(json.dumps(measure()), flush=True)
        return 0
    for row in run():
        print(f"{row.name}: {row.value:.3g} {row.unit} (budget {row.budget}) {row.note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
