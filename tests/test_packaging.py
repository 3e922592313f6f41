"""The wheel carries every package and the package data (shaders, demo motions).

``setup.py`` finds the packages under ``engine/`` and ``app/`` and adds the two data
packages that ``pyproject.toml`` maps to the top-level ``shaders/`` and
``resources/motions/`` folders. The wheel itself is built, installed and run by
``.ci/check_wheel`` (``make test``).
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
from importlib.resources import files
from pathlib import Path

from app.render.shaders import SHADER_DIR, known_programs
from engine.demos import MOTIONS_DIR, demo_names

ROOT = Path(__file__).resolve().parent.parent
CONFIG = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
SETUPTOOLS = CONFIG["tool"]["setuptools"]


def test_every_package_in_the_tree_and_the_data_packages_are_built() -> None:
    found = {".".join(p.parent.relative_to(ROOT).parts)
             for top in ("engine", "app") for p in (ROOT / top).rglob("__init__.py")}
    listed = subprocess.run(
        [sys.executable, "-c", "import setuptools, sys\n"
         "setuptools.setup = lambda **kw: print('\\n'.join(kw['packages']))\n"
         "sys.argv = ['setup.py']\nexec(open('setup.py').read())"],
        cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    assert sorted(listed) == sorted(found | {"engine.motions", "app.render.glsl"})
    assert "packages" not in SETUPTOOLS  # setup.py's list, not a second one to keep in step


def test_the_data_packages_are_the_top_level_folders() -> None:
    assert SETUPTOOLS["package-dir"] == {"engine.motions": "resources/motions", "app.render.glsl": "shaders"}
    assert SETUPTOOLS["package-data"] == {"engine.motions": ["*.json"], "app.render.glsl": ["*.glsl"]}
    assert (ROOT / "resources" / "motions" / "__init__.py").is_file()
    assert (ROOT / "shaders" / "__init__.py").is_file()


def test_data_is_found_through_importlib_resources() -> None:
    assert MOTIONS_DIR == Path(str(files("engine.motions")))
    # A source checkout uses its own shaders/ (an editable install may point at another checkout).
    assert SHADER_DIR in (Path(str(files("app.render.glsl"))), ROOT / "shaders")
    assert demo_names() and sorted(demo_names()) == sorted(p.stem for p in MOTIONS_DIR.glob("*.json"))
    assert known_programs() == sorted(p.stem for p in (ROOT / "shaders").glob("*.glsl"))
    assert {"box", "grid", "blit"} <= set(known_programs())


def test_the_entry_points() -> None:
    assert CONFIG["project"]["scripts"] == {"emphasis": "app.cli.main:main"}
    assert CONFIG["project"]["gui-scripts"] == {"emphasis-studio": "app.launch:main"}


def test_make_test_runs_the_wheel_check() -> None:
    makefile = (ROOT / "Makefile").read_text(encoding="utf-8")
    test_recipe = makefile.split("\ntest:", 1)[1].split("\n\n", 1)[0]
    assert "wheel-check" in test_recipe
    check = (ROOT / ".ci" / "check_wheel").read_text(encoding="utf-8")
    for command in ("emphasis\" --version", "emphasis\" demos", "render arch-and-spread -o x.png",
                    "studio --first-paint-exit", "xvfb-run", "set -euo pipefail"):
        assert command in check
