"""``bench_scale``'s studio rows at 1x, 4x and 16x the CMU clip: autosave stalls and memory,
and the stalls of the file work (save, open, re-key) on the six-minute take.

- **Autosave stalls**: ``python -m benchmarks.bench_scale --stall FILE`` (a 1 ms ``QTimer``
  heartbeat in the studio's event loop, :data:`benchmarks.bench_scale.STALL_EDITS` edits each
  followed by its recovery write): the longest gap between ticks overlapping a write, beside
  the same heartbeat's longest gap with the studio idle (the machine's own scheduling delays,
  large on a loaded machine), and the longest GUI-thread CPU time of one slice of a write
  (``time.thread_time``: what the write itself costs the event loop, whatever the load).
- **File work**: ``python -m benchmarks.bench_scale --io-stall FILE BVH`` (the same heartbeat
  during Save, File > Open of the BVH and of the motion file, Capture > Re-key, through the
  window's own actions): the longest gap while the worker runs, and while its result is
  applied on the GUI thread (the views rebuilt for the new motion), beside that work's CPU.
- **Memory**: ``python -m benchmarks.scale_studio --memory FILE`` opens the studio on the file
  as the user sees it (first paint, three objects selected), lets its event loop run until the
  background work is done, and reports the process's resident size then and its peak; the same
  on the default demo (no capture) is the studio's fixed cost (the interpreter, Qt, GL, fonts).
  The take's memory is the difference, beside the capture's own arrays (its frames and dense
  channels, float64). ``--open-memory FILE`` opens the file through File > Open in a studio
  on the demo instead (the reading as the window does it), and reports the peak during the
  open and what stays.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from benchmarks.bench_studio import XVFB_SCREEN, _environment
from benchmarks.common import Row

ROOT = Path(__file__).resolve().parent.parent
STALL_BUDGET_MS = 16.0
MEMORY_BUDGET_RATIO = 3.0
#: How long the studio's event loop runs after the first paint before memory is read.
SETTLE_S = 3.0


def run_module_child(module: str, *args: str, env: dict[str, str] | None = None) -> dict[str, Any]:
    """Run ``python -m MODULE ARGS`` with a display; its last JSON line."""
    command = [sys.executable, "-m", module, *args]
    env = dict(_environment() if env is None else env)
    if not env.get("DISPLAY"):
        command = ["xvfb-run", "-a", "-s", XVFB_SCREEN, *command]
    done = subprocess.run(command, capture_output=True, text=True, cwd=ROOT, env=env, timeout=1800)
    if done.returncode != 0:
        raise RuntimeError(f"{module} {' '.join(args[:1])} failed: {done.stderr.strip().splitlines()[-3:]}")
    result: dict[str, Any] = json.loads([ln for ln in done.stdout.splitlines() if ln.startswith("{")][-1])
    return result


def capture_megabytes(path: Path) -> float:
    """The capture's own arrays in ``path`` (frames, dense rotations and translations), MiB."""
    from engine.formats.motion_json import load_motion_json

    capture = load_motion_json(path).capture
    assert capture is not None
    arrays = [capture.frames, *capture.rotations.values(), *capture.translations.values()]
    return sum(a.nbytes for a in arrays) / 2**20


def stall_rows(files: dict[int, Path]) -> list[Row]:
    """The autosave rows for each ``{repeats: motion file}``."""
    rows: list[Row] = []
    for repeats, path in files.items():
        stall = run_module_child("benchmarks.bench_scale", "--stall", str(path))
        label = f"{repeats}x"
        rows += [
            Row(f"baseline: longest heartbeat gap, studio idle ({label})", stall["idle_ms"], "ms", "", None,
                f"the same heartbeat for {stall['idle_s']:.1f} s with nothing written: the machine's "
                "own scheduling delays"),
            Row(f"longest event-loop stall during the first recovery write ({label})", stall["first_ms"],
                "ms", f"<= {STALL_BUDGET_MS:g} ms", stall["first_ms"] <= STALL_BUDGET_MS,
                f"a 1 ms QTimer heartbeat, the longest gap between its ticks that overlaps the write "
                f"(which took {stall['first_write_s']:.2f} s in slices; the heartbeat's median gap "
                f"{stall['median_gap_ms']:.2f} ms)"),
            Row(f"longest event-loop stall during the later recovery writes ({label})", stall["later_ms"],
                "ms", f"<= {STALL_BUDGET_MS:g} ms", stall["later_ms"] <= STALL_BUDGET_MS,
                f"the longest over {stall['later_writes']} writes after edits (each "
                f"{stall['later_write_s']:.2f} s, median); per write "
                + ", ".join(f"{v:.1f}" for v in stall["per_write_ms"]) + " ms"),
            Row(f"longest GUI-thread work of one autosave slice ({label})", stall["slice_cpu_ms"], "ms CPU",
                f"<= {STALL_BUDGET_MS:g} ms", stall["slice_cpu_ms"] <= STALL_BUDGET_MS,
                f"thread CPU time of the longest of {stall['slices']} slices (the writes' whole share of "
                "the event loop; the load does not change it)"),
        ]
    return rows


