"""Studio responsiveness on the CMU-sized synthetic skeleton, under Xvfb with Mesa's llvmpipe.

The motion is ``benchmarks.bench_engine.synthetic_motion`` (31 objects x 3 axes,
2,752 frames, a key every 8 frames) with a shape rate, so angle and shape
emphasis both run. Three objects are selected (9 curves and 3 size curves shown).

- slider to repaint: from a rate slider's value change (mid-drag) until the event
  loop has repainted the curve editor, the size plot and the viewport (paint events
  counted; the viewport's swap to the screen included) and GL has finished
  (``glFinish``): emphasis recomputed once, the shown curves redrawn, one viewport
  frame. Measured at shape rate 0.01 and again at 0.
- viewport frame at 1280x720: from a playhead frame change (which starts the frame)
  through the viewport's paintGL (engine poses at the frame and both figures drawn
  into the window's framebuffer), GL finished; the swap to the screen not included.
- launch to first paint: a fresh ``python -m app.studio.main FILE --first-paint-exit``
  process on that motion saved as JSON, timed from process start (in the parent)
  until it reports the viewport's first finished paint.

- gestures (issue 10), each step timed from its Qt event (a slider value, a mouse move
  on a dragged key handle) until the views it changes (curve editor or size plot) and
  the viewport have repainted, GL finished, at shape rate 0.01 with three objects
  selected in a 1600x1000 window: a key drag step, a shape-rate slider step, an a_rate
  slider step and a t_rate slider step while three objects have their own rates. On
  the synthetic rig always, and on ``../shared/data/cmu-01_01.bvh`` when it is there,
  imported with each keys mode of :data:`CAPTURE_KEYS` (the mode given explicitly, so
  the rows keep their meaning when the import default changes). Each gesture also
  gets a breakdown row: the part until the event returned, the engine alone
  (``emphasize_after``, shapes and the viewport's one-frame ``sample``, replayed on the
  same motions) and the engine without the incremental path (``emphasize``).
- playback of the capture: distinct frames the viewport drew per second in the
  studio's event loop, and what the status bar said.

The synthetic rig and each capture are measured in :data:`ROUNDS` rounds, interleaved,
and each figure is the median of the rounds' medians (the gestures' notes give every
round's): the machines are shared, and another process's load for a few seconds then
moves one round rather than the figure.

Everything runs in a child process (under ``xvfb-run`` when no DISPLAY is set) so
the benchmark runner's own process never creates a QApplication.
"""

from __future__ import annotations

import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common import Row

TITLE = "Studio: slider to repaint, viewport frame, launch (CMU-sized skeleton, llvmpipe)"
COMMAND = ".venv/bin/python -m benchmarks.run bench_studio"
SLIDER_BUDGET_MS = 16.0
VIEWPORT_BUDGET_MS = 8.0
LAUNCH_BUDGET_S = 2.0
SELECTED = ("lhumerus", "lradius", "rfemur")
ROOT = Path(__file__).resolve().parent.parent
XVFB_SCREEN = "-screen 0 1920x1200x24"


def _child_command(*args: str) -> list[str]:
    command = [sys.executable, "-m", "benchmarks.bench_studio", *args]
    if os.environ.get("DISPLAY"):
        return command
    if shutil.which("xvfb-run") is None:
        raise RuntimeError("no DISPLAY and no xvfb-run (run `make system-deps`)")
    return ["xvfb-run", "-a", "-s", XVFB_SCREEN, *command]


def _environment() -> dict[str, str]:
    env = dict(os.environ)
    env.pop("QT_QPA_PLATFORM", None)  # never the offscreen platform for GL
    return env


def combine_rounds(rounds: list[Any]) -> Any:
    """Figures of several rounds of the same measurement as one: each number the median of
    the rounds' (a gesture's ``ms`` keeps the rounds' values in ``round_ms``), anything
    else the first round's."""
    first = rounds[0]
    if isinstance(first, dict):
        combined = {key: combine_rounds([r[key] for r in rounds]) for key in first}
        if "ms" in first and "handler_ms" in first:
            combined["round_ms"] = [r["ms"] for r in rounds]
        return combined
    if isinstance(first, (int, float)) and not isinstance(first, bool):
        return statistics.median(rounds)
    return first


def _rounds_note(f: dict[str, Any]) -> str:
    values = f.get("round_ms", [])
    if len(values) < 2:
        return ""
    return (f"; the median of {len(values)} rounds, interleaved with the other motions' ("
            + ", ".join(f"{v:.1f}" for v in values) + " ms)")


