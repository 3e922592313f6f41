"""``emphasis``: everything the studio computes, headless.

Each subcommand lives in a module of this package with a ``register(subparsers)``
function; this file only assembles them and turns user errors into one line on
stderr with exit status 2.

Only the module of the subcommand being run is imported (:data:`COMMANDS`), so
``emphasis keys`` does not pay for the renderer's imports (matplotlib, OpenGL);
``emphasis --help`` and unknown commands load them all, and ``emphasis --version`` none
(this module imports only the standard library and light modules at its top).
"""

from __future__ import annotations

import argparse
import gc
import importlib
import os
import sys

from app.cli.errors import CliError, OneLineParser
from engine.errors import EmphasisError

TYPE_CHECKING = False
if TYPE_CHECKING:  # for the annotations only: typing alone is a good part of --version's start
    from collections.abc import Sequence
    from typing import Any

#: Subcommand -> the module that registers it (a test checks each module registers exactly these).
COMMANDS = {
    "demos": "app.cli.inspect",
    "keys": "app.cli.inspect",
    "sites": "app.cli.inspect",
    "scales": "app.cli.inspect",
    "bake": "app.cli.bake",
    "render": "app.cli.render",
    "plot": "app.cli.render",
    "figures": "app.cli.render",
    "lesson": "app.cli.lesson",
    "import": "app.cli.mocap",
    "export": "app.cli.mocap",
    "studio": "app.cli.studio",
}

#: Modules that each register one or more subcommands, in help order.
SUBCOMMAND_MODULES = tuple(dict.fromkeys(COMMANDS.values()))


#: The distribution whose version ``emphasis --version`` prints.
DISTRIBUTION = "emphasis-studio"


def package_version() -> str:
    """The installed version of :data:`DISTRIBUTION` (its wheel's or editable install's metadata).

    Read from the first ``emphasis_studio-*.dist-info/METADATA`` on ``sys.path``, where
    ``importlib.metadata`` finds it too, without importing ``importlib.metadata`` (with the
    email parser it needs, about 0.1 s of a 0.03 s start); that module only when no
    ``dist-info`` is found that way (an egg, a zip)."""
    prefix = DISTRIBUTION.replace("-", "_") + "-"
    for entry in sys.path:
        try:
            names = os.listdir(entry or ".")
        except OSError:
            continue
        for name in sorted(n for n in names if n.startswith(prefix) and n.endswith(".dist-info")):
            try:
                with open(os.path.join(entry or ".", name, "METADATA"), encoding="utf-8") as metadata:
                    for line in metadata:
                        if line.startswith("Version:"):
                            return line.split(":", 1)[1].strip()
                        if not line.strip():
                            break  # the headers end here
            except OSError:
                continue
    import importlib.metadata

    try:
        return importlib.metadata.version(DISTRIBUTION)
    except importlib.metadata.PackageNotFoundError:
        return "unknown (not installed: pip install .)"


class _VersionAction(argparse.Action):
    """``--version``: print ``emphasis VERSION`` and exit; the metadata is read only then."""

    def __init__(self, option_strings: list[str], dest: str, **kwargs: Any) -> None:
        super().__init__(option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, nargs=0,
                         help="print the version and exit")

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: object, option_string: str | None = None) -> None:
        print(f"emphasis {package_version()}")
        parser.exit()


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The argument parser: with every subcommand, or only the module registering ``command``.

    Parameters
    ----------
    command
        A subcommand name from :data:`COMMANDS`: only its module is imported and
        registered. None (or an unknown name) registers every module.
    """
    parser = OneLineParser(
        prog="emphasis",
        description="Emphasised motion after Kobayashi and Kondo: inspect, bake, convert, render, "
        "and open the studio.",
    )
    parser.add_argument("--version", action=_VersionAction)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    modules = (COMMANDS[command],) if command in COMMANDS else SUBCOMMAND_MODULES
    for name in modules:
        importlib.import_module(name).register(sub)
    parser.subcommands = sub  # type: ignore[attr-defined]  # main reports unknown arguments through it
    return parser


def _command_of(argv: Sequence[str]) -> str | None:
    """The subcommand named on the command line (its first word, as no global option
    takes a value), or None."""
    return argv[0] if argv and not argv[0].startswith("-") else None


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``emphasis`` console script; returns the exit status."""
    words = list(sys.argv[1:] if argv is None else argv)
    if words[:1] == ["--version"]:
        # Before any subcommand module is imported: the version is metadata, nothing more.
        print(f"emphasis {package_version()}")
        return 0
    for stream in (sys.stdout, sys.stderr):
        # A file name that is not UTF-8 (argv's surrogate escapes) prints escaped, not as a traceback.
        reconfigure = getattr(stream, "reconfigure", None)
        if reconfigure is not None:
            reconfigure(errors="backslashreplace")
    # The subcommand's modules (numpy's and the engine's) make only objects that live as
    # long as the process: no collection during their import (a tenth of a short
    # command's start went to scanning them), and, in the console script's own process
    # (argv None; a caller's garbage would stay), none of them scanned again afterwards.
    gc.disable()
    try:
        parser = build_parser(_command_of(words))
    finally:
        if argv is None:
            gc.freeze()
        gc.enable()
    args, extra = parser.parse_known_args(words)
    if extra:
        # Reported by the subcommand's parser ("emphasis keys: error: ..."), not the top one.
        parser.subcommands.choices[args.command].error(  # type: ignore[attr-defined]
            f"unrecognized arguments: {' '.join(extra)}")
    try:
        status = args.func(args)
    except (CliError, EmphasisError) as exc:
        return _error(args.command, str(exc))
    except KeyboardInterrupt:
        print(f"emphasis {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    except OSError as exc:  # one no command foresaw (a full disk, say): still one line naming the file
        where = f"{exc.filename}: " if exc.filename else ""
        return _error(args.command, f"{where}{exc.strerror or exc}")
    except MemoryError:
        return _error(args.command, f"{_input_of(args)}out of memory")
    return int(status or 0)


def _input_of(args: argparse.Namespace) -> str:
    file = getattr(args, "file", None)
    return f"{file}: " if isinstance(file, str) else ""


def _error(command: str, message: str) -> int:
    """Print ``message`` as one line on stderr (newlines and lone surrogates in file or
    object names escaped, :func:`engine.formats.files.escaped`); returns exit status 2."""
    from engine.formats.files import escaped  # here: --version never needs it

    print(f"emphasis {command}: error: {escaped(message)}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
