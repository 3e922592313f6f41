"""A motion file's bytes in short steps, for a writer that shares its thread.

:func:`motion_file_chunks` yields the bytes of
``document_text(motion_to_document(motion, name, description, capture))`` (exactly those,
``engine.formats.motion_json``) in chunks, each made by a bounded amount of work, however
long the motion:

- one channel's key list built (work in proportion to that channel's keys: one key a
  frame at most), then encoded :data:`PIECE_ITEMS` keys at a time;
- the other one-line values (a vector, the settings) encoded, one a step;
- a capture's dense arrays base64-encoded :data:`BINARY_STEP_BYTES` bytes of array at a
  time (the array is never copied whole: the chunks are made from a view of it).

A caller that runs the steps in time slices (the studio's crash-recovery writer runs
them on the GUI thread, a few milliseconds at a time between events) keeps its thread
responsive while writing a six-minute capture; nothing else is held than the chunks it
has not written yet. The motion is immutable: the steps read it, never modify it.
"""

from __future__ import annotations

import base64
import json
import os
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from engine.formats.capture_json import (
    BINARY_CAPTURE_VERSION,
    BINARY_KEY,
    baseline_key_pairs,
    baseline_key_pieces,
    capture_to_document,
)
from engine.formats.files import write_atomic
from engine.formats.motion_json import (
    PIECE_ITEMS,
    check_writable,
    document_head,
    document_tail,
    document_version,
    key_list_document,
    key_list_pieces,
    object_document,
)
from engine.model.curves import Channel
from engine.model.motion import Capture, FloatArray, Motion
from engine.model.skeleton import Skeleton, SkeletonObject

#: :func:`write_motion_file`'s file buffer.
WRITE_BUFFER_BYTES = 2**20
#: Bytes of a dense array base64-encoded by one step (a multiple of 3, so the chunks'
#: base64 joins to the whole array's): 384 KiB of array, 512 KiB of text.
BINARY_STEP_BYTES = 3 * 2**17


class _Binary:
    """A dense array whose ``{"float64le": base64}`` is encoded when its turn comes."""

    __slots__ = ("values",)

    def __init__(self, values: FloatArray) -> None:
        self.values = values


class _Entry:
    """An entry of ``objects``, built when its turn comes (its key lists :class:`_Keys`)."""

    __slots__ = ("motion", "obj")

    def __init__(self, motion: Motion, obj: SkeletonObject) -> None:
        self.motion, self.obj = motion, obj


class _Keys:
    """A channel's key list, built when its turn comes: whole (``make``) when short, else
    :data:`PIECE_ITEMS` keys at a time (``pieces``), so a long channel's key lists never exist
    all at once (their making held the interpreter lock in one call, and so many containers
    alive made the garbage collector's full passes long)."""

    __slots__ = ("make", "pieces", "channel")

    def __init__(self, make: Callable[[Channel], list[Any]],
                 pieces: Callable[[Channel, int], Iterator[list[Any]]], channel: Channel) -> None:
        self.make, self.pieces, self.channel = make, pieces, channel


def _object_keys(channel: Channel) -> _Keys:
    return _Keys(key_list_document, key_list_pieces, channel)


def _baseline(channel: Channel) -> _Keys:
    return _Keys(baseline_key_pairs, baseline_key_pieces, channel)


class CaptureSection:
    """The ``capture`` section of a motion file, as :func:`motion_file_parts` yields it: a
    writer that still has this capture's section from an earlier file copies its bytes from
    there instead of drawing :meth:`chunks` (the capture is immutable)."""

    __slots__ = ("capture", "skeleton")

    def __init__(self, capture: Capture, skeleton: Skeleton) -> None:
        self.capture, self.skeleton = capture, skeleton

    def chunks(self) -> Iterator[bytes]:
        """The section's bytes in short steps (as nested in the file: one level deep)."""
        section = capture_to_document(self.capture, self.skeleton, binary=_Binary, keys=_baseline)
        return _chunks(section, 1)


def _nested(value: Any) -> bool:
    return isinstance(value, (dict, list, _Binary, _Entry, _Keys, CaptureSection))


