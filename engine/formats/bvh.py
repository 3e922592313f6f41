"""BVH (Biovision hierarchy) motion capture files: reader and writer on numpy.

Grammar read (keywords are matched case-insensitively)::

    HIERARCHY
    ROOT name            (one or more roots)
    {
        OFFSET x y z
        CHANNELS n c1 .. cn    (Xposition Yposition Zposition Xrotation Yrotation Zrotation, any order)
        JOINT name { ... }     (nested, any depth)
        End Site [name] { OFFSET x y z }
    }
    MOTION
    Frames: F
    Frame Time: seconds
    F lines of numbers, one per frame, the channels in hierarchy order

Files in the wild are accepted with CRLF or bare CR line ends, tabs, trailing
whitespace, blank lines, joint names with spaces or colons, any rotation order
on any joint, position channels on any joint and scientific notation.

Semantics (see ``docs/bvh.md``):

- Rotation channels are intrinsic rotations applied in the order listed:
  ``Zrotation Xrotation Yrotation`` means ``R = Rz @ Rx @ Ry``, which is exactly
  the engine's ``rotation_order="ZXY"``. Axes a joint does not list are zero.
- Position channels, when a joint has them, give the joint's position in its
  parent's frame; they replace its ``OFFSET`` (which is then only the rest
  position). This is what the common writers mean: roots written with an
  ``OFFSET`` and absolute positions, and six-channel joints whose position
  channels repeat their offsets. In the engine they become translation channels
  ``value - offset``, since forward kinematics adds translation to the offset.
- The frame rate is ``1 / Frame Time``, snapped to the nearest integer when the
  written frame time cannot tell them apart (``.0083333`` gives 120), otherwise
  rounded to 1e-3 (:func:`frame_rate`).

Every problem raises :class:`~engine.errors.MotionFileError` naming the file,
the line and what was expected.
"""

from __future__ import annotations

import dataclasses
import io
import os
import re
import unicodedata
import warnings
from collections.abc import Sequence
from dataclasses import replace
from decimal import Decimal, InvalidOperation
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from engine.capture.euler import (
    continuous_euler,
    euler_from_matrices,
    matrices_from_euler,
    orders_farthest_from_lock,
)
from engine.capture.key_extraction import DEFAULT_CAPTURE_KEYS, KeySpec, parse_keys_mode, unwrap_degrees
from engine.capture.keying import key_capture
from engine.errors import BakeError, EmphasisError, MotionFileError, quoted
from engine.formats.bvh_layout import _CHANNEL_NAMES, BvhLayout, BvhNode
from engine.formats.bvh_numbers import fast_frame_values
from engine.formats.files import MAX_BVH_BYTES, escaped, read_input_bytes, write_atomic
from engine.model.motion import ChannelKey, Motion
from engine.model.skeleton import AXES, Segment, Skeleton, SkeletonObject
from engine.types import FloatArray

if TYPE_CHECKING:  # the emphasis is imported where a bake needs it (reading a file does not)
    from engine.method.emphasis import EmphasisResult

#: Canonical spelling, used by the writer for skeletons that did not come from a BVH file.
CANONICAL_CHANNELS = {
    ("position", a): f"{a.upper()}position" for a in AXES
} | {("rotation", a): f"{a.upper()}rotation" for a in AXES}
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_WHOLE = re.compile(r"[0-9]+")
_FRAMES = re.compile(r"frames\s*:\s*(\S*)\s*$", re.IGNORECASE)
_FRAME_TIME = re.compile(r"frame\s+time\s*:\s*(\S*)\s*$", re.IGNORECASE)
#: Segment width as a fraction of its length, and the floor as a fraction of the
#: skeleton's rest-pose extent, so a BVH skeleton (which has no boxes) draws sensibly.
SEGMENT_WIDTH_FRACTION = 0.25
MIN_WIDTH_FRACTION = 0.015
#: Numbers beyond this magnitude are rejected: no capture has them, and they would
#: overflow the arithmetic downstream.
MAX_MAGNITUDE = 1e9
#: Accepted Frame Time range, seconds.
FRAME_TIME_RANGE = (1e-6, 1e6)


class _Error(Exception):
    def __init__(self, line: int, problem: str) -> None:
        super().__init__(problem)
        self.line = line
        self.problem = problem


def _float(token: str, line: int, what: str) -> float:
    if not _NUMBER.fullmatch(token):
        raise _Error(line, f"{what}: expected a number, found {quoted(token)}")
    value = float(token)
    if not abs(value) <= MAX_MAGNITUDE:
        raise _Error(line, f"{what}: {quoted(token)} is too large (the limit is {MAX_MAGNITUDE:g})")
    return value


def _whole(token: str, line: int, what: str) -> int:
    """A whole number already matched by ``_WHOLE``, refused past MAX_MAGNITUDE before
    converting (Python will not convert more than 4300 digits)."""
    digits = token.lstrip("0")
    if len(digits) > 10 or int(digits or "0") > MAX_MAGNITUDE:
        shown = repr(token) if len(token) <= 20 else f"a {len(token)}-digit number"
        raise _Error(line, f"{what}: {shown} is too large (the limit is {MAX_MAGNITUDE:g})")
    return int(digits or "0")


