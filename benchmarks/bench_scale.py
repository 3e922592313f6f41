"""Production scale (issue 23): a six-minute take, fast starts, a studio that never stalls.

The long take is ``../shared/data/cmu-01_01.bvh`` (2,752 frames at 120 fps, 31 joints)
with its MOTION block repeated :data:`REPEATS` times (44,032 frames, six minutes), built
in a temporary folder by :func:`long_take` (never in the project). Every figure is a
median, and each stands beside its floor measured in the same run:

- ``emphasis import`` of the six-minute take, wall time and peak memory (the child's
  ``ru_maxrss``), against a process that only parses the same file with numpy's
  ``loadtxt`` (the parse floor, interpreter and numpy import included in both);
- reading and writing the six-minute motion file (``load_motion_json`` /
  ``save_motion_json``, the capture's arrays binary), in this process;
- ``emphasis --version`` against ``python -c pass``;
- ``emphasis import cmu-01_01.bvh -o x.json`` against its parse floor;
- ``emphasis import`` of 1x, 4x and 16x the clip and of a rig with twice its joints
  (:func:`wide_rig`), CPU time (user + system of the child) and wall time beside the parse
  floor's, the two run in turns;
- the studio's launch to first paint (``python -m app.studio.main --first-paint-exit``)
  on the default demo and on the six-minute motion file, and the studio's peak memory
  on the latter beside the capture's own arrays;
- the longest event-loop stall during the file work on the six-minute take: Save, File >
  Open of its BVH and of its motion file, Capture > Re-key (:func:`measure_io_stalls`), while
  the worker runs and while its result is applied;
- File > Open of the six-minute motion file and of its BVH in a studio on the demo
  (:func:`benchmarks.scale_studio.open_memory_rows`): the peak memory during the open and
  what stays, beside the capture's arrays;
- the longest event-loop stall while the crash-recovery file is written, on the
  six-minute take: a 1 ms ``QTimer`` heartbeat in the studio's event loop, the
  longest gap between its ticks that overlaps a recovery write (the first write after
  an edit, which also encodes the capture, and the later ones);
- key drag, slider steps and playback on the six-minute take beside the 23 s clip
  (``benchmarks.bench_studio.measure_motion``, the same gestures as the studio section),
  and the key drag and slider steps on the 2x-joints rig; in :data:`GESTURE_ROUNDS` rounds,
  interleaved, each figure the median of its rounds' (listed in its note).

The studio figures run in child processes under ``xvfb-run`` when no DISPLAY is set. The
timed child processes keep their bytecode (``PYTHONPYCACHEPREFIX`` in the run's temporary
folder, written by an unmeasured first run), as an installed package does: a run that
compiles every module of the project first would measure the compiler.
"""

from __future__ import annotations

import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from benchmarks.bench_studio import _Display, _environment
from benchmarks.common import Row, median_seconds
from benchmarks.scale_studio import (
    capture_megabytes,
    io_stall_rows,
    memory_rows,
    open_memory_rows,
    run_module_child,
    stall_rows,
)

TITLE = "Production scale: a six-minute take, start-up, autosave stalls (CMU 01_01 x16)"
COMMAND = ".venv/bin/python -m benchmarks.run bench_scale"
ROOT = Path(__file__).resolve().parent.parent
CMU = ROOT.parent / "shared" / "data" / "cmu-01_01.bvh"
#: The CMU clip's MOTION block this many times: 44,032 frames at 120 fps, six minutes.
REPEATS = 16
FILE_BUDGET_S = 1.0
VERSION_BUDGET_S = 0.1
SMALL_IMPORT_BUDGET_RATIO = 2.0
DEMO_PAINT_BUDGET_S = 1.0
LONG_PAINT_BUDGET_S = 3.0
STALL_BUDGET_MS = 16.0
STEP_BUDGET_MS = 16.0
PLAYBACK_BUDGET_FPS = 60.0
MEMORY_BUDGET_RATIO = 3.0
#: Edits made in the stall child; each is followed by its recovery write.
STALL_EDITS = 6
HEARTBEAT_MS = 1


