"""Emphasis inside Blender on the CMU capture imported by Blender's BVH importer (issue 22).

The figures come from :mod:`benchmarks.blender_capture`, run in the Blender venv
(``.venv-blender``: bpy 5.0.1 with numpy and no scipy, as in real Blender; ``make test``
builds it). Budgets: p95 rotation change >= 4 deg, foot slide added during contacts <= 0.01
body heights per second (Blender's world space, the evaluated pose), p99.9 angular speed
ratio <= 1.3, original action unchanged, Emphasize <= 30 s, a live update <= 0.5 s (the
median of three, each a rate change).
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

from benchmarks.common import Row

TITLE = "Blender on capture (issue 22)"
COMMAND = (".venv/bin/python -m benchmarks.run bench_blender  "
           "(runs .venv-blender/bin/python -m benchmarks.blender_capture)")
ROOT = Path(__file__).resolve().parents[1]
BLENDER_PYTHON = ROOT / ".venv-blender" / "bin" / "python"
CMU = ROOT.parent / "shared" / "data" / "cmu-01_01.bvh"


def run() -> list[Row]:
    """The rows for docs/benchmarks.md."""
    if not BLENDER_PYTHON.exists():
        raise RuntimeError(f"{BLENDER_PYTHON} is absent (make test builds it)")
    if not CMU.exists():
        raise RuntimeError(f"{CMU} is absent (see ../shared/data/README.md)")
    done = subprocess.run([str(BLENDER_PYTHON), "-m", "benchmarks.blender_capture", str(CMU)], cwd=ROOT,
                          capture_output=True, text=True, check=True)
    f = json.loads(done.stdout.strip().splitlines()[-1])
    where = (f"{f['file']}, {f['frames']} frames at the scene's {f['fps']:g} fps, {f['bones']} bones, "
             f"{f['key_poses']} key poses")
    return [
        Row("p95 rotation change, bones x frames", f["p95"], "deg", ">= 4", f["p95"] >= 4.0, note=where),
        Row("p99.9 bone angular speed, emphasised / original", f["speed_ratio"], "x", "<= 1.3",
            f["speed_ratio"] <= 1.3),
        Row("foot slide added during contacts (Blender world space)", f["slide"], "body heights/s", "<= 0.01",
            f["slide"] <= 0.01, note=f"feet {', '.join(f['feet'])}: {f['contact_frames']} contact frames; "
                                     f"{f['slide_unplanted']:.3g} with planting off"),
        Row("original action unchanged", float(f["original_unchanged"]), "", "1 (yes)",
            bool(f["original_unchanged"])),
        Row("Emphasize", f["emphasize_seconds"], "s", "<= 30", f["emphasize_seconds"] <= 30.0),
        Row("live update (median of 3 rate changes)", f["live_seconds"], "s", "<= 0.5",
            f["live_seconds"] <= 0.5),
    ]