def _parse_hierarchy(lines: Sequence[str]) -> tuple[list[BvhNode], int]:
    """Nodes and the index of the MOTION line."""
    nodes: list[BvhNode] = []
    stack: list[int] = []  # open nodes
    pending: int | None = None  # a node header waiting for its "{"
    offsets_seen: set[int] = set()
    channels_seen: set[int] = set()
    names: dict[str, int] = {}
    seen_header = False
    for i, raw in enumerate(lines):
        line_no = i + 1
        tokens = raw.split()
        if not tokens:
            continue
        if not seen_header:
            first = tokens[0].lstrip("\ufeff")
            if first.upper() != "HIERARCHY":
                raise _Error(line_no, f"expected HIERARCHY, found {quoted(first)}")
            seen_header = True
            tokens = tokens[1:]
        pos = 0
        while pos < len(tokens):
            word = tokens[pos]
            key = word.upper()
            if pending is not None and word != "{":
                raise _Error(line_no, f"expected '{{' after {_describe(nodes[pending])}, "
                             f"found {quoted(word)}")
            if key in ("ROOT", "JOINT", "END"):
                if key == "ROOT" and stack:
                    raise _Error(line_no, f"ROOT inside {_describe(nodes[stack[-1]])}")
                if key != "ROOT" and not stack:
                    what = "JOINT" if key == "JOINT" else "End Site"
                    raise _Error(line_no, f"{what} outside any ROOT")
                if stack and nodes[stack[-1]].kind == "End":
                    raise _Error(line_no, "an End Site cannot have children")
                rest = tokens[pos + 1:]
                if key == "END":
                    if not rest or rest[0].upper() != "SITE":
                        raise _Error(line_no, "expected 'End Site'")
                    rest = rest[1:]
                # The name runs to the end of the line or to a "{" token, after which
                # parsing goes on (some writers put the brace, even a whole End Site, on one line).
                brace = rest.index("{") if "{" in rest else len(rest)
                name_tokens = rest[:brace]
                if "}" in name_tokens:
                    raise _Error(line_no, f"unexpected '}}' after {key}")
                if brace == len(rest) and name_tokens and key != "END":
                    name = raw.strip()[len(word):].strip()  # as written, inner spaces included
                else:
                    name = " ".join(name_tokens)
                if key == "END":
                    nodes.append(BvhNode("End", name or None, stack[-1], (0.0, 0.0, 0.0), (), line_no))
                else:
                    if not name:
                        raise _Error(line_no, f"{key} needs a name")
                    if name in names:
                        raise _Error(line_no, f"duplicate joint name {quoted(name)} "
                                     f"(also line {names[name]})")
                    names[name] = line_no
                    nodes.append(BvhNode("ROOT" if key == "ROOT" else "JOINT", name,
                                         stack[-1] if stack else -1, (0.0, 0.0, 0.0), (), line_no))
                pending = len(nodes) - 1
                pos = pos + 1 + (1 if key == "END" else 0) + brace
            elif word == "{":
                if pending is None:
                    raise _Error(line_no, "'{' without a ROOT, JOINT or End Site before it")
                stack.append(pending)
                pending = None
                pos += 1
            elif word == "}":
                if not stack:
                    raise _Error(line_no, "'}' without a matching '{'")
                closing = stack.pop()
                if closing not in offsets_seen:
                    raise _Error(line_no, f"{_describe(nodes[closing])} has no OFFSET")
                pos += 1
            elif key == "OFFSET":
                if not stack:
                    raise _Error(line_no, "OFFSET outside any ROOT, JOINT or End Site")
                owner = stack[-1]
                if owner in offsets_seen:
                    raise _Error(line_no, f"a second OFFSET for {_describe(nodes[owner])}")
                args = tokens[pos + 1:pos + 4]
                if len(args) != 3 or any(a in ("{", "}") for a in args):
                    found = len([a for a in args if a not in ("{", "}")])
                    raise _Error(line_no, f"OFFSET needs 3 numbers, found {found}")
                x, y, z = (_float(a, line_no, "OFFSET") for a in args)
                nodes[owner] = dataclasses.replace(nodes[owner], offset=(x, y, z))
                offsets_seen.add(owner)
                pos += 4
            elif key == "CHANNELS":
                if not stack:
                    raise _Error(line_no, "CHANNELS outside any ROOT or JOINT")
                owner = stack[-1]
                if nodes[owner].kind == "End":
                    raise _Error(line_no, "an End Site has no CHANNELS")
                if owner in channels_seen:
                    raise _Error(line_no, f"a second CHANNELS line for {_describe(nodes[owner])}")
                if pos + 1 >= len(tokens) or not _WHOLE.fullmatch(tokens[pos + 1]):
                    got = tokens[pos + 1] if pos + 1 < len(tokens) else "nothing"
                    raise _Error(line_no, f"CHANNELS needs a channel count, found {quoted(got)}")
                count = _whole(tokens[pos + 1], line_no, "CHANNELS count")
                listed = tokens[pos + 2:]
                if len(listed) != count:
                    raise _Error(line_no, f"CHANNELS {count} lists {len(listed)} channel names")
                used: set[str] = set()
                for c in listed:
                    low = c.lower()
                    if low not in _CHANNEL_NAMES:
                        raise _Error(line_no, f"unknown channel {quoted(c)}; known: "
                                     "Xposition Yposition Zposition Xrotation Yrotation Zrotation")
                    if low in used:
                        raise _Error(line_no, f"channel {quoted(c)} listed twice")
                    used.add(low)
                nodes[owner] = dataclasses.replace(nodes[owner], channels=tuple(listed))
                channels_seen.add(owner)
                pos = len(tokens)
            elif key == "MOTION":
                if pos != 0 or len(tokens) != 1:
                    raise _Error(line_no, "MOTION must stand alone on its line")
                if stack or pending is not None:
                    node = nodes[stack[-1] if stack else pending]  # type: ignore[index]
                    raise _Error(line_no, f"MOTION before {_describe(node)} was closed with '}}'")
                if not nodes:
                    raise _Error(line_no, "the HIERARCHY has no ROOT")
                return nodes, i
            else:
                expected = "ROOT, JOINT, End Site, OFFSET, CHANNELS, '{', '}' or MOTION"
                raise _Error(line_no, f"unexpected {quoted(word)}; expected {expected}")
    last = len(lines)
    if not seen_header:
        raise _Error(1, "empty file: expected HIERARCHY")
    raise _Error(last, "the file ends before MOTION")


