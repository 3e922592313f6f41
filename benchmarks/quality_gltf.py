"""Rates-0 round trip of glTF files: every joint's world transform at the file's key times,
the file against its emphasised export with every rate 0, measured by the tests' independent
evaluator (pygltflib, numpy, scipy; not the project's reader). ``docs/bvh.md`` quotes it.

Run: ``python -m benchmarks.quality_gltf [FILE.glb ...]`` (default: ../shared/data/cesium-man.glb,
../shared/data/fox.glb and a written 37.5-fps file with 1.4e-3 frames of time jitter).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from engine.formats.gltf_import import load_gltf
from engine.formats.io import reading_notes
from tests.engine.formats import test_gltf_import_exporters as exporters
from tests.engine.formats.gltf_helpers import write


def main(argv: list[str]) -> int:
    with tempfile.TemporaryDirectory() as folder:
        tmp = Path(folder)
        files = [Path(a) for a in argv] or [
            exporters.DATA / "cesium-man.glb", exporters.DATA / "fox.glb",
            write(exporters.jittered_scene(), tmp / "jitter-37_5fps")]
        for path in files:
            motion = load_gltf(path)
            degrees, size = exporters.joint_errors(path, motion, exporters.exported(motion, tmp))
            print(f"{path.name}: {motion.fps:g} fps, {len(motion.skeleton)} joints: rates-0 error "
                  f"{degrees:.2g} deg, {size:.2g} of the figure's size; notes: {len(reading_notes(motion))}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
