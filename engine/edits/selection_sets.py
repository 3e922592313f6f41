"""Selection sets: the current object and channel selection kept under a name, to recall
later (Blender's selection sets add-on, the Maya quick select sets).

A :class:`SelectionSet` is a name, object names and channel keys; a collection of sets is
a tuple in the order they were made. The studio keeps them in its settings as the JSON
:func:`sets_to_json` writes; :func:`sets_from_json` reads it back with one clear error
naming the place.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

from engine.errors import EditError
from engine.model.motion import ChannelKey, Motion
from engine.model.skeleton import AXES


@dataclass(frozen=True)
class SelectionSet:
    """A named selection: ``objects`` (skeleton names) and ``channels`` ((object, axis))."""

    name: str
    objects: tuple[str, ...] = ()
    channels: tuple[ChannelKey, ...] = ()

    def __post_init__(self) -> None:
        if not self.name.strip():
            raise EditError("a selection set needs a name")


def saved(sets: tuple[SelectionSet, ...], new: SelectionSet) -> tuple[SelectionSet, ...]:
    """``sets`` with ``new`` added, or replacing the set of the same name (in its place)."""
    if any(s.name == new.name for s in sets):
        return tuple(new if s.name == new.name else s for s in sets)
    return (*sets, new)


def deleted(sets: tuple[SelectionSet, ...], name: str) -> tuple[SelectionSet, ...]:
    """``sets`` without the set called ``name`` (unchanged when there is none)."""
    return tuple(s for s in sets if s.name != name)


def named(sets: Iterable[SelectionSet], name: str) -> SelectionSet:
    """The set called ``name``.

    Raises
    ------
    engine.errors.EditError
        When there is none.
    """
    for s in sets:
        if s.name == name:
            return s
    raise EditError(f"no selection set called {name!r}")


def capture(name: str, objects: Iterable[str], channels: Iterable[ChannelKey]) -> SelectionSet:
    """A set of the given selection (duplicates dropped, order kept)."""
    return SelectionSet(name.strip(), tuple(dict.fromkeys(objects)), tuple(dict.fromkeys(channels)))


def recalled(selection_set: SelectionSet, motion: Motion) -> tuple[tuple[str, ...], tuple[ChannelKey, ...]]:
    """What recalling ``selection_set`` on ``motion`` selects: its objects the skeleton has
    (skeleton order) and its channels the motion has; a set saved on another rig selects
    what it can."""
    names = set(selection_set.objects)
    objects = tuple(n for n in motion.skeleton.names if n in names)
    channels = tuple(k for k in selection_set.channels if k in motion.rotations)
    return objects, channels


def sets_to_json(sets: Iterable[SelectionSet]) -> str:
    """The sets as JSON (a list of ``{"name", "objects", "channels": ["obj.x", ...]}``)."""
    return json.dumps([{"name": s.name, "objects": list(s.objects),
                        "channels": [f"{o}.{a}" for o, a in s.channels]} for s in sets])


def sets_from_json(text: str, where: str = "selection sets") -> tuple[SelectionSet, ...]:
    """Read :func:`sets_to_json`'s text.

    Raises
    ------
    engine.errors.EditError
        Naming ``where``, the place (``[2].channels[0]``) and the problem.
    """
    try:
        raw: Any = json.loads(text)
    except json.JSONDecodeError as exc:
        raise EditError(f"{where}: line {exc.lineno}: not JSON ({exc.msg})") from None
    if not isinstance(raw, list):
        raise EditError(f"{where}: expected a list of selection sets")
    out: list[SelectionSet] = []
    for i, item in enumerate(raw):
        place = f"{where}: [{i}]"
        if not isinstance(item, dict) or not isinstance(item.get("name"), str) or not item["name"].strip():
            raise EditError(f"{place}: expected an object with a non-empty \"name\"")
        objects = item.get("objects", [])
        if not isinstance(objects, list) or not all(isinstance(o, str) for o in objects):
            raise EditError(f"{place}.objects: expected a list of object names")
        channels: list[ChannelKey] = []
        for j, text_key in enumerate(item.get("channels", [])):
            obj, dot, axis = str(text_key).rpartition(".") if isinstance(text_key, str) else ("", "", "")
            if not dot or not obj or axis not in AXES:
                raise EditError(f"{place}.channels[{j}]: expected \"object.axis\" with axis x, y or z, "
                                f"found {text_key!r}")
            channels.append((obj, axis))
        out.append(SelectionSet(item["name"].strip(), tuple(objects), tuple(channels)))
    return tuple(out)