def long_take(folder: Path, repeats: int = REPEATS, source: Path = CMU) -> tuple[Path, int]:
    """Write ``source`` with its frames repeated ``repeats`` times to ``folder``; returns the
    file and the line number (0-based) of its first frame (the parse floor's ``skiprows``)."""
    lines = source.read_text(encoding="utf-8").splitlines()
    head = lines.index("MOTION")
    frames = [line for line in lines[head + 3:] if line.strip()]
    out = folder / f"{source.stem}-x{repeats}.bvh"
    out.write_text("\n".join([*lines[:head], "MOTION", f"Frames: {len(frames) * repeats}", lines[head + 2],
                              *(frames * repeats)]) + "\n", encoding="utf-8")
    return out, head + 3


def wide_rig(folder: Path, source: Path = CMU) -> Path:
    """Write ``source`` with every joint below its root twice (the copies, named ``NAME_b``,
    after the originals, with the same frames): 61 joints from the CMU clip's 31, a rig of
    the size of one with fingers and face bones."""
    lines = source.read_text(encoding="utf-8").splitlines()
    head = lines.index("MOTION")
    first_joint = next(i for i, line in enumerate(lines) if line.strip().startswith("JOINT"))
    root_line = next(ln for ln in lines[:first_joint] if ln.strip().startswith("CHANNELS"))
    root_channels = int(root_line.split()[1])
    copies = [re.sub(r"^(\s*JOINT\s+)(\S+)", r"\1\2_b", line) for line in lines[first_joint: head - 1]]
    frames = [line.split() for line in lines[head + 3:] if line.strip()]
    out = folder / f"{source.stem}-wide.bvh"
    out.write_text("\n".join([*lines[:head - 1], *copies, *lines[head - 1: head + 3],
                              *(" ".join(v + v[root_channels:]) for v in frames)]) + "\n", encoding="utf-8")
    return out


def first_frame_line(path: Path) -> int:
    """The line number (0-based) of a BVH file's first frame."""
    lines = path.read_text(encoding="utf-8").splitlines()
    return lines.index("MOTION") + 3


def _timed_process(command: list[str], env: dict[str, str] | None = None) -> tuple[float, float]:
    """Wall seconds and peak resident megabytes of one child process (it must succeed)."""
    start = time.perf_counter()
    child = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, cwd=ROOT, env=env)
    _pid, status, usage = os.wait4(child.pid, 0)
    elapsed = time.perf_counter() - start
    child.returncode = os.waitstatus_to_exitcode(status)
    err = child.stderr.read().decode(errors="replace") if child.stderr else ""
    if child.returncode != 0:
        raise RuntimeError(f"{' '.join(command[:4])} failed: {err.strip().splitlines()[-1:]}")
    return elapsed, usage.ru_maxrss / 1024.0


def _median_process(command: list[str], repeats: int, env: dict[str, str] | None = None
                    ) -> tuple[float, float, list[float]]:
    """Median seconds and megabytes of ``repeats`` runs of ``command`` (after one unmeasured
    run that warms the file cache), and every run's seconds."""
    _timed_process(command, env)
    runs = [_timed_process(command, env) for _ in range(repeats)]
    seconds = [s for s, _ in runs]
    return statistics.median(seconds), statistics.median(m for _, m in runs), seconds


def _cpu_pairs(floor: list[str], command: list[str], repeats: int, env: dict[str, str]
               ) -> tuple[float, float, float, float]:
    """Median wall and CPU seconds (user + system, from ``wait4``) of ``floor`` and of
    ``command``, run in turns ``repeats`` times each after one unmeasured run of each (which
    also writes the bytecode cache): ``(floor wall, floor cpu, command wall, command cpu)``."""

    def one(c: list[str]) -> tuple[float, float]:
        start = time.perf_counter()
        child = subprocess.Popen(c, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, cwd=ROOT, env=env)
        _pid, status, usage = os.wait4(child.pid, 0)
        if os.waitstatus_to_exitcode(status) != 0:
            err = child.stderr.read().decode(errors="replace") if child.stderr else ""
            raise RuntimeError(f"{' '.join(c[:4])} failed: {err.strip().splitlines()[-1:]}")
        return time.perf_counter() - start, usage.ru_utime + usage.ru_stime

    one(floor)
    one(command)
    runs = [(one(floor), one(command)) for _ in range(repeats)]
    return (statistics.median(a[0] for a, _ in runs), statistics.median(a[1] for a, _ in runs),
            statistics.median(b[0] for _, b in runs), statistics.median(b[1] for _, b in runs))


