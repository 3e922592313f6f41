"""The bundled demo motions in ``resources/motions/``.

They ship as package data: ``pyproject.toml`` maps that folder to the package
``engine.motions``, so a wheel (or any non-editable install) carries them and they are
found through their package's import spec, not by walking up from this file.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

from engine.errors import EmphasisError
from engine.formats.motion_json import load_motion_json
from engine.model.motion import Motion


def _package_folder(package: str) -> Path:
    """The folder of data package ``package`` (installed on disk, as pip installs wheels)."""
    # The package's own folder from its import spec (where importlib.resources.files finds it,
    # without importing importlib.resources and zipfile at every start).
    spec = importlib.util.find_spec(package)
    locations = list(spec.submodule_search_locations or []) if spec is not None else []
    root = Path(locations[0]) if locations else None
    if root is None or not root.is_dir():
        raise RuntimeError(f"the package data {package!r} is not a folder on disk ({root or 'not found'}); "
                           "reinstall emphasis-studio from its wheel or source")
    return root


MOTIONS_DIR = _package_folder("engine.motions")
#: The demo ``make run`` opens: the paper's Fig. 7.
DEFAULT_DEMO = "arch-and-spread"


def demo_names() -> list[str]:
    """Names of the bundled motions, the paper's two examples first, then alphabetical."""
    names = sorted(p.stem for p in MOTIONS_DIR.glob("*.json"))
    first = [n for n in ("arch-and-spread", "punch") if n in names]
    return first + [n for n in names if n not in first]


def demo_path(name: str) -> Path:
    """Path of bundled motion ``name``; ``KeyError`` lists the known names."""
    path = MOTIONS_DIR / f"{name}.json"
    if not path.is_file():
        raise KeyError(f"no demo {name!r}; known: {', '.join(demo_names())}")
    return path


def load_demo(name: str) -> Motion:
    """Load bundled motion ``name``."""
    return load_motion_json(demo_path(name))


class InputNotFoundError(EmphasisError):
    """A command line's input names neither an existing file nor a bundled demo."""


def demo_named(word: str) -> str | None:
    """The bundled demo ``word`` names when it is no existing file but a demo's name, else None:
    the one rule by which the CLI, the studio and the launcher read a demo name as input (a
    file of that name in the working folder wins)."""
    if Path(word).exists() or word not in demo_names():
        return None
    return word


def resolve_input(word: str) -> Path:
    """The file ``word`` names: the file itself when it exists, else the bundled demo of that
    name (:func:`demo_named`).

    Raises
    ------
    InputNotFoundError
        When it is neither (naming the known demos unless ``word`` looks like a path).
    """
    if Path(word).exists():
        return Path(word)
    if word in demo_names():
        return demo_path(word)
    if Path(word).suffix or "/" in word:
        raise InputNotFoundError(f"{word}: no such file")
    raise InputNotFoundError(f"{word}: no such file, nor a bundled demo (known: {', '.join(demo_names())})")
