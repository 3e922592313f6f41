"""Issue 11, bounded work: synthetic worst cases (deep chains, long key spans, many keys)
checked by counting work (executed lines, samples drawn) and by tracemalloc peaks, never
by wall time (docs/cli.md, "Inputs, outputs and limits")."""

from __future__ import annotations

import json
import sys
import tracemalloc
from collections.abc import Callable
from pathlib import Path
from types import FrameType
from typing import Any

import numpy as np
import pytest

from app.cli.main import main
from app.render import plot
from engine.formats.bvh import default_layout, load_bvh
from engine.formats.motion_json import motion_from_document
from engine.method.emphasis import emphasize
from engine.model.curves import Channel
from engine.model.motion import Motion
from engine.model.skeleton import Segment, Skeleton, SkeletonObject, find_cycle


def chain_document(depth: int, keyed: bool = True) -> dict[str, Any]:
    """A motion file whose objects form one chain ``depth`` deep, listed leaf first (the
    order that made the parents-first sort re-walk the chain once per level)."""
    objects = []
    for i in reversed(range(depth)):
        o: dict[str, Any] = {"name": f"j{i}", "parent": None if i == 0 else f"j{i - 1}",
                             "offset": [0, 0.1, 0], "segment": {"length": 0.1}}
        if keyed:
            o["keys"] = {"x": [[0, 0], [10, 20]]}
        objects.append(o)
    return {"format": "emphasis-motion", "version": 1, "fps": 24, "objects": objects}


def executed_lines(fn: Callable[[], object]) -> int:
    """How many Python lines ``fn()`` executes (the project's and the libraries' alike)."""
    count = 0

    def tracer(frame: FrameType, event: str, arg: object) -> Any:
        nonlocal count
        if event == "line":
            count += 1
        return tracer

    sys.settrace(tracer)
    try:
        fn()
    finally:
        sys.settrace(None)
    return count


def growth(work: Callable[[int], int], small: int) -> float:
    """``work(2 n) / work(n)``: about 2 for linear work, 4 for quadratic, 8 for cubic."""
    return work(2 * small) / work(small)


def test_reading_a_deep_chain_is_linear_in_its_depth() -> None:
    ratio = growth(lambda n: executed_lines(lambda: motion_from_document(chain_document(n))), 300)
    assert ratio < 2.3, ratio  # it was cubic: 2,000 deep took 31 s in `keys`


def test_the_skeleton_orders_and_checks_a_reversed_chain_in_linear_work() -> None:
    def build(n: int) -> int:
        objects = [SkeletonObject(f"j{i}", None if i == 0 else f"j{i - 1}", (0.0, 0.1, 0.0), Segment(0.1))
                   for i in reversed(range(n))]
        return executed_lines(lambda: Skeleton.build(objects))

    assert growth(build, 400) < 2.3
    calls = 0

    def parent_of(name: str) -> str | None:
        nonlocal calls
        calls += 1
        i = int(name[1:])
        return None if i == 0 else f"j{i - 1}"

    names = [f"j{i}" for i in reversed(range(3000))]
    assert find_cycle(names, parent_of) is None
    assert calls <= 3000  # each object's parent looked up once
    assert find_cycle(["a", "b", "c"], {"a": "b", "b": "c", "c": "a"}.get) == ["a", "b", "c", "a"]


def test_a_3000_deep_chain_bakes_to_bvh_and_reads_back(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                                         ) -> None:
    source = tmp_path / "chain.json"
    source.write_text(json.dumps(chain_document(3000)), encoding="utf-8")
    out = tmp_path / "chain.bvh"
    assert main(["bake", str(source), "-o", str(out)]) == 0  # was a RecursionError past ~1,000
    capsys.readouterr()
    back = load_bvh(out, "all")
    assert len(back.skeleton) == 3000 and back.skeleton.parent_index[-1] == 2998

    def layout(n: int) -> int:
        motion = motion_from_document(chain_document(n))
        return executed_lines(lambda: default_layout(motion))

    assert growth(layout, 500) < 2.3  # it walked every object's children list: quadratic


