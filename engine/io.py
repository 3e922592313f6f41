"""Open any supported motion file by its extension."""

from __future__ import annotations

import os
from pathlib import Path

from engine.errors import MotionFileError
from engine.motion import Motion
from engine.motion_json import load_motion_json

#: Extensions :func:`load_motion` reads.
READABLE = (".json",)


def load_motion(path: str | os.PathLike[str]) -> Motion:
    """Load a motion from ``path``, dispatching on its extension.

    Raises
    ------
    MotionFileError
        For an unknown extension or any problem in the file.
    """
    suffix = Path(path).suffix.lower()
    if suffix == ".json":
        return load_motion_json(path)
    raise MotionFileError(
        str(path), "", f"unknown file type {suffix or '(none)'!r}; readable: {', '.join(READABLE)}"
    )
