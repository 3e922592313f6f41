"""The optional ``capture`` section of a motion file (version 2, ``docs/file-format.md``).

A motion imported from motion capture keeps the dense per-frame data it was keyed
from (:class:`~engine.model.motion.Capture`): the emphasis is an offset layer on it.
This section carries that data, so saving such a motion as JSON (and the studio's
recovery files) loses nothing: the frames, the cleaned rotations and the
translations per frame, the baseline keys, the calibration frame count and the
detected contacts.

From version 4 the dense arrays (``frames`` and every rotation and translation series)
are binary: ``{"float64le": "<base64>"}``, the array's little-endian IEEE doubles in
standard base64 (RFC 4648, padded). A six-minute capture's 30 million numbers are then
one encode and one decode, not a Python float each, and the round trip is exact to the
bit. Versions 2 and 3 wrote them as arrays of numbers (``repr``, also exact); those
still read.

Validated on loading like the rest of the document: each error names the place
(``capture.rotations.Hips.x[12]``) and the problem.
"""

from __future__ import annotations

import base64
import binascii
from collections.abc import Callable, Iterator, Mapping
from typing import Any

import numpy as np

from engine.formats.json_fields import (
    InvalidFieldError,
    checked_keys,
    checked_number,
    checked_object,
    json_type_name,
)
from engine.model.curves import Channel
from engine.model.motion import Capture, ChannelKey, FloatArray
from engine.model.planting import Interval
from engine.model.settings import MAX_MAGNITUDE
from engine.model.skeleton import AXES, Skeleton

#: The first file format version with the ``capture`` section.
CAPTURE_FORMAT_VERSION = 2
#: The version whose capture arrays are binary (``{"float64le": base64}``); writers use it.
BINARY_CAPTURE_VERSION = 4
#: The key of a binary array.
BINARY_KEY = "float64le"
_CAPTURE_FIELDS = {"frames", "calibration_frames", "rotations", "translations", "baseline", "contacts"}


def capture_to_document(capture: Capture, skeleton: Skeleton,
                        binary: Callable[[FloatArray], Any] | None = None,
                        keys: Callable[[Channel], Any] | None = None) -> dict[str, Any]:
    """The JSON-ready ``capture`` section for ``capture`` (objects in skeleton order).

    Parameters
    ----------
    capture
        The dense data (not modified).
    skeleton
        Gives the order objects are written in.
    binary
        What stands for each dense array (default :func:`binary_array`; a writer that
        encodes the arrays later passes its own).
    keys
        What stands for each baseline channel's key list (default the list of ``[frame,
        value]`` pairs).
    """
    binary = binary_array if binary is None else binary
    order = {name: i for i, name in enumerate(skeleton.names)}

    def ordered(keys: Any) -> list[Any]:
        return sorted(keys, key=lambda k: (order.get(k[0], len(order)), k[0], AXES.index(k[1]))
                      if isinstance(k, tuple) else (order.get(k, len(order)), k))

    def dense(table: Mapping[ChannelKey, FloatArray]) -> dict[str, dict[str, Any]]:
        out: dict[str, dict[str, Any]] = {}
        for obj, axis in ordered(table):
            out.setdefault(obj, {})[axis] = binary(table[(obj, axis)])
        return out

    keys = baseline_key_pairs if keys is None else keys
    baseline: dict[str, dict[str, Any]] = {}
    for obj, axis in ordered(capture.baseline):
        baseline.setdefault(obj, {})[axis] = keys(capture.baseline[(obj, axis)])
    return {
        "frames": binary(capture.frames),
        "calibration_frames": int(capture.calibration_frames),
        "rotations": dense(capture.rotations),
        "translations": dense(capture.translations),
        "baseline": baseline,
        "contacts": {name: [[float(a), float(b)] for a, b in capture.contacts[name]]
                     for name in ordered(capture.contacts)},
    }


def baseline_key_pairs(ch: Channel) -> list[list[float]]:
    """``[[time, value], ...]`` of a baseline channel's keys, as the capture section writes them."""
    return [[t, v] for t, v in zip(ch.times.tolist(), ch.values.tolist(), strict=True)]


def baseline_key_pieces(ch: Channel, size: int) -> Iterator[list[list[float]]]:
    """:func:`baseline_key_pairs` of ``ch`` in consecutive pieces of ``size`` >= 1 keys (their
    concatenation is the whole list)."""
    for start in range(0, ch.times.size, size):
        stop = start + size
        times, values = ch.times[start:stop].tolist(), ch.values[start:stop].tolist()
        yield [[t, v] for t, v in zip(times, values, strict=True)]


