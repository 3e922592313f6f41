"""Killed batches (issue 24.4): ``emphasis bake 'in/*.bvh' -o out/ --jobs 2`` SIGKILLed in rounds.

Each round bakes :data:`CLIPS` short BVH clips (the CMU capture's first 120 frames, or the
``punch`` demo baked to BVH when the capture is absent) with two workers and SIGKILLs the
batch process after a seeded number of its "wrote" lines (0 to 6; 0: as soon as the pool
has started). Then, counted per round: *processes left* (any process of the batch's session
alive 30 s after the kill), *unreported outputs* (an output in ``out/`` the batch never
reported), *outputs after the kill* (an output appearing or changing after the batch died,
watched for :data:`WATCH_SECONDS`), *pipes held* (the caller's pipes still open, so
``communicate`` would not return), and *broken outputs* (a reported output that does not
read back). Targets: 0 of each.
"""

from __future__ import annotations

import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from benchmarks.common import Row

TITLE = "Killed batches: no process left, no unreported output (issue 24)"
COMMAND = "python -m benchmarks.run batch_kills"
ROUNDS = 30
CLIPS = 16
SEED = 24
WATCH_SECONDS = 1.0
ROOT = Path(__file__).resolve().parent.parent
CMU = ROOT.parent / "shared" / "data" / "cmu-01_01.bvh"


@dataclass
class KillCounts:
    rounds: int = 0
    reported: int = 0
    processes_left: int = 0
    unreported_outputs: int = 0
    outputs_after_kill: int = 0
    pipes_held: int = 0
    broken_outputs: int = 0
    examples: dict[str, str] = field(default_factory=dict)

    def failure(self, what: str, example: str) -> None:
        setattr(self, what, getattr(self, what) + 1)
        self.examples.setdefault(what, example[:300])


def _clips(folder: Path) -> None:
    folder.mkdir(parents=True)
    if CMU.is_file():
        lines = CMU.read_text(encoding="utf-8").splitlines()
        start = lines.index("MOTION")
        text = "\n".join([*lines[:start + 1], "Frames: 120", lines[start + 2],
                          *lines[start + 3:start + 123]])
    else:
        from engine.demos import demo_path
        from engine.formats.bvh import baked_bvh_text
        from engine.formats.io import load_motion
        from engine.method.emphasis import emphasize

        motion = load_motion(demo_path("punch"))
        text = baked_bvh_text(emphasize(motion), motion.baked_frames(), emphasised=False)
    for i in range(CLIPS):
        (folder / f"clip{i:02d}.bvh").write_text(text + "\n", encoding="utf-8")


def session_processes(session: int) -> set[int]:
    """Live processes of ``session`` (processes reparented to init keep their session)."""
    out = set()
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()
        if fields[0] != "Z" and int(fields[3]) == session:
            out.add(int(entry.name))
    return out


def _snapshot(folder: Path) -> dict[str, int]:
    return {p.name: p.stat().st_mtime_ns for p in folder.iterdir() if not p.name.endswith(".part")} \
        if folder.is_dir() else {}


def kill_round(counts: KillCounts, folder: Path, lines_before_kill: int) -> None:
    """One round in ``folder`` (see the module docstring)."""
    from engine.formats.io import load_motion

    out = folder / "out"
    argv = [sys.executable, "-m", "app.cli.main", "bake", str(folder / "in" / "*.bvh"), "-o", f"{out}/",
            "--jobs", "2"]
    # Unbuffered: a buffered readline may take the next lines into its buffer, where the
    # communicate below (which reads the pipe itself) would never see them.
    child = subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, bufsize=0,
                             start_new_session=True)
    assert child.stdout is not None
    seen = []
    if lines_before_kill == 0:
        deadline = time.monotonic() + 60
        while len(session_processes(child.pid)) < 3 and time.monotonic() < deadline:
            time.sleep(0.01)  # the fork server and the workers are up
    for _ in range(lines_before_kill):
        seen.append(child.stdout.readline().decode("utf-8", "replace"))
    child.send_signal(signal.SIGKILL)
    counts.rounds += 1
    try:
        rest = child.communicate(timeout=30)[0].decode("utf-8", "replace")
    except subprocess.TimeoutExpired:
        counts.failure("pipes_held", f"round {counts.rounds}: communicate did not return in 30 s")
        rest = ""
    at_death = _snapshot(out)
    deadline = time.monotonic() + 30
    while session_processes(child.pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    left = session_processes(child.pid)
    if left:
        counts.failure("processes_left", f"round {counts.rounds}: {sorted(left)}")
        for pid in left:
            _kill(pid)
    time.sleep(WATCH_SECONDS)
    after = _snapshot(out)
    if after != at_death:
        changed = sorted(set(after.items()) ^ set(at_death.items()))
        counts.failure("outputs_after_kill", f"round {counts.rounds}: {changed}")
    reported = {Path(line.split()[1]).name for line in ("".join(seen) + rest).splitlines()
                if line.startswith("wrote ")}
    counts.reported += len(reported)
    for name in sorted(set(after) - reported):
        counts.failure("unreported_outputs", f"round {counts.rounds}: {name}")
    for name in sorted(reported & set(after)):
        try:
            load_motion(out / name) if name.endswith(".bvh") else None
        except Exception as exc:  # noqa: BLE001 - what the campaign counts
            counts.failure("broken_outputs", f"round {counts.rounds}: {name}: {exc}")


def _kill(pid: int) -> None:
    import os

    try:
        os.kill(pid, signal.SIGKILL)
    except OSError:
        pass


def campaign(rounds: int = ROUNDS, seed: int = SEED) -> KillCounts:
    counts = KillCounts()
    rng = random.Random(seed)
    folder = Path(tempfile.mkdtemp(prefix="emphasis-kills-"))
    try:
        _clips(folder / "in")
        for _ in range(rounds):
            shutil.rmtree(folder / "out", ignore_errors=True)
            kill_round(counts, folder, rng.randint(0, 6))
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return counts


def rows(c: KillCounts) -> list[Row]:
    def zero(name: str, key: str) -> Row:
        value = getattr(c, key)
        return Row(name, value, "rounds", "0", value == 0, c.examples.get(key, ""))

    return [
        Row("batches SIGKILLed", c.rounds, "rounds", f">= {ROUNDS}", c.rounds >= ROUNDS,
            f"{CLIPS} clips each, --jobs 2, killed after 0 to 6 reports; {c.reported} outputs reported "
            "in all"),
        zero("processes left 30 s after the kill", "processes_left"),
        zero("outputs not reported by the batch", "unreported_outputs"),
        zero(f"outputs appearing or changing after the kill (watched {WATCH_SECONDS:g} s)",
             "outputs_after_kill"),
        zero("caller's pipes held open", "pipes_held"),
        zero("reported outputs that do not read back", "broken_outputs"),
    ]


def run(rounds: int = ROUNDS) -> list[Row]:
    """``rounds`` killed batches (``python -m benchmarks.run batch_kills``)."""
    if not sys.platform.startswith("linux"):
        raise RuntimeError("the kill rounds read /proc (Linux)")
    return rows(campaign(rounds))
