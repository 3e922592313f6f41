"""``emphasis``'s start: no garbage collection while the subcommand's modules import, the
collector on again for the command's work, and the modules frozen (``gc.freeze``) only in
the console script's own process, never in a caller's (whose garbage would stay)."""

from __future__ import annotations

import gc
import subprocess
import sys

from app.cli.main import main
from engine.demos import demo_path

PUNCH = str(demo_path("punch"))


def test_a_caller_keeps_its_collector_and_nothing_is_frozen(capsys: object) -> None:
    frozen = gc.get_freeze_count()
    assert gc.isenabled()
    assert main(["keys", PUNCH]) == 0
    assert gc.isenabled()
    assert gc.get_freeze_count() == frozen


def test_the_collector_is_off_during_the_imports_and_on_for_the_work() -> None:
    # The console script's process (argv None): the import command's module sees the
    # collector off while it imports, the command runs with it on, the modules frozen.
    probe = (
        "import gc, sys, importlib\n"
        "import app.cli.mocap as m\n"
        "del sys.modules['app.cli.mocap']\n"
        "seen = {}\n"
        "real = importlib.import_module\n"
        "def spy(name, *a):\n"
        "    seen.setdefault('import', gc.isenabled())\n"
        "    return real(name, *a)\n"
        "importlib.import_module = spy\n"
        "import app.cli.main as cli\n"
        "def run(args):\n"
        "    seen['run'] = gc.isenabled()\n"
        "    seen['frozen'] = gc.get_freeze_count() > 0\n"
        "    return 0\n"
        "m.run_import = run\n"
        "sys.modules['app.cli.mocap'] = m\n"
        "sys.argv = ['emphasis', 'import', 'x.bvh', '-o', 'x.json']\n"
        "cli.main()\n"
        "print(seen['import'], seen['run'], seen['frozen'])\n"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "True", "True"]
