"""A file written in short steps on the GUI thread, its disk work on an I/O thread.

A worker thread that makes a six-minute capture's motion file in Python holds Python's
lock most of the time: the GUI thread waits for it whenever it wants the lock back (after
every call into Qt that released it), and the window stalls for tenths of a second though
the work is "off" its thread. :class:`SlicedWrite` splits the work instead:

- the content comes from an iterator of byte chunks, each made by a short, bounded step
  (``engine.formats.motion_stream.motion_file_chunks``); the GUI thread draws them in time
  slices of at most :data:`SLICE_SECONDS` (:meth:`SlicedWrite.step`, driven by a timer
  that pauses :data:`PAUSE_MS` between them), so events run between slices;
- the chunks go through a queue to an I/O thread, which only writes them
  (``engine.formats.files.write_atomic``: a temporary file, ``fsync``, rename): system calls
  that release Python's lock. At most :data:`MAX_IN_FLIGHT_BYTES` wait in the queue (the
  slices pause meanwhile), so memory stays bounded whatever the file's size.

The target is replaced only once the whole content is written and flushed: a write that
fails, is aborted (:meth:`SlicedWrite.abort`) or is cut short by the process's death
leaves the previous file as it was (a temporary ``.part`` file of a dead process is
removed by the next write there). :meth:`SlicedWrite.finish` does the rest of the work at
once (a quit, a synchronous write).
"""

from __future__ import annotations

import os
import queue
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

from engine.formats.files import write_atomic

#: The GUI thread's share of one slice: chunks are drawn until it is used up (at least one).
SLICE_SECONDS = 0.002
#: The pause between two slices, in milliseconds: the GUI thread sleeps between them (a
#: thread that never sleeps is the first the system preempts on a loaded machine).
PAUSE_MS = 1
#: Chunks are handed to the I/O thread joined in batches of at least this many bytes: one
#: system call each, so the I/O thread takes Python's lock back rarely.
BATCH_BYTES = 2 << 20
#: At most this many bytes wait for the I/O thread; beyond it :meth:`SlicedWrite.step` waits.
MAX_IN_FLIGHT_BYTES = 8 << 20


@dataclass(frozen=True)
class CopyFrom:
    """A part of the content the I/O thread copies from an existing file (``length`` bytes
    at ``offset`` of ``path``) instead of the GUI thread making it again: the system copies
    it (``os.copy_file_range`` where there is one). ``identity`` is the source's ``(device,
    inode, size, modification time in ns)`` when the copy was planned: a source that changed
    since fails the write (the target untouched)."""

    path: Path
    offset: int
    length: int
    identity: tuple[int, int, int, int]


