"""One ``emphasis`` for everything: ``--version``, ``studio``, demo names wherever a file is,
``--keys`` on every command that reads BVH, and one line naming what each writer wrote."""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import subprocess
import sys
from pathlib import Path

import pytest

from app.cli.main import build_parser, main
from app.cli.studio import studio_arguments
from engine.demos import demo_path
from tests.cli.test_inspect import one_line_error

#: Every command that reads a motion file (and so a BVH capture).
READERS = ("bake", "render", "plot", "sites", "scales", "keys", "import", "export")


def _subparser(name: str) -> argparse.ArgumentParser:
    parser = build_parser(name)
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices[name]  # type: ignore[no-any-return]


def test_version_is_the_installed_distributions(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--version"]) == 0
    assert capsys.readouterr().out == f"emphasis {importlib.metadata.version('emphasis-studio')}\n"


def test_version_imports_neither_numpy_nor_a_subcommand() -> None:
    # A fast start (issue 23): the version is metadata; numpy alone takes 0.1-1 s to import.
    code = ("import sys; from app.cli.main import main; main(['--version']); "
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'numpy' or m.startswith('app.cli.')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=Path(__file__).resolve().parents[2]).stdout.splitlines()
    assert out[0].startswith("emphasis ")
    assert out[1] == "['app.cli.errors', 'app.cli.main']"


@pytest.mark.parametrize("command", READERS)
def test_every_reader_takes_keys(command: str) -> None:
    options = {o for a in _subparser(command)._actions for o in a.option_strings}
    assert "--keys" in options


@pytest.mark.parametrize("command", ["sites", "scales", "keys", "bake"])
def test_keys_reaches_the_capture(command: str, tmp_path: Path, cmu_bvh: Path,
                                  capsys: pytest.CaptureFixture[str]) -> None:
    clip = tmp_path / "clip.bvh"
    lines = cmu_bvh.read_text(encoding="utf-8").splitlines()
    head = lines.index("MOTION")
    clip.write_text("\n".join([*lines[:head], "MOTION", "Frames: 121", lines[head + 2],
                               *lines[head + 3:head + 3 + 121]]) + "\n", encoding="utf-8")
    if command == "bake":
        out = tmp_path / "b.json"
        argv = [command, str(clip), "-o", str(out), "--keys", "every:40"]
    else:
        argv = [command, str(clip), "--json", "--keys", "every:40"]
    assert main(argv) == 0
    stdout = capsys.readouterr().out
    if command == "keys":
        hips = json.loads(stdout)["objects"]["Hips"]["axes"]["x"]
        assert [t for t, _ in hips] == [1.0, 41.0, 81.0, 120.0]  # frame 0 is the calibration pose
    elif command == "bake":
        assert stdout == f"wrote {out} (121 frames)\n"
    else:
        assert isinstance(json.loads(stdout), list)


def test_keys_on_a_motion_file_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    assert one_line_error(capsys, "sites", "punch", "--keys", "auto") == (
        "emphasis sites: error: punch: --keys auto applies to BVH and glTF input only; "
        "a motion file keeps its own keys\n")


@pytest.mark.parametrize("command", ["keys", "sites", "scales"])
def test_demo_names_are_accepted_where_a_file_is(command: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main([command, "punch", "--json"]) == 0
    by_name = capsys.readouterr().out
    assert main([command, str(demo_path("punch")), "--json"]) == 0
    assert capsys.readouterr().out == by_name


def test_a_file_wins_over_a_demo_of_the_same_name(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "punch").write_text("{}", encoding="utf-8")
    error = one_line_error(capsys, "keys", "punch")
    assert error.startswith("emphasis keys: error: punch: unknown file type")


def test_a_name_that_is_no_file_and_no_demo(capsys: pytest.CaptureFixture[str]) -> None:
    assert one_line_error(capsys, "keys", "pnuch") == (
        "emphasis keys: error: pnuch: no such file, nor a bundled demo (known: arch-and-spread, punch, "
        "bow, jump, wave)\n")


@pytest.mark.parametrize(("argv", "line"), [
    (["bake", "punch", "-o", "{tmp}/p.csv"], "wrote {tmp}/p.csv (25 frames)"),
    (["export", "punch", "-o", "{tmp}/p.glb"], "wrote {tmp}/p.glb (15 nodes, 25 frames at 24 fps)"),
    (["plot", "punch", "-o", "{tmp}/p.svg", "--object", "forearm_l", "--axis", "x"],
     "wrote {tmp}/p.svg (forearm_l.x curves)"),
])
def test_each_writer_prints_one_line_naming_its_output(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                       argv: list[str], line: str) -> None:
    assert main([a.format(tmp=tmp_path) for a in argv]) == 0
    assert capsys.readouterr().out == line.format(tmp=tmp_path) + "\n"


def test_studio_arguments_open_a_demo_by_name_or_a_file(tmp_path: Path) -> None:
    assert studio_arguments(None) == []
    assert studio_arguments("punch", 12.0, True) == ["--demo", "punch", "--frame", "12.0",
                                                     "--first-paint-exit"]
    motion = tmp_path / "m.json"
    motion.write_text("{}", encoding="utf-8")
    assert studio_arguments(str(motion)) == [str(motion)]


def test_studio_without_a_display_says_what_to_run(monkeypatch: pytest.MonkeyPatch,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    for name in ("DISPLAY", "WAYLAND_DISPLAY", "QT_QPA_PLATFORM"):
        monkeypatch.delenv(name, raising=False)
    assert main(["studio", "punch"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("emphasis studio: no display here") and "emphasis render FILE -o OUT.png" in out


def test_studio_refuses_a_missing_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert one_line_error(capsys, "studio", str(tmp_path / "gone.json")) == (
        f"emphasis studio: error: {tmp_path / 'gone.json'}: no such file\n")
