"""Open any supported motion file by its extension."""

from __future__ import annotations

import os
from pathlib import Path

from engine.capture.key_extraction import DEFAULT_CAPTURE_KEYS, parse_keys_mode
from engine.capture.keying import capture_loops, rekey
from engine.errors import MotionFileError
from engine.formats.bvh import load_bvh
from engine.formats.motion_json import load_motion_json
from engine.model.loops import keys_loop
from engine.model.motion import Motion

#: Extensions :func:`load_motion` reads.
READABLE = (".json", ".bvh", ".gltf", ".glb")
#: Extensions of dense files the keys mode applies to (a glTF file only when it is dense).
KEYED = (".bvh", ".gltf", ".glb")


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
        default) finds it for BVH and glTF (:func:`engine.capture.keying.capture_loops` on a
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

        return _gltf_loop(load_gltf(path, keys, animation), keys, loop)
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


def _gltf_loop(motion: Motion, keys: str, loop: bool | None) -> Motion:
    """A motion read from glTF with its loop found (``loop`` None) or set; a looping capture
    keyed by key poses is keyed again across its seam (:func:`engine.capture.keying.rekey`)."""
    cap = motion.capture
    if loop is None:
        if cap is not None:
            loop = capture_loops(motion.skeleton, cap.rotations, cap.translations, cap.frames.size,
                                 cap.calibration_frames)
        else:
            loop = keys_loop(motion)
    motion = motion.with_loop(loop)
    if loop and cap is not None:
        spec = parse_keys_mode(keys)
        if spec.mode == "poses":
            motion = rekey(motion, spec)
    return motion