def binary_array(values: FloatArray) -> dict[str, str]:
    """``{"float64le": base64}`` of ``values`` (any shape, flattened; not modified)."""
    data = np.ascontiguousarray(values, dtype="<f8").tobytes()
    return {BINARY_KEY: base64.b64encode(data).decode("ascii")}


def _binary(value: dict[str, Any], place: str, length: int | None, version: int) -> FloatArray:
    """The array a ``{"float64le": base64}`` object holds (see the module docstring)."""
    if version < BINARY_CAPTURE_VERSION:
        raise InvalidFieldError(place, f"a binary array needs version {BINARY_CAPTURE_VERSION}; "
                            f"the file is version {version}")
    if set(value) != {BINARY_KEY}:
        extra = sorted(set(value) - {BINARY_KEY})
        raise InvalidFieldError(place, f"a binary array is {{\"{BINARY_KEY}\": base64}}; found the fields "
                            + ", ".join(repr(k) for k in (extra or sorted(value))))
    text = value[BINARY_KEY]
    if not isinstance(text, str):
        raise InvalidFieldError(f"{place}.{BINARY_KEY}",
                                f"expected base64 text, found {json_type_name(text)}")
    try:
        data = base64.b64decode(text, validate=True)
    except (binascii.Error, ValueError):
        raise InvalidFieldError(f"{place}.{BINARY_KEY}", "not base64 (RFC 4648 with padding, no other "
                            "characters): the text is damaged or truncated") from None
    if len(data) % 8:
        raise InvalidFieldError(f"{place}.{BINARY_KEY}", f"holds {len(data)} bytes, not a whole number of "
                            "8-byte float64 values: truncated or damaged")
    array = np.frombuffer(data, dtype="<f8").astype(np.float64)
    if length is not None and array.size != length:
        raise InvalidFieldError(f"{place}.{BINARY_KEY}", f"holds {array.size} numbers, expected {length} "
                            "(one per capture frame)")
    bad = np.flatnonzero(~np.isfinite(array) | (np.abs(array) > MAX_MAGNITUDE))
    if bad.size:
        i = int(bad[0])
        raise InvalidFieldError(f"{place}[{i}]", f"{float(array[i])!r} is not a finite number within "
                            f"{MAX_MAGNITUDE:g}")
    array.setflags(write=False)
    return array


def _numbers(value: Any, place: str, length: int | None = None,
             version: int = BINARY_CAPTURE_VERSION) -> FloatArray:
    """A JSON array of finite numbers within the limit, or a binary array (version 4), as a
    read-only float64 array."""
    if isinstance(value, dict):
        return _binary(value, place, length, version)
    if not isinstance(value, list):
        raise InvalidFieldError(place, f"expected an array of numbers, found {json_type_name(value)}")
    if length is not None and len(value) != length:
        raise InvalidFieldError(place,
                                f"expected {length} numbers (one per capture frame), found {len(value)}")
    # Fast path: plain numbers (the common case, hundreds of thousands of them); any other
    # element is reported by checked_number with its place.
    if all(type(v) is float or type(v) is int for v in value):
        try:
            array = np.array(value, dtype=np.float64)
        except OverflowError:
            array = None
        if array is not None and bool(np.all(np.isfinite(array))) and (
                array.size == 0 or float(np.max(np.abs(array))) <= MAX_MAGNITUDE):
            array.setflags(write=False)
            return array
    for i, v in enumerate(value):
        checked_number(v, f"{place}[{i}]")
    raise AssertionError("unreachable: some element is invalid")  # pragma: no cover


def _dense(value: Any, place: str, names: set[str], frames: int,
           version: int) -> dict[ChannelKey, FloatArray]:
    doc = checked_object(value, place, names, set())
    out: dict[ChannelKey, FloatArray] = {}
    for obj, axes in doc.items():
        per_axis = checked_object(axes, f"{place}.{obj}", set(AXES), set())
        for axis, series in per_axis.items():
            out[(obj, axis)] = _numbers(series, f"{place}.{obj}.{axis}", frames, version)
    return out


