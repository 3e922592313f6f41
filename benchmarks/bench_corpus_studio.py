"""Whole-studio edit steps and playback on every motion file of ``../shared/data`` (the BVH and
glTF files found there when it runs: :func:`corpus_files`), under Xvfb with Mesa's llvmpipe.

``bench_studio`` and ``bench_gestures`` time the studio's steps on the CMU capture and a
synthetic rig; ``corpus_steps`` times only the engine's share on every file. This module times
the whole step, from the input event until the curve editor (or the size plot) and the
viewport have repainted and GL has finished, on each file as a user opens it: read by the
studio's own reader (``app.studio.main_window.load_motion_file``, the import defaults: keys
``poses``, the file's own rates), the window built on that file as ``emphasis studio FILE``
builds it (a glTF file's skinned character drawn, the studio's default), 1600x1000, three
objects selected (:func:`selected_objects`: the left upper arm and forearm and the right upper
leg, found by their names on any rig; ``bench_studio``'s CMU selection).

Each file's gestures, with real input events (:class:`benchmarks.bench_studio.StepClock`
times each step in wall and CPU time, ``time.process_time``: every thread, llvmpipe's
included; each row is the median over the steps after a warm-up, CPU in its note):

- a **one-key drag** (press on a key handle of the first shown curve, mouse moves);
- the **a_rate slider** and the **shape-rate slider** (press on the slider's handle, mouse moves;
  one undo step on release);
- a **modal grab**: A (every shown key selected), G, mouse moves without a button, Escape;
- the **tween bar**'s slider (tool ``tween``) on every other key of the shown channels
  (press on its handle, mouse moves);
- where a character is drawn (a glTF file's skinned mesh), the **a_rate slider** again with
  View > Draw boxes on, for comparison (not judged): what drawing the character costs a step;
- **playback**: distinct frames the viewport drew per second in the studio's event loop
  (:func:`benchmarks.bench_studio.playback_figures`), budget 60 frames/s, or 95 % of the file's
  own rate where that is lower (the playhead never shows more frames than the motion has).

The files are measured in :data:`ROUNDS` rounds, interleaved (every file, then again), and each
figure is the median of the rounds' medians (the notes give every round's), as in
``bench_studio``: a few seconds of another process's load then move one round, not the figure.

A file that cannot be opened, or a gesture that cannot be done on it, gives a row saying so
(``nan``, not met; a gesture the file has nothing for, such as no keys to tween, is not
judged) rather than stopping the run. Each file is measured in its own child process (under
``xvfb-run`` when no DISPLAY is set). ``BENCH_CORPUS_STEPS`` sets the number of timed steps per
gesture (default :data:`STEPS`).

Every file, the rows printed (docs/benchmarks.md untouched): ``.venv/bin/python -m
benchmarks.bench_corpus_studio [MORE_FOLDERS]``. One file, one round, its figures as JSON (needs a
display: ``xvfb-run -a -s "-screen 0 1920x1200x24"`` before it): ``.venv/bin/python -m
benchmarks.bench_corpus_studio --measure FILE [STEPS]``.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from benchmarks.bench_studio import _rounds_note
from benchmarks.common import Row

TITLE = "Studio: edit steps and playback on every file of ../shared/data (llvmpipe)"
COMMAND = ".venv/bin/python -m benchmarks.run bench_corpus_studio"
BUDGET_MS = 16.0
PLAYBACK_BUDGET_FPS = 60.0
STEPS, WARMUP = 20, 3
#: Each file is measured this many times, the rounds interleaved over the files (see run()).
ROUNDS = 3
#: Playback of a file below 60 fps: at least this share of its own rate (every frame shown but
#: one in twenty; the count over 3 s loses one at its ends).
PLAYBACK_SHARE = 0.95
#: The environment variable that sets the timed steps per gesture (a quick check: 5).
STEPS_VARIABLE = "BENCH_CORPUS_STEPS"
CHILD_TIMEOUT_S = 300

#: The gestures' rows: (figure name, label, what one step is).
GESTURES = (
    ("key_drag", "key drag step: one key", "a mouse move on a dragged key handle of the first shown curve"),
    ("a_rate", "a_rate slider step", "a mouse move on the pressed a_rate slider (every emphasised curve "
                                     "changes)"),
    ("shape_rate", "shape-rate slider step", "a mouse move on the pressed shape-rate slider (the size plot "
                                             "changes)"),
    ("modal_grab", "modal grab step (A, G: every shown key)", "a mouse move (no button) during G with every "
                                                              "shown key selected"),
    ("tween_bar", "tween bar slider step (tween, every other shown key)",
     "a mouse move on the pressed tween bar slider, tool tween, every other key of the shown channels "
     "selected"),
)


class NotApplicableError(Exception):
    """A gesture the file gives nothing to do (say, no keys to tween): reported, not judged."""


def step_count() -> int:
    """Timed steps per gesture: :data:`STEPS_VARIABLE` when set, else :data:`STEPS`."""
    value = os.environ.get(STEPS_VARIABLE, "")
    return max(1, int(value)) if value.strip() else STEPS


def corpus_files(folders: Iterable[Path] = ()) -> list[Path]:
    """The BVH and glTF files of ``../shared/data`` and of ``folders``, by name within each."""
    from benchmarks.corpus_steps import CORPUS, SUFFIXES

    files: list[Path] = []
    for folder in (CORPUS, *folders):
        if folder.is_dir():
            files += sorted(p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in SUFFIXES)
    return list(dict.fromkeys(files))


def selected_objects(motion: Any) -> tuple[str, ...]:
    """Three objects to select on ``motion``'s rig, as ``bench_studio`` selects on CMU's
    (LeftArm, LeftForeArm, RightUpLeg), found by their names
    (:func:`engine.model.presets.body_part_of`): the first two objects of the left arm whose keys
    move, shoulders and clavicles left out, and the first of the right leg, hip joints left out;
    where the names give fewer, the objects whose keys move most make up three."""
    import numpy as np

    from engine.model.presets import body_part_of, name_words

    travel: dict[str, float] = {}
    for (obj, _axis), channel in motion.rotations.items():
        travel[obj] = travel.get(obj, 0.0) + float(np.ptp(channel.values))
    names = [n for n in motion.skeleton.names if travel.get(n, 0.0) > 0.0]
    skipped = {"shoulder", "clavicle", "collar", "hip"}

    def found(part: str, sides: set[str], count: int) -> list[str]:
        return [n for n in names if body_part_of(n) == part and set(name_words(n)) & sides
                and not set(name_words(n)) & skipped][:count]

    chosen = found("arms", {"l", "left"}, 2) + found("legs", {"r", "right"}, 1)
    for name in sorted(names, key=lambda n: -travel[n]):
        if len(chosen) >= 3:
            break
        if name not in chosen:
            chosen.append(name)
    return tuple(chosen)


# -- the measuring child ---------------------------------------------------------------------------

def measure(path: Path, steps: int | None = None) -> dict[str, Any]:  # noqa: C901, PLR0915 (one session)
    """In a process with a display: open ``path`` in the studio and time each gesture's steps
    (module docstring). Never raises for the file or a gesture: their errors are in the figures
    (``error`` for the file, a gesture's ``error`` or ``skipped``)."""
    import time

    from app.studio.main import configure_qt

    configure_qt()
    import numpy as np
    from PySide6.QtCore import QEvent, QPointF, Qt
    from PySide6.QtGui import QKeyEvent, QMouseEvent
    from PySide6.QtWidgets import QApplication, QStyle, QStyleOptionSlider

    from app.studio.main_window import load_motion_file
    from benchmarks.bench_studio import StepClock, _open_studio, playback_figures

    steps = steps or step_count()
    path = Path(path)
    figures: dict[str, Any] = {"file": path.name, "steps": {}}
    started = time.perf_counter()
    try:
        motion = load_motion_file(path)
    except Exception as exc:  # noqa: BLE001 (every failure to open is a finding, not a crash)
        figures["error"] = f"cannot open: {type(exc).__name__}: {exc}"
        return figures
    read_s = time.perf_counter() - started
    selected = selected_objects(motion)
    try:
        app, window, counter, finish_gl = _open_studio(motion, path.name, selected, path=path.resolve())
    except Exception as exc:  # noqa: BLE001
        figures["error"] = f"the studio did not open it: {type(exc).__name__}: {exc}"
        return figures
    document, viewport, editor = window.document, window.viewport, window.curve_editor
    plot, view, size_view = editor.plot, editor.plot.viewport(), window.size_plot.plot.viewport()
    clock = StepClock(app, viewport, counter, finish_gl)
    settle = clock.settle
    settle()
    lo, hi = motion.frame_range()
    figures.update({
        "read_s": read_s, "objects": len(motion.skeleton.names),
        "keys": sum(len(c) for c in motion.rotations.values()),
        "frames": int(round(hi - lo)) + 1, "fps": motion.fps, "selected": list(selected),
        "shown_channels": len(editor.shown_channels()),
        "shown_keys": sum(len(motion.rotations[k]) for k in editor.shown_channels()),
        "rates": [motion.settings.t_rate, motion.settings.a_rate, motion.settings.shape_rate],
        "character": viewport.mesh_shown(),
        "gl_renderer": viewport.ctx.info.get("GL_RENDERER", "?") if viewport.ctx is not None else "?",
    })
    counts: dict[str, int] = {}
    figures["counts"] = counts
    left, none = Qt.MouseButton.LeftButton, Qt.MouseButton.NoButton
    press, move, release = QEvent.Type.MouseButtonPress, QEvent.Type.MouseMove, QEvent.Type.MouseButtonRelease
    cycle = [*range(1, 11), *range(9, 1, -1)]

    def send(kind: Any, pos: Any, button: Any, buttons: Any, widget: Any = view) -> None:
        event = QMouseEvent(kind, pos, QPointF(widget.mapToGlobal(pos.toPoint())), button, buttons,
                            Qt.KeyboardModifier.NoModifier)
        QApplication.sendEvent(widget, event)

    def key(code: Any, text: str) -> None:
        event = QKeyEvent(QEvent.Type.KeyPress, code, Qt.KeyboardModifier.NoModifier, text)
        QApplication.sendEvent(plot, event)

    def pixel(x: float, y: float) -> Any:
        return QPointF(plot.mapFromScene(editor.view_box.mapViewToScene(QPointF(x, y))))

    def record(name: str, moves: list[Any], views: tuple[Any, ...], widget: Any = view,
               buttons: Any = left) -> None:
        timed = [lambda p=p: send(move, p, none, buttons, widget) for p in moves]
        clock.record(figures["steps"], name, timed, views, WARMUP)

    def handle_centre(slider: Any) -> Any:
        option = QStyleOptionSlider()
        slider.initStyleOption(option)
        return QPointF(slider.style().subControlRect(QStyle.ComplexControl.CC_Slider, option,
                                                     QStyle.SubControl.SC_SliderHandle, slider).center())

    opened = document.motion

    def one_undo_step(what: str) -> None:
        """The gesture, released, left one undo step and a changed motion (else its steps timed nothing)."""
        if document.undo_stack.index() != 1 or document.motion is opened:
            raise RuntimeError(f"the {what} left {document.undo_stack.index()} undo steps "
                               f"({'the motion unchanged' if document.motion is opened else 'changed'})")

    def key_drag() -> None:
        shown = editor.shown_channels()
        if not shown:
            raise NotApplicableError("no curve shown for the selected objects")
        channel_key = shown[0]
        channel = document.motion.rotations[channel_key]
        index = int(np.argmin(np.abs(channel.times - (lo + 0.55 * (hi - lo)))))
        start = pixel(float(channel.times[index]), float(channel.values[index]))
        send(press, start, left, left)
        send(move, QPointF(start.x(), start.y() - 12.0), none, left)  # the drag starts
        settle()
        if not editor.dragging():
            raise RuntimeError(f"the key drag did not start (a press on key {index} of {channel_key})")
        moves = [QPointF(start.x(), start.y() - 14.0 - 3.0 * (i % 9)) for i in range(steps + WARMUP)]
        record("key_drag", moves, (view,))
        send(release, moves[-1], left, none)
        settle()
        if editor.dragging():
            raise RuntimeError("the key drag did not end on release")
        one_undo_step("key drag")

    def rate_slider(field: str, views: tuple[Any, ...], name: str | None = None) -> None:
        name = name or field
        slider = window.emphasis_panel.rows[field].slider
        centre = handle_centre(slider)
        before = slider.value()
        send(press, centre, left, left, slider)
        if not slider.isSliderDown():
            raise RuntimeError(f"a press on the {field} slider's handle did not take it")
        px = slider.width() / 100.0  # 1 % of the slider per step: the value changes at every move
        direction = 1.0 if before <= (slider.minimum() + slider.maximum()) / 2 else -1.0
        moves = [QPointF(centre.x() + direction * px * cycle[i % len(cycle)], centre.y())
                 for i in range(steps + WARMUP)]
        record(name, moves, views, slider)
        send(release, moves[-1], left, none, slider)
        settle()
        one_undo_step(f"{field} slider")

    def modal_grab() -> None:
        (x0, x1), (y0, y1) = editor.view_box.viewRange()
        start = pixel(x0 + 0.6 * (x1 - x0), (y0 + y1) / 2.0)
        send(move, start, none, none)
        key(Qt.Key.Key_A, "a")
        settle()
        counts["modal_grab"] = len(editor.selected_keys)
        if not editor.selected_keys:
            raise NotApplicableError("A selected no keys (no editable shown channel)")
        key(Qt.Key.Key_G, "g")
        if not editor.transform.active:
            raise RuntimeError("G did not start the modal grab")
        moves = [QPointF(start.x() + 2.0 * (i % 7), start.y() - 14.0 - 3.0 * (i % 9))
                 for i in range(steps + WARMUP)]
        record("modal_grab", moves, (view,), buttons=none)
        key(Qt.Key.Key_Escape, "")
        settle()
        if editor.transform.active:
            raise RuntimeError("Escape did not end the modal grab")
        if document.motion is not opened or document.undo_stack.index() != 0:
            raise RuntimeError("Escape did not give the motion back after the modal grab")

    def tween_bar() -> None:
        base = document.motion
        keys = {(k, i) for k in editor.editable_channels() for i in range(1, len(base.rotations[k]) - 1, 2)}
        counts["tween_bar"] = len(keys)
        if not keys:
            raise NotApplicableError("no shown channel has a key between two others to tween")
        editor.set_key_selection(keys)
        settle()
        bar = editor.curve_tools.tween_bar
        bar.set_tool("tween")
        slider = bar.slider
        centre = handle_centre(slider)
        send(press, centre, left, left, slider)
        if not bar.gesture_open():
            raise RuntimeError("a press on the tween bar's slider did not open the gesture")
        px = slider.width() / 100.0
        moves = [QPointF(centre.x() + px * cycle[i % len(cycle)], centre.y()) for i in range(steps + WARMUP)]
        record("tween_bar", moves, (view,), slider)
        send(release, moves[-1], left, none, slider)
        settle()
        one_undo_step("tween bar")

    def recover() -> None:
        """After a failed gesture: no button held, no modal tool, the motion as opened."""
        for widget in (view, window.emphasis_panel.rows["a_rate"].slider,
                       window.emphasis_panel.rows["shape_rate"].slider, editor.curve_tools.tween_bar.slider):
            send(release, QPointF(1.0, 1.0), left, none, widget)
        if editor.transform.active:
            key(Qt.Key.Key_Escape, "")
        editor.curve_tools.tween_bar.cancel()
        settle()
        document.undo_stack.setIndex(0)
        editor.set_key_selection(set())
        settle()

    def a_rate_boxes() -> None:
        """The a_rate slider again with boxes drawn instead of the character (View > Draw boxes)."""
        window.boxes_action.setChecked(True)
        settle()
        try:
            if viewport.mesh_shown():
                raise RuntimeError("View > Draw boxes did not take the character away")
            rate_slider("a_rate", (view,), "a_rate_boxes")
        finally:
            window.boxes_action.setChecked(False)
            settle()

    gestures = [("key_drag", key_drag), ("a_rate", lambda: rate_slider("a_rate", (view,))),
                ("shape_rate", lambda: rate_slider("shape_rate", (size_view,))),
                ("modal_grab", modal_grab), ("tween_bar", tween_bar)]
    if viewport.mesh_shown():  # what the character costs a step: the same slider, boxes drawn
        gestures.append(("a_rate_boxes", a_rate_boxes))
    for name, gesture in gestures:
        try:
            gesture()
        except NotApplicableError as exc:
            figures["steps"][name] = {"skipped": str(exc)}
            recover()
        except Exception as exc:  # noqa: BLE001 (a gesture that fails is a finding: recorded, the rest go on)
            figures["steps"][name] = {"error": f"{type(exc).__name__}: {exc}"}
            recover()
        else:
            document.undo_stack.setIndex(0)  # each gesture on the motion as opened
            editor.set_key_selection(set())
            settle()
    try:
        figures["playback"] = playback_figures(app, window)
    except Exception as exc:  # noqa: BLE001
        figures["playback"] = {"error": f"{type(exc).__name__}: {exc}"}
    document.undo_stack.setClean()
    window.close()
    return figures


def _child(path: Path, steps: int | None = None) -> dict[str, Any]:
    """:func:`measure` on ``path`` in a child process; a child that fails gives the file's
    ``error`` (its last line of stderr), not an exception."""
    from benchmarks.bench_studio import ROOT, XVFB_SCREEN, _environment

    command = [sys.executable, "-m", "benchmarks.bench_corpus_studio", "--measure", str(path)]
    if steps is not None:
        command.append(str(steps))
    if not os.environ.get("DISPLAY"):
        if shutil.which("xvfb-run") is None:
            raise RuntimeError("no DISPLAY and no xvfb-run (run `make system-deps`)")
        command = ["xvfb-run", "-a", "-s", XVFB_SCREEN, *command]
    try:
        done = subprocess.run(command, capture_output=True, text=True, cwd=ROOT, env=_environment(),
                              timeout=CHILD_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return {"file": path.name, "error": f"the measuring process took over {CHILD_TIMEOUT_S} s"}
    lines = [ln for ln in done.stdout.splitlines() if ln.startswith("{")]
    if done.returncode != 0 or not lines:
        last = (done.stderr.strip().splitlines() or ["no output"])[-1]
        return {"file": path.name, "error": f"the measuring process failed (exit {done.returncode}): {last}"}
    result: dict[str, Any] = json.loads(lines[-1])
    return result


# -- the rows ----------------------------------------------------------------------------------------

def _opened_note(f: dict[str, Any]) -> str:
    t_rate, a_rate, shape_rate = f["rates"]
    drawn = "its character mesh drawn" if f["character"] else "boxes drawn (no character)"
    return (f"{f['objects']} objects, {f['keys']:,} keys, {f['frames']:,} frames at {f['fps']:g} fps as "
            f"the studio imports it (read in {f['read_s']:.2f} s; rates t {t_rate:g}, a {a_rate:g}, shape "
            f"{shape_rate:g}); selected {', '.join(f['selected'])} ({f['shown_channels']} curves, "
            f"{f['shown_keys']:,} keys shown); {drawn}; window 1600x1000, GL {f['gl_renderer']}")


def _gesture_row(name: str, g: dict[str, Any], what: str, judged: bool, tail: str = "") -> Row:
    """One gesture's row: its median wall time against the budget (when ``judged``), or why it
    was not measured (skipped: not judged; failed: not met)."""
    budget = f"< {BUDGET_MS:g} ms" if judged else ""
    if "skipped" in g:
        return Row(name, math.nan, "ms", budget, None, f"not measured: {g['skipped']}")
    if "error" in g:
        return Row(name, math.nan, "ms", budget, False if judged else None, f"failed: {g['error']}")
    note = f"{what}median of {g['samples']:.0f} steps, wall{_rounds_note(g)}; CPU {g['cpu_ms']:.1f} ms{tail}"
    return Row(name, g["ms"], "ms", budget, g["ms"] < BUDGET_MS if judged else None, note)


def file_rows(f: dict[str, Any]) -> list[Row]:
    """The rows of one file's figures (:func:`measure`)."""
    name = f["file"]
    if "error" in f:
        return [Row(f"{name}: not measured", math.nan, "", "opens", False, f["error"])]
    rows = [Row(f"{name}: as opened (keys on the selected objects' curves)", float(f["shown_keys"]), "keys",
                "", None, _opened_note(f))]
    for key, label, what in GESTURES:
        count = f.get("counts", {}).get(key)
        keys = f"{count:,} key{'s' * (count != 1)} selected; " if count is not None else ""
        rows.append(_gesture_row(f"{label} ({name})", f["steps"].get(key, {"error": "not run"}),
                                 f"{what}: {keys}", judged=True))
    boxes, mesh = f["steps"].get("a_rate_boxes"), f["steps"].get("a_rate", {})
    if boxes is not None:  # a file with a character: the same slider with boxes drawn
        cost = (f"; with the character {mesh['cpu_ms']:.1f} ms CPU: it costs "
                f"{mesh['cpu_ms'] - boxes['cpu_ms']:+.1f} ms a step" if "cpu_ms" in mesh and "cpu_ms" in boxes
                else "")
        rows.append(_gesture_row(f"a_rate slider step, boxes instead of the character ({name}; "
                                 "for comparison)", boxes, "View > Draw boxes on, the same slider moves: ",
                                 judged=False, tail=cost))
    p = f.get("playback", {"error": "not run"})
    row_name = f"playback: distinct frames shown per second ({name})"
    if "error" in p:
        return [*rows, Row(row_name, math.nan, "frames/s", f">= {PLAYBACK_BUDGET_FPS:g}", False,
                           f"failed: {p['error']}")]
    wanted = min(PLAYBACK_BUDGET_FPS, PLAYBACK_SHARE * p["motion_fps"])
    rounds = p.get("round_fps", [])
    each = (f"; the median of {len(rounds)} rounds (" + ", ".join(f"{v:.1f}" for v in rounds) + " frames/s)"
            if len(rounds) > 1 else "")
    rows.append(Row(row_name, p["playback_fps"], "frames/s", f">= {wanted:.3g}", p["playback_fps"] >= wanted,
                    f"3 s of playback of the {p['motion_fps']:g} fps file in the studio's event loop, frames "
                    f"counted as the viewport drew them (the budget: {PLAYBACK_BUDGET_FPS:g}, or "
                    f"{PLAYBACK_SHARE:.0%} of the file's rate if lower){each}; the status bar said "
                    f"{p['status_fps']:.1f} fps"))
    return rows


def rows_for(figures: dict[str, dict[str, Any]]) -> list[Row]:
    """The rows of every file's figures (file name -> :func:`measure`'s figures, or
    :func:`combine_file_rounds`'), in order."""
    return [row for f in figures.values() for row in file_rows(f)]


def combine_file_rounds(rounds: list[dict[str, Any]]) -> dict[str, Any]:
    """One file's figures of several rounds as one: every number the median of the rounds'
    (:func:`benchmarks.bench_studio.combine_rounds`), each gesture keeping its rounds' ``ms`` in
    ``round_ms`` and playback its ``round_fps``; a file, gesture or playback that failed or was
    skipped in any round is reported as in the first such round."""
    from benchmarks.bench_studio import combine_rounds

    failed = [r for r in rounds if "error" in r]
    if failed:
        return failed[0]
    combined: dict[str, Any] = {**rounds[0], "read_s": combine_rounds([r["read_s"] for r in rounds])}
    steps: dict[str, Any] = {}
    for name in rounds[0]["steps"]:
        gestures = [r["steps"].get(name, {"error": "not run in every round"}) for r in rounds]
        odd = [g for g in gestures if "ms" not in g]
        steps[name] = odd[0] if odd else {**combine_rounds(gestures), "round_ms": [g["ms"] for g in gestures]}
    combined["steps"] = steps
    plays = [r.get("playback", {"error": "not run"}) for r in rounds]
    odd = [p for p in plays if "playback_fps" not in p]
    combined["playback"] = odd[0] if odd else {**combine_rounds(plays),
                                                "round_fps": [p["playback_fps"] for p in plays]}
    return combined


def run(corpus: list[Path] | None = None) -> list[Row]:
    """Measure every file of the corpus, each in a child process per round, :data:`ROUNDS`
    rounds interleaved (a file that cannot be opened is not tried again); the rows for
    docs/benchmarks.md."""
    files = corpus_files(corpus or ())
    if not files:
        raise RuntimeError("no BVH or glTF file in ../shared/data")
    measured: dict[str, list[dict[str, Any]]] = {str(p): [] for p in files}
    for _round in range(ROUNDS):
        for path in files:
            done = measured[str(path)]
            if not any("error" in r for r in done):
                done.append(_child(path))
    return rows_for({name: combine_file_rounds(rounds) for name, rounds in measured.items()})


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) in (2, 3) and args[0] == "--measure":
        print(json.dumps(measure(Path(args[1]), int(args[2]) if len(args) == 3 else None)), flush=True)
        return 0
    for row in run([Path(a) for a in args]):
        print(f"{row.name}: {row.value:.3g} {row.unit} (budget {row.budget}) {row.note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