def run() -> list[Row]:
    """Measure in child processes; returns the rows for docs/benchmarks.md.

    The synthetic rig and each capture are measured :data:`ROUNDS` times, the rounds
    interleaved (synthetic, each capture, then again), so that a few seconds of load from
    another process on the shared machine move one round, not the figure: each row gives
    the median of the rounds' medians, and a gesture's note every round's."""
    measured: list[dict[str, Any]] = []
    captured: dict[str, list[dict[str, Any]]] = {}
    for _round in range(ROUNDS):
        done = subprocess.run(_child_command("--measure"), capture_output=True, text=True, cwd=ROOT,
                              env=_environment(), timeout=600)
        if done.returncode != 0:
            raise RuntimeError(f"studio benchmark failed: {done.stderr.strip().splitlines()[-1:]}")
        line = [ln for ln in done.stdout.splitlines() if ln.startswith("{")][-1]
        measured.append(json.loads(line))
        for keys in _capture_modes():
            captured.setdefault(keys, []).append(_run_child("--capture", keys))
    figures = combine_rounds(measured)
    launches = _launch_times(figures["motion_file"])
    for round_figures in measured:
        Path(round_figures["motion_file"]).unlink(missing_ok=True)
    slider_ms = figures["slider_ms"]
    viewport_ms = figures["viewport_ms"]
    launch_s = statistics.median(launches)
    return [
        Row("slider change to curves + viewport repainted", slider_ms, "ms", f"< {SLIDER_BUDGET_MS:g} ms",
            slider_ms < SLIDER_BUDGET_MS,
            f"a_rate slider at shape rate 0.01, median of {figures['samples']}; 9 curves + 3 size curves "
            f"shown, viewport {figures['viewport_size']}, window 1600x1000; of it the engine's "
            f"emphasize {figures['emphasis_ms']:.2f} ms (its shape emphasis, "
            f"{figures['emphasis_with_shapes_ms'] - figures['emphasis_ms']:.1f} ms, is reused while "
            "only angle rates change)"),
        Row("same, shape rate 0 (angle emphasis only)", figures["slider_angle_only_ms"], "ms",
            f"< {SLIDER_BUDGET_MS:g} ms", figures["slider_angle_only_ms"] < SLIDER_BUDGET_MS),
        Row("viewport frame at 1280x720 (engine poses + both figures, GL finished)", viewport_ms, "ms",
            f"< {VIEWPORT_BUDGET_MS:g} ms", viewport_ms < VIEWPORT_BUDGET_MS,
            f"{figures['frame_size']} pixels; GL: {figures['gl_renderer']}"),
        Row("of a slider step: document, engine, curve data, viewport frame started",
            figures["step_python_ms"], "ms", "", None,
            "slider.setValue until it returns (the viewport queues its right panel for the rasteriser, "
            "which works on it during the repaints that follow); repaints not included"),
        Row("of a slider step: one curve editor repaint", figures["editor_repaint_ms"], "ms", "", None,
            f"{figures['key_handles']:,} key handles (a cached pixmap), {figures['site_markers']:,} site "
            "symbols, 9 emphasised curves over the static layer (axes, grid, unemphasised curves)"),
        Row("of a viewport frame: engine poses (both figures)", figures["poses_ms"], "ms", "", None),
        Row("for comparison: both figures through offscreen panels, same size", figures["offscreen_frame_ms"],
            "ms", "", None, "the stills' and videos' path (each panel offscreen, then copied) into an "
            "offscreen RGBA target, poses not included; the viewport draws straight into its window"),
        Row("launch to first painted window", launch_s, "s", f"< {LAUNCH_BUDGET_S:g} s",
            launch_s < LAUNCH_BUDGET_S,
            f"median of {len(launches)} fresh processes on the CMU-sized motion "
            f"({', '.join(f'{t:.2f}' for t in launches)} s), timed from process start"),
        *gesture_rows("synthetic rig, a key every 8 frames", figures["steps"]),
        *capture_rows({keys: combine_rounds(rounds) for keys, rounds in captured.items()}),
        *_navigation_rows(),  # issue 26: jumps, tick drags, preset applies beside a key drag
    ]


def _navigation_rows() -> list[Row]:
    from benchmarks.bench_navigation import navigation_rows  # it imports this module

    return navigation_rows()


def _launch_times(motion_file: str, repeats: int = 7) -> list[float]:
    """Wall times of fresh studio processes from their start until they report the first
    finished paint of the viewport (read as it is printed; the process then installs the
    plug-in menus and exits, which is not timed). One X server serves all launches."""
    command = [sys.executable, "-m", "app.studio.main", motion_file, "--first-paint-exit"]
    env = _environment()
    times = []
    with _Display(env):
        for _ in range(repeats):
            start = time.perf_counter()
            child = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                     cwd=ROOT, env=env)
            assert child.stdout is not None
            line = child.stdout.readline()
            elapsed = time.perf_counter() - start
            _out, err = child.communicate(timeout=120)
            if not line.startswith("first-paint"):
                raise RuntimeError(f"studio launch failed: {err.strip().splitlines()[-1:]}")
            times.append(elapsed)
    return times


