"""The motion file format: a versioned JSON document (see ``docs/file-format.md``).

Loading validates the whole document before building anything: an error names
the file, the place in the document (``objects[3].keys.z[2]``) and the problem.
Saving writes a temporary file in the target's folder and renames it over the
target, so a failed save never leaves a half-written file (symbolic links are
written through, an existing file keeps its permissions).
"""

from __future__ import annotations

import codecs
import json
import math
import os
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from engine.capture.contacts import limb_chain
from engine.errors import EmphasisError, MotionFileError, quoted
from engine.formats.capture_json import BINARY_CAPTURE_VERSION, capture_from_document, capture_to_document
from engine.formats.files import MAX_JSON_BYTES, escaped, read_input_bytes
from engine.formats.files import write_atomic as write_atomic
from engine.formats.json_fields import BEZIER_FORMAT_VERSION as BEZIER_FORMAT_VERSION
from engine.formats.json_fields import KEY_INTERPOLATIONS as KEY_INTERPOLATIONS
from engine.formats.json_fields import MIN_KEY_GAP as MIN_KEY_GAP
from engine.formats.json_fields import SITES_FORMAT_VERSION as SITES_FORMAT_VERSION
from engine.formats.json_fields import (
    InvalidFieldError,
    LongInteger,
    checked_keys,
    checked_number,
    checked_object,
    checked_vec3,
    json_type_name,
    parse_json_int,
    parsed_fields_hook,
)
from engine.model.bezier import (
    ALIGNED,
    HANDLE_TYPES,
    LEFT_DT,
    LEFT_DV,
    LEFT_TYPE,
    RIGHT_DT,
    RIGHT_DV,
    RIGHT_TYPE,
)
from engine.model.curves import INTERPOLANTS, KEY_MODES, Channel
from engine.model.extrapolation import EXTRAPOLATIONS, NO_EXTRAPOLATION
from engine.model.extrapolation import names as extrapolation_names
from engine.model.motion import ChannelKey, Motion
from engine.model.planting import Hold, Planting
from engine.model.settings import EFFECTS, RATE_FIELDS, EmphasisSettings
from engine.model.settings import MAX_MAGNITUDE as MAX_MAGNITUDE
from engine.model.site_controls import SiteControl, find
from engine.model.skeleton import AXES, ROTATION_ORDERS, Segment, Skeleton, SkeletonObject, find_cycle

FORMAT_NAME = "emphasis-motion"
FORMAT_VERSION = 1
#: The versions this program reads: 2 adds the optional ``capture`` section
#: (:mod:`engine.formats.capture_json`); 3 the optional per-object ``sites`` (site controls,
#: :mod:`engine.model.site_controls`); 4 binary capture arrays, ``loop`` and the settings'
#: ``bound_heading``; 5 Bézier keys (the ``"bezier"`` interpolation and per-key handles); 6 the
#: per-object ``extrapolation`` and ``translation_extrapolation`` (pre and post infinity). A
#: file is written with the lowest version it needs (4 with a capture, 5 with Bézier keys, 6
#: with a channel that does not hold its end values).
READABLE_VERSIONS = (1, 2, 3, 4, 5, 6)
#: The version that adds the channels' pre and post infinity (:mod:`engine.model.extrapolation`);
#: older files read as constant (held end values).
EXTRAPOLATION_FORMAT_VERSION = 6
#: The version that adds binary capture arrays, the top-level ``loop`` and the settings'
#: ``bound_heading`` (older files read as not looping, the heading bounded).
LOOP_FORMAT_VERSION = 4
#: The ``format`` of ``emphasis bake -o OUT.json`` (``docs/cli.md``): per-frame output,
#: not a motion; the reader names it instead of complaining about its fields.
BAKE_FORMAT_NAME = "emphasis-bake"
# Numbers beyond MAX_MAGNITUDE (1e9, defined with the settings since shape_rate shares
# it) are rejected, as in BVH files: no motion has them, and they would overflow the
# emphasis arithmetic (equations 2, 4, 6 and 7) to infinity.


#: Accepted ``fps``: the inverse of the BVH reader's Frame Time range
#: (:data:`engine.formats.bvh.FRAME_TIME_RANGE`, 1e-6..1e6 seconds), so every motion file
#: bakes to a BVH file this program reads back.
FPS_RANGE = (1e-6, 1e6)

_TOP_FIELDS = {"format", "version", "fps", "interpolant", "settings", "objects", "name", "description",
               "planting", "capture", "loop"}
