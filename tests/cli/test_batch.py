"""``emphasis bake|render|export IN... -o DIR/``: several inputs, worker processes, one progress
bar, every failure listed at the end, no partial outputs."""

from __future__ import annotations

import io
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from app.cli.batch import BatchProgress, expand_inputs, plan
from app.cli.main import main
from benchmarks.bench_batch import time_shifted_copies
from engine.demos import demo_path
from tests.cli.helpers import run


def _inputs(tmp_path: Path) -> Path:
    """A folder with two good motion files and one broken one."""
    folder = tmp_path / "in"
    folder.mkdir()
    shutil.copy(demo_path("punch"), folder / "a.json")
    shutil.copy(demo_path("wave"), folder / "b.json")
    (folder / "broken.json").write_text("{", encoding="utf-8")
    return folder


def test_demo_names_files_and_globs_bake_into_a_folder(tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    folder = _inputs(tmp_path)
    (folder / "broken.json").unlink()
    out = tmp_path / "out"
    status, stdout, stderr = run(capsys, "bake", "bow", str(folder / "*.json"), "-o", f"{out}/",
                                 "--format", "csv", "--jobs", "1")
    assert status == 0, stderr
    assert sorted(p.name for p in out.iterdir()) == ["a.csv", "b.csv", "bow.csv"]
    assert sorted(stdout.splitlines()) == sorted(
        f"wrote {out / n}.csv ({f} frames)" for n, f in (("bow", 45), ("a", 25), ("b", 53)))
    # stderr is no terminal here: a plain line per file, then the total.
    lines = stderr.splitlines()
    assert lines[:3] == ["bake 1/3 bow: done", f"bake 2/3 {folder / 'a.json'}: done",
                         f"bake 3/3 {folder / 'b.json'}: done"]
    assert lines[3].startswith(f"emphasis bake: 3 inputs written to {out} in ")


def test_bad_inputs_are_listed_at_the_end_and_leave_no_file(tmp_path: Path,
                                                           capsys: pytest.CaptureFixture[str]) -> None:
    folder = _inputs(tmp_path)
    out = tmp_path / "out"
    status, stdout, stderr = run(capsys, "bake", str(folder / "broken.json"), str(folder / "a.json"),
                                 str(tmp_path / "missing.json"), str(tmp_path / "none*.bvh"),
                                 str(folder / "b.json"), "-o", str(out) + "/", "--jobs", "1")
    assert status == 2
    assert sorted(p.name for p in out.iterdir()) == ["a.json", "b.json"]  # no broken.json, no .part
    assert stdout.count("wrote ") == 2
    summary = stderr[stderr.index("emphasis bake: 3 of 5 inputs failed:"):].splitlines()
    assert summary[1].startswith(f"  {folder / 'broken.json'}: line 1 column 2: not valid JSON")
    assert summary[2:] == [f"  {tmp_path / 'missing.json'}: no such file",
                           f"  {tmp_path / 'none*.bvh'}: no file matches this pattern"]


def test_worker_processes_write_what_one_process_writes(tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]) -> None:
    folder = _inputs(tmp_path)
    inputs = [str(folder / "a.json"), str(folder / "broken.json"), "jump", str(folder / "b.json")]
    status1, out1, _ = run(capsys, "bake", *inputs, "-o", f"{tmp_path}/one/", "--jobs", "1")
    status2, out2, err2 = run(capsys, "bake", *inputs, "-o", f"{tmp_path}/two/", "--jobs", "2")
    assert (status1, status2) == (2, 2)
    names = sorted(p.name for p in (tmp_path / "one").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "two").iterdir())
    assert names == ["a.json", "b.json", "jump.json"]
    for name in names:
        assert (json.loads((tmp_path / "one" / name).read_text(encoding="utf-8"))
                == json.loads((tmp_path / "two" / name).read_text(encoding="utf-8")))
    assert (sorted(out1.replace("/one/", "/x/").splitlines())
            == sorted(out2.replace("/two/", "/x/").splitlines()))
    assert "emphasis bake: 1 of 4 inputs failed:" in err2 and "broken.json: line 1 column 2" in err2


def test_export_takes_several_inputs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    status, stdout, stderr = run(capsys, "export", "punch", "wave", "-o", str(tmp_path), "-j", "2")
    assert status == 0, stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["punch.glb", "wave.glb"]
    assert sorted(stdout.splitlines()) == [
        f"wrote {tmp_path / 'punch.glb'} (15 nodes, 25 frames at 24 fps)",
        f"wrote {tmp_path / 'wave.glb'} (15 nodes, 53 frames at 24 fps)"]