def _bytecode_environment(folder: Path) -> dict[str, str]:
    """The children's environment with their bytecode cached in ``folder`` (as an installed
    package's is: a run that compiles every module first measures the compiler)."""
    env = _environment()
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = str(folder)
    return env


def _loadtxt(path: Path, skip: int) -> list[str]:
    return [sys.executable, "-c", "import sys, numpy; numpy.loadtxt(sys.argv[1], skiprows=int(sys.argv[2]))",
            str(path), str(skip)]


def _emphasis(*args: str) -> list[str]:
    return [sys.executable, "-m", "app.cli.main", *args]


def _first_paints(args: list[str], repeats: int, env: dict[str, str]) -> tuple[list[float], float, float]:
    """Seconds from process start to the viewport's first finished paint, per fresh studio
    process (``args`` after ``python -m app.studio.main``; one unmeasured run first), the
    median peak megabytes and the median CPU seconds of the process (to its exit)."""
    command = [sys.executable, "-m", "app.studio.main", *args, "--first-paint-exit"]
    times, memory, cpu = [], [], []
    for run in range(repeats + 1):
        start = time.perf_counter()
        child = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                 cwd=ROOT, env=env)
        assert child.stdout is not None and child.stderr is not None
        line = child.stdout.readline()
        elapsed = time.perf_counter() - start
        _pid, _status, usage = os.wait4(child.pid, 0)
        err = child.stderr.read()
        if not line.startswith("first-paint"):
            raise RuntimeError(f"studio launch failed: {err.strip().splitlines()[-1:]}")
        if run:
            times.append(elapsed)
            memory.append(usage.ru_maxrss / 1024.0)
            cpu.append(usage.ru_utime + usage.ru_stime)
    return times, statistics.median(memory), statistics.median(cpu)


def _child(*args: str) -> dict[str, Any]:
    """Run ``python -m benchmarks.bench_scale ARGS`` with a display; its last JSON line."""
    return run_module_child("benchmarks.bench_scale", *args)