_PLANTING_FIELDS = {"enabled", "off", "holds", "blend_seconds"}
_HOLD_FIELDS = {"object", "from", "to"}
_OBJECT_FIELDS = {
    "name", "parent", "offset", "rotation_order", "segment", "check", "keys",
    "translation", "settings", "sites", "scale", "base_scale", "axis_scale", "extrapolation",
    "translation_extrapolation",
}
_SITE_FIELDS = {"axis", "kind", "key_time", "on", "scale"}
_SEGMENT_FIELDS = {"length", "width", "depth", "bone_axis"}
_SETTINGS_FIELDS = {*RATE_FIELDS, "effects", "preserve_volume", "spacing", "bound_heading"}


def _settings(value: Any, place: str, base: EmphasisSettings) -> EmphasisSettings:
    doc = checked_object(value, place, _SETTINGS_FIELDS, set())
    changes: dict[str, Any] = {}
    for name in RATE_FIELDS:
        if name in doc:
            changes[name] = checked_number(doc[name], f"{place}.{name}")
    if "effects" in doc:
        effects = checked_object(doc["effects"], f"{place}.effects", set(EFFECTS), set())
        for name, flag in effects.items():
            if not isinstance(flag, bool):
                raise InvalidFieldError(f"{place}.effects.{name}",
                               f"expected true or false, found {json_type_name(flag)}")
            changes[name] = flag
    for switch in ("preserve_volume", "bound_heading"):  # optional (any version): off, on when absent
        if switch in doc:
            if not isinstance(doc[switch], bool):
                raise InvalidFieldError(f"{place}.{switch}",
                                    f"expected true or false, found {json_type_name(doc[switch])}")
            changes[switch] = doc[switch]
    if "spacing" in doc:  # "keys" (the paper's) or "beat" (engine.method.beat)
        if not isinstance(doc["spacing"], str):
            raise InvalidFieldError(f"{place}.spacing",
                                    f"expected a string, found {json_type_name(doc['spacing'])}")
        changes["spacing"] = doc["spacing"]
    try:
        return base.updated(**changes)
    except EmphasisError as exc:
        raise InvalidFieldError(place, str(exc)) from None


def _site_controls(value: Any, place: str) -> tuple[SiteControl, ...]:
    if not isinstance(value, list):
        raise InvalidFieldError(place, f"expected an array of site controls, found {json_type_name(value)}")
    controls: list[SiteControl] = []
    for i, raw in enumerate(value):
        here = f"{place}[{i}]"
        doc = checked_object(raw, here, _SITE_FIELDS, {"axis", "kind", "key_time"})
        for name in ("axis", "kind"):
            if not isinstance(doc[name], str):
                raise InvalidFieldError(f"{here}.{name}",
                                        f"expected a string, found {json_type_name(doc[name])}")
        on = doc.get("on", True)
        if not isinstance(on, bool):
            raise InvalidFieldError(f"{here}.on", f"expected true or false, found {json_type_name(on)}")
        try:
            control = SiteControl(doc["axis"],
                                  doc["kind"], checked_number(doc["key_time"], f"{here}.key_time"),
                                  on, checked_number(doc.get("scale", 1.0), f"{here}.scale"))
        except EmphasisError as exc:
            raise InvalidFieldError(here, str(exc)) from None
        if find(controls, control.axis, control.kind, control.key_time) is not None:
            raise InvalidFieldError(here, f"a second control for the {control.kind} of {control.axis} "
                                f"at key time {control.key_time:g}")
        controls.append(control)
    return tuple(controls)


def _planting(value: Any, place: str, names: dict[str, int]) -> Planting:
    doc = checked_object(value, place, _PLANTING_FIELDS, set())
    enabled = doc.get("enabled", True)
    if not isinstance(enabled, bool):
        raise InvalidFieldError(f"{place}.enabled",
                                f"expected true or false, found {json_type_name(enabled)}")
    off = doc.get("off", [])
    if not isinstance(off, list):
        raise InvalidFieldError(f"{place}.off",
                                f"expected an array of object names, found {json_type_name(off)}")
    for i, name in enumerate(off):
        if not isinstance(name, str) or name not in names:
            raise InvalidFieldError(f"{place}.off[{i}]", f"expected an object name, found {quoted(name)}")
    holds_doc = doc.get("holds", [])
    if not isinstance(holds_doc, list):
        raise InvalidFieldError(f"{place}.holds",
                                f"expected an array of holds, found {json_type_name(holds_doc)}")
    holds = []
    for i, raw in enumerate(holds_doc):
        where = f"{place}.holds[{i}]"
        h = checked_object(raw, where, _HOLD_FIELDS, _HOLD_FIELDS)
        obj = h["object"]
        if not isinstance(obj, str) or obj not in names:
            raise InvalidFieldError(f"{where}.object", f"expected an object name, found {quoted(obj)}")
        start, end = checked_number(h["from"], f"{where}.from"), checked_number(h["to"], f"{where}.to")
        if start > end:
            raise InvalidFieldError(where, f"'from' ({start:g}) is after 'to' ({end:g})")
        holds.append(Hold(obj, start, end))
    blend = checked_number(doc.get("blend_seconds", Planting().blend_seconds), f"{place}.blend_seconds")
    try:
        return Planting(enabled, frozenset(off), tuple(holds), blend)
    except EmphasisError as exc:
        raise InvalidFieldError(place, str(exc)) from None