def test_reading_a_deep_bvh_chain_is_linear(tmp_path: Path) -> None:
    def write(n: int) -> Path:
        lines = ["HIERARCHY"]
        for i in range(n):
            lines += [f"{'ROOT' if i == 0 else 'JOINT'} j{i}", "{", "OFFSET 0 1 0",
                      "CHANNELS 3 Zrotation Xrotation Yrotation"]
        lines += ["End Site", "{", "OFFSET 0 1 0", "}"] + ["}"] * n
        lines += ["MOTION", "Frames: 2", "Frame Time: 0.04", " ".join(["1"] * 3 * n), " ".join(["2"] * 3 * n)]
        path = tmp_path / f"c{n}.bvh"
        path.write_text("\n".join(lines) + "\n", encoding="utf-8")
        return path

    def work(n: int) -> int:
        path = write(n)
        return executed_lines(lambda: load_bvh(path, "all"))

    assert growth(work, 300) < 2.3


def _span_result(last_frame: float) -> Any:
    doc = {"format": "emphasis-motion", "version": 1, "fps": 24, "objects": [
        {"name": "a", "segment": {"length": 1}, "check": 1, "settings": {"shape_rate": 0.02},
         "keys": {"x": [[0, 0], [last_frame / 2, 40], [last_frame, 10]]}}]}
    return emphasize(motion_from_document(doc))


def _drawn_points(fig: Any) -> int:
    return sum(len(line.get_xdata()) for ax in fig.axes for line in ax.lines)


def test_plot_work_follows_pixels_not_the_key_span() -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    short = _drawn_points(plot.curve_figure(_span_result(24.0), "a"))
    tracemalloc.start()
    try:
        fig = plot.curve_figure(_span_result(1e7), "a")  # was 80 million samples, 7.9 GB
        FigureCanvasAgg(fig).draw()
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    points = _drawn_points(fig)
    assert points <= 2 * 2 * (plot.MAX_CURVE_SAMPLES + 4) + 100  # two panels, two curves each, keys
    assert short < points
    assert peak < 100 * 2**20, peak


def test_plot_of_many_keys_draws_a_bounded_number_of_markers() -> None:
    n = 200_000
    times = np.arange(n, dtype=np.float64)
    values = 30.0 * np.sin(times * 0.37)
    skeleton = Skeleton.build([SkeletonObject("a", None, (0.0, 0.0, 0.0), Segment(1.0))])
    motion = Motion(skeleton, {("a", "x"): Channel.make(times, values)}, 24.0)
    fig = plot.curve_figure(emphasize(motion), "a")
    assert _drawn_points(fig) <= 4 * plot.MAX_CURVE_SAMPLES + 4 * plot.MAX_MARKERS
    (keys,) = [line for line in fig.axes[0].lines if line.get_label().startswith("key")]
    assert keys.get_label() == f"key ({len(keys.get_xdata())} of {n})"
    assert len(keys.get_xdata()) <= plot.MAX_MARKERS


def test_render_frames_follow_rows_not_the_key_span() -> None:
    from app.render.export import MAX_FILMSTRIP_HEIGHT, ExportError, default_filmstrip_frames, video_frames

    motion = _span_result(1e7).motion
    tracemalloc.start()
    try:
        frames = default_filmstrip_frames(motion, row_height=400)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert 1 < len(frames) * 400 <= MAX_FILMSTRIP_HEIGHT and peak < 2**20
    with pytest.raises(ExportError, match="10,000,001 frames"):
        video_frames(motion, None, None)  # refused by counting, before any array is made


def test_a_gif_that_would_not_fit_in_memory_is_refused_before_rendering(tmp_path: Path) -> None:
    from app.render.export import MAX_GIF_BYTES, ExportError, export_video

    result = _span_result(9_000.0)
    with pytest.raises(ExportError, match=r"a GIF of 9,001 frames at 800x400 would hold 2\.7 GiB"):
        export_video(result, tmp_path / "v.gif", (800, 400))
    assert MAX_GIF_BYTES == 2**30 and list(tmp_path.iterdir()) == []


def test_a_video_too_long_to_sample_is_refused_naming_the_file(tmp_path: Path) -> None:
    """Found by the fuzz campaign: this refusal was the one message that named no file."""
    from app.render.export import ExportError, export_video

    with pytest.raises(ExportError, match=r"v\.mp4: the video would have 10,000,001 frames"):
        export_video(_span_result(1e7), tmp_path / "v.mp4", (64, 32))
    assert list(tmp_path.iterdir()) == []


def test_a_huge_fps_is_one_short_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``--fps 1e308`` printed the frame count's 300 digits."""
    from app.cli.main import main

    assert main(["render", "punch", "--fps", "1e308", "-o", str(tmp_path / "v.mp4")]) == 2
    err = capsys.readouterr().err
    assert "the video would have 1e+308 frames" in err and len(err) < 300 and err.count("\n") == 1