def _describe(node: BvhNode) -> str:
    if node.kind == "End":
        return f"the End Site on line {node.line}"
    return f"{node.kind} {quoted(node.name)}"


def _next_content(lines: Sequence[str], start: int) -> int:
    i = start
    while i < len(lines) and not lines[i].strip():
        i += 1
    return i


def _parse_motion_header(lines: Sequence[str], motion_line: int) -> tuple[int, float, str, int]:
    """Frames, frame time (seconds and text) and the index of the first data line."""
    i = _next_content(lines, motion_line + 1)
    if i >= len(lines):
        raise _Error(len(lines), "the file ends after MOTION: expected 'Frames: N'")
    m = _FRAMES.match(lines[i].strip())
    if not m:
        raise _Error(i + 1, f"expected 'Frames: N', found {quoted(lines[i].strip())}")
    if not _WHOLE.fullmatch(m.group(1)):
        raise _Error(i + 1, f"Frames: expected a whole number, found {quoted(m.group(1))}")
    frames = _whole(m.group(1), i + 1, "Frames")
    if frames < 1:
        raise _Error(i + 1, "Frames: 0: the file holds no motion")
    i = _next_content(lines, i + 1)
    if i >= len(lines):
        raise _Error(len(lines), "the file ends after Frames: expected 'Frame Time: seconds'")
    m = _FRAME_TIME.match(lines[i].strip())
    if not m:
        raise _Error(i + 1, f"expected 'Frame Time: seconds', found {quoted(lines[i].strip())}")
    text = m.group(1)
    frame_time = _float(text, i + 1, "Frame Time")
    if frame_time <= 0.0:
        raise _Error(i + 1, f"Frame Time must be positive, found {quoted(text)}")
    lo, hi = FRAME_TIME_RANGE
    if not lo <= frame_time <= hi:
        raise _Error(i + 1, f"Frame Time {quoted(text)} is outside {lo:g}..{hi:g} seconds")
    return frames, frame_time, text, i + 1


def _parse_frames(block: str, base: int, frames: int, columns: int, frames_line: int) -> FloatArray:
    """``(frames, columns)`` values from the data lines (fast path: one numpy parse).

    ``block`` is the text after the ``Frame Time`` line, whose first line is line
    ``base + 1`` of the file. The common form of the numbers is read by
    :func:`engine.formats.bvh_numbers.fast_frame_values` (the same bits); any other by
    numpy's ``loadtxt``. Only when that fails or disagrees with the header is the block
    walked line by line, to name the first problem exactly.
    """
    fast = fast_frame_values(block, frames, columns, MAX_MAGNITUDE)
    if fast is not None:
        return fast
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            parsed = np.loadtxt(io.StringIO(block), dtype=np.float64, comments=None, ndmin=2)
        if parsed.shape == (frames, columns) and (np.abs(parsed) <= MAX_MAGNITUDE).all():
            return parsed
    except (ValueError, UserWarning):
        pass
    return _parse_frames_slowly(block.split("\n"), base, frames, columns, frames_line)


def _parse_frames_slowly(lines: Sequence[str], base: int, frames: int, columns: int,
                         frames_line: int) -> FloatArray:
    # Never more rows than lines: a huge "Frames:" must not allocate before it fails.
    out = np.empty((min(frames, len(lines)), columns))
    frame = 0
    for i, line in enumerate(lines):
        tokens = line.split()
        if not tokens:
            continue
        line_no = base + i + 1
        if frame >= frames:
            raise _Error(line_no, f"more frame lines than 'Frames: {frames}' (line {frames_line}) says")
        if len(tokens) != columns:
            raise _Error(line_no, f"expected {columns} number{'s' if columns != 1 else ''} in frame "
                         f"{frame + 1}, found {len(tokens)}")
        for j, tok in enumerate(tokens):
            if not _NUMBER.fullmatch(tok):
                raise _Error(line_no, f"frame {frame + 1}, value {j + 1}: expected a number, "
                             f"found {quoted(tok)}")
            v = float(tok)
            if not abs(v) <= MAX_MAGNITUDE:
                raise _Error(line_no, f"frame {frame + 1}, value {j + 1}: {quoted(tok)} is too large "
                             f"(the limit is {MAX_MAGNITUDE:g})")
            out[frame, j] = v
        frame += 1
    if frame < frames:
        last = base + len(lines) - (1 if lines and not lines[-1] else 0)
        raise _Error(max(last, 1), f"'Frames: {frames}' (line {frames_line}) but the file has only "
                     f"{frame} frame line{'s' if frame != 1 else ''}")
    return out