def _read_extrapolation(value: Any, place: str, name: str, table: dict[ChannelKey, Channel]) -> None:
    """Set the ``{axis: [pre, post]}`` modes of object ``name``'s channels in ``table`` (in place)."""
    doc = checked_object(value, place, set(AXES), set())
    for axis, modes in doc.items():
        here = f"{place}.{axis}"
        if (name, axis) not in table:
            raise InvalidFieldError(here, "no keys on this axis to extrapolate")
        if not isinstance(modes, list) or len(modes) != 2 or not all(isinstance(m, str) for m in modes) \
                or not all(m in EXTRAPOLATIONS for m in modes):
            raise InvalidFieldError(here, f"expected [pre, post], each one of {', '.join(EXTRAPOLATIONS)}; "
                                f"found {quoted(modes)}")
        table[(name, axis)] = table[(name, axis)].with_extrapolation(tuple(modes))


def _extrapolation_doc(motion: Motion, obj: str, table: Any) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    for axis in AXES:
        ch = table.get((obj, axis))
        if ch is not None and ch.extrapolation != NO_EXTRAPOLATION:
            out[axis] = list(extrapolation_names(ch.extrapolation))
    return out


def _has_extrapolation(motion: Motion) -> bool:
    return any(c.extrapolation != NO_EXTRAPOLATION
               for c in (*motion.rotations.values(), *motion.translations.values()))


def _channels(value: Any, place: str, name: str,
              version: int = SITES_FORMAT_VERSION) -> dict[ChannelKey, Channel]:
    doc = checked_object(value, place, set(AXES), set())
    return {(name, axis): checked_keys(doc[axis], f"{place}.{axis}", version) for axis in AXES if axis in doc}


def motion_from_document(doc: Any, source: str = "<document>") -> Motion:
    """Build a :class:`Motion` from a parsed JSON document, validating everything.

    Parameters
    ----------
    doc
        The parsed document (any JSON value; not modified).
    source
        The file name errors start with.

    Returns
    -------
    Motion
        Built only once the whole document is valid.

    Raises
    ------
    MotionFileError
        Naming ``source``, the place in the document and the problem.
    """
    try:
        return _motion(doc)
    except InvalidFieldError as exc:
        raise MotionFileError(source, exc.place, exc.problem) from None


