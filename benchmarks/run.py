"""``make bench``: run every benchmark module and write docs/benchmarks.md.

Each module in :data:`MODULES` has ``TITLE`` (a section heading), ``COMMAND``
(how to rerun just it) and ``run() -> list[Row]``. A module that cannot run
here (say, no OpenGL) raises ``RuntimeError`` and its section says why.
``python -m benchmarks.run bench_engine ...`` reruns only those modules and replaces
only their sections of the existing file. The file is written atomically.
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import platform
import sys
import time
from pathlib import Path

from benchmarks.common import Row
from engine.formats.motion_json import write_atomic

MODULES = (
    "benchmarks.bench_engine",
    "benchmarks.bench_mocap",
    "benchmarks.bench_studio",
    "benchmarks.bench_curve_tools",
    "benchmarks.bench_handles",
    "benchmarks.bench_gestures",
    "benchmarks.bench_corpus_studio",
    "benchmarks.bench_render",
    "benchmarks.bench_batch",
    "benchmarks.bench_scale",
    "benchmarks.quality_capture",
    "benchmarks.bench_blender",
    "benchmarks.fuzz_campaign",
    "benchmarks.fuzz_gltf",
    "benchmarks.batch_kills",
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


def _split_sections(lines: list[str]) -> tuple[list[str], list[tuple[str, list[str]]]]:
    """The lines before the first ``## `` heading, and each (heading, its lines)."""
    head: list[str] = []
    sections: list[tuple[str, list[str]]] = []
    for line in lines:
        if line.startswith("## "):
            sections.append((line, [line]))
        elif sections:
            sections[-1][1].append(line)
        else:
            head.append(line)
    return head, sections


def merge_sections(old_text: str, new_lines: list[str], when: str) -> list[str]:
    """``old_text`` with the sections measured again (same heading) replaced by
    ``new_lines``'s, each marked as measured ``when``; new sections are appended. The
    old header stays: its date is that of the sections not measured again."""
    old_head, old_sections = _split_sections(old_text.split("\n"))
    _, new_sections = _split_sections(new_lines)
    fresh = {h: [h, "", f"Measured again {when}, alone.", *body[1:]] for h, body in new_sections}
    merged = [(h, fresh.pop(h, body)) for h, body in old_sections]
    merged += list(fresh.items())
    return [*old_head, *(line for _, body in merged for line in body)]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("modules", nargs="*", help="only these modules (e.g. bench_engine)")
    parser.add_argument("-o", "--output", type=Path, default=OUTPUT)
    parser.add_argument("--corpus", type=Path, action="append", default=[], metavar="DIR",
                        help="also measure every motion file in DIR (the modules that take a corpus: "
                             "quality_capture, bench_corpus_studio); repeatable")
    args = parser.parse_args(argv)
    when = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    for folder in args.corpus:
        if not folder.is_dir():
            parser.error(f"--corpus {folder}: not a folder")
    chosen = [m for m in MODULES if not args.modules or m.rsplit(".", 1)[1] in args.modules]
    unknown = sorted(set(args.modules) - {m.rsplit(".", 1)[1] for m in MODULES})
    if unknown:
        parser.error(f"unknown benchmark {unknown[0]!r}; known: "
                     + ", ".join(m.rsplit(".", 1)[1] for m in MODULES))
    out = [
        "# Benchmarks",
        "",
        "Written by `make bench` (`python -m benchmarks.run`). Every figure is a median over",
        "repeated runs on this shared, noisy machine; comparisons are ratios against a",
        "baseline measured in the same run.",
        "",
        f"Measured {when} on {platform.machine()},"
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
            takes_corpus = "corpus" in inspect.signature(module.run).parameters
            rows = module.run(corpus=args.corpus) if takes_corpus and args.corpus else module.run()
        except RuntimeError as exc:
            out += [f"## {module.TITLE}", "", f"Not measured here: {exc}", ""]
            continue
        for r in rows:
            print(f"  {r.name}: {_format(r.value)} {r.unit} {r.budget}", file=sys.stderr)
            failed |= r.passed is False
        out += section(module.TITLE, module.COMMAND, rows)
    if args.modules and args.output.exists():
        # Rerunning some modules (each section's "Rerun:" command) replaces only their
        # sections; the other modules' figures stay.
        out = merge_sections(args.output.read_text(encoding="utf-8"), out, when)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    text = "\n".join(out)
    write_atomic(args.output, lambda tmp: tmp.write_text(text, encoding="utf-8"))
    print(f"wrote {args.output}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
