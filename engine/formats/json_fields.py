"""Checked reading of JSON values shared by the motion and capture file formats: one clear
error (:class:`InvalidFieldError`, with the place in the document) per problem. It imports the
model and :mod:`engine.errors` only, so both :mod:`engine.formats.motion_json` and
:mod:`engine.formats.capture_json` import it (neither imports the other's readers back).
"""

from __future__ import annotations

import math
from itertools import chain
from typing import Any

import numpy as np

from engine.errors import quoted
from engine.model.bezier import HANDLE_COLUMNS, HANDLE_TYPES, handle_rows
from engine.model.curves import BEZIER, KEY_MODES, Channel
from engine.model.settings import MAX_MAGNITUDE

#: The version that adds per-object ``sites``.
SITES_FORMAT_VERSION = 3
#: The version that adds Bézier keys: the ``"bezier"`` interpolation and a key's handles (its
#: last element, an object: ``docs/file-format.md``).
BEZIER_FORMAT_VERSION = 5
_HANDLE_FIELDS = {"left", "right", "left_type", "right_type"}
#: The smallest gap between two keys of a channel, in frames (closer keys would make the
#: curves' slopes, up to 2e9 / gap, overflow to infinity).
MIN_KEY_GAP = 1e-6


class InvalidFieldError(Exception):
    """A problem at ``place`` in a JSON document; the reader turns it into one file error naming the file."""

    def __init__(self, place: str, problem: str) -> None:
        super().__init__(problem)
        self.place = place
        self.problem = problem


#: JSON integers with more digits than this are not converted (Python refuses past
#: 4300 digits, and any of them is far beyond MAX_MAGNITUDE): they parse to a
#: :class:`LongInteger` that every check reports as "a N-digit integer", with its place.
LONGEST_INTEGER_DIGITS = 30


class LongInteger:
    """A JSON integer literal too long to convert; only its digit count is kept."""

    def __init__(self, digits: int) -> None:
        self.digits = digits

    def __repr__(self) -> str:
        return f"a {self.digits}-digit integer"


def parse_json_int(text: str) -> int | LongInteger:
    """``json`` ``parse_int`` hook: the integer of ``text``, or a :class:`LongInteger` past
    ``LONGEST_INTEGER_DIGITS`` digits."""
    digits = len(text) - text.startswith("-")
    return LongInteger(digits) if digits > LONGEST_INTEGER_DIGITS else int(text)


def decimal_digits(value: int) -> int:
    """Decimal digits of ``abs(value)`` (without ``str``, which refuses past 4300 digits)."""
    bits = abs(value).bit_length()
    if bits < 10_000:
        return len(str(abs(value)))
    estimate = int(bits * 0.30102999566398120)  # log10(2): exact or one short
    power: int = 10 ** estimate
    return estimate + 1 if abs(value) >= power else estimate


def json_type_name(value: object) -> str:
    """How an error message names ``value``'s JSON type ("null", "a number", "an array", ...)."""
    if value is None:
        return "null"
    if isinstance(value, LongInteger):
        return "a number"
    for kind, name in ((bool, "a boolean"), (int, "a number"), (float, "a number"),
                       (str, "a string"), (list, "an array"), (dict, "an object")):
        if isinstance(value, kind):
            return name
    return type(value).__name__


class ParsedFields(dict[str, Any]):
    """A parsed JSON object that remembers the first field name it saw twice.

    ``json`` keeps the last of duplicated fields silently; we record the repeat
    instead so :func:`checked_object` can reject it with its place in the document.
    """

    repeated: str | None = None


def parsed_fields_hook(pairs: list[tuple[str, Any]]) -> ParsedFields:
    """``json`` ``object_pairs_hook``: the object ``pairs`` make, as :class:`ParsedFields` noting its
    first repeated field."""
    out = ParsedFields()
    for name, value in pairs:
        if name in out and out.repeated is None:
            out.repeated = name
        out[name] = value
    return out