_MOTION_LINE = re.compile(r"^[ \t\f\v]*MOTION[ \t\f\v]*$", re.MULTILINE | re.IGNORECASE)


def parse_bvh(text: str, path: str = "<text>") -> BvhLayout:
    """Parse BVH text into its layout and channel values.

    Parameters
    ----------
    text
        The whole file.
    path
        Names the source in error messages.

    Raises
    ------
    MotionFileError
        ``path: line N: problem`` for anything the grammar does not allow.
    """
    if "\r" in text:
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    # Only the hierarchy and the MOTION header are split into lines; the data block
    # goes to numpy whole.
    found = _MOTION_LINE.search(text)
    head_end = text.find("\n", found.end()) if found else -1
    for _ in range(2):  # the Frames and Frame Time lines (blank lines in between are rare)
        if head_end < 0:
            break
        nxt = text.find("\n", head_end + 1)
        while nxt >= 0 and not text[head_end + 1:nxt].strip():
            head_end, nxt = nxt, text.find("\n", nxt + 1)
        head_end = nxt
    if head_end < 0:
        head_end = len(text)
    lines = text[:head_end].split("\n")
    try:
        nodes, motion_line = _parse_hierarchy(lines)
        frames, frame_time, frame_time_text, first = _parse_motion_header(lines, motion_line)
        columns = sum(len(n.channels) for n in nodes)
        if columns == 0:
            raise _Error(motion_line + 1, "the HIERARCHY has no CHANNELS: nothing moves")
        frames_line = _next_content(lines, motion_line + 1) + 1
        if first < len(lines):  # the header scan stopped early (odd layout): data starts mid-head
            block = "\n".join(lines[first:]) + text[head_end:]
        else:
            block = text[head_end + 1:] if head_end < len(text) else ""
        values = _parse_frames(block, first, frames, columns, frames_line)
    except _Error as exc:
        raise MotionFileError(path, f"line {exc.line}", exc.problem) from None
    values.setflags(write=False)
    return BvhLayout(tuple(nodes), frame_time, frame_time_text, values)


def read_bvh(path: str | os.PathLike[str]) -> BvhLayout:
    """Read and parse the BVH file at ``path`` (see :func:`parse_bvh`).

    The file must be a regular file of at most :data:`engine.formats.files.MAX_BVH_BYTES`
    bytes (refused before reading otherwise). It is decoded as UTF-8 when it is valid
    UTF-8, else as Latin-1 (older exporters write joint names in a legacy 8-bit code
    page; every byte is then one character), as ``docs/bvh.md`` says. Universal newlines.
    """
    p = escaped(str(path))
    data = read_input_bytes(path, MAX_BVH_BYTES)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        text = data.decode("latin-1")
    text = text.replace("\r\n", "\n").replace("\r", "\n")
    return parse_bvh(text, p)


def frame_rate(frame_time: float, frame_time_text: str | None = None) -> float:
    """Frames per second for a BVH ``Frame Time``.

    ``1 / frame_time`` is snapped to the nearest integer when that integer's frame
    time rounds to the written one (the written digits cannot tell them apart,
    e.g. ``.0083333`` -> 120, ``0.033333`` -> 30), and otherwise rounded to 1e-3
    (``0.0333667`` -> 29.97), or below 1 fps to 4 significant digits (a Frame Time
    of 1e6 s is 1e-6 fps, not 0). Without the text the written precision is taken
    as 1e-7 seconds.
    """
    fps = 1.0 / frame_time
    exponent = -7
    if frame_time_text is not None:
        try:
            exp = Decimal(frame_time_text).as_tuple().exponent
            if isinstance(exp, int):
                exponent = exp
        except InvalidOperation:
            pass
    # Half a unit in the last written digit of the frame time, as a rate uncertainty.
    uncertainty = fps * fps * 0.5 * 10.0 ** exponent
    nearest = round(fps)
    if nearest > 0 and abs(fps - nearest) <= max(uncertainty, 1e-9 * fps):
        return float(nearest)
    if fps < 1.0:
        return float(f"{fps:.4g}")
    return round(fps, 3)


def _segments(nodes: Sequence[BvhNode]) -> dict[int, Segment]:
    """A box per joint from its first child (joint or End Site) with a non-zero offset."""
    children: dict[int, list[int]] = {}
    for i, n in enumerate(nodes):
        children.setdefault(n.parent, []).append(i)
    rest = _rest_positions(nodes)
    extent = float(np.ptp(rest, axis=0).max()) if rest.size else 0.0
    min_width = max(extent * MIN_WIDTH_FRACTION, 1e-6)
    out: dict[int, Segment] = {}
    for i, n in enumerate(nodes):
        if n.kind == "End":
            continue
        length, axis = 0.0, (0.0, 1.0, 0.0)
        for c in children.get(i, []):
            off = np.asarray(nodes[c].offset)
            norm = float(np.linalg.norm(off))
            if norm > 1e-9:
                length = norm
                axis = (float(off[0] / norm), float(off[1] / norm), float(off[2] / norm))
                break
        width = max(SEGMENT_WIDTH_FRACTION * length, min_width)
        out[i] = Segment(length, width, width, axis)
    return out


