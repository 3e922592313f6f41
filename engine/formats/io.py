"""Open any supported motion file by its extension."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Literal

from engine.capture.key_extraction import DEFAULT_CAPTURE_KEYS, KeySpec
from engine.errors import MotionFileError
from engine.formats.motion_json import load_motion_json
from engine.model.motion import Motion

#: The format of each extension :func:`load_motion` reads: the one table every reader choice
#: (the CLI's flag checks, the studio's open dialogs) consults.
FORMATS: dict[str, Literal["json", "bvh", "gltf"]] = {".json": "json", ".bvh": "bvh", ".gltf": "gltf",
                                                      ".glb": "gltf"}
#: Extensions :func:`load_motion` reads.
READABLE = tuple(FORMATS)
#: Extensions of dense files the keys mode applies to (a glTF file only when it is dense).
KEYED = tuple(suffix for suffix, kind in FORMATS.items() if kind in ("bvh", "gltf"))
#: Extensions of files with several animations to choose from.
ANIMATED = tuple(suffix for suffix, kind in FORMATS.items() if kind == "gltf")


def motion_format(path: str | os.PathLike[str]) -> Literal["json", "bvh", "gltf"] | None:
    """The format :func:`load_motion` reads ``path`` as, by its extension (None: unreadable)."""
    return FORMATS.get(Path(path).suffix.lower())


def takes_keys(path: str | os.PathLike[str]) -> bool:
    """Whether a keys mode applies to ``path`` (dense input: BVH, glTF)."""
    return Path(path).suffix.lower() in KEYED


def takes_animation(path: str | os.PathLike[str]) -> bool:
    """Whether an animation can be chosen in ``path`` (glTF)."""
    return Path(path).suffix.lower() in ANIMATED


def reading_notes(motion: Motion) -> tuple[str, ...]:
    """The reader's notes on ``motion``: one line each, what it read differently from the
    file's literal values (a glTF file's scale noise, key time jitter, CUBICSPLINE curves
    sampled; ``docs/bvh.md``). Empty for most files; the CLI prints them on stderr, the
    studio in its status bar."""
    notes = motion.source.get("notes", ())
    return tuple(str(n) for n in notes) if isinstance(notes, (tuple, list)) else ()


def load_motion(path: str | os.PathLike[str], keys: str | KeySpec = DEFAULT_CAPTURE_KEYS,
                animation: str | None = None, loop: bool | None = None) -> Motion:
    """Load a motion from ``path``, dispatching on its extension.

    Parameters
    ----------
    path
        A ``.json`` (``docs/file-format.md``), ``.bvh``, ``.gltf`` or ``.glb`` file.
    keys
        The key extraction mode for dense files (BVH, resampled glTF): ``"poses"`` (the
        default), ``"poses:D"``, ``"auto"``, ``"all"`` or
        ``"every:N"`` (see :mod:`engine.capture.key_extraction`), or the parsed
        :class:`~engine.capture.key_extraction.KeySpec` (passed on as it is, not printed and
        parsed again); JSON files ignore it.
    animation
        For glTF: the animation's name or index (``None``: the first); others refuse it.
    loop
        Whether the clip loops (``Motion.loop``), overriding what is found: None (the
        default) finds it for BVH and glTF (:func:`engine.capture.keying.capture_loop_kind` on a
        capture, :func:`engine.model.loops.keys_loop` on keyframes) and reads it from a
        motion file (which says it, or does not loop).

    Returns
    -------
    Motion
        The validated motion.

    Raises
    ------
    MotionFileError
        For an unknown extension or any problem in the file.
    """
    suffix = Path(path).suffix.lower()
    kind = motion_format(path)
    if kind == "gltf":
        # Imported on first use: the glTF reader is slow to import and most input is not glTF
        # (an import cost, not a cycle).
        from engine.formats.gltf_import import load_gltf

        return load_gltf(path, keys, animation, loop=loop)
    if animation is not None:
        raise MotionFileError(str(path), "", f"a {suffix or 'motion'} file has one animation; "
                              f"choosing one (animation {animation!r}) applies to glTF files only")
    if kind == "json":
        motion = load_motion_json(path)
        return motion if loop is None else motion.with_loop(loop)
    if kind == "bvh":
        # Imported on first use, as the glTF reader: the BVH reader pulls in the capture keying
        # (an import cost on the studio's start-up, which opens JSON files; not a cycle).
        from engine.formats.bvh import load_bvh

        return load_bvh(path, keys, loop)
    raise MotionFileError(
        str(path), "", f"unknown file type {suffix or '(none)'!r}; readable: {', '.join(READABLE)}"
    )