def run() -> list[Row]:
    if not CMU.is_file():
        raise RuntimeError(f"the CMU capture is not at {CMU} (see ../shared/data/README.md)")
    from engine.formats.motion_json import load_motion_json, save_motion_json

    with tempfile.TemporaryDirectory(prefix="bench-scale-") as name:
        folder = Path(name)
        take, skip = long_take(folder)
        long_json, small_json = folder / "six-minutes.json", folder / "cmu.json"
        rows: list[Row] = []
        load_before = os.getloadavg()
        env = _bytecode_environment(folder / "pycache")
        env["EMPHASIS_STUDIO_RECOVERY"] = str(folder / "recovery")

        # The command line: the six-minute import beside its parse floor.
        imp_s, imp_mb, imp_runs = _median_process(_emphasis("import", str(take), "-o", str(long_json)), 3,
                                                  env)
        floor_s, floor_mb, _ = _median_process(_loadtxt(take, skip), 3, env)
        size_mb = take.stat().st_size / 2**20
        rows += [
            Row("baseline: numpy loadtxt of the six-minute BVH (process)", floor_s, "s", "", None,
                f"{size_mb:.0f} MB, 44,032 frames x 96 channels; peak {floor_mb:.0f} MB"),
            Row("emphasis import, six-minute take: time", imp_s, "s", "", None,
                f"{imp_s / floor_s:.1f}x the parse floor; runs {', '.join(f'{s:.1f}' for s in imp_runs)} s"),
            Row("emphasis import, six-minute take: peak memory", imp_mb, "MB", "", None,
                f"{imp_mb / floor_mb:.1f}x the parse floor's {floor_mb:.0f} MB"),
        ]

        # Reading and writing the six-minute motion file.
        motion = load_motion_json(long_json)
        out = folder / "written.json"
        read_s = median_seconds(lambda: load_motion_json(long_json), 3, warmup=0)
        write_s = median_seconds(lambda: save_motion_json(motion, out), 3, warmup=0)
        file_mb = long_json.stat().st_size / 2**20
        rows += [
            Row("read the six-minute motion file (load_motion_json)", read_s, "s", f"< {FILE_BUDGET_S:g} s",
                read_s < FILE_BUDGET_S, f"{file_mb:.0f} MB, the capture's arrays binary (format 4)"),
            Row("write the six-minute motion file (save_motion_json)", write_s, "s", f"< {FILE_BUDGET_S:g} s",
                write_s < FILE_BUDGET_S),
        ]

        # Fast start.
        pass_s, _, _ = _median_process([sys.executable, "-c", "pass"], 11, env)
        version_s, _, _ = _median_process(_emphasis("--version"), 11, env)
        small_s, _, _ = _median_process(_emphasis("import", str(CMU), "-o", str(small_json)), 5, env)
        small_floor_s, _, _ = _median_process(_loadtxt(CMU, first_frame_line(CMU)), 5, env)
        rows += [
            Row("baseline: python -c pass", pass_s, "s"),
            Row("emphasis --version", version_s, "s", f"<= {VERSION_BUDGET_S:g} s",
                version_s <= VERSION_BUDGET_S, f"{version_s - pass_s:.3f} s more than the bare interpreter"),
            Row("baseline: numpy loadtxt of cmu-01_01.bvh (process)", small_floor_s, "s"),
            Row("emphasis import cmu-01_01.bvh -o x.json", small_s / small_floor_s, "x the floor",
                f"<= {SMALL_IMPORT_BUDGET_RATIO:g}x", small_s / small_floor_s <= SMALL_IMPORT_BUDGET_RATIO,
                f"{small_s:.2f} s against {small_floor_s:.2f} s"),
        ]
        # How the import grows with the take, CPU beside wall (a loaded machine's wall time is
        # its neighbours' as much as ours): 1x, 4x and 16x the clip, each beside its parse floor.
        for repeats, source in ((1, CMU), (4, long_take(folder, 4)[0]), (REPEATS, take)):
            out = folder / f"x{repeats}.json"
            fw, fc, cw, cc = _cpu_pairs(_loadtxt(source, first_frame_line(source)),
                                        _emphasis("import", str(source), "-o", str(out)),
                                        5 if repeats == 1 else 3, env)
            rows.append(Row(f"emphasis import, {repeats}x the clip: CPU against the parse floor's", cc / fc,
                            "x the floor", f"<= {SMALL_IMPORT_BUDGET_RATIO:g}x" if repeats == 1 else "",
                            cc / fc <= SMALL_IMPORT_BUDGET_RATIO if repeats == 1 else None,
                            f"CPU {cc:.2f} s against {fc:.2f} s; wall {cw:.2f} s against {fw:.2f} s "
                            f"({cw / fw:.1f}x); medians of runs in turns"))
        wide = wide_rig(folder)
        wide_json = folder / "wide.json"
        fw, fc, cw, cc = _cpu_pairs(_loadtxt(wide, first_frame_line(wide)),
                                    _emphasis("import", str(wide), "-o", str(wide_json)), 3, env)
        rows.append(Row("emphasis import, the 2x-joints rig (61 joints): CPU against the parse floor's",
                        cc / fc, "x the floor", "", None,
                        f"CPU {cc:.2f} s against {fc:.2f} s; wall {cw:.2f} s against {fw:.2f} s"))

        # The studio: first paint, memory, autosave stalls, gestures.
        with _Display(env):
            demo, _, demo_cpu = _first_paints([], 5, env)
            long_paint, long_mb, long_cpu = _first_paints([str(long_json)], 3, env)
        demo_s, long_s = statistics.median(demo), statistics.median(long_paint)
        capture_mb = capture_megabytes(long_json)
        rows += [
            Row("studio launch to first paint, default demo", demo_s, "s", f"<= {DEMO_PAINT_BUDGET_S:g} s",
                demo_s <= DEMO_PAINT_BUDGET_S, f"fresh processes: {', '.join(f'{t:.2f}' for t in demo)} s; "
                f"CPU {demo_cpu:.2f} s (median, the process to its exit)"),
            Row("studio launch to first paint, six-minute motion file", long_s, "s",
                f"<= {LONG_PAINT_BUDGET_S:g} s", long_s <= LONG_PAINT_BUDGET_S,
                f"fresh processes: {', '.join(f'{t:.2f}' for t in long_paint)} s; "
                f"CPU {long_cpu:.2f} s (median, the process to its exit)"),
            Row("studio peak memory at first paint, six-minute take", long_mb / capture_mb, "x the capture",
                f"<= {MEMORY_BUDGET_RATIO:g}x", long_mb / capture_mb <= MEMORY_BUDGET_RATIO,
                f"{long_mb:.0f} MB against the capture's own arrays, {capture_mb:.0f} MB (the process's "
                "peak resident size, the interpreter, Qt and GL included)"),
        ]
        # Autosave stalls and the studio's memory at 1x, 4x and 16x (benchmarks.scale_studio).

        take4, _ = long_take(folder, 4)
        four_json = folder / "four-times.json"
        _timed_process(_emphasis("import", str(take4), "-o", str(four_json)))
        lengths = {1: small_json, 4: four_json, 16: long_json}
        rows += stall_rows(lengths)
        rows += io_stall_rows(long_json, take)
        rows += open_memory_rows({"six-minute motion file": long_json, "six-minute BVH": take})
        rows += memory_rows(lengths)
        # Three rounds, interleaved, each figure the median of its rounds: one round's step
        # moved by up to 1.5x between runs on a quiet machine.
        runs: dict[str, list[dict[str, Any]]] = {"clip": [], "six": [], "wide": []}
        for _round in range(GESTURE_ROUNDS):
            for name, path in (("clip", small_json), ("six", long_json), ("wide", wide_json)):
                runs[name].append(_child("--gestures", str(path)))
        clip, six, wide_steps = (median_gestures(runs[name]) for name in ("clip", "six", "wide"))
        for key, label in (("key_drag", "key drag step"), ("a_rate", "a_rate slider step"),
                           ("shape_rate", "shape-rate slider step")):
            small_ms, long_ms = clip["steps"][key]["ms"], six["steps"][key]["ms"]

            def cpu(figures: dict[str, Any], key: str = key) -> str:
                """The step's CPU time beside the a_rate step's, in the same process."""
                steps = figures["steps"]
                return (f"CPU {steps[key]['cpu_ms']:.1f} ms (the a_rate step's "
                        f"{steps['a_rate']['cpu_ms']:.1f} ms)")

            rows += [
                Row(f"{label}, 23 s clip", small_ms, "ms", f"< {STEP_BUDGET_MS:g} ms",
                    small_ms < STEP_BUDGET_MS, f"{cpu(clip)}; rounds {clip['steps'][key]['rounds']}"),
                Row(f"{label}, six-minute take", long_ms, "ms", f"< {STEP_BUDGET_MS:g} ms",
                    long_ms < STEP_BUDGET_MS, f"{long_ms / small_ms:.2f}x the 23 s clip's; {cpu(six)}"),
                Row(f"{label}, 2x-joints rig (61 joints)", wide_steps["steps"][key]["ms"], "ms",
                    f"< {STEP_BUDGET_MS:g} ms", wide_steps["steps"][key]["ms"] < STEP_BUDGET_MS,
                    f"{wide_steps['steps'][key]['ms'] / small_ms:.2f}x the 23 s clip's; {cpu(wide_steps)}"),
            ]
        rows += [
            Row("playback, 23 s clip", clip["playback_fps"], "frames/s", f">= {PLAYBACK_BUDGET_FPS:g}",
                clip["playback_fps"] >= PLAYBACK_BUDGET_FPS, f"rounds {clip['playback_rounds']}"),
            Row("playback, six-minute take", six["playback_fps"], "frames/s", f">= {PLAYBACK_BUDGET_FPS:g}",
                six["playback_fps"] >= PLAYBACK_BUDGET_FPS,
                f"distinct frames drawn per second; the status bar said {six['status_fps']:.1f} fps; "
                f"rounds {six['playback_rounds']}"),
        ]
        load_after = os.getloadavg()
        rows.append(Row("machine load during this run: 1-minute load average at its end", load_after[0],
                        "processes", "", None,
                        f"{os.cpu_count()} cores; at the start {load_before[0]:.1f} (1 min), "
                        f"{load_before[1]:.1f} (5 min); at the end {load_after[1]:.1f} (5 min), "
                        f"{load_after[2]:.1f} (15 min): above the core count, other processes shared the "
                        "machine and wall times include their share"))
        return rows


