"""The ``emphasis`` entry point: only the running subcommand's module is imported, so a
quick command pays for neither scipy.signal nor matplotlib; usage errors name the subcommand."""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

import pytest

from app.cli.main import COMMANDS, build_parser, main
from engine.demos import demo_path

PUNCH = str(demo_path("punch"))
HEAVY = ("scipy.signal", "matplotlib", "moderngl", "PIL")


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def test_commands_lists_exactly_what_each_module_registers() -> None:
    assert sorted(_subcommands(build_parser())) == sorted(COMMANDS)
    for command, module in COMMANDS.items():
        registered = _subcommands(build_parser(command))
        assert command in registered
        assert sorted(registered) == sorted(c for c, m in COMMANDS.items() if m == module)


def _loaded_after(code: str) -> dict[str, bool]:
    probe = (
        "import sys, json, contextlib, io\n"
        + code
        + f"\nprint(json.dumps({{m: m in sys.modules for m in {HEAVY!r}}}))\n"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])  # type: ignore[no-any-return]


@pytest.mark.parametrize("argv", [["keys", PUNCH], ["keys", PUNCH, "--json"], ["sites", PUNCH],
                                  ["scales", PUNCH], ["demos"]])
def test_a_quick_command_imports_neither_scipy_signal_nor_matplotlib(argv: list[str]) -> None:
    loaded = _loaded_after(
        "import app.cli.main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        f"    assert app.cli.main.main({argv!r}) == 0\n"
    )
    assert loaded == dict.fromkeys(HEAVY, False)


@pytest.mark.parametrize(("output", "extra"), [("o.json", []), ("strip.png", ["--frames", "0,8"])],
                         ids=["bake to json", "render a filmstrip"])
def test_writing_commands_import_neither_either(tmp_path: object, output: str, extra: list[str]) -> None:
    command = "bake" if output.endswith(".json") else "render"
    argv = [command, PUNCH, "-o", f"{tmp_path}/{output}", *extra]
    loaded = _loaded_after(
        "import app.cli.main\n"
        "with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):\n"
        f"    assert app.cli.main.main({argv!r}) == 0\n"
    )
    assert not loaded["scipy.signal"] and not loaded["matplotlib"]


def test_key_extraction_runs_without_scipy() -> None:
    # The engine is numpy only (Blender ships no scipy): auto keys find their peaks without it.
    loaded = _loaded_after(
        "import numpy as np\n"
        "from engine.capture.key_extraction import KeySpec, extract_keys\n"
        "t = np.arange(50.0)\n"
        "assert len(extract_keys(t, np.sin(t / 5.0)[None] * 40.0, KeySpec('auto')).times) > 2\n"
    )
    assert not loaded["scipy.signal"] and not loaded["matplotlib"]


def test_unknown_arguments_are_reported_by_the_subcommand(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as caught:
        main(["keys", PUNCH, "--bogus"])
    assert caught.value.code == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err == "emphasis keys: error: unrecognized arguments: --bogus (see emphasis keys --help)\n"
    with pytest.raises(SystemExit):
        main(["bake", "--what", PUNCH, "-o", "x.json", "more"])
    assert capsys.readouterr().err == ("emphasis bake: error: unrecognized arguments: --what more "
                                       "(see emphasis bake --help)\n")


def test_unknown_commands_and_top_level_help_see_every_command(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as caught:
        main(["nosuch", PUNCH])
    assert caught.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("emphasis: error: argument COMMAND: invalid choice: 'nosuch'")
    assert all(repr(c) in err for c in COMMANDS)
    with pytest.raises(SystemExit) as caught:
        main(["--help"])
    assert caught.value.code == 0
    out = capsys.readouterr().out
    assert all(f"    {c} " in out for c in COMMANDS)
