"""Several inputs at once: ``emphasis bake|render|export IN... -o DIR/ [--jobs N]``.

A writing command registers its one-file function through :func:`batched`; with one
input and an output file it runs exactly as before. With several inputs (files, globs
or bundled demos' names), or an output folder (``-o DIR/``, or an existing folder), each
input ``a/clip.bvh`` is written to ``DIR/clip.EXT`` (``--format``, default the command's
first format) by the same one-file function, in ``--jobs`` worker processes (default:
the CPU count; 1 runs in this process).

- One progress bar on stderr when it is a terminal, else one plain line per file.
- The one-file function's own line (``wrote ...``) is printed on stdout for each file.
- A bad input does not stop the others: every failure is listed at the end, and the
  exit status is 2 when any input failed. Each output is written atomically by the
  one-file function (:func:`engine.formats.files.write_atomic`), so a failed input
  leaves no file, and neither does an interrupted batch.
- Workers never rename an output into place: each leaves its finished temporary file
  (:func:`engine.formats.files.deferred_renames`) and this process renames it as it reports
  it, so a batch killed at any moment (SIGKILL included) leaves no output it did not report;
  the workers die with it (:mod:`app.cli.die_with_parent`) and their temporaries are
  removed by the next write there.
- Two inputs that would write the same output are refused (the later ones fail).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, TextIO

from app.cli.common import CliError
from engine.errors import EmphasisError
from engine.formats.files import (
    PendingRename,
    complete_rename,
    deferred_renames,
    stale_temporaries,
    sync_folder,
)

if TYPE_CHECKING:  # the process pool is imported when a batch runs in parallel
    import multiprocessing.context
    import multiprocessing.process
    import threading
    from concurrent.futures import Future

#: ``run(args) -> status``: a command's one-file function (``args.file`` and ``args.output`` set).
OneFile = Callable[[argparse.Namespace], int]


def default_jobs() -> int:
    """The CPU count this process may use (its affinity where the platform has one)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


def _jobs(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"--jobs {text!r}: expected a whole number of processes, 1 or more")
    return value


def add_batch_flags(parser: argparse.ArgumentParser, formats: Sequence[str]) -> None:
    """``--jobs N`` and ``--format EXT`` (``formats``: extensions with the dot, the default first)."""
    group = parser.add_argument_group("several inputs (-o DIR/)")
    group.add_argument("--jobs", "-j", type=_jobs, default=None, metavar="N",
                       help=f"worker processes (default: the CPU count, here {default_jobs()})")
    names = [f.lstrip(".") for f in formats]
    group.add_argument("--format", choices=names, default=None, metavar="EXT",
                       help=f"output format in a folder: {', '.join(names)} (default {names[0]})")


def has_magic(word: str) -> bool:
    """Whether ``word`` is a glob pattern (``*``, ``?`` or ``[``)."""
    import glob  # here: glob, signal and threading are a batch's, not every command's start

    return glob.has_magic(word)


def expand_inputs(words: Sequence[str]) -> tuple[list[str], list[tuple[str, str]]]:
    """The inputs ``words`` name, in order without repeats, and (pattern, problem) for each
    glob that matches no file. A word that is an existing file, or no pattern, is kept as
    it is (a demo's name, or a missing file the command then reports)."""
    import glob

    inputs: list[str] = []
    unmatched: list[tuple[str, str]] = []
    seen: set[str] = set()
    for word in words:
        if has_magic(word) and not Path(word).exists():
            matches = sorted(m for m in glob.glob(word, recursive=True) if not Path(m).is_dir())
            if not matches:
                unmatched.append((word, "no file matches this pattern"))
            names = matches
        else:
            names = [word]
        for name in names:
            key = os.path.realpath(name) if Path(name).exists() else name
            if key not in seen:
                seen.add(key)
                inputs.append(name)
    return inputs, unmatched


def is_folder_output(output: str) -> bool:
    """Whether ``-o output`` names a folder: it ends in a slash or is an existing folder."""
    return output.endswith(("/", os.sep)) or Path(output).is_dir()


@dataclass
class Failure:
    """One input that failed, and why (one line)."""

    input: str
    message: str

    def line(self) -> str:
        message = self.message
        if message.startswith(f"{self.input}:"):
            return message
        return f"{self.input}: {message}"


@dataclass
class Outcome:
    """What running one input printed, and its failure if it failed."""

    stdout: str = ""
    stderr: str = ""
    failure: str | None = None
    #: Outputs written by a worker and left for the batch to rename (:func:`worker_run`).
    renames: list[PendingRename] = field(default_factory=list)