def _rest_positions(nodes: Sequence[BvhNode]) -> FloatArray:
    pos = np.zeros((len(nodes), 3))
    for i, n in enumerate(nodes):
        pos[i] = np.asarray(n.offset) + (pos[n.parent] if n.parent >= 0 else 0.0)
    return pos


def rotation_order(channels: Sequence[str]) -> str:
    """The engine rotation order for a joint's channels: listed rotation axes, then the rest.

    ``("Xposition", ..., "Zrotation", "Xrotation", "Yrotation")`` gives ``"ZXY"``; axes
    a joint does not list are always zero, so where they go does not matter.
    """
    listed = [_CHANNEL_NAMES[c.lower()][1].upper() for c in channels
              if _CHANNEL_NAMES[c.lower()][0] == "rotation"]
    return "".join(listed + [a for a in "XYZ" if a not in listed])


def bvh_skeleton(layout: BvhLayout) -> Skeleton:
    """The engine skeleton of a BVH hierarchy: one object per ROOT or JOINT.

    Offsets are kept, rotation orders come from the channel order, and each
    object's segment is sized from its first child's (or End Site's) offset, so
    the viewport can draw the skeleton as boxes.
    """
    nodes = layout.nodes
    segments = _segments(nodes)
    objects = []
    for i, n in enumerate(nodes):
        if n.kind == "End":
            continue
        parent = nodes[n.parent].name if n.parent >= 0 else None
        objects.append(SkeletonObject(str(n.name), parent, n.offset, segments[i],
                                      rotation_order(n.channels)))
    return Skeleton.build(objects)


def dense_channels(layout: BvhLayout) -> tuple[dict[ChannelKey, FloatArray], dict[ChannelKey, FloatArray]]:
    """Per-frame rotations (degrees, unwrapped) and translations (value - offset) by channel."""
    offsets = {str(n.name): n.offset for n in layout.joints}
    rot_keys: list[ChannelKey] = []
    rot_cols: list[int] = []
    translations: dict[ChannelKey, FloatArray] = {}
    for col, (name, kind, axis) in enumerate(layout.columns()):
        if kind == "rotation":
            rot_keys.append((name, axis))
            rot_cols.append(col)
        else:
            series = layout.values[:, col] - offsets[name][AXES.index(axis)]
            translations[(name, axis)] = series
    unwrapped = unwrap_degrees(layout.values[:, rot_cols].T) if rot_cols else np.zeros((0, 0))
    rotations = {k: unwrapped[i] for i, k in enumerate(rot_keys)}
    return rotations, translations


def motion_from_bvh(layout: BvhLayout, keys: str | KeySpec = DEFAULT_CAPTURE_KEYS,
                    name: str | None = None, loop: bool | None = None) -> Motion:
    """A :class:`Motion` from a parsed BVH file, keyed per ``keys``.

    The rotations are cleaned (continuous Euler triples of the same rotations), a
    leading calibration pose is kept out of the keys, the keys are extracted and the
    feet's contacts found (:func:`engine.capture.keying.key_capture`). The motion keeps
    the cleaned dense data as its :class:`~engine.model.motion.Capture` (so emphasis is
    an offset layer on it) and the layout in ``source["bvh"]`` (so :func:`save_bvh`
    reproduces the file's hierarchy, channel layout and frame time).

    Parameters
    ----------
    layout
        From :func:`parse_bvh` or :func:`read_bvh`.
    keys
        ``"poses"`` (the default), ``"poses:D"``, ``"auto"``, ``"all"`` or ``"every:N"``
        (see :mod:`engine.capture.key_extraction`).
    name
        Stored as the motion's name (``source["name"]``).
    loop
        Whether the clip loops (``Motion.loop``); None: found from the capture
        (:func:`engine.capture.keying.capture_loops`).

    Raises
    ------
    EmphasisError
        For an unknown keys mode.
    """
    spec = keys if isinstance(keys, KeySpec) else parse_keys_mode(keys)
    skeleton = bvh_skeleton(layout)
    fps = frame_rate(layout.frame_time, layout.frame_time_text)
    f = layout.values.shape[0]
    frames = np.arange(f, dtype=np.float64)
    rot_dense, trans_dense = dense_channels(layout)
    skeleton, rot_dense = _away_from_lock(skeleton, rot_dense)
    keyed = key_capture(skeleton, frames, rot_dense, trans_dense, fps, spec, loop)
    source: dict[str, object] = {"format": "bvh", "bvh": layout}
    if name:
        source["name"] = name
    return Motion(skeleton, keyed.rotations, fps, translations=keyed.translations, capture=keyed.capture,
                  source=source, loop=keyed.loop)


def _away_from_lock(skeleton: Skeleton, rotations: dict[ChannelKey, FloatArray]
                    ) -> tuple[Skeleton, dict[ChannelKey, FloatArray]]:
    """The skeleton and rotations with each joint that nears gimbal lock in its file's
    order re-expressed in the order the capture stays farthest from lock
    (:func:`engine.capture.euler.orders_farthest_from_lock`).

    Near lock a small rotation swings a joint's first and last angles far in opposite
    directions (a Y-up ``ZYX`` root whenever the performer faces sideways): curves
    that show motion that is not there, and that the per-channel emphasis would
    treat as motion. The same rotations in another order are small, smooth curves.
    The writer puts every joint back in its file's channel order (:func:`channel_values`).
    """
    full = [o.name for o in skeleton.objects if all((o.name, a) in rotations for a in AXES)]
    if not full or next(iter(rotations.values())).size == 0:
        return skeleton, rotations
    angles = np.stack([np.stack([rotations[(name, a)] for a in AXES], axis=-1) for name in full], axis=1)
    old = [skeleton.object(name).rotation_order for name in full]
    new = orders_farthest_from_lock(angles, old)
    if tuple(old) == tuple(new):
        return skeleton, rotations
    out = dict(rotations)
    orders = dict(zip(full, new, strict=True))
    for j, name in enumerate(full):
        if new[j] != old[j]:
            triples = euler_from_matrices(matrices_from_euler(angles[:, j], old[j]), new[j])
            for k, axis in enumerate(AXES):
                out[(name, axis)] = np.ascontiguousarray(triples[:, k])
    objects = [replace(o, rotation_order=orders.get(o.name, o.rotation_order)) for o in skeleton.objects]
    return Skeleton.build(objects), out


