"""``make bench``: run every benchmark module and write docs/benchmarks.md.

Each module in :data:`MODULES` has ``TITLE`` (a section heading), ``COMMAND``
(how to rerun just it) and ``run() -> list[Row]``. A module that cannot run
here (say, no OpenGL) raises ``RuntimeError`` and its section says why.
"""

from __future__ import annotations

import argparse
import importlib
import platform
import sys
import time
from pathlib import Path

from benchmarks.common import Row

MODULES = (
    "benchmarks.bench_engine",
    "benchmarks.bench_mocap",
    "benchmarks.bench_studio",
    "benchmarks.bench_render",
)
OUTPUT = Path(__file__).resolve().parent.parent / "docs" / "benchmarks.md"


def _format(value: float) -> str:
    return f"{value:.3g}" if abs(value) < 1000 else f"{value:,.0f}"


def section(title: str, command: str, rows: list[Row]) -> list[str]:
    lines = [f"## {title}", "", f"Rerun: `{command}`", "",
             "| measurement | median | budget | met |", "|---|---|---|---|"]
    for r in rows:
        met = "" if r.passed is None else ("yes" if r.passed else "**no**")
        lines.append(f"| {r.name} | {_format(r.value)} {r.unit} | {r.budget} | {met} |")
    notes = [r for r in rows if r.note]
    if notes:
        lines.append("")
        lines += [f"- {r.name}: {r.note}" for r in notes]
    return [*lines, ""]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("modules", nargs="*", help="only these modules (e.g. bench_engine)")
    parser.add_argument("-o", "--output", type=Path, default=OUTPUT)
    args = parser.parse_args(argv)
    chosen = [m for m in MODULES if not args.modules or m.rsplit(".", 1)[1] in args.modules]
    out = [
        "# Benchmarks",
        "",
        "Written by `make bench` (`python -m benchmarks.run`). Every figure is a median over",
        "repeated runs on this shared, noisy machine; comparisons are ratios against a",
        "baseline measured in the same run.",
        "",
        f"Measured {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} on {platform.machine()},"
        f" Python {platform.python_version()}, {platform.platform(terse=True)}.",
        "",
    ]
    failed = False
    for name in chosen:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:
                continue
            raise
        print(f"running {name} ...", file=sys.stderr, flush=True)
        try:
            rows = module.run()
        except RuntimeError as exc:
            out += [f"## {module.TITLE}", "", f"Not measured here: {exc}", ""]
            continue
        for r in rows:
            print(f"  {r.name}: {_format(r.value)} {r.unit} {r.budget}", file=sys.stderr)
            failed |= r.passed is False
        out += section(module.TITLE, module.COMMAND, rows)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text("\n".join(out), encoding="utf-8")
    print(f"wrote {args.output}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