@dataclass
class Plan:
    """The (input, output) pairs to run, and the inputs refused before any work."""

    jobs: list[tuple[str, Path]] = field(default_factory=list)
    refused: list[Failure] = field(default_factory=list)


def plan(inputs: Sequence[str], unmatched: Sequence[tuple[str, str]], folder: Path, ext: str) -> Plan:
    """Each input's output ``folder/STEM.ext``; an input whose output another input already
    writes is refused, as is a pattern that matched nothing."""
    out = Plan(refused=[Failure(p, m) for p, m in unmatched])
    owner: dict[str, str] = {}
    for name in inputs:
        target = folder / (Path(name).stem + ext)
        key = os.path.normcase(str(target))
        if key in owner:
            out.refused.append(Failure(name, f"its output {target} is also that of {owner[key]} "
                                             "(inputs with the same name: run them separately)"))
            continue
        owner[key] = name
        out.jobs.append((name, target))
    return out


def run_one(function: OneFile, args: argparse.Namespace, source: str, target: str) -> Outcome:
    """Run ``function`` on one input with its stdout and stderr captured; a user error (or
    any other exception) is its failure, not raised."""
    one = argparse.Namespace(**vars(args))
    one.file, one.output = source, target
    stdout, stderr = io.StringIO(), io.StringIO()
    failure: str | None = None
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        try:
            status = function(one)
            if status:
                failure = f"exit status {status}"
        except (CliError, EmphasisError) as exc:
            failure = str(exc)
        except OSError as exc:
            failure = f"{exc.filename or target}: {exc.strerror or exc}"
        except Exception as exc:  # noqa: BLE001  # one broken input must not stop the batch
            failure = f"internal error: {type(exc).__name__}: {exc}"
    return Outcome(stdout.getvalue(), stderr.getvalue(), failure)


class BatchProgress:
    """One progress bar on ``stream`` when it is a terminal, else one plain line per file."""

    WIDTH = 30

    def __init__(self, title: str, total: int, stream: TextIO | None = None) -> None:
        self.title = title
        self.total = total
        self.stream = stream if stream is not None else sys.stderr
        self.bar = bool(getattr(self.stream, "isatty", lambda: False)())
        self.done = 0
        self.failed = 0
        self._drawn = False

    def _draw(self) -> None:
        filled = self.WIDTH * self.done // max(self.total, 1)
        failed = f", {self.failed} failed" if self.failed else ""
        self.stream.write(f"\r{self.title} [{'#' * filled}{'-' * (self.WIDTH - filled)}] "
                          f"{self.done}/{self.total}{failed}")
        self.stream.flush()
        self._drawn = True

    def start(self) -> None:
        if self.bar:
            self._draw()

    def clear(self) -> None:
        """Take the bar off its line, so other output can be printed there."""
        if self._drawn:
            self.stream.write("\r\033[K")
            self.stream.flush()
            self._drawn = False

    def advance(self, source: str, failed: bool) -> None:
        self.done += 1
        self.failed += failed
        if self.bar:
            self._draw()
        else:
            self.stream.write(f"{self.title} {self.done}/{self.total} {source}: "
                              f"{'failed' if failed else 'done'}\n")
            self.stream.flush()

    def finish(self) -> None:
        if self._drawn:
            self.stream.write("\n")
            self.stream.flush()
            self._drawn = False


