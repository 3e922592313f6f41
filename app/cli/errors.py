"""The command line's user errors and its one-line argument parser: light on purpose (the
standard library only), so ``emphasis --version`` and the error path import nothing heavy."""

from __future__ import annotations

import argparse

TYPE_CHECKING = False
if TYPE_CHECKING:  # the annotation only: importing typing is a good part of --version's start
    from typing import NoReturn


class CliError(Exception):
    """A user error: printed as one line on stderr, exit status 2."""


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line on stderr (exit status 2),
    like every other user error of the command line; ``--help`` shows the usage."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")
