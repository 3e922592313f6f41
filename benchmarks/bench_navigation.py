"""Issue 26's navigation and preset gestures on ``../shared/data/cmu-01_01.bvh``, beside a key drag.

In a child process under Xvfb (llvmpipe), the studio at 1600x1000 on the capture (import
defaults, shape rate 0.01, :data:`benchmarks.bench_studio.CAPTURE_SELECTED` selected), each
step timed from its Qt event until the curve editor and the viewport have repainted and GL
has finished, by the wall clock and by the process's CPU time (``time.process_time``, every
thread: llvmpipe's rasteriser threads too):

- **key drag step** (the baseline, measured in the same run): a mouse move on a dragged key handle;
- **jump to the next / previous key**: Up / Down on the plot with no key selected (the playhead
  moves: the viewport draws the new frame, the plots move their playhead line);
- **tick drag step**: a mouse move while a dope-strip tick is dragged (every shown key of that
  frame moves in time: an edit), and for comparison the same keys dragged in time by one of
  their handles in the curves;
- **user preset applied**: the Emphasis panel's preset menu applying a saved preset file (read,
  applied, one undo step), two presets alternately;
- **body-part preset applied**: the current rates on the arms, then on the legs, alternately.

``.venv/bin/python -m benchmarks.bench_navigation`` prints the rows; ``bench_studio`` includes them.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from benchmarks.bench_studio import (
    CAPTURE_SELECTED,
    CMU,
    ROOT,
    SLIDER_BUDGET_MS,
    StepClock,
    _environment,
    _open_studio,
)
from benchmarks.common import Row

REPEATS = 31
WARMUP = 4


def _child_command(*args: str) -> list[str]:
    from benchmarks import bench_studio

    command = bench_studio._child_command(*args)
    return [*command[:command.index("benchmarks.bench_studio")], "benchmarks.bench_navigation",
            *command[command.index("benchmarks.bench_studio") + 1:]]


def measure() -> dict[str, Any]:
    """In a process with a display: the figures of every gesture (see the module docstring)."""
    from PySide6.QtCore import QEvent, QPointF, Qt
    from PySide6.QtGui import QKeyEvent, QMouseEvent
    from PySide6.QtWidgets import QApplication

    from engine.edits.dope_sheet import keys_at
    from engine.formats.io import load_motion
    from engine.model.presets import preset_file_name, preset_of, save_preset_file
    from engine.model.settings import EmphasisSettings

    motion = load_motion(CMU)
    motion = motion.with_settings(motion.settings.updated(shape_rate=0.01))
    app, window, counter, finish_gl = _open_studio(motion, CMU.name, CAPTURE_SELECTED)
    document, viewport, editor = window.document, window.viewport, window.curve_editor
    editor_view = editor.plot.viewport()
    figures: dict[str, Any] = {}

    clock = StepClock(app, viewport, counter, finish_gl)
    settle = clock.settle

    def timed(step: Any) -> tuple[float, float]:
        return clock.timed(step, (editor_view,))

    def record(name: str, steps: list[Any], before: Any = None) -> None:
        """Time each of ``steps``; ``before()`` (untimed, settled) runs ahead of each."""
        clock.record(figures, name, steps, (editor_view,), WARMUP, before)

    left, none = Qt.MouseButton.LeftButton, Qt.MouseButton.NoButton

    def send(widget: Any, kind: Any, pos: Any, button: Any, buttons: Any) -> None:
        event = QMouseEvent(kind, pos, QPointF(widget.mapToGlobal(pos.toPoint())), button, buttons,
                            Qt.KeyboardModifier.NoModifier)
        QApplication.sendEvent(widget, event)

    def pixel(plot: Any, x: float, y: float) -> QPointF:
        return QPointF(plot.mapFromScene(plot.getViewBox().mapViewToScene(QPointF(x, y))))

    settle()
    lo, hi = document.motion.frame_range()
    # The baseline: a key drag, as bench_studio's (a key of the first shown curve, moved in value).
    key = editor.shown_channels()[0]
    channel = document.motion.rotations[key]
    index = min(range(len(channel)), key=lambda i: abs(float(channel.times[i]) - (lo + 0.55 * (hi - lo))))
    start = pixel(editor.plot, float(channel.times[index]), float(channel.values[index]))
    send(editor_view, QEvent.Type.MouseButtonPress, start, left, left)
    send(editor_view, QEvent.Type.MouseMove, QPointF(start.x(), start.y() - 12.0), none, left)
    settle()
    if not editor.dragging():
        raise RuntimeError("the key drag did not start")
    moves = [QPointF(start.x(), start.y() - 14.0 - 3.0 * (i % 9)) for i in range(REPEATS + WARMUP)]
    record("key_drag", [lambda p=p: send(editor_view, QEvent.Type.MouseMove, p, none, left) for p in moves])
    send(editor_view, QEvent.Type.MouseButtonRelease, moves[-1], left, none)
    document.undo_stack.setIndex(0)
    editor.set_key_selection(set())
    settle()

    # Jumps: Up / Down on the plot, no key selected.
    editor.plot.setFocus()
    window.playhead.set_frame(round(lo + 0.4 * (hi - lo)))
    settle()

    def key_press(k: Any) -> None:
        event = QKeyEvent(QEvent.Type.KeyPress, k, Qt.KeyboardModifier.NoModifier)
        QApplication.sendEvent(editor.plot, event)

    record("jump", [lambda k=(Qt.Key.Key_Up if i % 2 == 0 else Qt.Key.Key_Down): key_press(k)
                    for i in range(REPEATS + WARMUP)])

    # A tick drag on the dope strip: a key frame in the middle of the shown channels.
    strip = editor.dope_strip
    strip_view = strip.plot.viewport()
    times = strip.ticks.times
    tick = float(times[min(range(times.size), key=lambda i: abs(float(times[i]) - (lo + 0.5 * (hi - lo))))])
    press = pixel(strip.plot, tick, 0.0)
    send(strip_view, QEvent.Type.MouseButtonPress, press, left, left)
    frame_px = abs(pixel(strip.plot, tick + 1.0, 0.0).x() - press.x())
    send(strip_view, QEvent.Type.MouseMove, QPointF(press.x() + 6.0, press.y()), none, left)
    settle()
    if not editor.dragging():
        raise RuntimeError("the tick drag did not start")
    moved = len(editor.selected_keys)
    tick_moves = [QPointF(press.x() + frame_px * (1 + i % 2), press.y()) for i in range(REPEATS + WARMUP)]
    record("tick_drag", [lambda p=p: send(strip_view, QEvent.Type.MouseMove, p, none, left)
                         for p in tick_moves])
    send(strip_view, QEvent.Type.MouseButtonRelease, tick_moves[-1], left, none)
    figures["tick_keys"] = moved
    document.undo_stack.setIndex(0)
    settle()
    # The same keys dragged in time by one of their handles in the curves (a column, K).
    column = keys_at(document.motion, editor.editable_channels(), tick)
    editor.set_key_selection(column)
    ref = min(column)
    grab = pixel(editor.plot, float(document.motion.rotations[ref[0]].times[ref[1]]),
                 float(document.motion.rotations[ref[0]].values[ref[1]]))
    send(editor_view, QEvent.Type.MouseButtonPress, grab, left, left)
    send(editor_view, QEvent.Type.MouseMove, QPointF(grab.x() + 6.0, grab.y()), none, left)
    settle()
    if not editor.dragging():
        raise RuntimeError("the column drag did not start")
    key_px = abs(pixel(editor.plot, tick + 1.0, 0.0).x() - pixel(editor.plot, tick, 0.0).x())
    column_moves = [QPointF(grab.x() + key_px * (1 + i % 2), grab.y()) for i in range(REPEATS + WARMUP)]
    record("column_drag", [lambda p=p: send(editor_view, QEvent.Type.MouseMove, p, none, left)
                           for p in column_moves])
    send(editor_view, QEvent.Type.MouseButtonRelease, column_moves[-1], left, none)
    document.undo_stack.setIndex(0)
    editor.set_key_selection(set())
    settle()

    # User presets: two files, applied alternately from the panel's menu.
    presets = window.emphasis_panel.user_presets
    presets.folder = Path(tempfile.mkdtemp(prefix="bench-presets-"))
    paths = []
    for name, rates in (("soft", (0.3, 0.2)), ("loud", (0.8, 0.9))):
        preset = preset_of(document.motion.with_settings(EmphasisSettings(t_rate=rates[0], a_rate=rates[1],
                                                                           shape_rate=0.01)), name)
        path = presets.folder / preset_file_name(name)
        save_preset_file(path, preset)
        paths.append(path)
    record("user_preset", [lambda p=paths[i % 2]: presets.apply(p) for i in range(REPEATS + WARMUP)])
    base = document.undo_stack.index()

    def back() -> None:  # each body-part apply starts from the same motion
        document.undo_stack.setIndex(base)

    record("body_part", [lambda part=("arms" if i % 2 == 0 else "legs"): presets.apply_body_part(part)
                         for i in range(REPEATS + WARMUP)], before=back)
    figures["keys"] = sum(len(c) for c in document.motion.rotations.values())
    document.undo_stack.setClean()
    window.close()
    return figures


_ROWS = (
    ("key_drag", "key drag step (baseline, same run)", True),
    ("jump", "jump to the next / previous key (Up / Down)", False),
    ("tick_drag", "dope-strip tick drag step", True),
    ("column_drag", "the same keys dragged in time by a key handle (for comparison)", True),
    ("user_preset", "user preset applied from the preset menu", True),
    ("body_part", "body-part preset applied (arms / legs)", True),
)


def navigation_rows() -> list[Row]:
    """The rows (none without the capture); measured in a child process."""
    if not CMU.is_file():
        return []
    done = subprocess.run(_child_command("--measure"), capture_output=True, text=True, cwd=ROOT,
                          env=_environment(), timeout=900)
    if done.returncode != 0:
        raise RuntimeError(f"navigation benchmark failed: {done.stderr.strip().splitlines()[-1:]}")
    figures = json.loads([ln for ln in done.stdout.splitlines() if ln.startswith("{")][-1])
    base = figures["key_drag"]
    rows = []
    for key, label, edit in _ROWS:
        f = figures[key]
        extra = (f"; {figures['tick_keys']} keys (one per shown channel) move per step"
                 if key in ("tick_drag", "column_drag") else "")
        rows.append(Row(
            f"{label} (CMU 01_01)", f["ms"], "ms", f"< {SLIDER_BUDGET_MS:g} ms" if edit else "",
            f["ms"] < SLIDER_BUDGET_MS if edit else None,
            f"from the Qt event until the curve editor and the viewport have repainted, GL finished; "
            f"median of {f['samples']} steps; CPU time {f['cpu_ms']:.1f} ms (all threads), "
            f"{f['cpu_ms'] / base['cpu_ms']:.2f}x the key drag's {base['cpu_ms']:.1f} ms in the same run"
            f"{extra}; {figures['keys']:,} keys, 3 objects shown, window 1600x1000"))
    return rows


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if args == ["--measure"]:
        print(json.dumps(measure()), flush=True)
        return 0
    for row in navigation_rows():
        print(f"{row.name}: {row.value:.3g} {row.unit} (budget {row.budget or '-'}) {row.note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