#: Rounds of the edit-step and playback children (:func:`median_gestures`).
GESTURE_ROUNDS = 3


def median_gestures(rounds: list[dict[str, Any]]) -> dict[str, Any]:
    """One ``--gestures`` figures dict from several rounds' (``rounds``, not modified): each
    step's wall and CPU medians and the playback rates the medians of the rounds', each
    step's and the playback's rounds listed (``rounds``, ``playback_rounds``) for the notes."""
    steps = {}
    for key, first in rounds[0]["steps"].items():
        if not (isinstance(first, dict) and "ms" in first):
            steps[key] = first  # not a timed step (the counts): the same in every round
            continue
        values = [r["steps"][key]["ms"] for r in rounds]
        steps[key] = {"ms": statistics.median(values),
                      "cpu_ms": statistics.median(r["steps"][key]["cpu_ms"] for r in rounds),
                      "rounds": ", ".join(f"{v:.1f}" for v in values) + " ms"}
    fps = [r["playback_fps"] for r in rounds]
    return {"steps": steps, "playback_fps": statistics.median(fps),
            "status_fps": statistics.median(r["status_fps"] for r in rounds),
            "playback_rounds": ", ".join(f"{v:.1f}" for v in fps) + " frames/s"}


def measure_stall(path: Path) -> dict[str, object]:
    """In a process with a display: the studio on ``path``, a 1 ms heartbeat, :data:`STALL_EDITS`
    edits each followed by its recovery write; the longest heartbeat gap overlapping each write."""
    from PySide6.QtCore import Qt, QTimer

    from benchmarks.bench_studio import CAPTURE_SELECTED, _open_studio
    from engine.formats.motion_json import load_motion_json

    app, window, _counter, _finish = _open_studio(load_motion_json(path), path.name, CAPTURE_SELECTED)
    ticks: list[float] = []
    heartbeat = QTimer()
    heartbeat.setTimerType(Qt.TimerType.PreciseTimer)
    heartbeat.setInterval(HEARTBEAT_MS)
    heartbeat.timeout.connect(lambda: ticks.append(time.perf_counter()))
    recovery = window.recovery
    writes: list[list[float]] = []
    # The GUI thread's own work in each slice of a write (its CPU time: the machine's load
    # does not change it), beside the wall-clock gaps the heartbeat sees.
    from app.studio.sliced_write import SlicedWrite

    slice_cpu: list[float] = []
    real_step = SlicedWrite.step

    def step(self: SlicedWrite, seconds: float = 0.002) -> bool:
        started = time.thread_time()
        try:
            return real_step(self, seconds)
        finally:
            slice_cpu.append(time.thread_time() - started)

    SlicedWrite.step = step  # type: ignore[method-assign]
    original_write_soon = recovery.write_soon

    def write_soon() -> None:
        started = time.perf_counter()
        original_write_soon()
        if recovery.writing():
            writes.append([started, float("nan")])

    recovery.write_soon = write_soon  # the timer's connection calls through the attribute
    recovery.timer.timeout.disconnect()
    recovery.timer.timeout.connect(write_soon)
    recovery.written.connect(lambda _ok: writes[-1].__setitem__(1, time.perf_counter()) if writes else None)

    def run_until(done: Any, limit: float = 120.0) -> None:
        deadline = time.perf_counter() + limit
        while not done():
            if time.perf_counter() > deadline:
                raise RuntimeError("the recovery write did not finish")
            app.processEvents()

    heartbeat.start()
    document = window.document
    for i in range(STALL_EDITS):
        motion = document.motion
        document.apply(motion.with_settings(motion.settings.updated(a_rate=0.4 + 0.05 * i)), "bench edit")
        run_until(lambda i=i: len(writes) > i and writes[i][1] == writes[i][1])  # the end is set (not nan)
        settle = time.perf_counter() + 0.2  # the write's end apart from the next edit's work
        run_until(lambda settle=settle: time.perf_counter() > settle)
    # The floor: the same heartbeat with the studio idle, as long as the longest write.
    idle_from = time.perf_counter()
    idle_for = max(e - s for s, e in writes)
    run_until(lambda: time.perf_counter() > idle_from + idle_for)
    idle_to = time.perf_counter()
    heartbeat.stop()

    def longest_gap(start: float, end: float) -> float:
        gaps = [b - a for a, b in zip(ticks, ticks[1:], strict=False) if b >= start and a <= end]
        return max(gaps) * 1e3 if gaps else float("nan")

    per_write = [longest_gap(s, e) for s, e in writes]
    all_gaps = [b - a for a, b in zip(ticks, ticks[1:], strict=False)]
    durations = [e - s for s, e in writes]
    SlicedWrite.step = real_step  # type: ignore[method-assign]
    document.undo_stack.setClean()
    window.close()
    return {"slice_cpu_ms": max(slice_cpu) * 1e3, "slices": len(slice_cpu),
            "idle_ms": longest_gap(idle_from, idle_to), "idle_s": idle_to - idle_from,
            "first_ms": per_write[0], "later_ms": max(per_write[1:]), "per_write_ms": per_write,
            "first_write_s": durations[0], "later_write_s": statistics.median(durations[1:]),
            "later_writes": len(per_write) - 1, "median_gap_ms": statistics.median(all_gaps) * 1e3}