def load_bvh(path: str | os.PathLike[str], keys: str | KeySpec = DEFAULT_CAPTURE_KEYS,
             loop: bool | None = None) -> Motion:
    """Read a BVH file as a :class:`Motion` (see :func:`motion_from_bvh`).

    Parameters
    ----------
    path
        The ``.bvh`` file.
    keys
        Key extraction mode: ``"poses"`` (the default), ``"poses:D"``, ``"auto"``,
        ``"all"``, ``"every:N"`` or a parsed :class:`~engine.capture.key_extraction.KeySpec`.

    Returns
    -------
    Motion
        The extracted keys, with the dense data as its ``capture`` and the source
        layout in ``source["bvh"]``.

    Raises
    ------
    MotionFileError
        For any problem in the file or an unknown keys mode, naming the file.
    """
    layout = read_bvh(path)
    try:
        return motion_from_bvh(layout, keys, Path(path).stem, loop)
    except MotionFileError:
        raise
    except EmphasisError as exc:
        raise MotionFileError(str(path), "", str(exc)) from None


# ---------------------------------------------------------------------------
# Writing


def default_layout(motion: Motion) -> BvhLayout:
    """A BVH layout for a motion that did not come from a BVH file (or whose skeleton changed).

    Every object gets its three rotation channels in its rotation order; objects
    with translation channels also get three position channels first; leaves get
    an End Site at their segment's far end. The frame time is ``1 / fps``.
    """
    sk = motion.skeleton
    moved = {o for o, _ in motion.translations}
    if motion.capture is not None:
        moved |= {o for o, _ in motion.capture.translations}
    nodes: list[BvhNode] = []
    index: dict[str, int] = {}

    children: list[list[int]] = [[] for _ in sk.objects]
    for j, p in enumerate(sk.parent_index):
        if p >= 0:
            children[p].append(j)
    # Depth first, children in skeleton order, with an explicit stack: a chain thousands
    # of objects deep is written like any other (no recursion, linear in the objects).
    stack = [(i, -1) for i in reversed(range(len(sk.objects))) if sk.parent_index[i] < 0]
    while stack:
        i, parent = stack.pop()
        o = sk.objects[i]
        chans = [CANONICAL_CHANNELS[("position", a)] for a in AXES] if o.name in moved else []
        chans += [CANONICAL_CHANNELS[("rotation", a.lower())] for a in o.rotation_order]
        index[o.name] = len(nodes)
        nodes.append(BvhNode("ROOT" if parent < 0 else "JOINT", o.name, parent, o.offset, tuple(chans)))
        if not children[i]:
            end = o.segment.far_end()
            nodes.append(BvhNode("End", None, index[o.name], (float(end[0]), float(end[1]), float(end[2]))))
        stack.extend((j, index[o.name]) for j in reversed(children[i]))
    frame_time = 1.0 / motion.fps
    return BvhLayout(tuple(nodes), frame_time, f"{frame_time:.8g}", np.zeros((0, 0)))


def layout_for(motion: Motion) -> BvhLayout:
    """The source BVH layout when it still fits the motion's skeleton, else :func:`default_layout`."""
    layout = motion.source.get("bvh")
    if isinstance(layout, BvhLayout):
        names = [str(n.name) for n in layout.joints]
        if sorted(names) == sorted(motion.skeleton.names) and all(
            motion.skeleton.object(n.name or "").offset == n.offset for n in layout.joints
        ):
            return layout
    return default_layout(motion)


def channel_values(layout: BvhLayout, skeleton: Skeleton, angles: FloatArray,
                   translation: FloatArray, reference: FloatArray | None = None) -> FloatArray:
    """``(F, C)`` MOTION-block values from engine angles and translations.

    Parameters
    ----------
    layout
        Whose channels to fill; its joints must be the skeleton's objects.
    skeleton
        Gives the object order of ``angles`` and ``translation``.
    angles, translation
        ``(F, N, 3)`` degrees and translations (added to offsets) in skeleton order.
    reference
        ``(F, C)`` values to stay near: each joint's rotation is written as the triple
        of the same rotation nearest the reference's (any family, any turn), so an
        unchanged motion is written back with the source's own numbers. ``None``
        writes the angles as they are, except that a joint whose engine rotation
        order differs from its channel order (re-expressed away from gimbal lock on
        reading) is converted, continuously from frame to frame.
    """
    cols = layout.columns()
    f = angles.shape[0]
    out = np.empty((f, len(cols)))
    offsets = {str(n.name): n.offset for n in layout.joints}
    rot_cols = []
    for c, (name, kind, axis) in enumerate(cols):
        i, j = skeleton.index(name), AXES.index(axis)
        if kind == "rotation":
            out[:, c] = angles[:, i, j]
            rot_cols.append(c)
        else:
            out[:, c] = translation[:, i, j] + offsets[name][j]
    if rot_cols:
        usable = reference is not None and reference.shape == out.shape
        _nearest_reference(layout, skeleton, out, reference if usable else None)
    return out


