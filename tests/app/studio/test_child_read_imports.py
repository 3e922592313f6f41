"""A motion read from BVH comes back from the reading process without the BVH reader's module:
unpickling its layout imports the small engine.formats.bvh_layout only (the reader and its
imports compiled for tens of milliseconds where there is no bytecode cache, holding the lock
while the window waited)."""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

from app.studio import child_read
from engine.formats.bvh import BvhLayout, load_bvh
from engine.formats.bvh_layout import BvhLayout as Layout

ROOT = Path(__file__).resolve().parents[3]
TINY = """HIERARCHY
ROOT hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT spine
  {
    OFFSET 0 1 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 1 0
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.0333333
0 0 0 0 0 0 0 0 0
0 0 0 10 0 0 5 0 0
0 0 0 20 0 0 10 0 0
"""


def test_the_layout_is_the_readers_class() -> None:
    assert BvhLayout is Layout and Layout.__module__ == "engine.formats.bvh_layout"


def test_a_bvh_motion_unpickles_without_the_reader(tmp_path: Path) -> None:
    source = tmp_path / "tiny.bvh"
    source.write_text(TINY, encoding="ascii")
    motion = load_bvh(source)
    answer = io.BytesIO()
    child_read.dump(("ok", motion), answer)
    (tmp_path / "answer.bin").write_bytes(answer.getvalue())
    script = ("import sys; from app.studio import child_read\n"
              "status, motion = child_read.load(open(sys.argv[1], 'rb'))\n"
              "assert status == 'ok' and motion.capture is not None\n"
              "print('engine.formats.bvh' in sys.modules, 'engine.capture.keying' in sys.modules)\n")
    done = subprocess.run([sys.executable, "-c", script, str(tmp_path / "answer.bin")], cwd=ROOT,
                          capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["False", "False"]
