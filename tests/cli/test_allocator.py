"""app.cli.allocator: glibc's thresholds raised where glibc is, nothing done elsewhere, and
``emphasis import`` writes the same file with them raised."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from app.cli import allocator
from tests.engine.bvh_samples import bvh_text, random_values, small_figure


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's mallopt")
def test_the_thresholds_are_raised_on_linux() -> None:
    code = "from app.cli.allocator import keep_freed_memory; print(keep_freed_memory())"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "True"


def test_nothing_is_done_without_linux(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(allocator.sys, "platform", "darwin")
    assert allocator.keep_freed_memory() is False


def test_import_writes_the_same_file_either_way(tmp_path: Path) -> None:
    roots = small_figure()
    source = tmp_path / "take.bvh"
    source.write_text(bvh_text(roots, random_values(roots, 120, seed=5)), encoding="utf-8")
    outputs = []
    for keep in (True, False):
        target = tmp_path / f"out-{keep}.json"
        code = ("import sys; import app.cli.allocator as a; import app.cli.main as m\n"
                f"a.keep_freed_memory = (lambda: True) if not {keep} else a.keep_freed_memory\n"
                "import app.cli.mocap as mo; mo.keep_freed_memory = a.keep_freed_memory\n"
                f"sys.exit(m.main(['import', {str(source)!r}, '-o', {str(target)!r}]))")
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
        outputs.append(target.read_bytes())
    assert outputs[0] == outputs[1]