def _nearest_reference(layout: BvhLayout, skeleton: Skeleton, out: FloatArray,
                       reference: FloatArray | None) -> None:
    """Write each rotation in ``out`` in its joint's file order, as the triple of the same
    rotation nearest ``reference``'s (or, without one, continuous from frame to frame).

    The engine works on continuous triples (:mod:`engine.capture.euler`), which may be
    the other family of the file's own (``(a + 180, 180 - b, c + 180)``) or another
    rotation order altogether (a joint near gimbal lock, :func:`_away_from_lock`); a joint
    with all three rotation channels is written in the file's channel order, in
    whichever family and turn lies nearest the source's numbers, so an unchanged motion
    is written back with the source's own numbers. A joint with fewer rotation channels
    can only move by whole turns.
    """
    column = {(name, kind, axis): c for c, (name, kind, axis) in enumerate(layout.columns())}
    for node in layout.joints:
        cols = [column.get((str(node.name), "rotation", axis)) for axis in AXES]
        present = [c for c in cols if c is not None]
        if not present or (reference is None and len(present) < 3):
            continue
        idx = np.array(present, dtype=np.intp)
        if len(present) < 3:
            assert reference is not None
            out[:, idx] -= 360.0 * np.round((out[:, idx] - reference[:, idx]) / 360.0)
            continue
        engine_order = skeleton.object(str(node.name)).rotation_order
        file_order = rotation_order(node.channels)
        if reference is None and engine_order == file_order:
            continue
        matrices = matrices_from_euler(out[:, idx], engine_order)
        if reference is not None:
            out[:, idx] = euler_from_matrices(matrices, file_order, reference[:, idx])
        else:
            out[:, idx] = continuous_euler(euler_from_matrices(matrices, file_order), file_order)


def name_problem(name: str) -> str | None:
    """Why ``name`` cannot be written as a BVH joint or End Site name, or None if it can.

    The reader (:func:`parse_bvh`) takes a name as the rest of its line, inner
    spaces, colons and ``#`` included, so a name must stay on one line, hold no
    brace (``{`` and ``}`` open and close nodes, even in the middle of a line),
    and neither start nor end with whitespace (it is stripped). Tabs and other
    control characters, and the Unicode line and paragraph separators, are refused
    too: other tools split lines or names on them. Anything else goes (inner
    spaces, colons, ``#``, any other Unicode).
    """
    if not name:
        return "it is empty"
    for ch in name:
        if ch in "{}":
            return f"it contains {ch!r}"
        if unicodedata.category(ch) in ("Cc", "Zl", "Zp"):
            what = {"\n": "a line break", "\r": "a line break", "\t": "a tab"}.get(ch)
            return f"it contains {what or f'the character U+{ord(ch):04X}'}"
    if name != name.strip():
        return "it starts or ends with a space"
    return None


def check_bvh_names(layout: BvhLayout) -> None:
    """Refuse a layout with a name the BVH reader would not read back (:func:`name_problem`).

    Raises
    ------
    EmphasisError
        Naming the first such object (or End Site) and the problem.
    """
    for n in layout.nodes:
        if n.name is None and n.kind == "End":
            continue
        problem = name_problem(str(n.name or ""))
        if problem is not None:
            what = "End Site" if n.kind == "End" else "object"
            raise EmphasisError(f"cannot write {what} {n.name!r} to BVH: {problem} "
                                "(a BVH name is one line without tabs, '{' or '}', "
                                "and no space at either end)")


def bvh_text(layout: BvhLayout, values: FloatArray, frame_time_text: str | None = None) -> str:
    """The BVH file for ``layout`` with MOTION ``values`` ``(F, C)``.

    Tabs indent the hierarchy; numbers are written with 6 decimals (1e-6 precision).

    Raises
    ------
    EmphasisError
        For a name the reader would not read back (:func:`check_bvh_names`).
    ValueError
        When ``values`` do not have the layout's channel count, or are not finite.
    """
    f, c = values.shape
    if c != layout.channel_count:
        raise ValueError(f"layout has {layout.channel_count} channels, values have {c}")
    check_bvh_names(layout)
    out = ["HIERARCHY"]
    depth_of: dict[int, int] = {}
    open_stack: list[int] = []
    for i, n in enumerate(layout.nodes):
        while open_stack and open_stack[-1] != n.parent:
            closing = open_stack.pop()
            out.append("\t" * depth_of[closing] + "}")
        depth = depth_of[n.parent] + 1 if n.parent >= 0 else 0
        depth_of[i] = depth
        pad = "\t" * depth
        if n.kind == "End":
            out.append(pad + ("End Site" if n.name is None else f"End Site {n.name}"))
        else:
            out.append(f"{pad}{n.kind} {n.name}")
        out.append(pad + "{")
        out.append(pad + "\tOFFSET " + " ".join(_fmt(v) for v in n.offset))
        if n.kind != "End":
            out.append(pad + f"\tCHANNELS {len(n.channels)}" + "".join(" " + ch for ch in n.channels))
        open_stack.append(i)
    while open_stack:
        closing = open_stack.pop()
        out.append("\t" * depth_of[closing] + "}")
    out += ["MOTION", f"Frames: {f}",
            f"Frame Time: {frame_time_text if frame_time_text is not None else layout.frame_time_text}"]
    header = "\n".join(out) + "\n"
    if not np.isfinite(values).all():
        raise ValueError("BVH values must be finite")
    too_large = np.argwhere(np.abs(values) > MAX_MAGNITUDE)
    if too_large.size:
        frame, column = (int(v) for v in too_large[0])
        joint, kind, axis = layout.columns()[column]
        raise BakeError(f"frame {frame}, {escaped(joint)} {axis} {kind}: {values[frame, column]:g} is beyond "
                        f"{MAX_MAGNITUDE:g}, the largest value a BVH reader accepts; nothing was written "
                        "(lower the rates, or move the motion nearer the origin)")
    row = " ".join(["%.6f"] * c) + "\n"
    clean = values + 0.0  # no "-0.000000" for negative zeros
    body: str = (row * f) % tuple(clean.ravel().tolist())
    return header + body