def run_batch(command: str, function: OneFile, args: argparse.Namespace, inputs: Sequence[str],
              unmatched: Sequence[tuple[str, str]], folder: Path, ext: str, jobs: int) -> int:
    """Run ``function`` on every input into ``folder`` (see the module's description)."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CliError(f"{folder}: cannot create the folder: {exc.strerror or exc}") from None
    work = plan(inputs, unmatched, folder, ext)
    shared = argparse.Namespace(**{k: v for k, v in vars(args).items() if k != "func"})
    progress = BatchProgress(command, len(work.jobs) + len(work.refused))
    failures = list(work.refused)
    for failure in work.refused:
        progress.advance(failure.input, True)

    reported: set[str] = set()
    before = {str(target): _identity(target) for _source, target in work.jobs}

    def report(source: str, outcome: Outcome) -> None:
        reported.add(source)
        progress.clear()
        sys.stdout.flush()
        renamed = True
        for pending in outcome.renames:
            # The worker's finished file goes into place here, and its line is written by the
            # very next system call: a kill between the two is the only way an output can go
            # unreported, so nothing (not even Python's buffering) lies between them.
            try:
                complete_rename(pending)
            except (EmphasisError, OSError) as exc:
                renamed = False
                if outcome.failure is None:
                    outcome.failure = (str(exc) if isinstance(exc, EmphasisError)
                                       else f"{exc.filename or pending.name}: {exc.strerror or exc}")
        _write_now(outcome.stdout if renamed else "")
        for pending in outcome.renames:
            sync_folder(pending.target)
        sys.stderr.write(outcome.stderr)
        if outcome.failure is not None:
            failures.append(Failure(source, outcome.failure))
        progress.advance(source, outcome.failure is not None)

    started = time.perf_counter()
    progress.start()
    try:
        workers = min(jobs, len(work.jobs))
        if workers <= 1:
            for source, target in work.jobs:
                report(source, run_one(function, shared, source, str(target)))
        else:
            _run_parallel(function, shared, work.jobs, workers, report)
    except BaseException:
        # Interrupted: a worker may have renamed its whole output into place just before
        # the stop, with its result not yet reported. Name every such file, so what the
        # batch leaves is exactly what it said it wrote.
        progress.clear()
        for source, target in work.jobs:
            if source not in reported:
                # Its worker is gone (the pool was shut down): a temporary it finished and
                # never handed over is removed, and any output it renamed itself is named.
                for stale in stale_temporaries(target.resolve()):
                    with contextlib.suppress(OSError):
                        stale.unlink()
                if _identity(target) not in (None, before[str(target)]):
                    sys.stdout.write(f"wrote {target} (finished as the batch was interrupted)\n")
        sys.stdout.flush()
        raise
    finally:
        progress.finish()
    elapsed = time.perf_counter() - started
    total = len(work.jobs) + len(work.refused)
    if failures:
        order = {name: i for i, name in enumerate([*inputs, *(p for p, _ in unmatched)])}
        failures.sort(key=lambda f: order.get(f.input, len(order)))
        print(f"emphasis {command}: {len(failures)} of {total} inputs failed:", file=sys.stderr)
        for failure in failures:
            print(f"  {failure.line()}", file=sys.stderr)
        return 2
    print(f"emphasis {command}: {total} inputs written to {folder} in {elapsed:.1f} s "
          f"({_processes(min(jobs, total))})", file=sys.stderr)
    return 0


def _write_now(text: str) -> None:
    """``text`` on stdout at once: straight to its file descriptor when it has one."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # a StringIO (tests), a closed stream
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    data = text.encode(sys.stdout.encoding or "utf-8", "backslashreplace")
    while data:
        data = data[os.write(fd, data):]


def _identity(path: Path) -> tuple[int, int, int] | None:
    """What tells a file written now from the one there before (None: no file)."""
    try:
        st = path.stat()
    except OSError:
        return None
    return (st.st_ino, st.st_mtime_ns, st.st_size)


def _run_parallel(function: OneFile, args: argparse.Namespace, jobs: Sequence[tuple[str, Path]],
                  workers: int, report: Callable[[str, Outcome], None]) -> None:
    """Run every job in ``workers`` processes, reporting each as it finishes. A worker that
    dies fails its input.

    Workers are forked from a fresh server process that has imported the command's module
    once ("forkserver", where the platform has it, else "spawn"): no state, GL context or
    lock of this process is inherited, and no worker pays the imports (about a second)
    again."""
    import multiprocessing
    import signal
    import threading

    context: multiprocessing.context.BaseContext
    if "forkserver" in multiprocessing.get_all_start_methods():
        forkserver = multiprocessing.get_context("forkserver")
        # The fork server, started from this process with its environment, dies with it
        # (app.cli.die_with_parent); each worker then dies with the fork server.
        os.environ["EMPHASIS_FORKSERVER_PARENT"] = str(os.getpid())
        forkserver.set_forkserver_preload(["app.cli.die_with_parent", function.__module__])
        context = forkserver
    else:
        context = multiprocessing.get_context("spawn")
    others = set(multiprocessing.active_children())
    # Ctrl+C sets a flag the loop below checks, rather than raising KeyboardInterrupt wherever
    # the main thread happens to be (inside the executor's locks a raise there can leave its
    # shutdown waiting forever).
    interrupted = threading.Event()
    on_main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, lambda signum, frame: interrupted.set()) if on_main else None
    try:
        _run_pool(function, args, jobs, workers, report, context, others, interrupted)
    finally:
        if on_main:
            signal.signal(signal.SIGINT, previous if previous is not None else signal.default_int_handler)


