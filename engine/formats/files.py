"""Safe files: inputs that cannot make a reader hang or run out of memory, outputs that
cannot destroy data.

Every reader of the program opens its file through :func:`read_input_bytes` (or checks
it with :func:`check_input`): a FIFO, a device, a folder or a file larger than the
reader's limit (:data:`MAX_JSON_BYTES`, :data:`MAX_BVH_BYTES`) is refused before a byte
is read. Every writer goes through :func:`write_atomic`:

- the output is resolved through symbolic links and the file they point to is written
  (the links stay links); a target that exists and is not a regular file (a device
  node, a FIFO, a folder, a socket) is refused;
- an output that is the same file (device and inode) as one of the command's inputs is
  refused, so ``emphasis bake c.bvh -o c.bvh`` cannot overwrite the capture;
- the content goes to a temporary file next to the target,
  ``.NAME.PID-XXXXXXXX.part`` (``PID`` the writer's process), is flushed to the disk
  (``fsync``), optionally verified, and only then renamed over the target; the
  temporary file is removed on every failure path;
- temporary files of writers that died without cleaning up (SIGKILL, power loss) are
  removed by the next write to the same target: a temporary whose ``PID`` is no live
  process is stale;
- an operating-system failure (a full disk, say) is raised as ``OSError`` whose
  ``filename`` is the output the caller named, never the temporary one;
- within :func:`deferred_renames` (a batch's worker process) the finished temporary is
  left in place and listed instead of renamed: the batch renames it
  (:func:`complete_rename`) when it reports the output, so a batch killed at any moment
  leaves no output it did not report (the worker's temporary, whose writer dies with the
  batch, is removed by the next write there).
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import stat
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from engine.errors import EmphasisError, MotionFileError

#: The largest motion file (JSON) the readers accept, in bytes (128 MiB: the motion file of a
#: capture at :data:`MAX_BVH_BYTES`, whose dense arrays are binary, about 1.4 bytes of file per
#: byte of array; a 12-minute take at 120 fps is about 95 MB). Keys as JSON numbers take about
#: 25 times their text in memory to read, binary arrays about twice theirs.
MAX_JSON_BYTES = 128 * 2**20
#: The largest BVH file the readers accept, in bytes (64 MiB: about 90,000 frames of 96
#: channels, 12 minutes at 120 fps). Reading takes about 25 times its size, at most ~1.6 GB.
MAX_BVH_BYTES = 64 * 2**20

_PART = re.compile(r"\A\.(?P<name>.+)\.(?P<pid>[0-9]+)-[0-9a-f]{8}\.part\Z", re.DOTALL)


class OutputError(EmphasisError):
    """An output the program refuses to write: ``FILE: PROBLEM`` (one line)."""


def escaped(text: str) -> str:
    """``text`` safe for a one-line message: control characters (a newline) and lone
    surrogates (a name from a file that is not valid Unicode) as ``\\n``, ``\\ud800``.

    Parameters
    ----------
    text
        A file name, an object name or any other text taken from the user.

    Returns
    -------
    str
        ``text`` itself when it holds neither; otherwise its escaped form.
    """
    if text.isprintable() and not any(0xD800 <= ord(c) <= 0xDFFF for c in text):
        return text
    out = []
    for c in text:
        code = ord(c)
        if 0xD800 <= code <= 0xDFFF:
            out.append(f"\\u{code:04x}")
        elif c.isprintable() or c == " ":
            out.append(c)
        else:
            out.append(c.encode("unicode_escape").decode("ascii"))
    return "".join(out)


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def check_input(path: str | os.PathLike[str], limit: int) -> os.stat_result:
    """Check that ``path`` is a regular file (after symbolic links) of at most ``limit`` bytes.

    Parameters
    ----------
    path
        The file a reader is about to open.
    limit
        The reader's size limit in bytes.

    Returns
    -------
    os.stat_result
        The file's status.

    Raises
    ------
    MotionFileError
        For a missing file, a FIFO, a device, a folder, a socket or a file over ``limit``.
    """
    name = escaped(os.fspath(path))
    try:
        st = os.stat(path)
    except OSError as exc:
        raise MotionFileError(name, "", f"cannot read the file: {exc.strerror or exc}") from None
    if not stat.S_ISREG(st.st_mode):
        raise MotionFileError(name, "", f"cannot read {_kind(st.st_mode)}: expected a regular file")
    if st.st_size > limit:
        raise MotionFileError(name, "", f"the file is {st.st_size:,} bytes; this reader accepts at "
                              f"most {limit:,} ({limit // 2**20} MiB)")
    return st


def read_input_bytes(path: str | os.PathLike[str], limit: int) -> bytes:
    """The content of the regular file ``path``, refused before reading when it is not one
    or is over ``limit`` bytes (:func:`check_input`); never more than ``limit`` bytes are read.

    Parameters
    ----------
    path
        The file to read.
    limit
        The reader's size limit in bytes.

    Returns
    -------
    bytes
        The file's content.

    Raises
    ------
    MotionFileError
        For a file :func:`check_input` refuses, one that grew past ``limit`` while being
        read, or a read error; the message names the file.
    """
    check_input(path, limit)
    name = escaped(os.fspath(path))
    try:
        # O_NONBLOCK: a file swapped for a FIFO after the check does not block the open.
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        try:
            st = os.fstat(fd)
            if not stat.S_ISREG(st.st_mode):
                raise MotionFileError(name, "", f"cannot read {_kind(st.st_mode)}: expected a regular file")
            with os.fdopen(fd, "rb", closefd=False) as f:
                data = f.read(limit + 1)
        finally:
            os.close(fd)
    except OSError as exc:
        raise MotionFileError(name, "", f"cannot read the file: {exc.strerror or exc}") from None
    if len(data) > limit:
        raise MotionFileError(name, "", f"the file grew past {limit:,} bytes while being read")
    return data


def confined_file(base: str | os.PathLike[str], uri: str) -> Path:
    """The regular file a relative URI in the motion file ``base`` names, confined to ``base``'s folder.

    The rule for every file a motion file may name (a glTF buffer or image, a sidecar):
    the URI is a relative path (no scheme, no host, not absolute), percent-escapes are
    decoded, and the path, resolved through ``..`` and every symbolic link, must lie
    inside the folder of ``base`` (itself resolved) and be a regular file there. Nothing
    is read: the caller reads the returned path with :func:`read_input_bytes`.

    Parameters
    ----------
    base
        The motion file whose folder bounds what it may name.
    uri
        The reference as the file gives it (e.g. ``"walk%20data.bin"``).

    Returns
    -------
    Path
        The resolved file.

    Raises
    ------
    EmphasisError
        One line naming the URI (escaped, never any byte of the file it names): a URL or
        absolute path, a ``%00`` (or any NUL), a path that leaves the folder, a missing
        file, a folder, a device, a FIFO or a socket.
    """
    import urllib.parse

    shown = escaped(uri if len(uri) <= 200 else uri[:200] + "...")
    parsed = urllib.parse.urlsplit(uri)
    if parsed.scheme or parsed.netloc or parsed.query or parsed.fragment:
        raise EmphasisError(f"{shown!r} is not a relative file path; only files in the motion file's "
                            "folder (and data URIs) are read")
    try:
        rel = urllib.parse.unquote(parsed.path, errors="strict")
    except UnicodeDecodeError:
        raise EmphasisError(f"{shown!r}: its percent-escapes are not UTF-8") from None
    if "\x00" in rel:
        raise EmphasisError(f"{shown!r} holds a NUL character (%00); not a file name")
    if not rel or os.path.isabs(rel) or rel.startswith("\\"):
        raise EmphasisError(f"{shown!r} is not a relative file path")
    folder = Path(os.path.realpath(Path(base).parent))
    target = Path(os.path.realpath(folder / rel))
    if target != folder and folder not in target.parents:
        raise EmphasisError(f"{shown!r} leads outside the motion file's folder; only files in that folder "
                            "are read")
    try:
        st = os.stat(target)
    except OSError as exc:
        raise EmphasisError(f"{shown!r}: cannot read the file: {exc.strerror or exc}") from None
    if not stat.S_ISREG(st.st_mode):
        raise EmphasisError(f"{shown!r}: cannot read {_kind(st.st_mode)}: expected a regular file")
    return target


def _same_file(a: os.stat_result, b: os.stat_result) -> bool:
    return (a.st_dev, a.st_ino) == (b.st_dev, b.st_ino)


def check_output(path: str | os.PathLike[str], inputs: Iterable[str | os.PathLike[str]] = ()) -> Path:
    """The resolved target of output ``path``, after refusing what :func:`write_atomic` refuses.

    Parameters
    ----------
    path
        The output the user named (a symbolic link is followed to its target).
    inputs
        Files the command reads; the output must not be any of them.

    Returns
    -------
    Path
        The file that will be replaced or created (symbolic links resolved).

    Raises
    ------
    OutputError
        When the target exists and is not a regular file, or is one of ``inputs``.
    """
    name = escaped(os.fspath(path))
    target = Path(os.path.realpath(path))
    try:
        st: os.stat_result | None = os.stat(target)
    except OSError:
        st = None
    if st is None:
        return target
    if not stat.S_ISREG(st.st_mode):
        raise OutputError(f"{name}: the output is {_kind(st.st_mode)}; refusing to replace it "
                          "(choose a regular file)")
    for source in inputs:
        try:
            other = os.stat(source)
        except OSError:
            continue
        if _same_file(st, other):
            raise OutputError(f"{name}: the output is the input file {escaped(os.fspath(source))}; "
                              "choose another output name")
    return target


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's live process
        return True
    except (OverflowError, OSError):
        return False
    return True


def stale_temporaries(target: Path) -> list[Path]:
    """Temporary files next to ``target`` left by writers that are no longer running.

    Parameters
    ----------
    target
        A resolved output path (:func:`check_output`).

    Returns
    -------
    list of Path
        Every ``.NAME.PID-XXXXXXXX.part`` beside ``target`` (``NAME`` its name) whose
        ``PID`` is not a live process.
    """
    prefix = f".{target.name}."
    # A temporary's NAME is everything before its last ".PID-XXXXXXXX.part".
    return [p for p in stale_temporaries_in(target.parent)
            if p.name.startswith(prefix) and "." not in p.name[len(prefix):-len(".part")]]


def stale_temporaries_in(folder: str | os.PathLike[str]) -> list[Path]:
    """Every temporary file in ``folder`` (``.NAME.PID-XXXXXXXX.part``, any ``NAME``) whose
    writer ``PID`` is no longer running, sorted by name; none when the folder cannot be read."""
    try:
        entries = sorted(os.listdir(folder))
    except OSError:
        return []
    out = []
    for entry in entries:
        match = _PART.match(entry)
        if match is not None and not _alive(int(match.group("pid"))):
            out.append(Path(folder) / entry)
    return out


def _new_temporary(target: Path) -> Path:
    """A new empty file next to ``target``, created with mode 0666 so the umask applies
    (``tempfile.mkstemp`` makes it 0600, and reading the umask means setting it)."""
    for _ in range(100):
        # secrets.token_hex(4), without importing secrets (and with it hmac and hashlib).
        candidate = target.with_name(f".{target.name}.{os.getpid()}-{os.urandom(4).hex()}.part")
        try:
            fd = os.open(candidate, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
        os.close(fd)
        return candidate
    raise FileExistsError(errno.EEXIST, "no free temporary name next to the file", str(target))


def probe_folder(path: str | os.PathLike[str]) -> None:
    """Create and remove a temporary file where :func:`write_atomic` would put one for
    ``path``, so an unwritable folder fails before any long work.

    Raises
    ------
    OSError
        When the folder cannot be written; ``filename`` is ``path``.
    """
    target = Path(os.path.realpath(path))
    try:
        _new_temporary(target).unlink()
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror or str(exc), os.fspath(path)) from None


def _fsync(path: Path, directory: bool = False) -> None:
    fd = os.open(path, os.O_RDONLY | (getattr(os, "O_DIRECTORY", 0) if directory else 0))
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@dataclass(frozen=True)
class PendingRename:
    """A finished, flushed and verified temporary file that :func:`write_atomic` left for
    another process to rename (:func:`deferred_renames`): ``temporary`` over ``target``
    (resolved), ``name`` the output as the caller named it, ``inputs`` the files it must not be."""

    temporary: str
    target: str
    name: str
    inputs: tuple[str, ...] = ()


_deferred: list[PendingRename] | None = None


@contextlib.contextmanager
def deferred_renames() -> Iterator[list[PendingRename]]:
    """Within the block, :func:`write_atomic` leaves each finished temporary file in place
    and appends it to the list yielded, instead of renaming it over its target.

    The caller must hand every entry to :func:`complete_rename` (or remove its temporary):
    a batch's workers write this way and the batch renames, so that no output appears
    that the batch has not reported. Not reentrant; one block per process at a time.
    """
    global _deferred
    if _deferred is not None:
        raise RuntimeError("deferred_renames is already active")
    pending: list[PendingRename] = []
    _deferred = pending
    try:
        yield pending
    finally:
        _deferred = None


def complete_rename(pending: PendingRename) -> None:
    """Rename a temporary file :func:`write_atomic` left (:func:`deferred_renames`) over its
    target, after the same last check write_atomic makes; the folder is not synced
    (:func:`sync_folder`).

    Raises
    ------
    OutputError
        When the target became something :func:`check_output` refuses; the temporary is removed.
    OSError
        When the rename fails (the temporary is gone, say); ``filename`` is the output's name.
    """
    tmp, target = Path(pending.temporary), Path(pending.target)
    try:
        check_output(pending.name, pending.inputs)
        os.replace(tmp, target)
    except BaseException as exc:
        try:
            tmp.unlink()
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise OSError(exc.errno, exc.strerror or str(exc), pending.name) from None
        raise


def sync_folder(path: str | os.PathLike[str]) -> None:
    """Flush a rename in the folder of ``path`` to the disk (best effort: some file systems
    cannot sync a folder). :func:`complete_rename`'s caller does it once it has reported the
    output, so that nothing slow lies between the rename and the report."""
    try:
        _fsync(Path(path).parent, directory=True)
    except OSError:
        pass


def write_atomic(
    path: str | os.PathLike[str],
    writer: Callable[[Path], None],
    inputs: Iterable[str | os.PathLike[str]] = (),
    verify: Callable[[Path], None] | None = None,
    durable: bool = True,
) -> None:
    """Write ``path`` through ``writer(tmp_path)`` then rename: never a half-written file.

    Parameters
    ----------
    path
        The target; its folder must exist and be writable (``OSError`` otherwise).
        A symbolic link is written through: the file it points to is replaced and
        the link stays a link. An existing target must be a regular file.
    writer
        Writes the whole content to the temporary path it is given (an existing,
        empty file in the target's folder, whose name ends in ``.part``: a writer
        must not pick a format from the path's extension).
    inputs
        The files the content was made from: the target must not be one of them.
    verify
        Called with the temporary path once it is written and flushed; it raises when
        the content is not what it should be (a video that does not decode), and the
        target is then left as it was.
    durable
        Flush the file and the rename to the disk (``fsync``). Without it the rename still
        comes after the whole content, so a killed writer never leaves a half-written file,
        but a power cut before the system writes its cache back may lose the new content
        (the crash-recovery file: flushing it every second stalls the machine's disk).

    Raises
    ------
    OutputError
        For a target that is not a regular file, or is one of ``inputs``.
    OSError
        When the folder cannot be written or the disk is full; its ``filename`` is
        ``path`` and its ``strerror`` the problem.
    BaseException
        Whatever ``writer`` or ``verify`` raise (other than ``OSError``), unchanged.

    Notes
    -----
    The temporary file lives in the (resolved) target's folder, so the rename is
    atomic on one file system, and is removed if anything fails, KeyboardInterrupt
    included. Temporary files of dead writers beside the target are removed first
    (:func:`stale_temporaries`). The result keeps an existing target's permission
    bits; a new file gets those of any new file, ``0666`` less the umask.
    """
    target = check_output(path, inputs)
    name = os.fspath(path)
    try:
        mode: int | None = stat.S_IMODE(os.stat(target).st_mode)
    except FileNotFoundError:
        mode = None
    for stale in stale_temporaries(target):
        try:
            stale.unlink()
        except OSError:
            pass
    tmp: Path | None = None
    try:
        tmp = _new_temporary(target)
        writer(tmp)
        if durable:
            _fsync(tmp)
        if verify is not None:
            verify(tmp)
        if mode is not None:
            os.chmod(tmp, mode)
        # The target may have been swapped for a device or a FIFO while we wrote.
        check_output(path, inputs)
        if _deferred is not None:
            # Another process renames it (deferred_renames): a batch's worker.
            _deferred.append(PendingRename(os.fspath(tmp), os.fspath(target), name,
                                           tuple(os.fspath(i) for i in inputs)))
            tmp = None
            return
        os.replace(tmp, target)
        tmp = None
        try:
            if durable:
                _fsync(target.parent, directory=True)
        except OSError:
            pass  # some file systems cannot sync a folder; the rename is done
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror or str(exc), name) from None
    finally:
        if tmp is not None:
            try:
                tmp.unlink()
            except OSError:
                pass