def file_identity(path: Path) -> tuple[int, int, int, int] | None:
    """``path``'s :attr:`CopyFrom.identity` now, or None when it cannot be read."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    return (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns)


class AbortedError(Exception):
    """The write was aborted (:meth:`SlicedWrite.abort`): the target was not touched."""


_END = object()
_ABORT = object()


class SlicedWrite:
    """One atomic file write of ``chunks`` (see the module docstring).

    Parameters
    ----------
    path
        The target (written through :func:`engine.formats.files.write_atomic`).
    chunks
        The content; each ``next`` must be a short step. An exception it raises fails the
        write (the target untouched) and is kept in :attr:`error`. A :class:`CopyFrom` is a
        part the I/O thread copies from another file.
    before
        Run on the I/O thread before the target is written (a small side file); when it
        raises, the write fails.
    done
        Called on the I/O thread when the write ended (written, failed or aborted); it must
        only post to the GUI thread (emit a signal).
    durable
        As for :func:`engine.formats.files.write_atomic`.
    """

    def __init__(self, path: Path, chunks: Iterator[bytes | CopyFrom],
                 before: Callable[[], None] | None = None,
                 done: Callable[[SlicedWrite], None] | None = None, durable: bool = True) -> None:
        self.path = path
        self._chunks = chunks
        self._before = before
        self._done = done
        self._durable = durable
        self._queue: queue.SimpleQueue[object] = queue.SimpleQueue()
        self._batch = bytearray()
        self._queued = 0  # bytes handed to the I/O thread (GUI thread's count)
        self._written = 0  # bytes the I/O thread wrote (its count; an int store is atomic)
        #: Whether every chunk was drawn (the I/O thread may still be writing).
        self.drawn = False
        #: Chunks drawn so far, and the bytes copied from other files (:class:`CopyFrom`).
        self.chunks_drawn = 0
        self.copied = 0
        #: Why the write failed (None while it runs or when it succeeded).
        self.error: BaseException | None = None
        self._thread = threading.Thread(target=self._io, name="sliced-write", daemon=True)
        self._thread.start()

    # -- the GUI thread ---------------------------------------------------------------
    def waiting(self) -> bool:
        """Whether the I/O thread is behind by more than :data:`MAX_IN_FLIGHT_BYTES`."""
        return self._queued - self._written > MAX_IN_FLIGHT_BYTES

    def step(self, seconds: float = SLICE_SECONDS) -> bool:
        """Draw chunks for about ``seconds`` (at least one, unless the I/O thread is behind);
        whether all are drawn."""
        if self.drawn:
            return True
        if self.waiting():
            return False
        deadline = time.perf_counter() + seconds
        while True:
            try:
                chunk = next(self._chunks)
            except StopIteration:
                self._hand_over()
                self._queue.put(_END)
                self.drawn = True
                return True
            except BaseException as exc:
                self.error = exc
                self._queue.put(_ABORT)
                self.drawn = True
                return True
            self.chunks_drawn += 1
            if isinstance(chunk, CopyFrom):
                self._hand_over()
                self._queue.put(chunk)
                self._queued += chunk.length
                self.copied += chunk.length
            elif chunk:
                self._batch += chunk
                if len(self._batch) >= BATCH_BYTES:
                    self._hand_over()
                    if self.waiting():
                        return False
            if time.perf_counter() >= deadline:
                return False

    def _hand_over(self) -> None:
        if self._batch:
            self._queue.put(self._batch)
            self._queued += len(self._batch)
            self._batch = bytearray()

    def finish(self) -> None:
        """Draw the remaining chunks at once and wait for the I/O thread to end."""
        while not self.drawn:
            if self.waiting():
                time.sleep(0.001)  # the I/O thread catches up
            else:
                self.step(float("inf"))
        self._thread.join()

    def abort(self) -> None:
        """Stop the write (the target as it was, unless it was already renamed) and wait for
        the I/O thread to end."""
        if not self.drawn:
            self.drawn = True
            self._queue.put(_ABORT)
        self._thread.join()

    def running(self) -> bool:
        """Whether the I/O thread is still at work (or chunks are still to be drawn)."""
        return not self.drawn or self._thread.is_alive()

    # -- the I/O thread -----------------------------------------------------------------
    def _io(self) -> None:
        try:
            if self._before is not None:
                self._before()
            write_atomic(self.path, self._consume, durable=self._durable)
        except AbortedError:
            if self.error is None:
                self.error = AbortedError(f"the write of {self.path} was aborted")
        except BaseException as exc:  # kept for the GUI thread: never a silent death
            if self.error is None:
                self.error = exc
            self.drawn = True  # nothing more to draw: the write is over
        finally:
            if self._done is not None:
                self._done(self)

    def _consume(self, tmp: Path) -> None:
        with open(tmp, "wb", buffering=0) as out:
            while True:
                item = self._queue.get()
                if item is _END:
                    return
                if item is _ABORT:
                    raise AbortedError
                if isinstance(item, CopyFrom):
                    _copy(item, out.fileno())
                    self._written += item.length
                    continue
                assert isinstance(item, bytearray)
                view = memoryview(item)
                while view:
                    done = out.write(view)
                    view = view[done or 0:]
                self._written += len(item)


def _copy(part: CopyFrom, out: int) -> None:
    """Append ``part`` of its file to the file open as ``out`` (the I/O thread)."""
    with open(part.path, "rb", buffering=0) as source:
        st = os.fstat(source.fileno())
        if (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns) != part.identity:
            raise OSError(f"{part.path} changed since it was written: its part is made again next time")
        offset, left = part.offset, part.length
        while left > 0:
            done = 0
            if hasattr(os, "copy_file_range"):
                try:
                    done = os.copy_file_range(source.fileno(), out, left, offset)
                except OSError:  # a file system that cannot: read and write below
                    done = 0
            if done <= 0:
                source.seek(offset)
                done = os.write(out, source.read(min(left, 1 << 20)))
            if done <= 0:
                raise OSError(f"{part.path} is shorter than the part to copy")
            offset, left = offset + done, left - done