def _run_pool(function: OneFile, args: argparse.Namespace, jobs: Sequence[tuple[str, Path]], workers: int,
              report: Callable[[str, Outcome], None], context: multiprocessing.context.BaseContext,
              others: set[multiprocessing.process.BaseProcess], interrupted: threading.Event) -> None:
    """:func:`_run_parallel`'s pool: every job submitted, each reported as it ends; Ctrl+C
    (``interrupted``) stops the workers."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures import wait as wait_futures

    with ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_worker_init) as pool:
        pending: dict[Future[Outcome], str] = {
            pool.submit(worker_run, function, args, source, str(target)): source for source, target in jobs
        }
        try:
            while pending:
                if interrupted.is_set():
                    raise KeyboardInterrupt
                done, _ = wait_futures(pending, timeout=0.1, return_when="FIRST_COMPLETED")
                for future in done:
                    source = pending.pop(future)
                    try:
                        outcome = future.result()
                    except Exception as exc:  # noqa: BLE001  # a worker process that died
                        outcome = Outcome(failure=f"worker process failed: {type(exc).__name__}: {exc}")
                    report(source, outcome)
        except BaseException:
            # Interrupted (Ctrl+C): stop the workers now, not after the calls already queued
            # to them. Each ends its write (the temporary file removed) and exits.
            for child in set(multiprocessing.active_children()) - others:
                child.terminate()
            pool.shutdown(wait=True, cancel_futures=True)
            raise


class _Stop(BaseException):
    """Raised in a worker by SIGTERM (the batch was interrupted): unwinds its write, then it exits."""


_busy = False


def _on_stop(signum: int, frame: object) -> None:
    if not _busy:
        os._exit(130)
    raise _Stop


def _worker_init() -> None:
    """In each worker: Ctrl+C is the command's to handle, which then stops the workers with
    SIGTERM; and the worker dies with the process that forked it (Linux), so a killed batch
    leaves none behind (:mod:`app.cli.die_with_parent`)."""
    import signal

    from app.cli.die_with_parent import die_with_parent

    die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _on_stop)


def worker_run(function: OneFile, args: argparse.Namespace, source: str, target: str) -> Outcome:
    """:func:`run_one` in a worker process, its outputs left for the batch to rename
    (:func:`engine.formats.files.deferred_renames`); a SIGTERM there exits the process once
    the interrupted write has cleaned up after itself."""
    global _busy
    _busy = True
    try:
        with deferred_renames() as renames:
            outcome = run_one(function, args, source, target)
        if outcome.failure is not None:
            for pending in renames:  # a failed input leaves no file, as in one process
                with contextlib.suppress(OSError):
                    os.unlink(pending.temporary)
        else:
            outcome.renames = renames
        return outcome
    except _Stop:
        os._exit(130)
    finally:
        _busy = False


def batched(command: str, function: OneFile, formats: Sequence[str]) -> OneFile:
    """``function`` (a command's one-file run) extended to several inputs and ``-o DIR/``.

    ``args.file`` is the list of input words (``nargs="+"``); ``formats`` are the output
    extensions a folder output may take (``--format``), the default first.
    """

    def run(args: argparse.Namespace) -> int:
        words = list(args.file) if isinstance(args.file, list) else [args.file]
        inputs, unmatched = expand_inputs(words)
        fmt = getattr(args, "format", None)
        jobs = getattr(args, "jobs", None)
        if not is_folder_output(args.output):
            if len(words) > 1 or len(inputs) > 1:
                raise CliError(f"{len(inputs) + len(unmatched)} inputs need an output folder: "
                               f"-o DIR/ (not {args.output})")
            if unmatched:
                raise CliError(f"{unmatched[0][0]}: {unmatched[0][1]}")
            if fmt is not None:
                raise CliError(f"--format applies to an output folder (-o DIR/); "
                               f"{args.output}'s extension gives its format")
            one = argparse.Namespace(**vars(args))
            one.file = inputs[0]
            return function(one)
        ext = f".{fmt}" if fmt is not None else formats[0]
        return run_batch(command, function, args, inputs, unmatched, Path(args.output), ext,
                         jobs if jobs is not None else default_jobs())

    run.__doc__ = function.__doc__
    return run


def _processes(count: int) -> str:
    return "1 process" if count <= 1 else f"{count} processes"