def _motion(doc: Any) -> Motion:
    # The format first: another document's fields would only be "unknown".
    if isinstance(doc, dict) and doc.get("format") == BAKE_FORMAT_NAME:
        raise InvalidFieldError("format", f"this is a baked output ({BAKE_FORMAT_NAME!r}, written by "
                            "emphasis bake), not a motion file: use the motion file it was baked from")
    if isinstance(doc, dict) and "format" in doc and doc["format"] != FORMAT_NAME:
        raise InvalidFieldError("format", f"expected {FORMAT_NAME!r}, found {quoted(doc['format'])}")
    top = checked_object(doc, "", _TOP_FIELDS, {"format", "version", "objects"})
    version = top["version"]
    if isinstance(version, LongInteger):
        raise InvalidFieldError("version", f"this program reads versions {_versions()}, "
                            f"the file's version is {version!r}")
    if isinstance(version, bool) or not isinstance(version, int):
        raise InvalidFieldError("version", f"expected an integer, found {json_type_name(version)}")
    if version not in READABLE_VERSIONS:
        raise InvalidFieldError("version", f"this program reads versions {_versions()}, "
                       f"the file is version {version}")
    if "capture" in top and version < 2:
        raise InvalidFieldError("capture",
                                f"a capture section needs version 2; the file is version {version}")
    fps = checked_number(top.get("fps", 24), "fps")
    if not FPS_RANGE[0] <= fps <= FPS_RANGE[1]:
        raise InvalidFieldError("fps", f"expected a frame rate from {FPS_RANGE[0]:g} to {FPS_RANGE[1]:g} "
                            f"frames per second, found {fps:g}")
    interpolant = top.get("interpolant", "pchip")
    if interpolant not in INTERPOLANTS:
        raise InvalidFieldError("interpolant", f"expected one of {', '.join(INTERPOLANTS)}, "
                       f"found {quoted(interpolant)}")
    loop = top.get("loop", False)  # files written before loops existed do not loop
    if not isinstance(loop, bool):
        raise InvalidFieldError("loop", f"expected true or false, found {json_type_name(loop)}")
    settings = _settings(top.get("settings", {}), "settings", EmphasisSettings())
    objects_doc = top["objects"]
    if not isinstance(objects_doc, list) or not objects_doc:
        raise InvalidFieldError("objects", "expected a non-empty array of objects")
    objects: list[SkeletonObject] = []
    rotations: dict[ChannelKey, Channel] = {}
    translations: dict[ChannelKey, Channel] = {}
    overrides: dict[str, EmphasisSettings] = {}
    site_controls: dict[str, tuple[SiteControl, ...]] = {}
    base_scales: dict[str, Channel] = {}
    axis_scales: dict[ChannelKey, Channel] = {}
    index_of: dict[str, int] = {}
    for i, raw in enumerate(objects_doc):
        place = f"objects[{i}]"
        o = checked_object(raw, place, _OBJECT_FIELDS, {"name"})
        name = o["name"]
        if not isinstance(name, str) or not name:
            raise InvalidFieldError(f"{place}.name", "expected a non-empty string")
        if any(0xD800 <= ord(c) <= 0xDFFF for c in name):
            raise InvalidFieldError(f"{place}.name", f"{quoted(name)} holds a lone surrogate: not Unicode "
                                "text, so no output could hold it")
        if name in index_of:
            raise InvalidFieldError(f"{place}.name",
                           f"duplicate object name {quoted(name)} (also objects[{index_of[name]}])")
        index_of[name] = i
        parent = o.get("parent")
        if parent is not None and not isinstance(parent, str):
            raise InvalidFieldError(f"{place}.parent",
                                    f"expected a name or null, found {json_type_name(parent)}")
        offset = checked_vec3(o.get("offset", [0, 0, 0]), f"{place}.offset")
        order = o.get("rotation_order", "XYZ")
        if order not in ROTATION_ORDERS:
            raise InvalidFieldError(f"{place}.rotation_order",
                           f"expected one of {', '.join(ROTATION_ORDERS)}, found {quoted(order)}")
        seg_doc = checked_object(o.get("segment", {"length": 0}), f"{place}.segment",
                       _SEGMENT_FIELDS, {"length"})
        length = checked_number(seg_doc["length"], f"{place}.segment.length")
        width = checked_number(seg_doc.get("width", 0.1), f"{place}.segment.width")
        depth = checked_number(seg_doc.get("depth", 0.1), f"{place}.segment.depth")
        for what, val in (("length", length), ("width", width), ("depth", depth)):
            if val < 0:
                raise InvalidFieldError(f"{place}.segment.{what}", f"expected >= 0, found {val:g}")
        bone = checked_vec3(seg_doc.get("bone_axis", [0, 1, 0]), f"{place}.segment.bone_axis")
        norm = math.sqrt(sum(c * c for c in bone))
        if norm < 1e-9:
            raise InvalidFieldError(f"{place}.segment.bone_axis", "expected a non-zero direction")
        if abs(norm - 1.0) > 1e-12:
            # Normalised, unless it already is (to rounding): dividing a unit vector by its
            # computed norm can move its last digit, so a saved motion would not read back equal.
            bone = (bone[0] / norm, bone[1] / norm, bone[2] / norm)
        check = o.get("check")
        if check is not None and (not isinstance(check, int) or isinstance(check, bool)
                                  or check not in (1, -1)):
            raise InvalidFieldError(f"{place}.check", f"expected 1, -1 or null, found {quoted(check)}")
        scale = checked_vec3(o.get("scale", [1.0, 1.0, 1.0]), f"{place}.scale")
        if not all(x > 0.0 for x in scale):
            raise InvalidFieldError(f"{place}.scale", "expected 3 numbers > 0")
        objects.append(SkeletonObject(name, parent, offset, Segment(length, width, depth, bone),
                                      order, check, scale))
        if "base_scale" in o:
            base = checked_keys(o["base_scale"], f"{place}.base_scale", version)
            if np.any(base.values <= 0.0):
                raise InvalidFieldError(f"{place}.base_scale", "scales must be > 0")
            base_scales[name] = base
        if "axis_scale" in o:
            axes = _channels(o["axis_scale"], f"{place}.axis_scale", name, version)
            for (_, axis), channel in axes.items():
                if np.any(channel.values <= 0.0):
                    raise InvalidFieldError(f"{place}.axis_scale.{axis}", "scales must be > 0")
            axis_scales.update(axes)
        if "keys" in o:
            rotations.update(_channels(o["keys"], f"{place}.keys", name, version))
        if "translation" in o:
            translations.update(_channels(o["translation"], f"{place}.translation", name, version))
        for field, table in (("extrapolation", rotations), ("translation_extrapolation", translations)):
            if field in o:
                if version < EXTRAPOLATION_FORMAT_VERSION:
                    raise InvalidFieldError(f"{place}.{field}", f"extrapolation needs version "
                                        f"{EXTRAPOLATION_FORMAT_VERSION}; the file is version {version}")
                _read_extrapolation(o[field], f"{place}.{field}", name, table)
        if "settings" in o:
            overrides[name] = _settings(o["settings"], f"{place}.settings", settings)
        if "sites" in o:
            if version < SITES_FORMAT_VERSION:
                raise InvalidFieldError(f"{place}.sites",
                                        f"site controls need version {SITES_FORMAT_VERSION}; "
                                    f"the file is version {version}")
            site_controls[name] = _site_controls(o["sites"], f"{place}.sites")
    for i, so in enumerate(objects):
        if so.parent is not None and so.parent not in index_of:
            raise InvalidFieldError(f"objects[{i}].parent", f"unknown parent {quoted(so.parent)}")
    cycle = find_cycle([so.name for so in objects], lambda n: objects[index_of[n]].parent)
    if cycle is not None:
        raise InvalidFieldError(f"objects[{index_of[cycle[0]]}].parent",
                            "cycle in the hierarchy: " + " -> ".join(cycle))
    skeleton = Skeleton.build(objects)
    meta: dict[str, object] = {}
    for field_name in ("name", "description"):
        if field_name in top:
            if not isinstance(top[field_name], str):
                raise InvalidFieldError(field_name,
                                        f"expected a string, found {json_type_name(top[field_name])}")
            meta[field_name] = top[field_name]
    planting = _planting(top["planting"], "planting", index_of) if "planting" in top else Planting()
    for i, hold in enumerate(planting.holds):
        try:
            limb_chain(skeleton, hold.effector)
        except EmphasisError as exc:
            raise InvalidFieldError(f"planting.holds[{i}].object", str(exc)) from None
    capture = None
    if "capture" in top:
        capture = capture_from_document(top["capture"], skeleton, version=version)
    return Motion(skeleton, rotations, fps, settings, overrides, translations, interpolant,
                  capture=capture, source=meta, planting=planting, site_controls=site_controls,
                  base_scales=base_scales, loop=loop, axis_scales=axis_scales)


