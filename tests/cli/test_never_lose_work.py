"""Issue 11 on the command line: outputs that cannot destroy data, one-line errors for
full disks, ffmpeg failures and odd names, and ffmpeg dying with its parent."""

from __future__ import annotations

import errno
import json
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import imageio_ffmpeg
import pytest

from app.cli.main import main
from app.render import export as export_module
from engine.demos import demo_path
from engine.errors import EmphasisError
from engine.formats.motion_json import check_writable, load_motion_json, save_motion_json
from engine.model.curves import Channel
from tests.cli.test_inspect import one_line_error

PUNCH = str(demo_path("punch"))
ROOT = Path(__file__).resolve().parents[2]


def _motion_file(tmp_path: Path, name: str = "p.json") -> Path:
    path = tmp_path / name
    path.write_bytes(Path(PUNCH).read_bytes())
    return path


def _listing(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


@pytest.mark.parametrize("extension", [".json", ".csv", ".bvh"])
def test_bake_refuses_to_overwrite_its_input(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                             extension: str) -> None:
    source = _motion_file(tmp_path, "p" + extension)  # a bake output named like the input
    before = source.read_bytes()
    err = one_line_error(capsys, "bake", str(source), "-o", str(source))
    assert f"{source}: the output is the input file" in err
    assert source.read_bytes() == before and _listing(tmp_path) == [source.name]


def test_bake_of_a_capture_onto_itself_through_a_link_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    source = tmp_path / "c.bvh"
    assert main(["bake", PUNCH, "-o", str(source)]) == 0
    capsys.readouterr()
    before = source.read_bytes()
    link = tmp_path / "link.bvh"
    link.symlink_to(source.name)
    for out in (source, link):
        err = one_line_error(capsys, "bake", str(source), "-o", str(out))
        assert "is the input file" in err
    assert source.read_bytes() == before


@pytest.mark.parametrize(("command", "output", "extra"), [
    ("bake", "o.json", []), ("bake", "o.csv", []), ("bake", "o.bvh", []),
    ("export", "o.glb", []), ("import", "o.json", []), ("plot", "o.png", ["--object", "chest"]),
    ("render", "o.png", []), ("render", "o.mp4", []), ("render", "o.gif", []),
])
def test_no_writer_replaces_a_device_behind_a_link(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                   command: str, output: str, extra: list[str]) -> None:
    source = PUNCH
    if command == "import":
        source = str(tmp_path / "in.bvh")
        assert main(["bake", PUNCH, "-o", source]) == 0
        capsys.readouterr()
    link = tmp_path / output
    link.symlink_to("/dev/null")
    err = one_line_error(capsys, command, source, "-o", str(link), *extra)
    assert f"{link}: the output is a character device; refusing to replace it" in err
    assert link.is_symlink() and stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_a_full_disk_is_one_line_naming_the_file(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "o.json"
    out.write_text("old", encoding="utf-8")

    def full(self: Path, *args: object, **kwargs: object) -> int:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Path, "write_text", full)
    err = one_line_error(capsys, "bake", PUNCH, "-o", str(out))
    assert err == f"emphasis bake: error: {out}: cannot write: No space left on device\n"
    monkeypatch.undo()
    assert out.read_text(encoding="utf-8") == "old" and _listing(tmp_path) == ["o.json"]


def test_an_unforeseen_os_error_is_still_one_line_with_the_file(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from app.cli import inspect as inspect_cli

    def broken(args: object) -> int:
        raise OSError(errno.EIO, "Input/output error", "/mnt/x.json")

    monkeypatch.setattr(inspect_cli, "run_keys", broken)
    err = one_line_error(capsys, "keys", PUNCH)
    assert err == "emphasis keys: error: /mnt/x.json: Input/output error\n"


def test_names_with_newlines_and_surrogates_give_one_line(tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    err = one_line_error(capsys, "keys", str(tmp_path / "a\nb.json"))
    assert "a\\nb.json: no such file" in err
    doc = json.loads(Path(PUNCH).read_text(encoding="utf-8"))
    doc["objects"][0]["name"] = "\ud800"
    for o in doc["objects"]:
        if o.get("parent") == "waist":
            o["parent"] = "\ud800"
    bad = tmp_path / "s.json"
    bad.write_text(json.dumps(doc), encoding="utf-8")  # ASCII: the surrogate is a \ud800 escape
    for argv in (["keys"], ["sites"], ["scales"], ["bake", "-o", str(tmp_path / "o.csv")],
                 ["bake", "-o", str(tmp_path / "o.bvh")]):
        err = one_line_error(capsys, argv[0], str(bad), *argv[1:])
        assert "objects[0].name: '\\ud800' holds a lone surrogate" in err
    assert _listing(tmp_path) == ["s.json"]


def test_a_newline_in_an_object_name_stays_on_its_table_row(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    doc = json.loads(Path(PUNCH).read_text(encoding="utf-8"))
    doc["objects"][-1]["name"] = "a\nb"
    path = tmp_path / "n.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    assert main(["keys", str(path)]) == 0
    out = capsys.readouterr().out
    assert "a\\nb" in out and all(not line.startswith("b") for line in out.splitlines())


def test_bvh_bake_refuses_values_beyond_the_readers_limit(tmp_path: Path,
                                                           capsys: pytest.CaptureFixture[str]) -> None:
    doc = json.loads(Path(PUNCH).read_text(encoding="utf-8"))
    root = doc["objects"][0]
    root["offset"] = [6e8, 0.0, 0.0]
    root["translation"] = {"x": [[0, 6e8], [24, 6e8]]}  # each within 1e9, their sum is not
    path = tmp_path / "far.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    err = one_line_error(capsys, "bake", str(path), "-o", str(tmp_path / "far.bvh"))
    assert "1.2e+09 is beyond 1e+09, the largest value a BVH reader accepts" in err
    assert _listing(tmp_path) == ["far.json"]


def test_a_motion_file_is_never_written_with_a_number_its_reader_refuses(tmp_path: Path) -> None:
    motion = load_motion_json(PUNCH)
    key = next(iter(motion.rotations))
    channel = motion.rotations[key]
    values = channel.values.copy()
    values[1] = 1.0000001e9
    bad = motion.with_channel(key[0], key[1], Channel.make(channel.times, values))
    with pytest.raises(EmphasisError, match=r"key 1 has value 1e\+09, beyond 1e\+09"):
        check_writable(bad)
    target = tmp_path / "m.json"
    target.write_text("old", encoding="utf-8")
    with pytest.raises(EmphasisError):
        save_motion_json(bad, target)
    assert target.read_text(encoding="utf-8") == "old" and _listing(tmp_path) == ["m.json"]
    check_writable(motion)  # the demo itself is fine


def _fake_ffmpeg(script: str) -> list[str]:
    return [sys.executable, "-c", "import sys; sys.stdin.buffer.read()\n" + script]


@pytest.mark.gl
@pytest.mark.parametrize(("script", "message"), [
    ("sys.stderr.write('[out#0/mp4 @ 0x1] Error writing trailer: No space left on device\\n');"
     " sys.exit(1)", "the video could not be written: Error writing trailer: No space left on device"),
    ("open(sys.argv[-1], 'wb').write(b'no moov atom')", "the video written does not play back"),
    ("sys.stderr.write('[libx264 @ 0x2] error: broken\\n')", "the video could not be written: error: broken"),
])
def test_an_mp4_ffmpeg_could_not_write_keeps_the_old_video(
    needs_gl: None, tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
    script: str, message: str,
) -> None:
    out = tmp_path / "v.mp4"
    out.write_bytes(b"the old video")
    monkeypatch.setattr(export_module, "ffmpeg_command",
                        lambda size, rate, tmp: [*_fake_ffmpeg(script), str(tmp)])
    err = one_line_error(capsys, "render", PUNCH, "-o", str(out), "--size", "64x32")
    assert err.startswith(f"emphasis render: error: {out}: {message}"), err
    assert out.read_bytes() == b"the old video" and _listing(tmp_path) == ["v.mp4"]


@pytest.mark.gl
def test_an_mp4_is_written_through_a_link_and_keeps_the_permissions(
    needs_gl: None, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    real = tmp_path / "real.mp4"
    real.write_bytes(b"old")
    real.chmod(0o640)
    link = tmp_path / "link.mp4"
    link.symlink_to(real.name)
    assert main(["render", PUNCH, "-o", str(link), "--size", "64x32"]) == 0
    capsys.readouterr()
    assert link.is_symlink() and stat.S_IMODE(real.stat().st_mode) == 0o640
    frames, _ = imageio_ffmpeg.count_frames_and_secs(str(real))
    assert frames == 25  # punch: frames 0..24
    assert _listing(tmp_path) == ["link.mp4", "real.mp4"]


def _children(pid: int) -> list[int]:
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(p) for p in text.split()]


#: A child that renders through a stand-in ffmpeg which, once its input ends, stays alive a minute
#: (the real one finishing a long video after its parent was killed).
_KILLED_RENDER = """
import sys
import app.render.export as export
export.ffmpeg_command = lambda size, rate, tmp: [
    sys.executable, "-c", "import sys, time; sys.stdin.buffer.read(); time.sleep(60)", str(tmp)]
from app.cli.main import main
sys.exit(main(sys.argv[1:]))
"""


def _is_stand_in(pid: int) -> bool:
    try:
        argv = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
    except OSError:
        return False
    return len(argv) > 2 and argv[1] == b"-c" and argv[2].startswith(b"import sys, time; sys.stdin")


def _running(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except (OSError, IndexError):
        return False


@pytest.mark.gl
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_ffmpeg_dies_with_a_killed_render(needs_gl: None, tmp_path: Path) -> None:
    out = tmp_path / "v.mp4"
    render = subprocess.Popen([sys.executable, "-c", _KILLED_RENDER, "render", PUNCH, "-o", str(out),
                               "--size", "64x32"], cwd=ROOT, stderr=subprocess.DEVNULL)
    ffmpeg: list[int] = []
    deadline = time.monotonic() + 60
    # The stand-in ffmpeg by its own command line, once it runs (after exec: its death signal is
    # set before exec). Another child (ctypes' ldconfig, finding libEGL) or the forked render
    # before exec is not it; taking one of those killed the render before it began its video.
    while not ffmpeg and render.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
        ffmpeg = [pid for pid in _children(render.pid) if _is_stand_in(pid)]
    assert ffmpeg, "ffmpeg never started"
    render.send_signal(signal.SIGKILL)
    render.wait()
    deadline = time.monotonic() + 10
    while _running(ffmpeg[0]) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _running(ffmpeg[0]), "ffmpeg outlived its killed parent"
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".v.mp4.")]  # the killed writer's
    # ... is stale: the next write to the same place removes it.
    assert main(["render", PUNCH, "-o", str(out), "--size", "64x32"]) == 0
    assert _listing(tmp_path) == ["v.mp4"]


_FAR_CAPTURE = """HIERARCHY
ROOT waist
{
\tOFFSET 0 1 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT chest
\t{
\t\tOFFSET 0 1 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 1 0
\t\t}
\t}
}
MOTION
Frames: 3
Frame Time: 0.04
0 0 0 0 0 0 0 0 0
0 -1e9 0 10 0 0 5 0 0
0 0 0 0 0 0 0 0 0
"""


def test_import_refuses_a_capture_position_its_reader_would_refuse(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Found by the fuzz campaign: a BVH position of -1e9 (the reader's limit) plus the root's
    offset is beyond it; the JSON was written and then refused by `keys`."""
    source = tmp_path / "far.bvh"
    source.write_text(_FAR_CAPTURE, encoding="utf-8")
    out = tmp_path / "far.json"
    err = one_line_error(capsys, "import", str(source), "-o", str(out))
    assert f"{out}: cannot write: object 'waist' capture translation y: frame 1 has -1000000001" in err
    assert _listing(tmp_path) == ["far.bvh"]


def test_keys_too_close_together_are_refused_when_read(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                                       ) -> None:
    """Found by the fuzz campaign: keys 1e-320 frames apart made the slopes infinite, and
    `bake -o OUT.json` died on the NaN it could not write."""
    doc = json.loads(Path(PUNCH).read_text(encoding="utf-8"))
    doc["objects"][0]["keys"]["y"][1][0] = 1e-320
    path = tmp_path / "close.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    err = one_line_error(capsys, "bake", str(path), "-o", str(tmp_path / "o.json"))
    assert ("objects[0].keys.y[1]: key time 1e-320 is only 1e-320 frames after the previous key's; "
            "keys must be at least 1e-06 frames apart") in err
    doc["objects"][0]["keys"]["y"][1][0] = 1e-6  # the smallest gap allowed
    path.write_text(json.dumps(doc), encoding="utf-8")
    assert main(["bake", str(path), "-o", str(tmp_path / "o.json")]) == 0
    assert json.loads((tmp_path / "o.json").read_text(encoding="utf-8"))["format"] == "emphasis-bake"