#: The file work timed by :func:`measure_io_stalls`, in this order.
IO_STEPS = ("save", "open_bvh", "open_json", "rekey")


def measure_io_stalls(path: Path, bvh: Path) -> dict[str, object]:
    """In a process with a display: the studio on the motion file ``path`` (the six-minute
    take), a 1 ms heartbeat, then each of :data:`IO_STEPS` through the window's own actions
    (save to a new file, File > Open of the BVH ``bvh`` and of ``path``, Capture > Re-key);
    per step the longest heartbeat gap while the worker ran (``*_work_ms``: gaps that end
    before its result is applied) and from then until the result was applied on the GUI
    thread and, when the document changed, the viewport drew it (``*_apply_ms``: the views
    rebuilt for the new document, over the event-loop turns they take; ``*_apply_cpu_ms``
    the thread CPU time of the call that applies it; ``*_apply_turn_cpu_ms`` the GUI
    thread's CPU time between two heartbeat ticks, the longest in that span: the longest
    turn's own work, whatever the machine's load), their durations, and whether the
    progress dialog showed."""
    from PySide6.QtCore import Qt, QTimer

    from app.studio import io_worker
    from benchmarks.bench_studio import CAPTURE_SELECTED, _open_studio
    from engine.capture.key_extraction import KeySpec
    from engine.formats.motion_json import load_motion_json

    app, window, _counter, _finish = _open_studio(load_motion_json(path), path.name, CAPTURE_SELECTED)
    window.document.path = path.resolve()
    ticks: list[float] = []
    cpus: list[float] = []  # the GUI thread's CPU time at each tick
    heartbeat = QTimer()
    heartbeat.setTimerType(Qt.TimerType.PreciseTimer)
    heartbeat.setInterval(HEARTBEAT_MS)
    heartbeat.timeout.connect(lambda: (ticks.append(time.perf_counter()), cpus.append(time.thread_time())))
    # When each task's result began to be applied (on the GUI thread), that work's thread CPU
    # time, and whether its progress dialog showed.
    marks: dict[str, float] = {}
    dialogs: list[str] = []
    real_deliver, real_show = io_worker.IoRunner._deliver, io_worker.IoRunner._show_progress

    def deliver(self: Any, task: Any, result: Any, error: Any) -> None:
        marks.setdefault("applying", time.perf_counter())
        cpu = time.thread_time()
        try:
            real_deliver(self, task, result, error)
        finally:
            marks["apply_cpu"] = marks.get("apply_cpu", 0.0) + time.thread_time() - cpu

    def show(self: Any, task: Any, *args: Any) -> None:
        real_show(self, task, *args)
        if task.dialog is not None:
            dialogs.append(task.label)

    io_worker.IoRunner._deliver = deliver  # type: ignore[method-assign]
    io_worker.IoRunner._show_progress = show  # type: ignore[method-assign]
    io_worker.io_runner(window)._delivered.disconnect()
    window.io._delivered.connect(window.io._deliver)
    errors: list[str] = []
    window.show_error = lambda title, text: errors.append(f"{title}: {text}")
    window.recovery.timer.stop()
    window.recovery.timer.timeout.disconnect()  # the autosave's own stalls are measured apart
    folder = Path(tempfile.mkdtemp(prefix="bench-scale-io-"))

    def settle(seconds: float) -> None:
        until = time.perf_counter() + seconds
        while time.perf_counter() < until:
            app.processEvents()

    def longest_gap(start: float, end: float) -> float:
        gaps = [b - a for a, b in zip(ticks, ticks[1:], strict=False) if b >= start and a <= end]
        return max(gaps) * 1e3 if gaps else float("nan")

    steps = {"save": lambda: window.save_to(folder / "saved.json"),
             "open_bvh": lambda: window.open_path(bvh),
             "open_json": lambda: window.open_path(path),
             "rekey": lambda: window.capture_menu.rekey(KeySpec("poses", 0.6))}
    heartbeat.start()
    settle(0.5)
    idle_from = time.perf_counter()
    settle(1.0)
    figures: dict[str, object] = {"idle_ms": longest_gap(idle_from, time.perf_counter())}
    for name in IO_STEPS:
        marks.clear()
        dialogs.clear()
        window.document.undo_stack.setClean()
        motion_before, paints_before = window.document.motion, window.viewport.paint_count
        started, cpu = time.perf_counter(), time.process_time()
        if not steps[name]():
            raise RuntimeError(f"{name} did not start")
        deadline = started + 600.0
        while window.io.busy():
            if time.perf_counter() > deadline:
                raise RuntimeError(f"{name} did not finish")
            app.processEvents()
        if window.document.motion is not motion_before:  # the viewport draws it over turns of its own
            while window.viewport.opening() or window.viewport.paint_count == paints_before:
                if time.perf_counter() > deadline:
                    raise RuntimeError(f"{name}: the viewport did not draw the new document")
                app.processEvents()
        ended = time.perf_counter()
        if errors:
            raise RuntimeError(f"{name} failed: {errors[-1]}")
        applying = marks.get("applying", ended)
        figures[f"{name}_apply_cpu_ms"] = marks.get("apply_cpu", 0.0) * 1e3
        figures[f"{name}_work_s"] = applying - started
        figures[f"{name}_apply_s"] = ended - applying
        figures[f"{name}_cpu_s"] = time.process_time() - cpu
        figures[f"{name}_progress"] = bool(dialogs)
        settle(0.5)  # the heartbeat's next tick after the apply, which closes its gap, comes first
        work_gaps = [b - a for a, b in zip(ticks, ticks[1:], strict=False) if started <= b <= applying]
        figures[f"{name}_work_ms"] = max(work_gaps) * 1e3 if work_gaps else float("nan")
        figures[f"{name}_apply_ms"] = longest_gap(applying, ended)
        turns = [c - b for a, z, b, c in zip(ticks, ticks[1:], cpus, cpus[1:], strict=False)
                 if z >= applying and a <= ended]
        figures[f"{name}_apply_turn_cpu_ms"] = max(turns) * 1e3 if turns else float("nan")
    heartbeat.stop()
    io_worker.IoRunner._deliver = real_deliver  # type: ignore[method-assign]
    io_worker.IoRunner._show_progress = real_show  # type: ignore[method-assign]
    window.document.undo_stack.setClean()
    window.close()
    return figures


def measure_gestures(path: Path) -> dict[str, object]:
    """In a process with a display: the studio section's gestures and playback on ``path``."""
    from benchmarks.bench_studio import measure_motion
    from engine.formats.motion_json import load_motion_json

    motion = load_motion_json(path)
    return measure_motion(motion.with_settings(motion.settings.updated(shape_rate=0.01)), path.name)


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) == 3 and args[0] == "--io-stall":
        with tempfile.TemporaryDirectory(prefix="bench-scale-recovery-") as folder:
            os.environ.setdefault("EMPHASIS_STUDIO_RECOVERY", folder)
            print(json.dumps(measure_io_stalls(Path(args[1]), Path(args[2]))), flush=True)
        return 0
    if len(args) == 2 and args[0] in ("--stall", "--gestures"):
        with tempfile.TemporaryDirectory(prefix="bench-scale-recovery-") as folder:
            os.environ.setdefault("EMPHASIS_STUDIO_RECOVERY", folder)
            measure = measure_stall if args[0] == "--stall" else measure_gestures
            print(json.dumps(measure(Path(args[1]))), flush=True)
        return 0
    for row in run():
        print(f"{row.name}: {row.value:.3g} {row.unit} (budget {row.budget}) {row.note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