@pytest.mark.gl
def test_render_takes_several_inputs(needs_gl: None, tmp_path: Path,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    status, stdout, stderr = run(capsys, "render", "punch", "bow", "-o", f"{tmp_path}/",
                                 "--frames", "0,8", "--size", "64x32", "-j", "2")
    assert status == 0, stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bow.png", "punch.png"]
    assert sorted(stdout.splitlines()) == [f"wrote {tmp_path / n}.png (filmstrip of 2 frames, 64x32 each)"
                                           for n in ("bow", "punch")]


def test_two_inputs_with_one_output_name_are_refused(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "x").mkdir()
    shutil.copy(demo_path("punch"), tmp_path / "x" / "wave.json")
    status, _, stderr = run(capsys, "bake", "wave", str(tmp_path / "x" / "wave.json"), "-o",
                            f"{tmp_path}/out/", "-j", "1")
    assert status == 2
    assert f"its output {tmp_path / 'out' / 'wave.json'} is also that of wave" in stderr
    assert [p.name for p in (tmp_path / "out").iterdir()] == ["wave.json"]


@pytest.mark.parametrize(("argv", "message"), [
    (["bake", "punch", "wave", "-o", "{tmp}/o.json"],
     "emphasis bake: error: 2 inputs need an output folder: -o DIR/ (not {tmp}/o.json)"),
    (["bake", "punch", "-o", "{tmp}/o.json", "--format", "csv"],
     "emphasis bake: error: --format applies to an output folder (-o DIR/); {tmp}/o.json's extension "
     "gives its format"),
    (["bake", "{tmp}/no*.json", "-o", "{tmp}/o.json"], "emphasis bake: error: {tmp}/no*.json: "
     "no file matches this pattern"),
])
def test_usage_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str],
                                   message: str) -> None:
    status, out, err = run(capsys, *[a.format(tmp=tmp_path) for a in argv])
    assert (status, out, err) == (2, "", message.format(tmp=tmp_path) + "\n")