def _versions() -> str:
    names = [str(v) for v in READABLE_VERSIONS]
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def load_motion_json(path: str | os.PathLike[str]) -> Motion:
    """Read and validate a motion file (UTF-8, a leading byte order mark allowed).

    Parameters
    ----------
    path
        The ``.json`` file.

    Returns
    -------
    Motion
        The validated motion.

    Raises
    ------
    MotionFileError
        If the file cannot be read, is empty (or only white space), is not JSON, or breaks
        the format; the message names the file, the place and the problem.
    """
    p = escaped(str(path))
    data = read_input_bytes(path, MAX_JSON_BYTES)
    start = len(codecs.BOM_UTF8) if data.startswith(codecs.BOM_UTF8) else 0  # editors on Windows write one
    try:
        text = data[start:].decode("utf-8")
    except UnicodeDecodeError as exc:
        raise MotionFileError(p, f"byte {start + exc.start}", "not UTF-8 text") from None
    if not text or text.isspace():  # not text.strip(): no copy of a large file's text
        raise MotionFileError(p, "", "empty file (no JSON document)")
    try:
        # NaN and Infinity parse to floats here and are rejected where they stand
        # (with their place) by the validation below; duplicate fields likewise.
        doc = json.loads(text, object_pairs_hook=parsed_fields_hook, parse_int=parse_json_int)
    except json.JSONDecodeError as exc:
        raise MotionFileError(p, f"line {exc.lineno} column {exc.colno}",
                              f"not valid JSON: {exc.msg}") from None
    except RecursionError:
        raise MotionFileError(p, "", "not valid JSON: nested too deeply") from None
    return motion_from_document(doc, p)


