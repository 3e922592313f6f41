"""Strength presets (beyond the paper): subtle, cartoony and extreme rates.

The paper's rates scale the control points' offsets: an anticipation or reaction
point moves the angle by ``a_rate / 2`` of the neighbouring move (equations 2 and 4), a
turn by ``a_rate / 2`` of the key's prominence over its neighbours (equation 6). So
``a_rate / 2`` is the exaggeration as a fraction of the motion it exaggerates.

The presets sit on either side of the perception result they draw on: Hyde, Carter,
Kiesler and Hodgins, "Perceptual effects of damped and exaggerated facial motion in
animated characters", IEEE FG 2013 (doi:10.1109/FG.2013.6553775), exaggerated and damped
tracked motion in 10% steps up to 40% and found that changes of about 20% from the
original are where viewers' judgements (likeability, intelligence) start to differ.

- **subtle**: 10% exaggeration (a_rate 0.2), below that threshold: the motion reads as
  the same performance, livelier;
- **cartoony**: 30% (a_rate 0.6), past it: clearly stylised; the shape rate of the
  paper's Fig. 8 (0.02);
- **extreme**: 50% (a_rate 1.0, the paper's maximum), t_rate 1.0 and a larger shape rate.

A preset sets the three rates only; the effect switches and the other options stay.

**User presets** (:class:`UserPreset`) are named files in the user's config folder holding
all rates and switches and the per-object overrides (:func:`save_preset_file`,
:func:`load_preset_file`). **Body-part presets** (:data:`BODY_PARTS`) give the current rates
to just the arms, legs, spine or root, found by the words of the objects' names.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from engine.errors import MotionFileError, SettingsError
from engine.model.motion import Motion
from engine.model.settings import EFFECTS, RATE_FIELDS, EmphasisSettings

#: name -> (t_rate, a_rate, shape_rate).
PRESETS: dict[str, tuple[float, float, float]] = {
    "subtle": (0.3, 0.2, 0.0),
    "cartoony": (0.6, 0.6, 0.02),
    "extreme": (1.0, 1.0, 0.05),
}
PRESET_NAMES: tuple[str, ...] = tuple(PRESETS)


def exaggeration(settings: EmphasisSettings) -> float:
    """The angle exaggeration of ``settings`` as a fraction of the move it exaggerates (a_rate / 2)."""
    return settings.a_rate / 2.0


def preset_settings(settings: EmphasisSettings, name: str) -> EmphasisSettings:
    """``settings`` with the rates of preset ``name`` (switches and options unchanged).

    Raises
    ------
    engine.errors.SettingsError
        For an unknown preset name.
    """
    if name not in PRESETS:
        raise SettingsError(f"unknown preset {name!r}; known: {', '.join(PRESET_NAMES)}")
    t_rate, a_rate, shape_rate = PRESETS[name]
    return settings.updated(t_rate=t_rate, a_rate=a_rate, shape_rate=shape_rate)


def matching_preset(settings: EmphasisSettings) -> str | None:
    """The preset whose rates ``settings`` has, or None."""
    rates = (settings.t_rate, settings.a_rate, settings.shape_rate)
    return next((name for name, values in PRESETS.items() if values == rates), None)


def with_preset(motion: Motion, name: str, targets: Sequence[str] | None = None) -> Motion:
    """``motion`` with preset ``name`` applied to the figure's settings (``targets`` None;
    objects with their own rates keep theirs) or to each named object's own settings
    (its override, or a copy of the figure's).

    Returns
    -------
    Motion
        A new motion (``motion`` is not modified); ``motion`` itself when nothing changes.
    """
    if targets is None:
        wanted = preset_settings(motion.settings, name)
        return motion if wanted == motion.settings else motion.with_settings(wanted)
    for obj in targets:
        own = preset_settings(motion.settings_for(obj), name)
        if obj not in motion.overrides or own != motion.overrides[obj]:
            motion = motion.with_override(obj, own)
    return motion


# -- user presets: named files of rates, switches and per-object overrides ----------------

#: The version of the user preset file (``{"format": "emphasis-preset", "version": 1, ...}``).
PRESET_FILE_FORMAT, PRESET_FILE_VERSION = "emphasis-preset", 1
#: The extension of user preset files in the user's config folder.
PRESET_SUFFIX = ".preset.json"


@dataclass(frozen=True)
class UserPreset:
    """A named emphasis setup: the figure's ``settings`` (all rates and switches) and the
    per-object ``overrides`` (object name -> settings) of the motion it was saved from."""

    name: str
    settings: EmphasisSettings
    overrides: Mapping[str, EmphasisSettings] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.name.strip():
            raise SettingsError("a preset needs a name")
        object.__setattr__(self, "overrides", MappingProxyType(dict(self.overrides)))


def preset_of(motion: Motion, name: str) -> UserPreset:
    """The user preset holding ``motion``'s settings and overrides, called ``name``."""
    return UserPreset(name.strip(), motion.settings, dict(motion.overrides))


def with_user_preset(motion: Motion, preset: UserPreset) -> Motion:
    """``motion`` with the preset's figure settings, and the preset's overrides on the
    objects ``motion`` has (other objects lose their own rates; overrides for objects the
    skeleton lacks are skipped: a preset saved on another rig). ``motion`` itself when
    nothing changes."""
    names = set(motion.skeleton.names)
    wanted = {obj: s for obj, s in preset.overrides.items() if obj in names}
    if motion.settings == preset.settings and dict(motion.overrides) == wanted:
        return motion
    out = motion.with_settings(preset.settings)
    for obj in list(out.overrides):
        if obj not in wanted:
            out = out.with_override(obj, None)
    for obj, settings in wanted.items():
        out = out.with_override(obj, settings)
    return out


def preset_file_name(name: str) -> str:
    """The file a preset called ``name`` is saved in: the name with characters other than
    letters, digits, ``-``, ``_`` and space replaced by ``_``, plus :data:`PRESET_SUFFIX`."""
    safe = re.sub(r"[^\w\- ]", "_", name.strip()) or "preset"
    return safe + PRESET_SUFFIX


def preset_to_dict(preset: UserPreset) -> dict[str, Any]:
    """The preset file's JSON document."""
    return {"format": PRESET_FILE_FORMAT, "version": PRESET_FILE_VERSION, "name": preset.name,
            "settings": preset.settings.to_dict(),
            "overrides": {obj: s.to_dict() for obj, s in preset.overrides.items()}}


def save_preset_file(path: Path, preset: UserPreset) -> None:
    """Write ``preset`` to ``path`` (a temporary file, then renamed over it).

    Raises
    ------
    OSError
        When the folder cannot be written.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.name}.{os.getpid()}.part")
    temporary.write_text(json.dumps(preset_to_dict(preset), indent=2) + "\n", encoding="utf-8")
    os.replace(temporary, path)


def load_preset_file(path: Path) -> UserPreset:
    """Read a preset file :func:`save_preset_file` wrote.

    Raises
    ------
    engine.errors.MotionFileError
        Naming the file, the place (``settings.a_rate``) and the problem: not JSON, not a
        preset, an unknown field, a value out of range.
    OSError
        When the file cannot be read.
    """
    where = str(path)
    text = Path(path).read_text(encoding="utf-8")
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise MotionFileError(where, f"line {exc.lineno}", f"not JSON ({exc.msg})") from None
    if not isinstance(doc, dict) or doc.get("format") != PRESET_FILE_FORMAT:
        raise MotionFileError(where, "format", f"not an emphasis preset (expected \"format\": "
                                               f"\"{PRESET_FILE_FORMAT}\")")
    if doc.get("version") != PRESET_FILE_VERSION:
        raise MotionFileError(where, "version", f"unsupported preset version {doc.get('version')!r} "
                                                f"(this program reads {PRESET_FILE_VERSION})")
    unknown = set(doc) - {"format", "version", "name", "settings", "overrides"}
    if unknown:
        raise MotionFileError(where, "", f"unknown field {sorted(unknown)[0]!r}")
    name = doc.get("name")
    if not isinstance(name, str) or not name.strip():
        raise MotionFileError(where, "name", "expected a non-empty string")
    settings = settings_from_dict(doc.get("settings", {}), where, "settings")
    raw = doc.get("overrides", {})
    if not isinstance(raw, dict):
        raise MotionFileError(where, "overrides", "expected an object of object name -> settings")
    overrides = {str(obj): settings_from_dict(value, where, f"overrides.{obj}") for obj, value in raw.items()}
    return UserPreset(name.strip(), settings, overrides)


def settings_from_dict(value: Any, where: str, place: str) -> EmphasisSettings:
    """:meth:`EmphasisSettings.to_dict`'s form read back (missing fields take the defaults).

    Raises
    ------
    engine.errors.MotionFileError
        Naming ``where`` (the file), ``place`` and the problem.
    """
    if not isinstance(value, dict):
        raise MotionFileError(where, place, "expected an object of settings")
    known = {*RATE_FIELDS, "effects", "preserve_volume", "spacing", "bound_heading"}
    changes: dict[str, Any] = {}
    for key, item in value.items():
        if key not in known:
            raise MotionFileError(where, f"{place}.{key}", "unknown setting")
        if key == "effects":
            if not isinstance(item, dict):
                raise MotionFileError(where, f"{place}.effects", "expected an object of effect switches")
            for effect, on in item.items():
                if effect not in EFFECTS or not isinstance(on, bool):
                    raise MotionFileError(where, f"{place}.effects.{effect}",
                                          "expected a known effect set to true or false")
                changes[effect] = on
        elif key in RATE_FIELDS and (isinstance(item, bool) or not isinstance(item, (int, float))):
            raise MotionFileError(where, f"{place}.{key}", f"expected a number, found {item!r}")
        else:
            changes[key] = item
    try:
        return EmphasisSettings().updated(**changes)
    except SettingsError as exc:
        raise MotionFileError(where, place, str(exc)) from None


# -- body-part presets: the current rates on just the arms, legs, spine or root -----------

#: Name tokens of each body part (matched case-insensitively against the words of an object's
#: name: ``LeftForeArm`` -> left, fore, arm; ``upper_arm_l`` -> upper, arm, l; ``b_LeftLeg01`` ->
#: b, left, leg, 01). Names on the demos, CMU/BVH rigs, glTF rigs (cesium-man, fox).
BODY_PARTS: dict[str, frozenset[str]] = {
    "arms": frozenset({"arm", "forearm", "upperarm", "shoulder", "clavicle", "collar", "elbow", "hand",
                       "wrist", "finger", "fingers", "thumb", "index", "palm"}),
    "legs": frozenset({"leg", "upleg", "thigh", "shin", "calf", "knee", "foot", "ankle", "toe", "toes",
                       "toebase"}),
    "spine": frozenset({"spine", "back", "lowerback", "chest", "torso", "neck", "head", "abdomen"}),
    "root": frozenset({"root", "hips", "hip", "pelvis", "waist"}),
}
BODY_PART_NAMES: tuple[str, ...] = tuple(BODY_PARTS)
_SIDES = frozenset({"l", "r", "left", "right"})
_WORDS = re.compile(r"[A-Z]+(?=[A-Z][a-z])|[A-Z]?[a-z]+|[A-Z]+|\d+")


def name_words(name: str) -> tuple[str, ...]:
    """The lower-case words of an object name (split at case changes, digits, ``_``, ``.``)."""
    return tuple(word.lower() for word in _WORDS.findall(name))


def body_part_of(name: str) -> str | None:
    """The body part an object called ``name`` belongs to, or None. A sided hip
    (``LHipJoint``) is a leg; arms and legs are judged before the spine and the root."""
    words = set(name_words(name))
    sided = bool(words & _SIDES)
    if words & BODY_PARTS["arms"]:
        return "arms"
    if words & BODY_PARTS["legs"] or ("hip" in words and sided):
        return "legs"
    if words & BODY_PARTS["spine"]:
        return "spine"
    if words & BODY_PARTS["root"] and not sided:
        return "root"
    return None


def body_part_objects(motion: Motion, part: str) -> tuple[str, ...]:
    """The objects of ``motion`` in body part ``part`` (skeleton order). For ``root`` with
    no object named like one, the topmost object whose rotation keys move (else the
    topmost keyed one).

    Raises
    ------
    engine.errors.SettingsError
        For an unknown part name.
    """
    if part not in BODY_PARTS:
        raise SettingsError(f"unknown body part {part!r}; known: {', '.join(BODY_PART_NAMES)}")
    names = motion.skeleton.names
    chosen = tuple(n for n in names if body_part_of(n) == part)
    if part == "root" and not chosen:
        # The topmost object whose rotation keys move (a glTF file's fixed Z_UP / Armature
        # nodes above the rig are skipped), else the topmost keyed one.
        moving = {obj for (obj, _axis), c in motion.rotations.items() if np.ptp(c.values) > 0.0}
        keyed = {obj for obj, _axis in motion.rotations}
        chosen = (tuple(n for n in names if n in moving) or tuple(n for n in names if n in keyed))[:1]
    return chosen


def with_rates_on(motion: Motion, objects: Sequence[str], settings: EmphasisSettings) -> Motion:
    """``motion`` with the emphasis of ``settings`` on just ``objects`` (a body-part preset):
    each of them gets ``settings`` as its own, the figure gets ``settings`` with all three
    rates 0 (no emphasis elsewhere: at ``a_rate`` 0 a ``t_rate`` still inserts holds; the
    switches are kept); other objects keep their own rates, so parts applied one after the
    other add up (arms, then legs). ``motion`` itself when nothing changes."""
    chosen = set(objects)
    figure = settings.updated(t_rate=0.0, a_rate=0.0, shape_rate=0.0)
    out = motion if motion.settings == figure else motion.with_settings(figure)
    for obj in motion.skeleton.names:
        if obj in chosen and out.overrides.get(obj) != settings:
            out = out.with_override(obj, settings)
    return out