def test_jobs_must_be_a_positive_count(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as caught:
        main(["bake", "punch", "-o", "x/", "--jobs", "0"])
    assert caught.value.code == 2
    assert "--jobs '0': expected a whole number of processes, 1 or more" in capsys.readouterr().err


def test_a_glob_expands_once_per_file_and_in_order(tmp_path: Path) -> None:
    for name in ("b.bvh", "a.bvh", "c.json"):
        (tmp_path / name).write_text("", encoding="utf-8")
    inputs, unmatched = expand_inputs([str(tmp_path / "*.bvh"), str(tmp_path / "a.bvh"), "punch",
                                       str(tmp_path / "*.glb")])
    assert inputs == [str(tmp_path / "a.bvh"), str(tmp_path / "b.bvh"), "punch"]
    assert unmatched == [(str(tmp_path / "*.glb"), "no file matches this pattern")]
    work = plan(inputs, unmatched, tmp_path / "out", ".json")
    assert work.jobs == [(inputs[0], tmp_path / "out" / "a.json"), (inputs[1], tmp_path / "out" / "b.json"),
                         ("punch", tmp_path / "out" / "punch.json")]
    assert [f.line() for f in work.refused] == [f"{tmp_path / '*.glb'}: no file matches this pattern"]


def test_progress_is_one_bar_on_a_terminal() -> None:
    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True

    stream = Tty()
    progress = BatchProgress("bake", 2, stream)
    progress.start()
    progress.advance("a.bvh", False)
    progress.clear()
    progress.advance("b.bvh", True)
    progress.finish()
    assert stream.getvalue() == (
        "\rbake [------------------------------] 0/2"
        "\rbake [###############---------------] 1/2\r\033[K"
        "\rbake [##############################] 2/2, 1 failed\n")


def _start_batch(clips: list[Path], out: Path) -> subprocess.Popen[str]:
    """``emphasis bake CLIPS -o OUT/ --jobs 2`` in a session of its own, its output piped."""
    return subprocess.Popen([sys.executable, "-m", "app.cli.main", "bake", *map(str, clips), "-o", f"{out}/",
                             "--jobs", "2"], cwd=Path(__file__).resolve().parents[2], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def test_ctrl_c_stops_the_workers_and_leaves_only_whole_reported_files(tmp_path: Path, cmu_bvh: Path) -> None:
    clips = time_shifted_copies(cmu_bvh, tmp_path, 6)
    out = tmp_path / "out"
    child = _start_batch(clips, out)
    assert child.stdout is not None
    first = child.stdout.readline()
    os.killpg(child.pid, signal.SIGINT)  # what Ctrl+C in a terminal does: the whole process group
    rest, err = child.communicate(timeout=120)
    assert child.returncode == 130, err
    assert err.endswith("emphasis bake: interrupted\n")
    reported = sorted(Path(line.split()[1]).name for line in (first + rest).splitlines())
    assert first.startswith("wrote ") and len(reported) < len(clips)
    assert sorted(p.name for p in out.iterdir()) == reported  # no file unreported, no temporary
    for name in reported:
        assert json.loads((out / name).read_text(encoding="utf-8"))["frames"][-1] == 2751.0


def _descendants(pid: int) -> set[int]:
    """Every live process whose ancestry leads to ``pid`` (from /proc), or whose session is
    ``pid``'s (processes reparented to init after their parent died keep the session)."""
    out: set[int] = set()
    parents: dict[int, int] = {}
    sessions: dict[int, int] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()
        if fields[0] == "Z":
            continue
        parents[int(entry.name)] = int(fields[1])
        sessions[int(entry.name)] = int(fields[3])
    for p in parents:
        q = p
        while q in parents and q != pid and q > 1:
            q = parents[q]
        if (q == pid or sessions[p] == pid) and p != pid:
            out.add(p)
    return out


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_a_killed_batch_leaves_no_process_and_frees_its_pipes(tmp_path: Path, cmu_bvh: Path) -> None:
    clips = time_shifted_copies(cmu_bvh, tmp_path, 6)
    out = tmp_path / "out"
    child = _start_batch(clips, out)
    assert child.stdout is not None
    first = child.stdout.readline()  # a worker has written its first file: the pool is running
    assert first.startswith("wrote "), first
    helpers = _descendants(child.pid)
    assert len(helpers) >= 3  # the fork server, two workers (and the resource tracker)
    child.kill()
    # The pipes close (no helper holds them), so communicate returns at once.
    rest, _ = child.communicate(timeout=60)
    deadline = time.monotonic() + 30
    while _descendants(child.pid) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not _descendants(child.pid), "processes outlived the killed batch"
    # Nothing is written after the kill: every output there is whole (a worker killed
    # mid-write leaves at most its temporary file, which the next write there removes).
    written = sorted(p.name for p in out.iterdir() if not p.name.endswith(".part"))
    snapshot = {name: (out / name).stat().st_mtime_ns for name in written}
    time.sleep(1.0)
    assert sorted(p.name for p in out.iterdir() if not p.name.endswith(".part")) == written
    assert {name: (out / name).stat().st_mtime_ns for name in written} == snapshot
    for name in written:
        assert json.loads((out / name).read_text(encoding="utf-8"))["frames"][-1] == 2751.0
    del rest


def short_clips(source: Path, folder: Path, count: int, frames: int = 120) -> list[Path]:
    """``count`` BVH clips of ``source``'s first ``frames`` frames in ``folder`` (quick to bake)."""
    lines = source.read_text(encoding="utf-8").splitlines()
    start = lines.index("MOTION")
    header = [*lines[:start + 1], f"Frames: {frames}", lines[start + 2]]
    body = lines[start + 3:start + 3 + frames]
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for i in range(count):
        path = folder / f"clip{i:02d}.bvh"
        path.write_text("\n".join([*header, *body]) + "\n", encoding="utf-8")
        out.append(path)
    return out


def test_a_worker_leaves_its_output_for_the_batch_to_rename(tmp_path: Path) -> None:
    """Issue 24: workers renamed their outputs into place themselves, so a batch killed between a
    worker's rename and its report left an output nobody reported (and a worker outliving the
    batch by a moment could still write one). Now only the batch renames, as it reports."""
    import argparse

    from app.cli.bake import run_bake
    from app.cli.batch import worker_run
    from app.cli.main import build_parser

    target = tmp_path / "punch.json"
    args = build_parser().parse_args(["bake", "punch", "-o", str(target)])
    outcome = worker_run(run_bake, argparse.Namespace(**vars(args)), demo_path("punch").as_posix(),
                          str(target))
    assert outcome.failure is None, outcome.failure
    assert not target.exists(), "the worker renamed its output itself"
    assert [Path(p.temporary).parent for p in outcome.renames] == [tmp_path]
    from engine.formats.files import complete_rename

    complete_rename(outcome.renames[0])
    assert json.loads(target.read_text(encoding="utf-8"))["format"] == "emphasis-bake"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["punch.json"]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
@pytest.mark.parametrize("lines_before_kill", [1, 2, 4])
def test_a_batch_killed_at_any_point_leaves_only_outputs_it_reported(tmp_path: Path, cmu_bvh: Path,
                                                                     lines_before_kill: int) -> None:
    """SIGKILL of the batch after its first, second or fourth report: no process is left, and the
    outputs there are exactly those it reported (benchmarks/batch_kills.py runs 30 rounds)."""
    clips = short_clips(cmu_bvh, tmp_path / "in", 12)
    out = tmp_path / "out"
    # Unbuffered: a buffered readline may take the next lines into its buffer, where
    # communicate (which reads the pipe itself) never sees them.
    child = subprocess.Popen([sys.executable, "-m", "app.cli.main", "bake", *map(str, clips), "-o", f"{out}/",
                              "--jobs", "2"], cwd=Path(__file__).resolve().parents[2], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, bufsize=0, start_new_session=True)
    assert child.stdout is not None
    seen = [child.stdout.readline().decode() for _ in range(lines_before_kill)]
    assert all(line.startswith("wrote ") for line in seen), seen
    child.kill()
    rest = child.communicate(timeout=60)[0].decode()
    deadline = time.monotonic() + 30
    while _descendants(child.pid) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not _descendants(child.pid), "processes outlived the killed batch"
    reported = sorted(Path(line.split()[1]).name for line in ("".join(seen) + rest).splitlines()
                      if line.startswith("wrote "))
    assert sorted(p.name for p in out.iterdir() if not p.name.endswith(".part")) == reported