def key_list_document(ch: Channel) -> list[list[Any]]:
    """A channel's keys as the file writes them: ``[time, value]`` plus the interpolation name where a
    key does not inherit (version 3) and the handles object where the channel has Bézier keys (version 5)."""
    keys: list[list[Any]] = []
    for piece in key_list_pieces(ch, max(1, ch.times.size)):
        keys += piece
    return keys


def key_list_pieces(ch: Channel, size: int) -> Iterator[list[list[Any]]]:
    """:func:`key_list_document` of ``ch`` in consecutive pieces of ``size`` >= 1 keys (the last
    shorter; their concatenation is the whole list, none for a channel without keys): a writer
    that encodes a long channel piece by piece never holds all its key lists at once."""
    times, values = ch.times, ch.values
    modes = ch.modes
    handles = None
    if ch.handles is not None or ch.has_bezier():
        # Every key of a channel with Bézier keys carries its handles (version 5) and their
        # types: automatic ones where evaluation puts them (recomputed on reading), free and
        # aligned ones as given (an aligned one is turned on reading as in evaluation).
        rows = ch.handle_rows()
        given = np.column_stack([ch.times + rows[:, LEFT_DT], ch.values + rows[:, LEFT_DV],
                                 ch.times + rows[:, RIGHT_DT], ch.values + rows[:, RIGHT_DV]])
        manual = np.repeat(rows[:, [LEFT_TYPE, RIGHT_TYPE]] >= ALIGNED, 2, axis=1)
        handles = (np.where(manual, given, ch.handle_points()), rows)
    for start in range(0, times.size, size):
        stop = start + size
        keys: list[list[Any]] = np.column_stack((times[start:stop], values[start:stop])).astype(
            np.float64).tolist()
        if modes is not None:  # a key that does not inherit names its interpolation (version 3)
            for key, code in zip(keys, modes[start:stop].tolist(), strict=True):
                if code:
                    key.append(KEY_MODES[code])
        if handles is not None:
            points, rows = handles[0][start:stop].tolist(), handles[1][start:stop]
            for key, (lt, lv, rt, rv), row in zip(keys, points, rows, strict=True):
                key.append({"left": [lt, lv], "right": [rt, rv],
                            "left_type": HANDLE_TYPES[int(row[LEFT_TYPE])],
                            "right_type": HANDLE_TYPES[int(row[RIGHT_TYPE])]})
        yield keys


def _channel_doc(motion: Motion, obj: str, table: Any,
                 keys: Callable[[Channel], Any] = key_list_document) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for axis in AXES:
        ch = table.get((obj, axis))
        if ch is not None:
            out[axis] = keys(ch)
    return out


def _has_bezier(motion: Motion) -> bool:
    channels = (*motion.rotations.values(), *motion.translations.values(), *motion.base_scales.values(),
                *motion.axis_scales.values())
    return any(c.handles is not None or c.has_bezier() for c in channels)


def _has_key_modes(motion: Motion) -> bool:
    return any(c.modes is not None for c in (*motion.rotations.values(), *motion.translations.values(),
                                             *motion.base_scales.values(), *motion.axis_scales.values()))


def motion_to_document(
    motion: Motion, name: str | None = None, description: str | None = None, capture: bool = True
) -> dict[str, Any]:
    """The JSON document for ``motion`` (the inverse of :func:`motion_from_document`).

    Parameters
    ----------
    motion
        The motion to describe (not modified).
    name, description
        Written into the document; default to those the motion was loaded with.
    capture
        Whether a motion capture's dense data is written (the ``capture`` section,
        version 4: binary arrays; :mod:`engine.formats.capture_json`). Without it the
        document is version 1 (3 with site controls or per-key interpolation, 4 looping);
        5 whenever a channel has Bézier keys or handles, 6 with pre or post infinity.

    Returns
    -------
    dict
        A fresh JSON-ready document (``docs/file-format.md``).
    """
    doc = document_head(motion, name, description)
    doc["objects"] = [object_document(motion, o) for o in motion.skeleton.objects]
    doc.update(document_tail(motion))
    if capture and motion.capture is not None:
        doc["capture"] = capture_to_document(motion.capture, motion.skeleton)
    doc["version"] = document_version(motion, capture)
    return doc


def document_head(motion: Motion, name: str | None = None, description: str | None = None) -> dict[str, Any]:
    """The fields of :func:`motion_to_document` before ``objects`` (``version`` is 1 here:
    :func:`document_version` gives the document's)."""
    doc: dict[str, Any] = {"format": FORMAT_NAME, "version": FORMAT_VERSION}
    name = name or _meta(motion, "name")
    description = description or _meta(motion, "description")
    if name:
        doc["name"] = name
    if description:
        doc["description"] = description
    doc["fps"] = motion.fps
    doc["interpolant"] = motion.interpolant
    doc["settings"] = motion.settings.to_dict()
    return doc