def checked_object(value: Any, place: str, allowed: set[str], required: set[str]) -> dict[str, Any]:
    """``value`` if it is an object with only ``allowed`` fields, all ``required`` ones and none
    repeated; raises :class:`InvalidFieldError` at ``place`` otherwise."""
    if not isinstance(value, dict):
        raise InvalidFieldError(place or "document", f"expected an object, found {json_type_name(value)}")
    repeated = getattr(value, "repeated", None)
    if repeated is not None:
        raise InvalidFieldError(f"{place}.{repeated}" if place else repeated,
                            f"field {quoted(repeated)} appears more than once")
    unknown = sorted(set(value) - allowed)
    if unknown:
        raise InvalidFieldError(
            f"{place}.{unknown[0]}" if place else unknown[0],
            f"unknown field {quoted(unknown[0])}; allowed: {', '.join(sorted(allowed))}",
        )
    for name in sorted(required):
        if name not in value:
            raise InvalidFieldError(place or "document", f"missing required field {name!r}")
    return value


def checked_number(value: Any, place: str) -> float:
    """``value`` as a float if it is a finite JSON number within ``MAX_MAGNITUDE``; raises
    :class:`InvalidFieldError` at ``place`` otherwise."""
    if isinstance(value, LongInteger):
        raise InvalidFieldError(place,
                                f"{value!r} is too large (the limit is {MAX_MAGNITUDE:g} in magnitude)")
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InvalidFieldError(place, f"expected a number, found {json_type_name(value)}")
    if isinstance(value, float) and not math.isfinite(value):
        shown = "NaN" if math.isnan(value) else ("Infinity" if value > 0 else "-Infinity")
        raise InvalidFieldError(place, f"expected a finite number, found {shown}")
    if abs(value) > MAX_MAGNITUDE:
        # A JSON integer may be too large for a double: never convert it to show it.
        shown = f"{value:g}" if isinstance(value, float) else repr(LongInteger(decimal_digits(value)))
        raise InvalidFieldError(place, f"{shown} is too large (the limit is {MAX_MAGNITUDE:g} in magnitude)")
    return float(value)


def checked_vec3(value: Any, place: str) -> tuple[float, float, float]:
    """``value`` as three floats if it is an array of 3 numbers (each :func:`checked_number`); raises
    :class:`InvalidFieldError` at ``place`` otherwise."""
    if not isinstance(value, list) or len(value) != 3:
        raise InvalidFieldError(place, f"expected an array of 3 numbers, found {json_type_name(value)}"
                       + (f" of length {len(value)}" if isinstance(value, list) else ""))
    x, y, z = (checked_number(v, f"{place}[{i}]") for i, v in enumerate(value))
    return (x, y, z)


#: Per-key interpolation names a key may carry as a third element (version 3; "bezier" version 5).
KEY_INTERPOLATIONS = KEY_MODES[1:]


_LIST: frozenset[type] = frozenset({list})
_PAIR = frozenset({2})
#: A plain number's exact types (bool, a subclass of int, is not one).
_PLAIN_NUMBERS: frozenset[type] = frozenset({float, int})


def _plain_keys(value: list[Any]) -> Channel | None:
    """The channel of ``value`` when every key is a valid plain ``[time, value]`` pair (the
    common case: tens of thousands of keys in a long capture's file), checked in whole
    arrays; None when any key needs :func:`checked_keys`'s per-key checks (which name its place)."""
    # Whole-list checks through map and sets (C loops, no Python step per key).
    if not set(map(type, value)) <= _LIST or not set(map(len, value)) <= _PAIR:
        return None
    flat = list(chain.from_iterable(value))
    if not set(map(type, flat)) <= _PLAIN_NUMBERS:
        return None
    try:
        keys = np.array(flat, dtype=np.float64).reshape(-1, 2)
    except OverflowError:
        return None
    if not bool(np.all(np.isfinite(keys))) or float(np.max(np.abs(keys))) > MAX_MAGNITUDE:
        return None
    times = keys[:, 0]
    if times.size > 1 and not bool(np.all(np.diff(times) >= MIN_KEY_GAP)):
        return None
    return Channel.make(times.tolist(), keys[:, 1].tolist())


