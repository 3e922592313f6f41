"""The import contracts of ``pyproject.toml`` ([tool.importlinter], docs/architecture.md) hold.

``lint-imports`` (import-linter, a dev dependency) is run on the checkout: the engine imports no
app, Qt, OpenGL or scipy; app/render no studio and no Qt; app/cli no studio; the studio's rooms
only downwards. Indirect imports count.
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CONTRACTS = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["importlinter"]
#: Installed beside the interpreter by `pip install -e '.[dev]'` (make test, make lint).
LINT_IMPORTS = Path(sys.executable).with_name("lint-imports")


def test_every_import_contract_is_kept() -> None:
    # --no-cache: nothing written into the checkout; the checkout itself is analysed (cwd first).
    done = subprocess.run([str(LINT_IMPORTS), "--no-cache"], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"Contracts: {len(CONTRACTS['contracts'])} kept, 0 broken." in done.stdout


def test_the_contracts_cover_both_roots_and_the_external_packages() -> None:
    assert CONTRACTS["root_packages"] == ["engine", "app"]
    assert CONTRACTS["include_external_packages"] is True  # so PySide6, moderngl, scipy can be forbidden