def object_document(motion: Motion, o: SkeletonObject,
                    keys: Callable[[Channel], Any] = key_list_document) -> dict[str, Any]:
    """The entry of :func:`motion_to_document`'s ``objects`` for the skeleton's object ``o``
    (``keys`` makes what stands for a channel's key list: by default the list itself)."""
    entry: dict[str, Any] = {
        "name": o.name,
        "parent": o.parent,
        "offset": list(o.offset),
        "rotation_order": o.rotation_order,
        "segment": {"length": o.segment.length, "width": o.segment.width,
                    "depth": o.segment.depth, "bone_axis": list(o.segment.bone_axis)},
    }
    if o.check is not None:
        entry["check"] = o.check
    if o.scale != (1.0, 1.0, 1.0):
        entry["scale"] = list(o.scale)
    if o.name in motion.base_scales:
        entry["base_scale"] = keys(motion.base_scales[o.name])
    axis_scale = _channel_doc(motion, o.name, motion.axis_scales, keys)
    if axis_scale:
        entry["axis_scale"] = axis_scale
    rotations = _channel_doc(motion, o.name, motion.rotations, keys)
    if rotations:
        entry["keys"] = rotations
    trans = _channel_doc(motion, o.name, motion.translations, keys)
    if trans:
        entry["translation"] = trans
    for field, table in (("extrapolation", motion.rotations), ("translation_extrapolation",
                                                                motion.translations)):
        modes = _extrapolation_doc(motion, o.name, table)
        if modes:
            entry[field] = modes
    if o.name in motion.overrides:
        entry["settings"] = motion.overrides[o.name].to_dict()
        if motion.overrides[o.name].preserve_volume != motion.settings.preserve_volume:
            # Not inherited from the global setting on reading.
            entry["settings"]["preserve_volume"] = motion.overrides[o.name].preserve_volume
        if motion.overrides[o.name].spacing != motion.settings.spacing:
            entry["settings"]["spacing"] = motion.overrides[o.name].spacing
        if motion.overrides[o.name].bound_heading != motion.settings.bound_heading:
            entry["settings"]["bound_heading"] = motion.overrides[o.name].bound_heading
    if o.name in motion.site_controls:
        entry["sites"] = [c.to_dict() for c in motion.site_controls[o.name]]
    return entry


def document_tail(motion: Motion) -> dict[str, Any]:
    """The fields of :func:`motion_to_document` after ``objects`` and before ``capture``."""
    doc: dict[str, Any] = {}
    if motion.planting != Planting():
        doc["planting"] = motion.planting.to_dict()
    if motion.loop:
        doc["loop"] = True  # written only when set: a clip that plays once reads as before
    return doc


def document_version(motion: Motion, capture: bool = True) -> int:
    """The lowest version of :data:`READABLE_VERSIONS` that holds :func:`motion_to_document`'s
    document for ``motion`` (``capture`` as there)."""
    version = FORMAT_VERSION
    if motion.site_controls or _has_key_modes(motion):
        version = SITES_FORMAT_VERSION
    if motion.loop or not all(s.bound_heading for s in (motion.settings, *motion.overrides.values())):
        # Fields a version-3 reader would refuse as unknown (the versioning rule).
        version = LOOP_FORMAT_VERSION
    if capture and motion.capture is not None:
        version = BINARY_CAPTURE_VERSION
    if _has_bezier(motion):
        version = max(version, BEZIER_FORMAT_VERSION)
    if _has_extrapolation(motion):
        version = max(version, EXTRAPOLATION_FORMAT_VERSION)
    return version