#: The file work of :func:`benchmarks.bench_scale.measure_io_stalls`, with its row labels.
IO_STEP_LABELS = {"save": "Save", "open_bvh": "File > Open of the six-minute BVH",
                  "open_json": "File > Open of the six-minute motion file",
                  "rekey": "Capture > Re-key of the six-minute take (poses:0.6)"}


def io_stall_rows(path: Path, bvh: Path) -> list[Row]:
    """The file-work rows on the six-minute take (motion file ``path``, BVH ``bvh``):
    ``python -m benchmarks.bench_scale --io-stall PATH BVH``."""
    got = run_module_child("benchmarks.bench_scale", "--io-stall", str(path), str(bvh))
    rows = [Row("baseline: longest heartbeat gap, studio idle (file work)", got["idle_ms"], "ms", "", None,
                "the same 1 ms heartbeat for 1 s with nothing running")]
    for step, label in IO_STEP_LABELS.items():
        work, apply = got[f"{step}_work_ms"], got[f"{step}_apply_ms"]
        shown = "yes" if got[f"{step}_progress"] else "no"
        cpu_ms, until_s = got[f"{step}_apply_cpu_ms"], got[f"{step}_apply_s"]
        rows += [
            Row(f"longest event-loop stall while the worker runs: {label}", work, "ms",
                f"<= {STALL_BUDGET_MS:g} ms", work <= STALL_BUDGET_MS,
                f"the worker ran {got[f'{step}_work_s']:.2f} s; a 1 ms QTimer heartbeat, its longest gap "
                f"before the result is applied; progress dialog shown: {shown}"),
            Row(f"longest event-loop stall while the result is applied: {label}", apply, "ms", "", None,
                f"the GUI thread's own work (the views rebuilt for the new motion, until the viewport "
                f"drew it): {cpu_ms:.0f} ms of its CPU in the call that applies it, the longest "
                f"event-loop turn {got[f'{step}_apply_turn_cpu_ms']:.0f} ms of CPU; "
                f"until done {until_s:.2f} s"),
        ]
    return rows


def memory_rows(files: dict[int, Path]) -> list[Row]:
    """The memory rows for each ``{repeats: motion file}``, beside the studio on the demo."""
    base = run_module_child("benchmarks.scale_studio", "--memory", "")
    rows = [Row("baseline: studio on the default demo, resident memory", base["rss_mb"], "MB", "", None,
                f"peak {base['peak_mb']:.0f} MB: the interpreter, Qt, GL, fonts (the fixed cost)")]
    for repeats, path in files.items():
        got = run_module_child("benchmarks.scale_studio", "--memory", str(path))
        capture_mb = capture_megabytes(path)
        take = got["rss_mb"] - base["rss_mb"]
        peak = got["peak_mb"] - base["peak_mb"]
        rows += [
            Row(f"studio memory with the take open, beyond the demo ({repeats}x)", take / capture_mb,
                "x the capture", f"<= {MEMORY_BUDGET_RATIO:g}x", take / capture_mb <= MEMORY_BUDGET_RATIO,
                f"{got['rss_mb']:.0f} MB resident {SETTLE_S:g} s after the first paint, {take:.0f} MB beyond "
                f"the demo's, against the capture's own arrays, {capture_mb:.1f} MB"),
            Row(f"studio peak memory while opening the take, beyond the demo ({repeats}x)", peak / capture_mb,
                "x the capture", "", None,
                f"peak {got['peak_mb']:.0f} MB (the process's ru_maxrss), {peak:.0f} MB beyond the demo's"),
        ]
    return rows