class _Display:
    """A context that provides an X display in ``env`` (an Xvfb started for it when needed)."""

    def __init__(self, env: dict[str, str]) -> None:
        self.env = env
        self.server: subprocess.Popen[bytes] | None = None

    def __enter__(self) -> _Display:
        if self.env.get("DISPLAY"):
            return self
        number = 90 + os.getpid() % 500
        self.server = subprocess.Popen(["Xvfb", f":{number}", *XVFB_SCREEN.split(), "-nolisten", "tcp"],
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.perf_counter() + 10.0
        while not Path(f"/tmp/.X11-unix/X{number}").exists():
            if time.perf_counter() > deadline or self.server.poll() is not None:
                raise RuntimeError("Xvfb did not start")
            time.sleep(0.05)
        self.env["DISPLAY"] = f":{number}"
        return self

    def __exit__(self, *exc: object) -> None:
        if self.server is not None:
            self.server.terminate()
            self.server.wait(timeout=10)
            self.env.pop("DISPLAY", None)


def measure() -> dict[str, object]:
    """In a process with a display: build the studio on the synthetic motion and time it."""
    from app.studio.main import configure_qt

    configure_qt()
    import pyqtgraph as pg
    from PySide6.QtCore import QEvent, QObject, QSettings, Qt
    from PySide6.QtWidgets import QApplication

    from app.studio.main_window import MainWindow
    from benchmarks.bench_engine import synthetic_motion

    # Every synthesised move delivered (pyqtgraph drops moves closer than 10 ms by default:
    # a step that repainted within 10 ms of the last made the next move vanish, and the
    # benchmark waited 5 s for a repaint that never came).
    pg.setConfigOption("mouseRateLimit", -1)
    from engine.formats.motion_json import save_motion_json
    from engine.method.emphasis import emphasize
    from engine.model.settings import EmphasisSettings

    app = QApplication.instance() or QApplication([sys.argv[0]])
    motion = synthetic_motion(settings=EmphasisSettings(t_rate=0.5, a_rate=0.5, shape_rate=0.01))
    folder = Path(tempfile.mkdtemp(prefix="bench-studio-"))
    settings = QSettings(str(folder / "studio.ini"), QSettings.Format.IniFormat)
    window = MainWindow(motion, name="synthetic", settings=settings, install_plugins=False)
    window.resize(1600, 1000)
    window.show()
    window.resizeDocks([window.curves_dock], [450], Qt.Orientation.Vertical)
    window.document.set_selection(list(SELECTED))
    window.playhead.set_frame(1000.0)
    deadline = time.perf_counter() + 20.0
    while window.viewport.paint_count == 0 and time.perf_counter() < deadline:
        app.processEvents()
    if window.viewport.renderer is None:
        raise RuntimeError(f"viewport has no GL: {window.viewport.error}")
    viewport = window.viewport
    slider = window.emphasis_panel.rows["a_rate"].slider
    plots = (window.curve_editor.plot.viewport(), window.size_plot.plot.viewport())

    def finish_gl() -> None:
        viewport.makeCurrent()
        viewport.ctx.finish()  # type: ignore[union-attr]
        viewport.doneCurrent()

    class PaintCounter(QObject):
        """Counts the paint events of the widgets it filters."""

        def __init__(self) -> None:
            super().__init__()
            self.counts: dict[object, int] = {}

        def eventFilter(self, watched: QObject, event: QEvent) -> bool:  # noqa: N802 (Qt override)
            if event.type() == QEvent.Type.Paint:
                self.counts[watched] = self.counts.get(watched, 0) + 1
            return False

    counter = PaintCounter()
    for widget in plots:
        widget.installEventFilter(counter)

    def wait_for_repaint(before_plots: dict[object, int], before_gl: int) -> None:
        """Run the event loop until the curve editor and the viewport have painted since the
        change (the size plot repaints only when the sizes change, which an angle rate does
        not), then once more for anything still pending, and finish GL."""
        deadline = time.perf_counter() + 5.0
        editor = plots[0]
        while time.perf_counter() < deadline:
            app.processEvents()
            painted = counter.counts.get(editor, 0) > before_plots.get(editor, 0)
            if viewport.paint_count > before_gl and painted:
                app.processEvents()
                finish_gl()
                return
        raise RuntimeError("the studio did not repaint within 5 s")

    def slider_series() -> list[float]:
        slider.setSliderDown(True)
        samples = []
        values = [300 + (i * 37) % 400 for i in range(60)]
        for i, value in enumerate(values):
            before_plots, before_gl = dict(counter.counts), viewport.paint_count
            start = time.perf_counter()
            slider.setValue(value)  # previews: emphasis once, curves, size plot, viewport update()
            wait_for_repaint(before_plots, before_gl)
            elapsed = time.perf_counter() - start
            if i >= 5:  # warm-up
                samples.append(elapsed)
        slider.setSliderDown(False)
        return samples

    samples = slider_series()
    steps = _gesture_figures(app, window, counter, finish_gl)
    window.document.undo_stack.setIndex(0)  # back to the motion as opened (no own rates)
    for _ in range(3):
        app.processEvents()

    def breakdown() -> tuple[list[float], list[float]]:
        """Where a slider step goes: the Python work of the change (document, engine,
        curve data), then one synchronous repaint of the curve editor."""
        slider.setSliderDown(True)
        python_times, editor_times = [], []
        for i in range(40):
            start = time.perf_counter()
            slider.setValue(320 + (i * 41) % 380)
            changed = time.perf_counter()
            plots[0].repaint()
            painted = time.perf_counter()
            for _ in range(3):
                app.processEvents()
            finish_gl()
            if i >= 5:
                python_times.append(changed - start)
                editor_times.append(painted - changed)
        slider.setSliderDown(False)
        return python_times, editor_times

    python_times, editor_times = breakdown()
    shape_emphasis_times = []
    for _ in range(20):
        start = time.perf_counter()
        _ = emphasize(window.document.motion).shapes
        shape_emphasis_times.append(time.perf_counter() - start)
    # The same without shape emphasis (shape rate 0): the engine then skips eq. 7.
    document = window.document
    document.apply(document.motion.with_settings(document.motion.settings.updated(shape_rate=0.0)), "bench")
    angle_only = slider_series()
    slider_viewport_size = f"{viewport.width()}x{viewport.height()}"
    emphasis_times = []
    for _ in range(20):
        start = time.perf_counter()
        emphasize(window.document.motion.with_settings(window.document.motion.settings.updated(a_rate=0.3)))
        emphasis_times.append(time.perf_counter() - start)

    # One viewport frame at 1280x720, the viewport undocked to that size.
    window.curves_dock.hide()
    window.tree_dock.hide()
    window.panel_dock.hide()
    window.resize(1280 + 40, 720 + 200)
    app.processEvents()
    extra_w = window.width() - viewport.width()
    extra_h = window.height() - viewport.height()
    window.resize(1280 + extra_w, 720 + extra_h)
    for _ in range(10):
        app.processEvents()
    frame_samples = []
    for i in range(40):
        start = time.perf_counter()
        # The frame change starts the frame (the viewport queues what it can at once), the
        # paint finishes it: engine poses + both figures into the window's framebuffer.
        window.playhead.set_frame(500.0 + i * 7)
        viewport.makeCurrent()
        viewport.paintGL()
        viewport.ctx.finish()  # type: ignore[union-attr]
        elapsed = time.perf_counter() - start
        viewport.doneCurrent()
        if i >= 5:
            frame_samples.append(elapsed)
    # The same frames drawn into an offscreen framebuffer of the same size: the
    # difference is the copy of the panels into the window's surface.
    from app.render.headless import frame_label
    from app.render.poses import poses_at

    viewport.makeCurrent()
    ctx = viewport.ctx
    assert ctx is not None and viewport.renderer is not None
    width, height = viewport.width(), viewport.height()
    offscreen = ctx.framebuffer([ctx.texture((width, height), 4)], ctx.depth_renderbuffer((width, height)))
    pose_samples, offscreen_samples = [], []
    for i in range(40):
        frame = 500.0 + i * 7
        start = time.perf_counter()
        left, right = poses_at(window.document.result(), [frame])
        posed = time.perf_counter()
        viewport.renderer.render(offscreen, width, height, left, right, viewport.camera(), frame_label(frame))
        ctx.finish()
        drawn = time.perf_counter()
        if i >= 5:
            pose_samples.append(posed - start)
            offscreen_samples.append(drawn - posed)
    offscreen.release()
    gl_renderer = viewport.ctx.info.get("GL_RENDERER", "?")  # type: ignore[union-attr]
    viewport.doneCurrent()
    motion_file = folder / "synthetic.json"
    save_motion_json(motion, motion_file)
    window.document.undo_stack.setClean()
    figures = {
        "slider_ms": statistics.median(samples) * 1000.0,
        "slider_angle_only_ms": statistics.median(angle_only) * 1000.0,
        "emphasis_with_shapes_ms": statistics.median(shape_emphasis_times) * 1000.0,
        "samples": len(samples),
        "emphasis_ms": statistics.median(emphasis_times) * 1000.0,
        "viewport_ms": statistics.median(frame_samples) * 1000.0,
        "step_python_ms": statistics.median(python_times) * 1000.0,
        "editor_repaint_ms": statistics.median(editor_times) * 1000.0,
        "poses_ms": statistics.median(pose_samples) * 1000.0,
        "offscreen_frame_ms": statistics.median(offscreen_samples) * 1000.0,
        "viewport_size": slider_viewport_size,
        "key_handles": len(window.curve_editor.key_handles.data),
        "site_markers": len(window.curve_editor.site_markers.data),
        "frame_size": f"{viewport.width()}x{viewport.height()}",
        "gl_renderer": gl_renderer,
        "motion_file": str(motion_file),
        "steps": steps,
    }
    window.close()
    return figures


#: Keys modes of the capture the gesture rows are measured with (``engine.capture.key_extraction``):
#: ``auto`` (the default import when issue 10 was filed), every 8 frames, and key poses
#: (measured where the engine knows the mode).
CAPTURE_KEYS = ("auto", "every:8", "poses")
#: The selection on the capture's skeleton (the synthetic rig's lhumerus, lradius, rfemur).
CAPTURE_SELECTED = ("LeftArm", "LeftForeArm", "RightUpLeg")
CMU = ROOT.parent / "shared" / "data" / "cmu-01_01.bvh"
#: Objects given their own rates for the t_rate row (the global t_rate slider leaves them alone).
OVERRIDDEN = 3
#: Each motion is measured this many times, the rounds interleaved (see run()).
ROUNDS = 3
STEP_REPEATS = 45
WARMUP = 5
PLAYBACK_SECONDS = 3.0
PLAYBACK_BUDGET_FPS = 60.0


class StepClock:
    """Times studio steps in a measuring child (the curve tools' and navigation's benchmarks):
    from a step until the given plot views and the viewport have repainted, GL finished, in
    wall and CPU seconds (``time.process_time``: every thread, llvmpipe's too). ``counter``,
    ``finish_gl`` as :func:`_open_studio` returns them."""

    def __init__(self, app: Any, viewport: Any, counter: Any, finish_gl: Any) -> None:
        self.app, self.viewport, self.counter, self.finish_gl = app, viewport, counter, finish_gl

    def settle(self) -> None:
        """Whatever the last step queued, done."""
        for _ in range(3):
            self.app.processEvents()
        self.finish_gl()

    def timed(self, step: Any, views: tuple[Any, ...]) -> tuple[float, float]:
        """Wall and CPU seconds from ``step()`` until ``views`` and the viewport repainted."""
        counts = self.counter.counts
        before, before_gl = [counts.get(v, 0) for v in views], self.viewport.paint_count
        wall, cpu = time.perf_counter(), time.process_time()
        step()
        deadline = wall + 5.0
        while time.perf_counter() < deadline:
            self.app.processEvents()
            if self.viewport.paint_count > before_gl and all(
                    counts.get(v, 0) > b for v, b in zip(views, before, strict=True)):
                self.app.processEvents()
                self.finish_gl()
                return time.perf_counter() - wall, time.process_time() - cpu
        unpainted = [type(v.parent()).__name__ for v, b in zip(views, before, strict=True)
                     if counts.get(v, 0) <= b]
        if self.viewport.paint_count <= before_gl:
            unpainted.append("viewport")
        raise RuntimeError(f"the studio did not repaint within 5 s (not painted: {', '.join(unpainted)})")

    def record(self, figures: dict[str, Any], name: str, steps: list[Any], views: tuple[Any, ...],
               warmup: int, before: Any = None) -> None:
        """Time each of ``steps`` (``before()``, untimed and settled, ahead of each); the medians
        after the first ``warmup`` into ``figures[name]``: ``ms``, ``cpu_ms``, ``samples``."""
        walls, cpus = [], []
        for i, step in enumerate(steps):
            if before is not None:
                before()
                self.settle()
            try:
                w, c = self.timed(step, views)
            except RuntimeError as error:
                raise RuntimeError(f"{name}, step {i}: {error}") from error
            if i >= warmup:
                walls.append(w)
                cpus.append(c)
        figures[name] = {"ms": statistics.median(walls) * 1e3, "cpu_ms": statistics.median(cpus) * 1e3,
                         "samples": len(walls)}
        self.settle()


def _open_studio(motion: object, name: str, selected: tuple[str, ...],
                 path: Path | None = None) -> tuple[Any, Any, Any, Any]:
    """A studio window on ``motion`` as the user sees it (1600x1000, three objects selected,
    first paint done); returns the application, the window, a paint counter on the two
    plots and a function that finishes the viewport's GL work. With ``path`` (the file
    ``motion`` was read from) the document is that file's, as ``emphasis studio FILE`` opens
    it (a glTF file's character drawn)."""
    from app.studio.main import configure_qt

    configure_qt()
    import pyqtgraph as pg
    from PySide6.QtCore import QEvent, QObject, QSettings, Qt
    from PySide6.QtWidgets import QApplication

    from app.studio.main_window import MainWindow

    pg.setConfigOption("mouseRateLimit", -1)  # every synthesised move delivered, as in the GUI tests
    app = QApplication.instance() or QApplication([sys.argv[0]])
    folder = Path(tempfile.mkdtemp(prefix="bench-studio-"))
    settings = QSettings(str(folder / "studio.ini"), QSettings.Format.IniFormat)
    window = MainWindow(motion, path=path, name=None if path else name,  # type: ignore[arg-type]
                        settings=settings, install_plugins=False)
    window.resize(1600, 1000)
    window.show()
    window.resizeDocks([window.curves_dock], [450], Qt.Orientation.Vertical)
    window.document.set_selection(list(selected))
    lo, hi = window.document.motion.frame_range()
    window.playhead.set_frame(round(lo + 0.36 * (hi - lo)))
    deadline = time.perf_counter() + 20.0
    while window.viewport.paint_count == 0 and time.perf_counter() < deadline:
        app.processEvents()
    if window.viewport.renderer is None:
        raise RuntimeError(f"viewport has no GL: {window.viewport.error}")
    viewport = window.viewport

    def finish_gl() -> None:
        viewport.makeCurrent()
        viewport.ctx.finish()
        viewport.doneCurrent()

    class PaintCounter(QObject):
        """Counts the paint events of the widgets it filters."""

        def __init__(self) -> None:
            super().__init__()
            self.counts: dict[object, int] = {}

        def eventFilter(self, watched: QObject, event: QEvent) -> bool:  # noqa: N802 (Qt override)
            if event.type() == QEvent.Type.Paint:
                self.counts[watched] = self.counts.get(watched, 0) + 1
            return False

    counter = PaintCounter()
    for widget in (window.curve_editor.plot.viewport(), window.size_plot.plot.viewport()):
        widget.installEventFilter(counter)
    return app, window, counter, finish_gl


def _gesture_figures(app: Any, window: Any, counter: Any, finish_gl: Any) -> dict[str, dict[str, float]]:
    """Median milliseconds of one step of each gesture, end to end: from the Qt event (a
    slider value, a mouse move on a key handle) until the views it changes have repainted
    (paint events counted; the viewport's swap included) and GL has finished. Per gesture
    also the part until the event returned (document, engine, curve data, viewport frame
    started) and the engine alone (``emphasize_after`` + shapes + the viewport's one-frame
    ``sample``) replayed on the same motions."""
    from PySide6.QtCore import QEvent, QPointF, Qt
    from PySide6.QtGui import QMouseEvent
    from PySide6.QtWidgets import QApplication

    from engine.method.emphasis import emphasize, emphasize_after, sample

    document, viewport = window.document, window.viewport
    editor_view, size_view = window.curve_editor.plot.viewport(), window.size_plot.plot.viewport()
    figures: dict[str, dict[str, float]] = {}

    def settle() -> None:
        for _ in range(3):
            app.processEvents()
        finish_gl()

    def timed(step: Any, waits_for: tuple[Any, ...]) -> tuple[float, float]:
        """Run ``step()`` (sends the event); seconds until it returned and until repainted."""
        before = {w: counter.counts.get(w, 0) for w in waits_for}
        before_gl = viewport.paint_count
        start = time.perf_counter()
        step()
        returned = time.perf_counter()
        deadline = start + 5.0
        while time.perf_counter() < deadline:
            app.processEvents()
            painted = all(counter.counts.get(w, 0) > before[w] for w in waits_for)
            if viewport.paint_count > before_gl and painted:
                app.processEvents()  # anything else the change queued (the other plot)
                finish_gl()
                return returned - start, time.perf_counter() - start
        unpainted = [type(w.parent()).__name__ for w in waits_for if counter.counts.get(w, 0) <= before[w]]
        if viewport.paint_count <= before_gl:
            unpainted.append("viewport")
        raise RuntimeError(f"the studio did not repaint within 5 s (not painted: {', '.join(unpainted)})")

    def record(name: str, steps: list[Any], waits_for: tuple[Any, ...]) -> None:
        base = document.result()
        _ = base.shapes
        motions, totals, handlers, cpus = [], [], [], []
        for i, step in enumerate(steps):
            cpu = time.process_time()  # every thread of the process (llvmpipe's too)
            try:
                handler, total = timed(step, waits_for)
            except RuntimeError as error:
                raise RuntimeError(f"{name}, step {i}: {error}") from error
            cpu = time.process_time() - cpu
            motions.append(document.motion)
            if i >= WARMUP:
                handlers.append(handler)
                totals.append(total)
                cpus.append(cpu)
        engine = []
        previous = base
        frame = [window.playhead.frame]
        for i, motion in enumerate(motions):
            start = time.perf_counter()
            result = emphasize_after(motion, previous)
            _ = result.shapes
            sample(result, frame)
            if i >= WARMUP:
                engine.append(time.perf_counter() - start)
            previous = result
        full = []
        for motion in motions[WARMUP: WARMUP + 9]:
            start = time.perf_counter()
            result = emphasize(motion)
            _ = result.shapes
            sample(result, frame)
            full.append(time.perf_counter() - start)
        figures[name] = {
            "ms": statistics.median(totals) * 1e3, "handler_ms": statistics.median(handlers) * 1e3,
            "cpu_ms": statistics.median(cpus) * 1e3,
            "engine_ms": statistics.median(engine) * 1e3, "full_engine_ms": statistics.median(full) * 1e3,
            "samples": float(len(totals))}
        settle()

    def slider_steps(field: str, low: int, high: int) -> list[Any]:
        slider = window.emphasis_panel.rows[field].slider
        values = [low + (i * 37) % (high - low) for i in range(STEP_REPEATS + WARMUP)]
        return [lambda v=v: slider.setValue(v) for v in values]

    def slider_gesture(name: str, field: str, waits_for: tuple[Any, ...]) -> None:
        slider = window.emphasis_panel.rows[field].slider
        lo, hi = slider.minimum(), slider.maximum()
        slider.setSliderDown(True)
        record(name, slider_steps(field, lo + (hi - lo) // 4, hi - (hi - lo) // 4), waits_for)
        slider.setSliderDown(False)
        settle()

    slider_gesture("a_rate", "a_rate", (editor_view,))
    slider_gesture("shape_rate", "shape_rate", (size_view,))

    # A key drag: a press on a key handle of the first shown curve, then
    # mouse moves up and down (each move one step), as Qt delivers them to the plot.
    editor = window.curve_editor
    key = editor.shown_channels()[0]
    channel = document.motion.rotations[key]
    lo, hi = document.motion.frame_range()  # a key in view, away from the playhead's line
    index = int(np.argmin(np.abs(channel.times - (lo + 0.55 * (hi - lo)))))
    plot = editor.plot
    at = QPointF(float(channel.times[index]), float(channel.values[index]))
    scene = plot.getViewBox().mapViewToScene(at)
    start = QPointF(plot.mapFromScene(scene))

    def send(kind: Any, pos: Any, button: Any, buttons: Any) -> None:
        event = QMouseEvent(kind, pos, QPointF(editor_view.mapToGlobal(pos.toPoint())), button, buttons,
                            Qt.KeyboardModifier.NoModifier)
        QApplication.sendEvent(editor_view, event)

    left, none = Qt.MouseButton.LeftButton, Qt.MouseButton.NoButton
    send(QEvent.Type.MouseButtonPress, start, left, left)
    send(QEvent.Type.MouseMove, QPointF(start.x(), start.y() - 12.0), none, left)  # the drag starts
    settle()
    if not editor.dragging():
        raise RuntimeError("the key drag did not start")
    moves = [QPointF(start.x(), start.y() - 14.0 - 3.0 * (i % 9)) for i in range(STEP_REPEATS + WARMUP)]
    record("key_drag", [lambda p=p: send(QEvent.Type.MouseMove, p, none, left) for p in moves],
           (editor_view,))
    send(QEvent.Type.MouseButtonRelease, moves[-1], left, none)
    settle()
    if editor.dragging():
        raise RuntimeError("the key drag did not end")

    _modal_figures(window, editor, send, record, settle)

    # The t_rate slider (the figure's rates) with a few objects on their own rates.
    motion = document.motion
    for name in motion.skeleton.names[1: 1 + OVERRIDDEN]:
        motion = motion.with_override(name, motion.settings.updated(t_rate=0.3, a_rate=0.7))
    document.apply(motion, "bench: own rates")
    settle()
    slider_gesture("t_rate_overrides", "t_rate", (editor_view,))
    figures["_counts"] = {"keys": float(sum(len(c) for c in document.motion.rotations.values())),
                          "handles": float(len(editor.key_handles.data))}
    return figures


def _modal_figures(window: Any, editor: Any, send: Any, record: Any, settle: Any) -> None:
    """Modal transforms (issue 26): every shown key selected (A), G (then S) pressed with the
    mouse over the plot, then mouse moves without a button (each move one step), as Qt
    delivers them; Escape cancels each, so the motion is as before."""
    from PySide6.QtCore import QEvent, QPointF, Qt
    from PySide6.QtGui import QKeyEvent
    from PySide6.QtWidgets import QApplication

    plot, view = editor.plot, editor.plot.viewport()
    none = Qt.MouseButton.NoButton

    def key(code: Any, text: str) -> None:
        event = QKeyEvent(QEvent.Type.KeyPress, code, Qt.KeyboardModifier.NoModifier, text)
        QApplication.sendEvent(plot, event)

    editor.select_all()
    (x0, x1), (y0, y1) = editor.view_box.viewRange()
    centre = plot.mapFromScene(editor.view_box.mapViewToScene(QPointF(x0 + 0.6 * (x1 - x0), (y0 + y1) / 2.0)))
    start = QPointF(centre)
    for name, code, text in (("modal_grab", Qt.Key.Key_G, "g"), ("modal_grab_value", Qt.Key.Key_G, "g"),
                             ("modal_scale", Qt.Key.Key_S, "s")):
        send(QEvent.Type.MouseMove, start, none, none)
        key(code, text)
        if name == "modal_grab_value":
            key(Qt.Key.Key_Y, "y")  # values only: the key times stay
        if not editor.transform.active:
            raise RuntimeError(f"the {name} transform did not start")
        moves = [QPointF(start.x() + 2.0 * (i % 7), start.y() - 14.0 - 3.0 * (i % 9))
                 for i in range(STEP_REPEATS + WARMUP)]
        record(name, [lambda p=p: send(QEvent.Type.MouseMove, p, none, none) for p in moves], (view,))
        key(Qt.Key.Key_Escape, "")
        settle()
        if editor.transform.active:
            raise RuntimeError(f"the {name} transform did not end")
    editor.set_key_selection(set())
    settle()


def measure_capture(keys: str) -> dict[str, object]:
    """In a process with a display: the gestures, and playback, on the CMU capture imported
    with key mode ``keys`` (shape rate 0.01)."""
    from engine.formats.bvh import load_bvh

    motion = load_bvh(CMU, keys)
    figures = measure_motion(motion.with_settings(motion.settings.updated(shape_rate=0.01)), CMU.name)
    figures["keys"] = keys
    return figures


def measure_motion(motion: Any, name: str) -> dict[str, object]:
    """In a process with a display: the gestures and playback on ``motion`` (a capture of
    the CMU skeleton; :data:`CAPTURE_SELECTED` selected), as :func:`measure_capture`."""
    app, window, counter, finish_gl = _open_studio(motion, name, CAPTURE_SELECTED)
    steps = _gesture_figures(app, window, counter, finish_gl)
    document = window.document
    document.undo_stack.setIndex(0)  # the motion as imported (no own rates)
    for _ in range(3):
        app.processEvents()
    figures: dict[str, object] = {"steps": steps, **playback_figures(app, window)}
    document.undo_stack.setClean()
    window.close()
    return figures


def playback_figures(app: Any, window: Any, seconds: float = PLAYBACK_SECONDS) -> dict[str, float]:
    """Play the open document from its first frame for ``seconds`` in the studio's event loop:
    ``playback_fps``, the distinct frames the viewport drew per second (from its paints),
    ``status_fps`` (what the status bar said), ``motion_fps`` and ``prefetch_ahead``."""
    from PySide6.QtCore import QEventLoop, QTimer

    shown: list[float] = []

    def painted(_s: object) -> None:
        shown.append(window.playhead.frame)

    window.viewport.painted.connect(painted)
    window.playhead.go_to(window.playhead.first)
    loop = QEventLoop()
    window.playhead.play()
    started = time.perf_counter()
    QTimer.singleShot(int(seconds * 1000), loop.quit)
    loop.exec()
    elapsed = time.perf_counter() - started
    status_rate = window.playhead.measured_rate()
    window.playhead.pause()
    window.viewport.painted.disconnect(painted)
    distinct = sum(1 for a, b in zip([None, *shown], shown, strict=False) if a != b)
    return {"playback_fps": distinct / elapsed, "status_fps": status_rate,
            "motion_fps": window.document.motion.fps, "prefetch_ahead": window.viewport.prefetch.ahead}


def _run_child(*args: str) -> dict[str, Any]:
    done = subprocess.run(_child_command(*args), capture_output=True, text=True, cwd=ROOT,
                          env=_environment(), timeout=900)
    if done.returncode != 0:
        last = done.stderr.strip().splitlines()[-1:]
        raise RuntimeError(f"studio benchmark {' '.join(args)} failed: {last}")
    line = [ln for ln in done.stdout.splitlines() if ln.startswith("{")][-1]
    result: dict[str, Any] = json.loads(line)
    return result


_GESTURES = (
    ("key_drag", "key drag step", "a mouse move on a dragged key handle (one channel's key moves in value)"),
    ("shape_rate", "shape-rate slider step", "the figure's shape_rate slider (size plot + viewport change)"),
    ("a_rate", "a_rate slider step", "the figure's a_rate slider"),
    ("t_rate_overrides", f"t_rate slider step, {OVERRIDDEN} objects on own rates",
     "the figure's t_rate slider while three objects keep their own rates"),
    ("modal_grab", "modal grab step (G, every shown key)",
     "a mouse move (no button) during G with every shown key selected (all of them move)"),
    ("modal_grab_value", "modal grab step in value (G Y, every shown key)",
     "a mouse move (no button) during G Y with every shown key selected (their values move)"),
    ("modal_scale", "modal scale step (S, every shown key)",
     "a mouse move (no button) during S with every shown key selected (times and values scale)"),
)


#: Where the time of a step goes beyond the engine, and what was done about it (issue 10),
#: for the gestures whose budget llvmpipe misses.
_TRIED = {
    "key_drag": "per step the engine re-emphasises the dragged channel alone, recomputes the dragged "
                "object's shape inputs, splices the sample plan and evaluates at the viewport's frame only "
                "the curves that changed (about 1.2-1.4 ms in all); the curve editor draws the dragged "
                "channels' original and emphasised curves, key handles, site markers and labels in live "
                "items over the untouched static layer and pixmaps of everything else, resampling a "
                "dragged curve only where it can change (engine.model.curve_spans); the size plot "
                "resamples the dragged object's sizes the same way over a static layer of its axes; the "
                "viewport draws both figures (its GL work runs on the main thread: llvmpipe's flushes, "
                "clears and draws about 1.5-2.5 ms)",
    "shape_rate": "equation 7 is arithmetic on cached inputs; the curve editor is neither touched nor "
                  "repainted (MotionChange.unangled_channels; the Bezier handles and the site row leave "
                  "their unchanged items alone); the size plot draws every shown object's curve in one "
                  "item and their size keys in one scatter, moved in place, over a static layer of its "
                  "axes, the keys' sizes their key values where exact (explain.key_sizes); the viewport's "
                  "frame runs the contact IK (the legs' sizes change), its targets reused",
    "a_rate": "every channel's emphasised curve and sites change: the editor redraws them all (labels "
              "follow their sites per channel in one pass and are painted by one item); the viewport's "
              "frame runs the contact IK (the legs' emphasis changes; its targets are reused)",
    "t_rate_overrides": "as for a_rate: the editor's redraw of every emphasised curve and site, the "
                        "viewport's contact IK",
    "modal_grab": "every key of the nine shown channels moves, so the engine re-emphasises nine channels "
                  "(a key drag: one) and the editor redraws nine originals and nine emphasised curves whole, "
                  "in the key drag's live items, all eighteen sampled in one packed evaluation "
                  "(CurveEditor._sampled; a drag's changed parts in one more); the dope strip lays its moved "
                  "ticks out from drawn ones (pg_scatter.replace_points, no setData) and keeps them when "
                  "only values move; the Bézier handles skip channels without Bézier keys; the sample grid "
                  "keeps the frames of the gesture's start (moving the last key no longer resamples every "
                  "curve and capture offset per step); the size plot moves its key marks in place. What is "
                  "left beyond the key drag is mostly drawing (18 curves and every shown key handle and site "
                  "marker repainted per step), the viewport's sampling and the size plot",
    "modal_grab_value": "as for the modal grab; with the key times unchanged the shape emphasis is "
                        "recomputed on whole arrays (engine.method.shape_emphasis.SCALAR_QUERIES: its scalar "
                        "path for a few changed keys cost 27 ms here)",
    "modal_scale": "as for the modal grab; the scale also retimes every key (Channel.make per channel, about "
                   "2 ms for the 4,274 keys)",
}


def gesture_rows(where: str, steps: dict[str, dict[str, float]]) -> list[Row]:
    """The rows of one motion's gestures: each step end to end, then its breakdown."""
    counts = steps["_counts"]
    rows = []
    for key, label, what in _GESTURES:
        if key not in steps:
            continue
        f = steps[key]
        rows.append(Row(
            f"{label} ({where})", f["ms"], "ms", f"< {SLIDER_BUDGET_MS:g} ms", f["ms"] < SLIDER_BUDGET_MS,
            f"{what}: from the Qt event until the curve editor / size plot and the viewport have "
            f"repainted, GL finished; median of {f['samples']:.0f} steps{_rounds_note(f)}; "
            f"{counts['keys']:,.0f} keys, {counts['handles']:,.0f} key handles shown (3 objects), "
            "window 1600x1000"))
        rows.append(Row(
            f"of a {label} ({where}): event handled / engine / engine if not incremental",
            f["handler_ms"], "ms", "", None,
            f"until the event returned (document, engine, curve data, viewport frame started) "
            f"{f['handler_ms']:.2f} ms; of it the engine (emphasize_after + shapes + one-frame sample) "
            f"{f['engine_ms']:.2f} ms; a full emphasize + shapes + sample instead "
            f"{f['full_engine_ms']:.2f} ms; "
            f"the rest of the step ({f['ms'] - f['handler_ms']:.2f} ms) is the repaints and GL"
            + (f". Beyond the engine: {_TRIED[key]}"
               if key in _TRIED and f["ms"] >= SLIDER_BUDGET_MS else "")))
        drag = steps.get("key_drag", {})
        if key.startswith("modal_") and "cpu_ms" in f and "cpu_ms" in drag:
            ratio = f["cpu_ms"] / drag["cpu_ms"]
            note = (f"CPU time per step (time.process_time, every thread) {f['cpu_ms']:.1f} ms against "
                    f"the key drag's {drag['cpu_ms']:.1f} ms; wall {f['ms']:.1f} ms against "
                    f"{drag['ms']:.1f} ms ({f['ms'] / drag['ms']:.2f}x); medians of the same process")
            rows.append(Row(f"{label} / key drag step, CPU time, same run ({where})", ratio, "x", "", None,
                            note))
    return rows


def _capture_modes() -> list[str]:
    """The keys modes of :data:`CAPTURE_KEYS` this engine has (none without the capture)."""
    if not CMU.is_file():
        return []
    from engine.capture.key_extraction import parse_keys_mode
    from engine.errors import EmphasisError

    modes = []
    for keys in CAPTURE_KEYS:
        try:
            parse_keys_mode(keys)
        except EmphasisError:
            continue  # a mode this engine does not have yet
        modes.append(keys)
    return modes


def capture_rows(captured: dict[str, dict[str, Any]]) -> list[Row]:
    """Gesture and playback rows on the CMU capture, per keys mode, from the figures of
    :func:`measure_capture` (rounds combined); none when the capture is absent."""
    rows = []
    for keys, figures in captured.items():
        where = f"CMU 01_01, keys {keys}"
        rows += gesture_rows(where, figures["steps"])
        fps = figures["playback_fps"]
        rows.append(Row(
            f"playback: distinct frames shown per second ({where})", fps, "frames/s",
            f">= {PLAYBACK_BUDGET_FPS:g}", fps >= PLAYBACK_BUDGET_FPS,
            f"{PLAYBACK_SECONDS:g} s of playback of the {figures['motion_fps']:g} fps capture in the "
            f"studio's event loop, frames counted as the viewport drew them; the status bar said "
            f"{figures['status_fps']:.1f} fps; each frame: the viewport's poses (sampled "
            f"{figures.get('prefetch_ahead', 0):.0f} whole frames at a time while playing, contact IK "
            "included), its GL frame and swap, and the playhead line's repaint in the curve editor, the "
            "size plot and the contact strip"))
    return rows


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if args == ["--measure"]:
        print(json.dumps(measure()), flush=True)
        return 0
    if len(args) == 2 and args[0] == "--capture":
        print(json.dumps(measure_capture(args[1])), flush=True)
        return 0
    if len(args) == 2 and args[0] == "--capture-rows":
        # One round of one capture's gesture rows (the modal transforms' among them), as a
        # docs/benchmarks.md section: quicker than the whole module on a shared machine.
        from benchmarks.run import section

        rows = [r for r in capture_rows({args[1]: _run_child("--capture", args[1])})
                if not r.name.startswith("playback")]
        title = f"Studio gestures, modal transforms included (CMU 01_01, keys {args[1]}, one round)"
        command = f".venv/bin/python -m benchmarks.bench_studio --capture-rows {args[1]}"
        print("\n".join(section(title, command, rows)))
        return 0
    for row in run():
        print(f"{row.name}: {row.value:.3g} {row.unit} (budget {row.budget}) {row.note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
