"""Open any supported motion file by its extension."""

from __future__ import annotations

import os
from pathlib import Path

from engine.capture.key_extraction import DEFAULT_CAPTURE_KEYS
from engine.errors import MotionFileError
from engine.formats.bvh import load_bvh
from engine.formats.motion_json import load_motion_json
from engine.model.motion import Motion

#: Extensions :func:`load_motion` reads.
READABLE = (".json", ".bvh", ".gltf", ".glb")
#: Extensions of dense files the keys mode applies to (a glTF file only when it is dense).
KEYED = (".bvh", ".gltf", ".glb")


def reading_notes(motion: Motion) -> tuple[str, ...]:
    """The reader's notes on ``motion``: one line each, what it read differently from the
    file's literal values (a glTF file's scale noise, key time jitter, CUBICSPLINE curves
    sampled; ``docs/bvh.md``). Empty for most files; the CLI prints them on stderr, the
    studio in its status bar."""
    notes = motion.source.get("notes", ())
    return tuple(str(n) for n in notes) if isinstance(notes, (tuple, list)) else ()


def load_motion(path: str | os.PathLike[str], keys: str = DEFAULT_CAPTURE_KEYS,
                animation: str | None = None, loop: bool | None = None) -> Motion:
    """Load a motion from ``path``, dispatching on its extension.

    Parameters
    ----------
    path
        A ``.json`` (``docs/file-format.md``), ``.bvh``, ``.gltf`` or ``.glb`` file.
    keys
        The key extraction mode for dense files (BVH, resampled glTF): ``"poses"`` (the
        default), ``"poses:D"``, ``"auto"``, ``"all"`` or
        ``"every:N"`` (see :mod:`engine.capture.key_extraction`); JSON files ignore it.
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
    if suffix in (".gltf", ".glb"):
        from engine.formats.gltf_import import load_gltf

        return load_gltf(path, keys, animation, loop=loop)
    if animation is not None:
        raise MotionFileError(str(path), "", f"a {suffix or 'motion'} file has one animation; "
                              f"choosing one (animation {animation!r}) applies to glTF files only")
    if suffix == ".json":
        motion = load_motion_json(path)
        return motion if loop is None else motion.with_loop(loop)
    if suffix == ".bvh":
        return load_bvh(path, keys, loop)
    raise MotionFileError(
        str(path), "", f"unknown file type {suffix or '(none)'!r}; readable: {', '.join(READABLE)}"
    )