def _chunks(value: Any, depth: int) -> Iterator[bytes]:
    """``engine.formats.motion_json.document_pieces(value, depth)``'s text, lazily: the
    same layout, with :class:`_Binary` and :class:`_Entry` made when reached."""
    if isinstance(value, CaptureSection):
        yield from value.chunks()
        return
    if isinstance(value, _Entry):
        value = object_document(value.motion, value.obj, keys=_object_keys)
    elif isinstance(value, _Keys):
        if value.channel.times.size > PIECE_ITEMS:  # the sliced list below, a piece a step
            yield b"["
            for i, piece in enumerate(value.pieces(value.channel, PIECE_ITEMS)):
                yield (("" if i == 0 else ", ") + json.dumps(piece)[1:-1]).encode("ascii")
            yield b"]"
            return
        value = value.make(value.channel)
        yield b""  # building a channel's key list is a step of its own
    pad = "\n" + " " * (depth + 1)
    if isinstance(value, _Binary):
        data = np.ascontiguousarray(value.values, dtype="<f8").reshape(-1).view(np.uint8).data
        yield f'{{"{BINARY_KEY}": "'.encode("ascii")
        for start in range(0, len(data), BINARY_STEP_BYTES):
            yield base64.b64encode(data[start:start + BINARY_STEP_BYTES])
        yield b'"}'
    elif isinstance(value, dict) and any(_nested(v) for v in value.values()):
        yield b"{"
        for i, (key, item) in enumerate(value.items()):
            yield (("," if i else "") + pad + json.dumps(key) + ": ").encode("ascii")
            yield from _chunks(item, depth + 1)
        yield ("\n" + " " * depth + "}").encode("ascii")
    elif isinstance(value, list) and value and isinstance(value[0], (dict, _Entry)):
        yield b"["
        for i, item in enumerate(value):
            yield (("," if i else "") + pad).encode("ascii")
            yield from _chunks(item, depth + 1)
        yield ("\n" + " " * depth + "]").encode("ascii")
    elif isinstance(value, list) and len(value) > PIECE_ITEMS:
        yield b"["
        for start in range(0, len(value), PIECE_ITEMS):
            text = json.dumps(value[start:start + PIECE_ITEMS])[1:-1]
            yield (("" if start == 0 else ", ") + text).encode("ascii")
        yield b"]"
    else:
        yield json.dumps(value).encode("ascii")


def motion_file_parts(
    motion: Motion, name: str | None = None, description: str | None = None, capture: bool = True
) -> Iterator[bytes | CaptureSection]:
    """:func:`motion_file_chunks` with the capture section as one :class:`CaptureSection`
    (its place in the file: the chunks before it, then its bytes, then the rest)."""
    doc = document_head(motion, name, description)
    doc["version"] = document_version(motion, capture)
    doc["objects"] = [_Entry(motion, o) for o in motion.skeleton.objects]
    doc.update(document_tail(motion))
    dense = motion.capture if capture else None
    if dense is not None:
        doc["capture"] = None  # its place, written "null": the section is yielded instead
    pieces = _chunks(doc, 0)
    if dense is None:
        yield from pieces
        yield b"\n"
        return
    # The last two pieces are the placeholder's "null" and the document's closing "\n}".
    before: bytes | None = None
    last: bytes | None = None
    for piece in pieces:
        if before is not None:
            yield before
        before, last = last, piece
    assert before == b"null" and last == b"\n}", (before, last)
    yield CaptureSection(dense, motion.skeleton)
    yield last
    yield b"\n"


def motion_file_chunks(
    motion: Motion, name: str | None = None, description: str | None = None, capture: bool = True
) -> Iterator[bytes]:
    """The motion file of ``motion`` in chunks made by short steps (the module docstring).

    Parameters
    ----------
    motion
        The motion to write (not modified; it must stay alive while the chunks are drawn).
    name, description, capture
        As for :func:`engine.formats.motion_json.motion_to_document`.

    Yields
    ------
    bytes
        ASCII chunks (``json.dumps`` escapes every other character) whose concatenation is
        ``document_text(motion_to_document(motion, name, description, capture))``, encoded;
        some are empty (a step that only built a channel's key list). Each ``next`` does at
        most one step's work.
    """
    for part in motion_file_parts(motion, name, description, capture):
        if isinstance(part, CaptureSection):
            yield from part.chunks()
        else:
            yield part


def write_motion_file(motion: Motion, path: str | os.PathLike[str], name: str | None = None,
                      description: str | None = None) -> None:
    """:func:`engine.formats.motion_json.save_motion_json`'s file, the same bytes, written
    chunk by chunk (:func:`motion_file_chunks`) instead of from one text: a six-minute
    capture's file is neither built whole as a string nor encoded again (about half the
    time, and its size less memory); the command line's ``emphasis import`` writes with it.

    Parameters
    ----------
    motion
        The motion to save (not modified).
    path
        The ``.json`` file to write, atomically (temporary file, then rename:
        :func:`engine.formats.files.write_atomic`).
    name, description
        As for :func:`engine.formats.motion_json.motion_to_document`.

    Raises
    ------
    EmphasisError
        For a number a motion file cannot hold (:func:`~engine.formats.motion_json.check_writable`),
        before anything is written.
    """
    check_writable(motion)

    def write(tmp: Path) -> None:
        with open(tmp, "wb", buffering=WRITE_BUFFER_BYTES) as out:  # the many short chunks, few writes
            for chunk in motion_file_chunks(motion, name, description):
                out.write(chunk)

    write_atomic(path, write)


__all__ = ["BINARY_CAPTURE_VERSION", "BINARY_STEP_BYTES", "CaptureSection", "motion_file_chunks",
           "motion_file_parts", "write_motion_file"]