def check_writable(motion: Motion) -> None:
    """Refuse a motion holding a number this reader would refuse (beyond :data:`MAX_MAGNITUDE`).

    Parameters
    ----------
    motion
        The motion about to be written (not modified).

    Raises
    ------
    EmphasisError
        Naming the object, the channel, the frame and the value, for a key time or
        value, an offset or a segment size beyond :data:`MAX_MAGNITUDE` (a capture's
        unwrapped angles, say): the file would be written and then refused.
    """
    for o in motion.skeleton.objects:
        numbers = (*o.offset, o.segment.length, o.segment.width, o.segment.depth)
        if not all(abs(v) <= MAX_MAGNITUDE for v in numbers):
            raise EmphasisError(f"object {quoted(o.name)}: an offset or segment size is beyond "
                                f"{MAX_MAGNITUDE:g}, the largest number a motion file holds")
    for what, table in (("keys", motion.rotations), ("translation", motion.translations)):
        for (obj, axis), channel in table.items():
            for label, array in (("frame", channel.times), ("value", channel.values)):
                bad = np.flatnonzero(np.abs(np.asarray(array, dtype=np.float64)) > MAX_MAGNITUDE)
                if bad.size:
                    k = int(bad[0])
                    raise EmphasisError(
                        f"object {quoted(obj)} {what} {axis}: key {k} has {label} "
                        f"{float(array[k]):g}, beyond {MAX_MAGNITUDE:g}, the largest number a motion "
                        "file holds; nothing was written")
    capture = motion.capture
    if capture is None:
        return
    dense = [("capture rotation", capture.rotations), ("capture translation", capture.translations)]
    for what, arrays in dense:
        for (obj, axis), values in arrays.items():
            bad = np.flatnonzero(~(np.abs(np.asarray(values, dtype=np.float64)) <= MAX_MAGNITUDE))
            if bad.size:
                k = int(bad[0])
                raise EmphasisError(
                    f"object {quoted(obj)} {what} {axis}: frame {k} has {float(values[k]):.17g}, beyond "
                    f"{MAX_MAGNITUDE:g}, the largest number a motion file holds (a position of the "
                    "capture plus its joint's offset, say); nothing was written")


def _meta(motion: Motion, key: str) -> str | None:
    value = motion.source.get(key)
    return value if isinstance(value, str) else None


def document_text(doc: Any) -> str:
    """``doc`` as the motion file's JSON text: objects and lists of objects one field or item
    a line (indented by one space a level), every other value (a channel's keys, a vector, a
    binary array) on one line.

    The same JSON as ``json.dumps(doc, indent=1)`` up to white space, but each one-line value
    goes through the standard library's C encoder in one call: a six-minute capture's keys
    are a few calls, not the pure-Python encoder's call per number that ``indent`` implies.

    Parameters
    ----------
    doc
        A JSON-ready document (dicts with string keys, lists, strings, numbers, booleans, None).
    """
    return "".join(document_pieces(doc))


#: :func:`document_pieces` encodes a long list this many items at a time.
PIECE_ITEMS = 512


def document_pieces(doc: Any, depth: int = 0) -> list[str]:
    """:func:`document_text` as pieces that join to it, each encoded by one short call
    (a long list :data:`PIECE_ITEMS` items at a time). A worker thread that writes a file
    piece by piece then lets other threads run between pieces: the C encoder holds Python's
    lock for the whole of one call, a whole motion's keys would be tenths of a second.

    With ``depth`` > 0: the pieces of ``doc`` as a value nested that deep (indented so),
    without the final newline.
    """
    out: list[str] = []
    _emit(doc, depth, out)
    if depth == 0:
        out.append("\n")
    return out


def _emit(value: Any, depth: int, out: list[str]) -> None:
    pad = "\n" + " " * (depth + 1)
    if isinstance(value, dict) and any(isinstance(v, (dict, list)) for v in value.values()):
        out.append("{")
        for i, (key, item) in enumerate(value.items()):
            out.append(("," if i else "") + pad + json.dumps(key) + ": ")
            _emit(item, depth + 1, out)
        out.append("\n" + " " * depth + "}")
    elif isinstance(value, list) and value and isinstance(value[0], dict):  # objects, sites (never keys)
        out.append("[")
        for i, item in enumerate(value):
            out.append(("," if i else "") + pad)
            _emit(item, depth + 1, out)
        out.append("\n" + " " * depth + "]")
    elif isinstance(value, list) and len(value) > PIECE_ITEMS:
        # json.dumps(value) in parts: "[" + the items' text joined by ", " + "]".
        out.append("[")
        for start in range(0, len(value), PIECE_ITEMS):
            out.append(("" if start == 0 else ", ") + json.dumps(value[start:start + PIECE_ITEMS])[1:-1])
        out.append("]")
    else:
        out.append(json.dumps(value))


def save_motion_json(
    motion: Motion,
    path: str | os.PathLike[str],
    name: str | None = None,
    description: str | None = None,
) -> None:
    """Write ``motion`` to ``path`` atomically (temporary file, then rename).

    Parameters
    ----------
    motion
        The motion to save (not modified).
    path
        The ``.json`` file to write (see :func:`write_atomic`).
    name, description
        As for :func:`motion_to_document`.
    """
    check_writable(motion)
    text = document_text(motion_to_document(motion, name, description))

    def write(tmp: Path) -> None:
        tmp.write_text(text, encoding="utf-8")

    write_atomic(path, write)