def open_memory_rows(files: dict[str, Path]) -> list[Row]:
    """For each ``{label: file}``: the studio on the default demo, then File > Open of the file
    (``python -m benchmarks.scale_studio --open-memory FILE``): its resident memory's peak
    during the open and its growth :data:`SETTLE_S` after, beside the capture's arrays."""
    rows: list[Row] = []
    for label, path in files.items():
        got = run_module_child("benchmarks.scale_studio", "--open-memory", str(path))
        capture_mb = got["capture_mb"]
        kept = got["kept_mb"] / capture_mb
        rows += [
            Row(f"File > Open of the {label}: peak memory beyond the studio's before",
                got["peak_mb"] / capture_mb, "x the capture", "", None,
                f"{got['peak_mb']:.0f} MB more at the peak (VmHWM, reset before the open) than the "
                f"{got['before_mb']:.0f} MB resident on the demo before, against the capture's arrays, "
                f"{capture_mb:.1f} MB"),
            Row(f"File > Open of the {label}: memory kept beyond the studio's before", kept,
                "x the capture", f"<= {MEMORY_BUDGET_RATIO:g}x", kept <= MEMORY_BUDGET_RATIO,
                f"{got['kept_mb']:.0f} MB more resident {SETTLE_S:g} s after the open"),
        ]
    return rows


def _status_mb() -> dict[str, float]:
    with open("/proc/self/status", encoding="ascii") as f:
        return {k: int(v.split()[0]) / 1024.0 for k, v in (ln.split(":", 1) for ln in f)
                if k in ("VmRSS", "VmHWM")}


def measure_open_memory(path: Path) -> dict[str, float]:
    """In a process with a display: the studio on the default demo, then File > Open of
    ``path`` (``open_path``, waited for); the resident megabytes before, the peak during (the
    process's VmHWM, reset first) and the growth once the event loop has run :data:`SETTLE_S`."""
    import gc

    from benchmarks.bench_studio import _open_studio
    from engine.demos import DEFAULT_DEMO, load_demo

    app, window, _counter, _finish = _open_studio(load_demo(DEFAULT_DEMO), DEFAULT_DEMO, ())
    errors: list[str] = []
    window.show_error = lambda _title, text: errors.append(text)
    gc.collect()
    before = _status_mb()["VmRSS"]
    with open("/proc/self/clear_refs", "w", encoding="ascii") as f:
        f.write("5")  # VmHWM from the resident size now
    if not window.open_path(path, wait=True):
        raise RuntimeError(f"opening {path} failed: {errors[-1:]}")
    deadline = time.perf_counter() + SETTLE_S
    while time.perf_counter() < deadline:
        app.processEvents()
        time.sleep(0.005)
    gc.collect()
    after = _status_mb()
    capture = window.document.motion.capture
    assert capture is not None
    arrays = [capture.frames, *capture.rotations.values(), *capture.translations.values()]
    result = {"before_mb": before, "peak_mb": after["VmHWM"] - before, "kept_mb": after["VmRSS"] - before,
              "capture_mb": sum(a.nbytes for a in arrays) / 2**20}
    window.document.undo_stack.setClean()
    window.close()
    return result


def _resident_mb() -> float:
    with open("/proc/self/statm", encoding="ascii") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def measure_memory(path: Path | None) -> dict[str, float]:
    """In a process with a display: the studio on ``path`` (None: the default demo) as the
    user sees it; its resident and peak megabytes once the event loop has run :data:`SETTLE_S`."""
    import gc

    from benchmarks.bench_studio import CAPTURE_SELECTED, _open_studio

    if path is None:
        from engine.demos import DEFAULT_DEMO, load_demo

        motion, name, selected = load_demo(DEFAULT_DEMO), DEFAULT_DEMO, tuple[str, ...]()
    else:
        from engine.formats.motion_json import load_motion_json

        motion, name, selected = load_motion_json(path), path.name, CAPTURE_SELECTED
    app, window, _counter, _finish = _open_studio(motion, name, selected)
    del motion
    deadline = time.perf_counter() + SETTLE_S
    while time.perf_counter() < deadline:
        app.processEvents()
        time.sleep(0.005)
    gc.collect()
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    result = {"rss_mb": _resident_mb(), "peak_mb": peak}
    window.document.undo_stack.setClean()
    window.close()
    return result


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) == 2 and args[0] == "--open-memory":
        import tempfile

        with tempfile.TemporaryDirectory(prefix="bench-scale-memory-") as folder:
            os.environ.setdefault("EMPHASIS_STUDIO_RECOVERY", folder)
            print(json.dumps(measure_open_memory(Path(args[1]))), flush=True)
        return 0
    if len(args) == 2 and args[0] == "--memory":
        import tempfile

        with tempfile.TemporaryDirectory(prefix="bench-scale-memory-") as folder:
            os.environ.setdefault("EMPHASIS_STUDIO_RECOVERY", folder)
            print(json.dumps(measure_memory(Path(args[1]) if args[1] else None)), flush=True)
        return 0
    print("usage: python -m benchmarks.scale_studio --memory FILE|''", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
