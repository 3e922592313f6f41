"""``emphasis studio [FILE]``: open the studio (the same as the ``emphasis-studio`` program)."""

from __future__ import annotations

import argparse

from app.cli.common import resolve_input
from engine.demos import DEFAULT_DEMO, demo_named


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``studio`` to the ``emphasis`` parser."""
    p = subparsers.add_parser(
        "studio", help="open the studio window on a motion file or a bundled demo",
        description=f"Open Emphasis Studio on FILE, a motion file (.json, .bvh) or a bundled demo's "
        f"name (default: {DEFAULT_DEMO}). Without a display it says so and exits.",
    )
    p.add_argument("file", nargs="?", metavar="FILE", help="a motion file or a bundled demo's name")
    p.add_argument("--frame", type=float, default=None, metavar="N", help="start at this frame")
    p.add_argument("--first-paint-exit", action="store_true",
                   help="print the seconds until the window is first painted, then exit (a smoke test)")
    p.set_defaults(func=run_studio)


def studio_arguments(file: str | None, frame: float | None = None,
                     first_paint_exit: bool = False) -> list[str]:
    """The studio's own command line (:func:`app.studio.main.main`) for these options: a bundled
    demo's name becomes ``--demo NAME``, a file its path.

    Raises
    ------
    app.cli.common.CliError
        For a file that does not exist and is no demo's name.
    """
    argv: list[str] = []
    if file is not None:
        is_demo = demo_named(file) is not None
        argv += ["--demo", file] if is_demo else [str(resolve_input(file))]
    if frame is not None:
        argv += ["--frame", repr(frame)]
    if first_paint_exit:
        argv.append("--first-paint-exit")
    return argv


def run_studio(args: argparse.Namespace) -> int:
    """``emphasis studio``."""
    from app.launch import launch

    return launch(studio_arguments(args.file, args.frame, args.first_paint_exit))
