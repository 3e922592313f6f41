"""``benchmarks.run`` assembles docs/benchmarks.md (fake modules here: no timing)."""

from __future__ import annotations

import types
from pathlib import Path

import pytest

from benchmarks import run
from benchmarks.common import Row


def fake_module(title: str, value: float) -> types.ModuleType:
    module = types.ModuleType(title)
    module.TITLE = title  # type: ignore[attr-defined]
    module.COMMAND = f"rerun {title}"  # type: ignore[attr-defined]
    module.run = lambda: [Row(f"{title} speed", value, "ms", "< 10", value < 10)]  # type: ignore[attr-defined]
    return module


@pytest.fixture()
def two_modules(monkeypatch: pytest.MonkeyPatch) -> dict[str, types.ModuleType]:
    modules = {"benchmarks.bench_a": fake_module("A", 1.0), "benchmarks.bench_b": fake_module("B", 2.0)}
    monkeypatch.setattr(run, "MODULES", tuple(modules))
    monkeypatch.setattr(run.importlib, "import_module", modules.__getitem__)
    return modules


def test_a_full_run_writes_every_section(two_modules: dict[str, types.ModuleType], tmp_path: Path) -> None:
    out = tmp_path / "benchmarks.md"
    assert run.main(["-o", str(out)]) == 0
    text = out.read_text(encoding="utf-8")
    assert text.startswith("# Benchmarks\n")
    assert "## A\n\nRerun: `rerun A`" in text and "| A speed | 1 ms | < 10 | yes |" in text
    assert text.index("## A") < text.index("## B")
    assert [p.name for p in tmp_path.iterdir()] == ["benchmarks.md"]  # no temporary file left


def test_rerunning_one_module_keeps_the_others(two_modules: dict[str, types.ModuleType],
                                               tmp_path: Path) -> None:
    out = tmp_path / "benchmarks.md"
    run.main(["-o", str(out)])
    two_modules["benchmarks.bench_a"].run = lambda: [Row("A speed", 12.0, "ms", "< 10", False)]  # type: ignore[attr-defined]
    assert run.main(["bench_a", "-o", str(out)]) == 1  # a budget missed fails the run
    text = out.read_text(encoding="utf-8")
    assert "| A speed | 12 ms | < 10 | **no** |" in text and "| A speed | 1 ms" not in text
    assert "| B speed | 2 ms | < 10 | yes |" in text  # untouched
    assert text.count("## A") == 1 and text.index("## A") < text.index("## B")
    assert "Measured again " in text.split("## B")[0].split("## A")[1]


def test_an_unknown_module_is_a_usage_error(two_modules: dict[str, types.ModuleType], tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        run.main(["bench_c", "-o", str(tmp_path / "b.md")])
    assert exc.value.code == 2
    assert "unknown benchmark 'bench_c'; known: bench_a, bench_b" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
