"""The numbers of a BVH MOTION block parsed in numpy, without a float conversion per number.

:func:`fast_frame_values` reads the common form of a BVH data block (decimal numbers such
as ``-12.3456``, ``0``, ``+.5`` or ``7.``, separated by spaces or tabs, one frame per line)
with array arithmetic over its bytes, a fixed number of passes whatever the length of
the take. Each number is its digits as an integer ``M`` (at most :data:`MAX_DIGITS`
digits, so exact in a float64) divided by ``10**k`` (``k`` its decimals, exact too): one
correctly rounded IEEE division of two exact values, which is the correctly rounded value
of the decimal, the float64 that Python's ``float`` and numpy's ``loadtxt`` give (Clinger's
fast path). The result is bit for bit the reader's own.

Anything else (an exponent, a NaN, more digits, another separator, a line with another
count of numbers, a number beyond the reader's magnitude limit, a wrong frame count) makes
it return None, and the caller parses the block its general way, which also names any
problem (:mod:`engine.formats.bvh`). It never raises for a bad block.
"""

from __future__ import annotations

import warnings

import numpy as np

from engine.types import FloatArray, IntArray

#: The most digits a number may have here: below 2**53, so its integer is exact in a float64.
MAX_DIGITS = 15
#: Bytes of text parsed per step (whole lines): keeps the temporaries small and in cache.
CHUNK_BYTES = 1 << 18

_BAD, _DIGIT, _DOT, _MINUS, _PLUS, _BLANK, _NEWLINE = range(7)
#: Each byte's kind, as a bytes.translate table (one C pass over the text).
_OTHER_KINDS = {".": _DOT, "-": _MINUS, "+": _PLUS, " ": _BLANK, "\t": _BLANK, "\n": _NEWLINE}
_KIND = bytes(_DIGIT if 48 <= c <= 57 else _OTHER_KINDS.get(chr(c), _BAD) for c in range(256))
_SIGNS = (bytes([_MINUS]), bytes([_PLUS]))
#: 10**k, exact in a float64 for every k here.
_POWERS_FLOAT = np.array([float(10**k) for k in range(MAX_DIGITS + 1)])
_POWERS_FLOAT.setflags(write=False)


def fast_frame_values(block: str, frames: int, columns: int, limit: float) -> FloatArray | None:
    """The ``(frames, columns)`` values of a MOTION block's lines, or None.

    Parameters
    ----------
    block
        The text after the ``Frame Time`` line, line ends ``\\n`` (the caller's obligation;
        ``\\r`` and every other byte outside the common form give None).
    frames, columns
        What the header says: the block must hold exactly ``frames`` non-blank lines of
        ``columns`` numbers each (``columns >= 1``), else None.
    limit
        The largest magnitude accepted; a larger number gives None.

    Returns
    -------
    ndarray or None
        A new float64 array, the same bits as the general parse's, or None when the block
        is not in the common form (the caller then parses it the general way).
    """
    if columns < 1 or frames < 1 or not block.isascii():
        return None
    data = block.encode("ascii")
    # Every number takes at least two bytes but the last: a header that promises more
    # numbers than the text can hold is refused before anything is allocated.
    if frames * columns > len(data) // 2 + 1:
        return None
    out = np.empty(frames * columns)
    filled = 0
    start = 0
    while start < len(data):
        end = data.find(b"\n", start + CHUNK_BYTES)
        end = len(data) if end < 0 else end + 1
        values = _chunk_values(data[start:end], columns, limit)
        if values is None or filled + values.size > out.size:
            return None
        out[filled: filled + values.size] = values
        filled += values.size
        start = end
    if filled != out.size:
        return None
    return out.reshape(frames, columns)


def _chunk_values(chunk: bytes, columns: int, limit: float) -> FloatArray | None:
    """The numbers of whole lines ``chunk`` in order, or None (see :func:`fast_frame_values`)."""
    kinds = chunk.translate(_KIND)
    if kinds.find(_BAD) >= 0:  # a byte outside the common form
        return None
    kind = np.frombuffer(kinds, dtype=np.uint8)
    filled = kind < _BLANK
    edge = np.empty(kind.size + 1, dtype=bool)  # a number starts or ends before each position
    edge[0] = filled[0]
    edge[-1] = filled[-1]
    np.not_equal(filled[1:], filled[:-1], out=edge[1:-1])
    bounds = np.flatnonzero(edge)
    starts: IntArray = bounds[0::2]
    ends: IntArray = bounds[1::2]
    count = starts.size
    if count == 0:
        return np.zeros(0)
    # Every non-blank line holds exactly `columns` numbers.
    newlines = np.flatnonzero(kind == _NEWLINE)
    before = np.searchsorted(starts, newlines)
    per_line = np.diff(before, prepend=0)
    last_line = count - (int(before[-1]) if before.size else 0)  # after the last line end
    if (per_line[per_line != 0] != columns).any() or last_line not in (0, columns):
        return None
    first = kind.take(starts)
    minus = first == _MINUS
    signed = minus | (first == _PLUS)
    # A sign only as a number's first character, at most one point per number, 1 to
    # MAX_DIGITS digits: each number is [+-]?(digits[.digits?] | .digits).
    if kinds.count(_SIGNS[0]) + kinds.count(_SIGNS[1]) != np.count_nonzero(signed):
        return None
    dots = np.flatnonzero(kind == _DOT)
    if dots.size == count and (dots > starts).all() and (dots < ends).all():
        owner = np.arange(count)  # the usual block: one point in every number
    else:
        owner = np.searchsorted(starts, dots, side="right") - 1
        if owner.size > 1 and not (np.diff(owner) > 0).all():
            return None
    decimals = np.zeros(count, dtype=np.intp)
    decimals[owner] = ends[owner] - 1 - dots
    digits = ends - starts - signed
    digits[owner] -= 1
    if digits.min() < 1 or digits.max() > MAX_DIGITS:
        return None
    # The digits of each number, its point taken out, as one integer (numpy's integer
    # parse: exact), then one division by the power of ten of its decimals.
    whole = chunk.replace(b".", b"") if dots.size else chunk
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            mantissa = np.fromstring(whole, dtype=np.int64, sep=" ")
    except (ValueError, DeprecationWarning):
        return None
    if mantissa.size != count:
        return None
    out: FloatArray = np.abs(mantissa).astype(np.float64) / _POWERS_FLOAT.take(decimals)
    np.negative(out, out=out, where=minus)
    if not (out <= limit).all() or not (out >= -limit).all():
        return None
    return out
