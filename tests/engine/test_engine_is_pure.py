"""engine/ must stay free of Qt, pyqtgraph and OpenGL, so it runs headless anywhere."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ENGINE = Path(__file__).resolve().parents[2] / "engine"
FORBIDDEN = ("PySide6", "PyQt5", "PyQt6", "pyqtgraph", "moderngl", "OpenGL", "app")


def test_no_forbidden_imports_in_source() -> None:
    offenders = []
    for path in sorted(ENGINE.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            names: list[str] = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            for name in names:
                if name.split(".")[0] in FORBIDDEN:
                    offenders.append(f"{path.name}:{node.lineno}: {name}")
    assert offenders == []


def test_importing_every_engine_module_loads_no_gui_package() -> None:
    modules = [".".join(("engine", *p.relative_to(ENGINE).with_suffix("").parts))
               for p in sorted(ENGINE.rglob("*.py")) if p.stem != "__init__"]
    code = (
        "import sys, importlib\n"
        f"for m in {modules!r}: importlib.import_module(m)\n"
        f"bad = [m for m in sys.modules if m.split('.')[0] in {FORBIDDEN[:-1]!r}]\n"
        "print(','.join(bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_engine_imports_only_numpy_and_the_standard_library() -> None:
    # The house rule is positive ("numpy only": Blender ships no scipy): scipy, matplotlib,
    # Pillow, imageio or pygltflib in engine/ would break it as surely as Qt.
    allowed = {"numpy", "engine", *sys.stdlib_module_names}
    imported = set()
    for path in sorted(ENGINE.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                imported |= {(path.name, a.name.split(".")[0]) for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                imported.add((path.name, node.module.split(".")[0]))
    assert sorted(f"{file}: {name}" for file, name in imported if name not in allowed) == []
    assert {name for _, name in imported} >= {"numpy", "engine"}  # the walk sees imports


def test_every_engine_module_imports_and_runs_without_scipy() -> None:
    # As inside Blender: scipy cannot be imported at all. Importing every module, then
    # reading and emphasising a capture with every keys mode and the cartoon filter.
    modules = [".".join(("engine", *p.relative_to(ENGINE).with_suffix("").parts))
               for p in sorted(ENGINE.rglob("*.py")) if p.stem != "__init__"]
    code = (
        "import sys, importlib, importlib.abc\n"
        "class NoScipy(importlib.abc.MetaPathFinder):\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name.split('.')[0] == 'scipy': raise ImportError('no scipy here')\n"
        "sys.meta_path.insert(0, NoScipy())\n"
        f"for m in {modules!r}: importlib.import_module(m)\n"
        "import numpy as np\n"
        "from engine.formats.bvh import parse_bvh, motion_from_bvh\n"
        "from engine.method.emphasis import emphasize, sample\n"
        "from engine.method.caf import cartoon_filter, cartoon_filter_many, dominant_sigmas\n"
        f"text = {_walk_bvh()!r}\n"
        "for keys in ('poses', 'auto', 'every:4'):\n"
        "    m = motion_from_bvh(parse_bvh(text, 'walk.bvh'), keys)\n"
        "    s = sample(emphasize(m), m.capture.frames)\n"
        "    assert np.isfinite(s.emphasised).all()\n"
        "x = np.sin(np.linspace(0, 6, 200))[None, :]\n"
        "cartoon_filter(x, 3.0, 1.0); cartoon_filter_many(x, [3.0], 1.0); dominant_sigmas(x)\n"
        "print('scipy' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"


def _walk_bvh() -> str:
    """A two-legged figure swinging its legs for 3 s at 30 fps, as BVH text."""
    from tests.engine.bvh_samples import bvh_text, random_values, small_figure

    roots = small_figure()
    return bvh_text(roots, random_values(roots, 90, seed=5, spread=30.0))