def checked_keys(value: Any, place: str, version: int = SITES_FORMAT_VERSION) -> Channel:
    """The :class:`Channel` of a non-empty key array (``[time, value]`` pairs, with the interpolation
    names and handles ``version`` allows), times increasing by at least ``MIN_KEY_GAP``; raises
    :class:`InvalidFieldError` at the bad key's place otherwise."""
    if not isinstance(value, list) or not value:
        raise InvalidFieldError(place, "expected a non-empty array of [time, value] pairs")
    fast = _plain_keys(value)
    if fast is not None:
        return fast
    times: list[float] = []
    values: list[float] = []
    modes: list[int] = []
    handles: dict[int, tuple[str, Any]] = {}  # key index -> (its place, its handle object)
    for i, pair in enumerate(value):
        here = f"{place}[{i}]"
        if isinstance(pair, list) and len(pair) in (3, 4) and isinstance(pair[-1], dict):
            if version < BEZIER_FORMAT_VERSION:
                raise InvalidFieldError(f"{here}[{len(pair) - 1}]", "a key's handles need version "
                                    f"{BEZIER_FORMAT_VERSION}; the file is version {version}")
            handles[i] = (f"{here}[{len(pair) - 1}]", pair[-1])
            pair = pair[:-1]
        if isinstance(pair, list) and len(pair) == 3 and isinstance(pair[2], str):
            if version < SITES_FORMAT_VERSION:
                raise InvalidFieldError(f"{here}[2]", "a key's interpolation needs version "
                                    f"{SITES_FORMAT_VERSION}; the file is version {version}")
            if pair[2] not in KEY_INTERPOLATIONS:
                raise InvalidFieldError(f"{here}[2]", f"expected one of {', '.join(KEY_INTERPOLATIONS)}, "
                                    f"found {quoted(pair[2])}")
            if pair[2] == KEY_MODES[BEZIER] and version < BEZIER_FORMAT_VERSION:
                raise InvalidFieldError(f"{here}[2]", "a Bézier key needs version "
                                    f"{BEZIER_FORMAT_VERSION}; the file is version {version}")
            modes += [0] * (len(times) - len(modes)) + [KEY_MODES.index(pair[2])]
            pair = pair[:2]
        if not isinstance(pair, list) or len(pair) != 2:
            raise InvalidFieldError(here, f"expected a [time, value] pair, found {json_type_name(pair)}")
        t = checked_number(pair[0], f"{here}[0]")
        v = checked_number(pair[1], f"{here}[1]")
        if times and t <= times[-1]:
            word = "repeats" if t == times[-1] else "comes before"
            raise InvalidFieldError(here, f"key time {t:g} {word} the previous key's time {times[-1]:g};"
                           " key times must increase strictly")
        if times and t - times[-1] < MIN_KEY_GAP:
            # Closer keys make the curves' slopes overflow (values up to 1e9 over a 1e-320 gap).
            raise InvalidFieldError(here, f"key time {t!r} is only {t - times[-1]:.3g} frames after the "
                                f"previous key's; keys must be at least {MIN_KEY_GAP:g} frames apart")
        times.append(t)
        values.append(v)
    rows = None
    if handles:
        rows = np.zeros((len(times), HANDLE_COLUMNS))
        for i, (here, doc) in handles.items():
            rows[i] = _handle_row(doc, here, times[i], values[i])
    all_modes = None if not modes else modes + [0] * (len(times) - len(modes))
    return Channel.make(times, values, all_modes, rows)


def _handle_row(value: Any, place: str, time: float, key_value: float) -> Any:
    """One key's handle object as a handle row (:mod:`engine.model.bezier`)."""
    doc = checked_object(value, place, _HANDLE_FIELDS, set())
    types = []
    for side in ("left_type", "right_type"):
        name = doc.get(side, HANDLE_TYPES[0])
        if name not in HANDLE_TYPES:
            raise InvalidFieldError(f"{place}.{side}", f"expected one of {', '.join(HANDLE_TYPES)}, "
                                f"found {quoted(name)}")
        types.append(HANDLE_TYPES.index(name))
    points = []
    for side, sign in (("left", -1.0), ("right", 1.0)):
        point = doc.get(side, [time, key_value])
        if not isinstance(point, list) or len(point) != 2:
            raise InvalidFieldError(f"{place}.{side}", "expected a [time, value] point, found "
                                f"{json_type_name(point)}")
        ht, hv = checked_number(point[0],
                                f"{place}.{side}[0]"), checked_number(point[1], f"{place}.{side}[1]")
        if (ht - time) * sign < 0.0:
            word = "after" if sign < 0 else "before"
            raise InvalidFieldError(f"{place}.{side}[0]",
                                    f"the {side} handle at frame {ht:g} is {word} its key "
                                f"at frame {time:g}; a handle stays on its own side of its key")
        points.append((ht, hv))
    return handle_rows([points[0]], [points[1]], [types[0]], [types[1]], [time], [key_value])[0]
