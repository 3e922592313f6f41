"""``emphasis``: everything the studio computes, headless.

Each subcommand lives in a module of this package with a ``register(subparsers)``
function; this file only assembles them and turns user errors into one line on
stderr with exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from app.cli.common import CliError, OneLineParser
from engine.errors import EmphasisError

#: Modules that each register one or more subcommands.
SUBCOMMAND_MODULES = (
    "app.cli.inspect",
    "app.cli.bake",
    "app.cli.render",
    "app.cli.mocap",
)


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser (every subcommand registered)."""
    parser = OneLineParser(
        prog="emphasis",
        description="Emphasised motion after Kobayashi and Kondo: inspect, bake, convert, render.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in SUBCOMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:
                continue  # subcommand not built yet
            raise
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``emphasis`` console script; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        status = args.func(args)
    except (CliError, EmphasisError) as exc:
        print(f"emphasis {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"emphasis {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    return int(status or 0)


if __name__ == "__main__":
    sys.exit(main())
