"""Reading a long motion file in a child process, so the studio's interpreter lock stays free.

A worker thread does not keep the window live by itself: numpy's text parser (a BVH file's
frames, ``numpy.loadtxt``) and the JSON decoder hold Python's lock for the whole of one
call, seconds for a six-minute take, and the GUI thread waits for the lock meanwhile (the
window froze for 1-2 s while the worker read the six-minute BVH). :func:`read_in_child`
reads the file in a fresh interpreter instead (``python -m app.studio.child_read``, which
imports the engine only: no Qt) and hands the motion back through a pipe as a pickle whose
arrays travel out of band (protocol 5): the calling thread only reads bytes (system calls,
the lock released) and unpickles small objects around buffers it already holds, so no
step of it holds the lock for long. The child's memory is its own: the parse's transient
copies never add to the studio's peak.

The child's answer on its standard output: a header (``<QI``: the pickle's length, the
number of buffers), per buffer ``<QB`` (its length, whether it is read-only), the pickle,
then the buffers. An error in the child comes back the same way, as the pickled exception
(one that does not pickle comes back as an :class:`~engine.errors.EmphasisError` or a
``RuntimeError`` with its text), and :func:`read_in_child` raises it.
"""

from __future__ import annotations

import copyreg
import io
import os
import pickle
import struct
import subprocess
import sys
from pathlib import Path
from types import MappingProxyType
from typing import IO, Any, BinaryIO

import numpy as np

_HEAD = struct.Struct("<QI")
_BUFFER = struct.Struct("<QB")
#: The project's folder (the one holding ``app`` and ``engine``): the child imports from it.
_ROOT = Path(__file__).resolve().parent.parent.parent


def _proxy(items: dict[Any, Any]) -> MappingProxyType[Any, Any]:
    """A read-only view of ``items`` (how a pickled ``MappingProxyType`` is rebuilt)."""
    return MappingProxyType(items)


def _reduce_proxy(proxy: MappingProxyType[Any, Any]) -> tuple[Any, tuple[dict[Any, Any]]]:
    return _proxy, (dict(proxy),)


def dump(value: object, out: BinaryIO) -> None:
    """Write ``value`` to ``out`` in the child's answer format (see the module docstring):
    its arrays' bytes out of band, never copied into the pickle."""
    buffers: list[pickle.PickleBuffer] = []
    stream = io.BytesIO()
    pickler = pickle.Pickler(stream, protocol=5, buffer_callback=buffers.append)
    table = copyreg.dispatch_table.copy()
    table[MappingProxyType] = _reduce_proxy
    pickler.dispatch_table = table
    pickler.dump(value)
    raws = [b.raw() for b in buffers]
    out.write(_HEAD.pack(stream.tell(), len(raws)))
    for raw in raws:
        out.write(_BUFFER.pack(raw.nbytes, raw.readonly))
    out.write(stream.getbuffer())
    for raw in raws:
        out.write(raw)
    out.flush()


def _read_exactly(source: IO[bytes], size: int) -> Any:
    # numpy's empty, not bytearray(size): no zeroing with the lock held (its pages are touched
    # first by the read, a system call that releases the lock).
    data = np.empty(size, dtype=np.uint8)
    view, got = memoryview(data.data), 0
    while got < size:
        n = source.readinto(view[got:])  # type: ignore[attr-defined]
        if not n:
            raise EOFError(f"the reading process's answer ended after {got} of {size} bytes")
        got += n
    return data


def load(source: IO[bytes]) -> Any:
    """Read one value :func:`dump` wrote to ``source``."""
    length, count = _HEAD.unpack(_read_exactly(source, _HEAD.size).tobytes())
    sizes = [_BUFFER.unpack(_read_exactly(source, _BUFFER.size).tobytes()) for _ in range(count)]
    body = _read_exactly(source, length)
    buffers: list[Any] = []
    for size, readonly in sizes:
        data = _read_exactly(source, size)
        buffers.append(memoryview(data).toreadonly() if readonly else data)
    return pickle.loads(body, buffers=buffers)


def portable_error(exc: BaseException) -> BaseException:
    """``exc`` when it survives a pickle round trip, else an error of the same kind with its text."""
    try:
        back = pickle.loads(pickle.dumps(exc))
        if type(back) is type(exc) and str(back) == str(exc):
            return exc
    except Exception:  # noqa: S110 (any failure: the substitute below)
        pass
    from engine.errors import EmphasisError

    if isinstance(exc, EmphasisError):
        return EmphasisError(str(exc))
    if isinstance(exc, OSError):
        return OSError(exc.errno, exc.strerror, exc.filename)
    return RuntimeError(f"{type(exc).__name__}: {exc}")


#: Files at least this long are read in a child process (:func:`read_motion`); a shorter one is
#: read on the calling thread (a child's start, about 0.3 s of CPU, costs more than its stall).
CHILD_READ_BYTES = 1 << 20


def read_motion(path: Path, keys: str | None = None) -> Any:
    """:func:`engine.formats.io.load_motion` of ``path`` (with the keys mode ``keys`` when
    given): in a child process (:func:`read_in_child`) when the file has at least
    :data:`CHILD_READ_BYTES`, else here. Call it on a worker thread."""
    try:
        size = Path(path).stat().st_size
    except OSError:
        size = 0  # the reader says what is wrong with it
    if size >= CHILD_READ_BYTES:
        return read_in_child(path, keys)
    from engine.formats.io import load_motion

    return load_motion(path) if keys is None else load_motion(path, keys=keys)


def read_in_child(path: Path, keys: str | None = None) -> Any:
    """The motion in ``path`` read by :func:`engine.formats.io.load_motion` (with ``keys``,
    the keys mode of a dense file, when given) in a child process; raises what the reader
    raised. Blocks until the child is done: call it on a worker thread."""
    command = [sys.executable, "-m", "app.studio.child_read", str(path)]
    if keys is not None:
        command.append(keys)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(_ROOT), env.get("PYTHONPATH", "")) if p)
    with subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, env=env) as child:
        assert child.stdout is not None and child.stderr is not None
        try:
            status, value = load(child.stdout)
        except EOFError:
            child.wait()
            err = child.stderr.read().decode(errors="replace").strip().splitlines()
            raise RuntimeError(f"{path}: the reading process stopped (exit {child.returncode}): "
                               f"{err[-1] if err else 'no message'}") from None
        child.stderr.read()
    if status == "error":
        raise value
    return value


def main(argv: list[str] | None = None) -> int:
    """``python -m app.studio.child_read PATH [KEYS]``: the answer on standard output."""
    args = sys.argv[1:] if argv is None else argv
    from engine.formats.io import load_motion

    try:
        motion = load_motion(args[0]) if len(args) == 1 else load_motion(args[0], keys=args[1])
        answer: tuple[str, object] = ("ok", motion)
    except Exception as exc:  # every error goes back to the studio, which shows it
        answer = ("error", portable_error(exc))
    # Through the module's own name, not __main__'s: the pickle names the proxy's rebuilder so.
    from app.studio import child_read

    child_read.dump(answer, sys.stdout.buffer)
    return 0


if __name__ == "__main__":
    sys.exit(main())