def capture_from_document(value: Any, skeleton: Skeleton, place: str = "capture",
                          version: int = BINARY_CAPTURE_VERSION) -> Capture:
    """Validate a ``capture`` section and build the :class:`Capture` (raises ``InvalidFieldError``).

    Parameters
    ----------
    value
        The parsed section.
    skeleton
        The motion's skeleton: every object named must be one of its objects.
    place
        Where the section is in the document (for errors).
    version
        The file's version: binary arrays need :data:`BINARY_CAPTURE_VERSION`.
    """
    names = set(skeleton.names)
    doc = checked_object(value, place, _CAPTURE_FIELDS, {"frames", "rotations"})
    frames = _numbers(doc["frames"], f"{place}.frames", version=version)
    if frames.size == 0:
        raise InvalidFieldError(f"{place}.frames", "expected a non-empty array of frame numbers")
    bad = np.flatnonzero(np.diff(frames) <= 0.0)
    if bad.size:
        i = int(bad[0]) + 1
        raise InvalidFieldError(f"{place}.frames[{i}]", f"frame {frames[i]:g} does not come after "
                            f"frame {frames[i - 1]:g}; capture frames must increase strictly")
    count = int(frames.size)
    calibration = doc.get("calibration_frames", 0)
    if isinstance(calibration, bool) or not isinstance(calibration, int):
        raise InvalidFieldError(f"{place}.calibration_frames",
                            f"expected an integer, found {json_type_name(calibration)}")
    if not 0 <= calibration <= count:
        raise InvalidFieldError(f"{place}.calibration_frames",
                            f"expected an integer from 0 to {count} (the frame count), found {calibration}")
    rotations = _dense(doc["rotations"], f"{place}.rotations", names, count, version)
    translations = _dense(doc.get("translations", {}), f"{place}.translations", names, count, version)
    baseline: dict[ChannelKey, Channel] = {}
    base_doc = checked_object(doc.get("baseline", {}), f"{place}.baseline", names, set())
    for obj, axes in base_doc.items():
        per_axis = checked_object(axes, f"{place}.baseline.{obj}", set(AXES), set())
        for axis, keys in per_axis.items():
            baseline[(obj, axis)] = checked_keys(keys, f"{place}.baseline.{obj}.{axis}")
    contacts: dict[str, tuple[Interval, ...]] = {}
    contact_doc = checked_object(doc.get("contacts", {}), f"{place}.contacts", names, set())
    for obj, spans in contact_doc.items():
        where = f"{place}.contacts.{obj}"
        if not isinstance(spans, list):
            raise InvalidFieldError(where, "expected an array of [from, to] frame pairs, "
                                f"found {json_type_name(spans)}")
        intervals: list[Interval] = []
        for i, pair in enumerate(spans):
            if not isinstance(pair, list) or len(pair) != 2:
                raise InvalidFieldError(f"{where}[{i}]",
                                        f"expected a [from, to] pair, found {json_type_name(pair)}")
            start = checked_number(pair[0], f"{where}[{i}][0]")
            end = checked_number(pair[1], f"{where}[{i}][1]")
            if start > end:
                raise InvalidFieldError(f"{where}[{i}]", f"'from' ({start:g}) is after 'to' ({end:g})")
            intervals.append((start, end))
        contacts[obj] = tuple(intervals)
    return Capture(frames, rotations, translations, baseline=baseline, calibration_frames=calibration,
                   contacts=contacts)


def captures_equal(a: Capture | None, b: Capture | None) -> bool:
    """Whether two captures hold the same data exactly (``Motion.__eq__`` ignores the capture)."""
    if a is None or b is None:
        return a is b

    def same_arrays(x: Mapping[ChannelKey, FloatArray], y: Mapping[ChannelKey, FloatArray]) -> bool:
        return set(x) == set(y) and all(np.array_equal(x[k], y[k]) for k in x)

    def same_contacts(x: Mapping[str, tuple[Interval, ...]], y: Mapping[str, tuple[Interval, ...]]) -> bool:
        def norm(m: Mapping[str, tuple[Interval, ...]]) -> dict[str, tuple[Interval, ...]]:
            return {k: tuple((float(s), float(e)) for s, e in v) for k, v in m.items()}

        return norm(x) == norm(y)

    return (np.array_equal(a.frames, b.frames)
            and same_arrays(a.rotations, b.rotations)
            and same_arrays(a.translations, b.translations)
            and dict(a.baseline) == dict(b.baseline)
            and a.calibration_frames == b.calibration_frames
            and same_contacts(a.contacts, b.contacts))


__all__ = ["BINARY_CAPTURE_VERSION", "CAPTURE_FORMAT_VERSION", "binary_array", "capture_from_document",
           "capture_to_document", "captures_equal"]
