"""Shared pieces of the ``emphasis`` subcommands: input loading (files or bundled demos'
names, ``--keys`` for BVH), rate flags, errors."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from app.cli.errors import CliError as CliError
from app.cli.errors import OneLineParser as OneLineParser
from engine.capture.contacts import limb_chain
from engine.capture.key_extraction import (
    DEFAULT_CAPTURE_KEYS,
    DEFAULT_POSE_DENSITY,
    ROTATION_TOLERANCE,
    KeySpec,
    parse_keys_mode,
)
from engine.demos import InputNotFoundError
from engine.demos import resolve_input as engine_resolve_input
from engine.edits.scopes import set_setting
from engine.errors import EmphasisError
from engine.formats.files import escaped
from engine.formats.io import load_motion, reading_notes, takes_animation, takes_keys
from engine.model.motion import Motion
from engine.model.planting import Hold
from engine.model.presets import PRESET_NAMES, with_preset


def add_rate_flags(parser: argparse.ArgumentParser) -> None:
    """``--t-rate``, ``--a-rate``, ``--shape-rate`` and ``--no-EFFECT`` switches."""
    group = parser.add_argument_group("emphasis (default: the file's settings)")
    group.add_argument("--preset", action="append", default=[], metavar="[OBJECT:]NAME",
                       help="strength preset (" + ", ".join(PRESET_NAMES) + ") for the figure and every "
                       "object's own rates, or OBJECT:NAME for one object (repeatable); the rate "
                       "flags below win over it")
    group.add_argument("--t-rate", type=float, metavar="T", help="time rate, 0..1")
    group.add_argument("--a-rate", type=float, metavar="A", help="angle rate, 0..1")
    group.add_argument("--shape-rate", type=float, metavar="R",
                       help="shape rate, >= 0 (paper Fig. 8: 0.02)")
    for effect in ("anticipation", "turn", "reaction", "stretch", "squash"):
        group.add_argument(f"--no-{effect}", action="store_true", help=f"switch {effect} off")
    group.add_argument("--preserve-volume", action="store_true",
                       help="volume-preserving squash and stretch (cross-section 1/sqrt(s))")
    group.add_argument("--beat-spacing", action="store_true",
                       help="spacing-independent emphasis: control points from the local beat")
    group.add_argument("--free-heading", action="store_true",
                       help="on a capture, emphasise the root's heading like any joint (the paper's) "
                       "instead of keeping the figure within 30 degrees of the capture's heading")
    plant = parser.add_argument_group("planted limbs (default: every foot contact of a capture planted)")
    plant.add_argument("--no-plant", action="store_true",
                       help="plant nothing: the emphasis may slide the feet (and the file's holds are off)")
    plant.add_argument("--unplant", action="append", default=[], metavar="OBJECT",
                       help="do not plant this effector's detected contacts (repeatable), e.g. LeftToeBase")
    plant.add_argument("--hold", action="append", default=[], metavar="OBJECT:FROM:TO", type=_hold,
                       help="keep OBJECT's far end where the unemphasised motion has it from frame FROM "
                       "to TO (repeatable; a hand on a wall)")


def _hold(text: str) -> Hold:
    name, sep, rest = text.rpartition(":")
    head, sep2, start = name.rpartition(":")
    try:
        if not sep or not sep2 or not head:
            raise ValueError
        return Hold(head, float(start), float(rest))
    except (ValueError, EmphasisError) as exc:
        detail = f": {exc}" if isinstance(exc, EmphasisError) else ""
        raise argparse.ArgumentTypeError(f"--hold {text!r}: expected OBJECT:FROM:TO with frame "
                                         f"numbers FROM <= TO{detail}") from None


def apply_planting_flags(motion: Motion, args: argparse.Namespace) -> Motion:
    """The motion with ``--no-plant``, ``--unplant`` and ``--hold`` applied.

    Raises
    ------
    CliError
        For an object the motion does not have, or one with no limb to plant.
    """
    planting = motion.planting
    names = set(motion.skeleton.names)
    for name in [*getattr(args, "unplant", []), *(h.effector for h in getattr(args, "hold", []))]:
        if name not in names:
            raise CliError(f"no object {name!r} in this motion (objects: {', '.join(motion.skeleton.names)})")
    for name in getattr(args, "unplant", []):
        planting = planting.with_limb(name, False)
    holds = getattr(args, "hold", [])
    if holds:
        for hold in holds:
            try:
                limb_chain(motion.skeleton, hold.effector)
            except EmphasisError as exc:
                raise CliError(f"--hold {hold.effector}: {exc}") from None
        planting = planting.with_holds([*planting.holds, *holds])
    if getattr(args, "no_plant", False):
        planting = planting.with_enabled(False)
    return motion if planting == motion.planting else motion.with_planting(planting)


def apply_rate_flags(motion: Motion, args: argparse.Namespace) -> Motion:
    """The motion with the command line's rates applied to the global settings and to
    every per-object override (a flag given on the command line wins everywhere)."""
    changes: dict[str, float | bool | str] = {}
    for name in ("t_rate", "a_rate", "shape_rate"):
        value = getattr(args, name, None)
        if value is not None:
            changes[name] = value
    for effect in ("anticipation", "turn", "reaction", "stretch", "squash"):
        if getattr(args, f"no_{effect}", False):
            changes[effect] = False
    if getattr(args, "preserve_volume", False):
        changes["preserve_volume"] = True
    if getattr(args, "beat_spacing", False):
        changes["spacing"] = "beat"
    if getattr(args, "free_heading", False):
        changes["bound_heading"] = False
    motion = apply_planting_flags(motion, args)
    motion = _apply_presets(motion, getattr(args, "preset", None) or [])
    if not changes:
        return motion
    # The studio's scope rules (engine.edits.scopes): the figure's settings, then every
    # object with its own rates, so a flag given on the command line wins everywhere.
    own = list(motion.overrides)
    try:
        for name, value in changes.items():
            motion = set_setting(motion, name, value)
            if own:
                motion = set_setting(motion, name, value, own)
    except EmphasisError as exc:
        raise CliError(str(exc)) from None
    return motion


def _apply_presets(motion: Motion, presets: list[str]) -> Motion:
    """``--preset NAME`` (the figure and every override) and ``--preset OBJECT:NAME``, in order."""
    for text in presets:
        obj, _, name = text.rpartition(":")
        if name not in PRESET_NAMES:
            raise CliError(f"--preset: unknown preset {name!r}; known: {', '.join(PRESET_NAMES)}")
        if obj and obj not in motion.skeleton.names:
            raise CliError(f"--preset: no object {obj!r} in the skeleton")
        motion = with_preset(motion, name, [obj] if obj else None)
        if not obj:
            for own in list(motion.overrides):
                motion = with_preset(motion, name, [own])
    return motion


def _keys_mode(text: str) -> KeySpec:
    try:
        return parse_keys_mode(text)
    except EmphasisError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_keys_flag(parser: argparse.ArgumentParser) -> None:
    """``--keys poses[:D]|auto|all|every:N`` (how dense BVH data becomes keys); None when not given.

    Every command that reads its input with :func:`load_input` takes it.
    """
    parser.add_argument(
        "--keys", type=_keys_mode, default=None, metavar="MODE",
        help="key extraction for BVH input only: poses (the default: whole-body key poses at the "
        "motion's steps, extremes and holds, shared by every channel), poses:D (key density D from 0, "
        f"coarse, to 1, fine; poses is poses:{DEFAULT_POSE_DENSITY:g}), auto (per channel: holds and "
        f"reversals plus as few keys as keep the curve within {ROTATION_TOLERANCE:g} degrees of the "
        "capture), all (every frame), every:N (every Nth frame)",
    )
    parser.add_argument(
        "--loop", action=argparse.BooleanOptionalAction, default=None,
        help="the clip loops (--loop) or plays once (--no-loop), whatever is found: by default a BVH or "
        "glTF clip whose last pose is its first (every joint within 1 degree, the root's travel free) "
        "loops, and a motion file loops when it says so; a loop's keys and emphasis wrap around the seam",
    )
    parser.add_argument(
        "--animation", default=None, metavar="NAME|INDEX",
        help="for glTF input (.gltf, .glb): the animation to read, by name or index (default: the first)",
    )


def resolve_input(path: str) -> Path:
    """The file ``path`` names: the file itself when it exists, else the bundled demo of that
    name (``emphasis demos`` lists them).

    Raises
    ------
    CliError
        When it is neither.
    """
    try:
        return engine_resolve_input(path)  # the one rule (engine.demos)
    except InputNotFoundError as exc:
        raise CliError(str(exc)) from None


def load_input(path: str, args: argparse.Namespace | None = None) -> Motion:
    """Load ``path`` (any readable format, or a bundled demo's name) with the ``--keys`` mode
    of ``args`` and apply its rate flags.

    Raises
    ------
    CliError
        For a missing file, or ``--keys`` given for input that is not BVH (a motion
        file's keys are its own: silently ignoring the flag would mislead).
    """
    source = resolve_input(path)
    keys = getattr(args, "keys", None)
    if keys is not None and not takes_keys(source):
        raise CliError(f"{path}: --keys {keys} applies to BVH and glTF input only; "
                       "a motion file keeps its own keys")
    animation = getattr(args, "animation", None)
    if animation is not None and not takes_animation(source):
        raise CliError(f"{path}: --animation {animation} applies to glTF input (.gltf, .glb) only")
    motion = load_motion(source, keys=keys or parse_keys_mode(DEFAULT_CAPTURE_KEYS), animation=animation,
                         loop=getattr(args, "loop", None))
    command = getattr(args, "command", None)
    for note in reading_notes(motion):
        # What the reader read differently from the file's literal values (glTF scale noise, key
        # time jitter, CUBICSPLINE sampled): one line each, the command goes on.
        print(f"emphasis{' ' + command if command else ''}: note: {escaped(str(source))}: {escaped(note)}",
              file=sys.stderr)
    return apply_rate_flags(motion, args) if args is not None else motion
