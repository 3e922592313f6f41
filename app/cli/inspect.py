"""Read-only subcommands: ``demos``, ``keys``, ``sites`` and ``scales``.

Each prints a readable table, or with ``--json`` exactly the JSON documented in
``docs/cli.md`` (one document on stdout, nothing else), so scripts and tests can
check the engine's numbers without the studio.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from typing import Any

from app.cli.common import add_keys_flag, add_rate_flags, load_input
from engine.demos import demo_names, demo_path
from engine.formats.files import escaped
from engine.method.emphasis import emphasize
from engine.model.motion import Motion
from engine.model.skeleton import AXES


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``demos``, ``keys``, ``sites`` and ``scales`` to the ``emphasis`` parser."""
    demos = subparsers.add_parser(
        "demos", help="list the bundled motions",
        description="List the bundled demo motions (resources/motions/), the paper's examples first.",
    )
    _add_json_flag(demos)
    demos.set_defaults(func=run_demos)

    keys = subparsers.add_parser(
        "keys", help="print a motion's keyframes",
        description="Print every object's parent and its keys per axis (frame, degrees).",
    )
    _add_file(keys)
    add_keys_flag(keys)
    _add_json_flag(keys)
    keys.set_defaults(func=run_keys)

    sites = subparsers.add_parser(
        "sites", help="print the emphasis control points (equations 1-6)",
        description="Print one line per angle-emphasis control point: anticipation (eqs. 1-2), "
        "turn (5-6) and reaction (3-4). Rates default to the file's settings.",
    )
    _add_file(sites)
    add_keys_flag(sites)
    add_rate_flags(sites)
    _add_json_flag(sites)
    sites.set_defaults(func=run_sites)

    scales = subparsers.add_parser(
        "scales", help="print the shape-emphasis sizes (equation 7)",
        description="Print one line per object key: size by equation 7, Check (+1 opening, "
        "-1 closing) and the axis chosen. Rates default to the file's settings.",
    )
    _add_file(scales)
    add_keys_flag(scales)
    add_rate_flags(scales)
    _add_json_flag(scales)
    scales.set_defaults(func=run_scales)


def _add_file(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE", help="a motion file (.json, .bvh) or a bundled demo's name")


def _add_json_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")


def print_json(document: Any) -> None:
    """Print ``document`` as JSON on stdout (NaN is never produced: the engine keeps values finite)."""
    sys.stdout.write(json.dumps(document, allow_nan=False) + "\n")


def print_table(header: Sequence[str], rows: Sequence[Sequence[object]], right: Sequence[bool]) -> None:
    """Print ``rows`` under ``header`` in aligned columns (``right[i]``: right-align column i)."""
    cells = [[str(h) for h in header], *[[format_cell(v) for v in row] for row in rows]]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    for r in cells:
        parts = [c.rjust(w) if right[i] else c.ljust(w)
                 for i, (c, w) in enumerate(zip(r, widths, strict=True))]
        sys.stdout.write("  ".join(parts).rstrip() + "\n")


def format_cell(value: object) -> str:
    """A table cell: floats to 4 decimals without trailing zeros (and never "-0")."""
    if isinstance(value, float):
        text = f"{value:.4f}".rstrip("0").rstrip(".")
        return "0" if text == "-0" else text
    return "-" if value is None else escaped(str(value))  # a name with a newline stays on its row


def demos_document() -> list[dict[str, str]]:
    """``[{"name", "description", "path"}]`` for every bundled motion."""
    out = []
    for name in demo_names():
        path = demo_path(name)
        try:
            description = json.loads(path.read_text(encoding="utf-8")).get("description", "")
        except (OSError, ValueError):
            description = ""
        out.append({"name": name, "description": str(description), "path": str(path)})
    return out


def run_demos(args: argparse.Namespace) -> int:
    doc = demos_document()
    if args.json:
        print_json(doc)
    else:
        print_table(("name", "description", "path"),
                    [(d["name"], d["description"], d["path"]) for d in doc], (False, False, False))
    return 0


def keys_document(motion: Motion) -> dict[str, Any]:
    """``{"fps", "objects": {NAME: {"parent", "axes": {AXIS: [[t, angle], ...]}}}}``.

    Every object appears, in skeleton order; ``axes`` holds only the axes with keys.
    """
    objects: dict[str, Any] = {}
    for o in motion.skeleton.objects:
        axes = {}
        for axis in AXES:
            channel = motion.rotations.get((o.name, axis))
            if channel is not None:
                axes[axis] = [[float(t), float(v)]
                              for t, v in zip(channel.times, channel.values, strict=True)]
        objects[o.name] = {"parent": o.parent, "axes": axes}
    return {"fps": motion.fps, "objects": objects}


def run_keys(args: argparse.Namespace) -> int:
    motion = load_input(args.file, args)
    doc = keys_document(motion)
    if args.json:
        print_json(doc)
        return 0
    sys.stdout.write(f"{args.file}: {motion.fps:g} fps, {len(motion.skeleton)} objects, "
                     f"{len(motion.rotations)} keyed channels\n")
    rows = []
    for name, entry in doc["objects"].items():
        if not entry["axes"]:
            rows.append((name, entry["parent"], "-", "(no keys)"))
        for axis, pairs in entry["axes"].items():
            rows.append((name, entry["parent"], axis,
                         "  ".join(f"{format_cell(t)}:{format_cell(v)}" for t, v in pairs)))
    print_table(("object", "parent", "axis", "keys (frame:degrees)"), rows, (False, False, False, False))
    return 0


def sites_document(motion: Motion) -> list[dict[str, Any]]:
    """One ``{"object", "axis", "kind", "key", "time", "angle"}`` per control point."""
    return [
        {"object": s.object, "axis": s.axis, "kind": s.kind, "key": s.key, "time": s.time, "angle": s.angle}
        for s in emphasize(motion).sites
    ]


def run_sites(args: argparse.Namespace) -> int:
    motion = load_input(args.file, args)
    doc = sites_document(motion)
    if args.json:
        print_json(doc)
        return 0
    s = motion.settings
    sys.stdout.write(f"{args.file}: t_rate {s.t_rate:g}, a_rate {s.a_rate:g}, {len(doc)} control points\n")
    print_table(("object", "axis", "kind", "key", "time", "angle"),
                [(d["object"], d["axis"], d["kind"], d["key"], d["time"], d["angle"]) for d in doc],
                (False, False, False, True, True, True))
    return 0


def scales_document(motion: Motion) -> list[dict[str, Any]]:
    """One ``{"object", "key", "time", "size", "check", "axis"}`` per object key (equation 7)."""
    out = []
    for shape in emphasize(motion).shapes.values():
        for k in shape.keys:
            out.append({"object": k.object, "key": k.key, "time": k.time, "size": k.size,
                        "check": k.check, "axis": k.axis})
    return out


def run_scales(args: argparse.Namespace) -> int:
    motion = load_input(args.file, args)
    doc = scales_document(motion)
    if args.json:
        print_json(doc)
        return 0
    sys.stdout.write(f"{args.file}: shape_rate {motion.settings.shape_rate:g}, "
                     f"{len({d['object'] for d in doc})} objects with shape emphasis\n")
    print_table(("object", "key", "time", "size", "check", "axis"),
                [(d["object"], d["key"], d["time"], d["size"], f"{d['check']:+d}", d["axis"]) for d in doc],
                (False, True, True, True, True, False))
    return 0
