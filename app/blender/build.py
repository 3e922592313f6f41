"""Build the installable Blender add-on zip: ``python -m app.blender.build [OUT.zip]``.

The zip holds the package ``emphasis_studio/`` (the add-on, ``app/blender/emphasis_studio``)
and, in ``emphasis_studio/vendor/engine/``, a copy of this project's ``engine`` (numpy only at
run time: Blender ships numpy, and the engine needs nothing else).
Install it with Blender's Preferences > Add-ons > Install from Disk (legacy add-ons: ``bl_info``),
or as an extension (Blender 4.2 and later: ``emphasis_studio/blender_manifest.toml``; an
extension's files may sit in one folder of the zip, as here): ``docs/blender.md``.
"""

from __future__ import annotations

import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ADDON = Path(__file__).resolve().parent / "emphasis_studio"
DEFAULT_OUT = ROOT / "build" / "emphasis_studio_blender.zip"
#: Fixed timestamp so the same sources give the same zip.
STAMP = (2024, 1, 1, 0, 0, 0)


def files() -> list[tuple[Path, str]]:
    """(source file, name in the zip) for every file the add-on needs, sorted."""
    out = [(p, f"emphasis_studio/{p.relative_to(ADDON).as_posix()}") for p in sorted(ADDON.rglob("*.py"))
           if "vendor" not in p.parts and "__pycache__" not in p.parts]
    out.append((ADDON / "blender_manifest.toml", "emphasis_studio/blender_manifest.toml"))
    engine = ROOT / "engine"
    out += [(p, f"emphasis_studio/vendor/engine/{p.relative_to(engine).as_posix()}")
            for p in sorted(engine.rglob("*.py")) if "__pycache__" not in p.parts]
    return out


def build(target: Path = DEFAULT_OUT) -> Path:
    """Write the zip to ``target`` (its folder made when missing) and return it."""
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(target.name + ".tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for source, name in files():
            info = zipfile.ZipInfo(name, STAMP)
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, source.read_bytes())
    tmp.replace(target)
    return target


if __name__ == "__main__":
    print(build(Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_OUT))