def _fmt(v: float) -> str:
    return f"{v + 0.0:.6f}"


def _frame_time_for(layout: BvhLayout, motion: Motion, frames: FloatArray) -> str:
    step = float(frames[1] - frames[0]) if frames.size > 1 else 1.0
    if frames.size > 1 and not np.allclose(np.diff(frames), step, rtol=0, atol=1e-9):
        raise EmphasisError("BVH frames must be evenly spaced")
    if step == 1.0 and "bvh" in motion.source and motion.source["bvh"] is layout:
        return layout.frame_time_text
    return f"{step / motion.fps:.8g}"


def write_bvh_file(path: str | os.PathLike[str], text: str) -> None:
    """Write BVH ``text`` to ``path`` (plain write; callers wanting atomicity use write_atomic)."""
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write(text)


def baked_bvh_text(result: EmphasisResult, frames: npt.ArrayLike, emphasised: bool = True) -> str:
    """The motion of ``result`` sampled at ``frames`` as BVH text.

    ``emphasised=True`` writes the emphasised motion (for a capture, the offset
    layer ``capture + E - I``), ``False`` the unemphasised one. Shape emphasis
    (sizes) cannot be expressed in BVH and is left out. The hierarchy, channel
    layout and frame time are the source file's when the motion came from one.

    Parameters
    ----------
    result
        From :func:`engine.method.emphasis.emphasize` (not modified).
    frames
        Evenly spaced frame times to sample (``EmphasisError`` otherwise).
    emphasised
        Write the emphasised (True) or the unemphasised (False) motion.

    Returns
    -------
    str
        The whole BVH file.

    Raises
    ------
    BakeError
        For no frames: a BVH file holds at least one (its reader refuses ``Frames: 0``).
    EmphasisError
        For frames that are not evenly spaced, or an object name BVH cannot hold
        (:func:`check_bvh_names`).
    """
    motion = result.motion
    q = np.asarray(frames, dtype=np.float64).reshape(-1)
    if q.size == 0:
        raise BakeError("no frames to write: a BVH file holds at least one")
    layout = layout_for(motion)
    check_bvh_names(layout)  # before sampling
    from engine.method.emphasis import sample

    s = sample(result, q)
    reference = None
    if layout.values.size and motion.capture is not None and np.array_equal(q, motion.capture.frames):
        reference = layout.values
    angles = s.emphasised if emphasised else s.original
    values = channel_values(layout, motion.skeleton, angles, s.translation, reference)
    return bvh_text(layout, values, _frame_time_for(layout, motion, q))


def write_baked_bvh(motion: Motion, result: EmphasisResult, frames: FloatArray, path: Path) -> None:
    """Bake writer (``app.cli.bake.BAKE_WRITERS[".bvh"]``): the emphasised motion as BVH.

    ``motion`` must be ``result.motion``; ``path`` is written directly (the bake
    command makes it atomic).
    """
    del motion  # result.motion is the same motion
    write_bvh_file(path, baked_bvh_text(result, frames))


def save_bvh(motion: Motion, path: str | os.PathLike[str], emphasised: bool = False,
             result: EmphasisResult | None = None) -> None:
    """Write ``motion`` as BVH atomically, every frame of its capture (or whole frame of its keys).

    ``emphasised=False`` writes the motion itself, so a BVH file read and saved
    unchanged keeps its values (within 1e-6); ``True`` writes the emphasised one.
    ``result`` may pass an already computed :func:`engine.method.emphasis.emphasize` result.

    Parameters
    ----------
    motion
        The motion to write (not modified).
    path
        The ``.bvh`` file (written through :func:`engine.formats.motion_json.write_atomic`).
    emphasised
        Write the emphasised motion instead of the motion itself.
    result
        ``emphasize(motion)`` if already computed; the caller keeps it in step with ``motion``.

    Raises
    ------
    BakeError
        When the keys' range holds no whole frame, or too many
        (:meth:`engine.model.motion.Motion.baked_frames`).
    """
    frames = motion.capture.frames if motion.capture is not None else motion.baked_frames()
    from engine.method.emphasis import emphasize

    res = result if result is not None else emphasize(motion)
    text = baked_bvh_text(res, frames, emphasised)
    write_atomic(path, lambda tmp: write_bvh_file(tmp, text))
