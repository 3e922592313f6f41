"""Exports: predictable sizes, exact frame counts, GIF timing, no partial files."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import numpy as np
import pytest
from PIL import Image

from app.render import export, headless
from app.render.export import (
    MAX_FILMSTRIP_HEIGHT,
    ExportCancelledError,
    ExportError,
    FilmstripTooTallError,
    check_target,
    default_filmstrip_frames,
    export_filmstrip,
    export_video,
    filmstrip_frames,
    gif_delays,
    parse_frames,
    parse_size,
    video_frames,
)
from engine.method.emphasis import EmphasisResult
from engine.model.curves import Channel

SIZE = (320, 160)


def test_sizes_and_frame_lists_parse_or_fail_clearly() -> None:
    assert parse_size("800x400") == (800, 400)
    assert parse_size("64X32") == (64, 32)
    for bad in ("800", "axb", "10x10", "800x400x2", "20000x100"):
        with pytest.raises(ExportError):
            parse_size(bad)
    assert parse_frames("0,4, 8.5") == [0.0, 4.0, 8.5]
    for bad in ("", "a,b", "nan"):
        with pytest.raises(ExportError):
            parse_frames(bad)


def test_default_filmstrip_frames_are_every_fourth(arch: EmphasisResult, punch: EmphasisResult) -> None:
    assert filmstrip_frames(arch.motion) == [0, 4, 8, 12, 16, 20, 24, 28, 32]
    assert filmstrip_frames(punch.motion) == [0, 4, 8, 12, 16, 20, 24]
    # Short motions: the capped default is the paper's every-4th-frame list.
    assert default_filmstrip_frames(arch.motion) == filmstrip_frames(arch.motion)
    assert default_filmstrip_frames(punch.motion) == filmstrip_frames(punch.motion)


def test_long_motions_default_to_about_twelve_frames_a_nice_step_apart(arch: EmphasisResult,
                                                                       cmu_bvh: Path) -> None:
    from engine.formats.io import load_motion

    capture = load_motion(cmu_bvh)
    assert capture.frame_range() == (0.0, 2751.0)
    assert default_filmstrip_frames(capture) == [float(f) for f in range(0, 2751, 250)]
    assert default_filmstrip_frames(capture, (0, 100)) == [float(f) for f in range(0, 101, 10)]
    assert default_filmstrip_frames(capture, (0, 44)) == [float(f) for f in range(0, 45, 4)]  # 12 rows
    assert default_filmstrip_frames(capture, (0, 48)) == [float(f) for f in range(0, 49, 5)]
    assert default_filmstrip_frames(capture, (0, 60)) == [float(f) for f in range(0, 61, 6)]
    assert default_filmstrip_frames(capture, (10.5, 500)) == [float(f) for f in range(11, 501, 50)]
    four_rows_tall = MAX_FILMSTRIP_HEIGHT // 4
    assert default_filmstrip_frames(capture, row_height=four_rows_tall) == [0.0, 800.0, 1600.0, 2400.0]
    assert default_filmstrip_frames(arch.motion, (3.2, 3.7)) == [3.2]
    # Counted, never listed: a key at frame 1e9 (a billion whole frames) still gives 12 rows.
    channel = next(iter(arch.motion.rotations))
    far = arch.motion.with_channel(*channel, Channel.make([0.0, 1e9], [0.0, 10.0]))
    assert default_filmstrip_frames(far) == [float(f) for f in range(0, 1_000_000_001, 100_000_000)][:11]
    assert export.filmstrip_rows(far) == 250_000_001 and export.filmstrip_rows(capture) == 688
    for hi in range(1, 3000, 7):
        frames = default_filmstrip_frames(capture, (0, hi))
        assert 1 <= len(frames) <= export.DEFAULT_MAX_ROWS and frames[0] == 0 and frames[-1] <= hi
        assert len(frames) >= 6 or frames == [float(f) for f in range(0, hi + 1, 4)]


def test_video_frames_at_the_motion_rate_and_resampled(arch: EmphasisResult) -> None:
    frames, rate = video_frames(arch.motion)
    assert frames == [float(f) for f in range(33)] and rate == arch.motion.fps
    half, rate = video_frames(arch.motion, fps=12.0)
    assert rate == 12.0 and half == [float(f) for f in range(0, 33, 2)]
    with pytest.raises(ExportError):
        video_frames(arch.motion, fps=0.0)


@pytest.mark.parametrize("fps", [None, 12.0])
def test_video_frames_are_counted_before_they_are_listed(arch: EmphasisResult, fps: float | None) -> None:
    # A key at frame 1e9 is a valid file; listing its frames would need gigabytes.
    with pytest.raises(ExportError, match="1,000,000,001 frames|500,000,001 frames"):
        video_frames(arch.motion, fps=fps, frame_range=(0.0, 1e9))


def test_gif_delays_are_tens_of_milliseconds_that_add_up() -> None:
    delays = gif_delays(24, 24.0)
    assert all(d % 10 == 0 for d in delays)
    assert sum(delays) == 1000
    assert set(delays) == {40, 50}
    assert delays[:9] == [40, 40, 40, 50, 40, 40, 40, 40, 50]  # docs/rendering.md
    assert gif_delays(3, 25.0) == [40, 40, 40]
    assert min(gif_delays(10, 200.0)) >= 10


def test_targets_are_checked_before_rendering(tmp_path: Path) -> None:
    with pytest.raises(ExportError, match=r"unknown output type '\.txt'.*\.png"):
        check_target(tmp_path / "out.txt", export.EXPORT_EXTENSIONS)
    with pytest.raises(ExportError, match="does not exist"):
        check_target(tmp_path / "missing" / "out.png", export.EXPORT_EXTENSIONS)
    (tmp_path / "folder.png").mkdir()
    with pytest.raises(ExportError, match="is a folder"):
        check_target(tmp_path / "folder.png", export.EXPORT_EXTENSIONS)
    # /proc refuses new files even to root.
    with pytest.raises(ExportError, match="not writable"):
        check_target("/proc/emphasis-out.png", export.EXPORT_EXTENSIONS)


@pytest.mark.gl
def test_filmstrip_png_is_rows_of_the_given_size(gl_context: object, arch: EmphasisResult,
                                                 tmp_path: Path) -> None:
    out = export_filmstrip(arch, tmp_path / "strip.png", [0, 4, 16], SIZE)
    with Image.open(out) as image:
        assert image.size == (SIZE[0], 3 * SIZE[1])
        pixels = np.asarray(image.convert("RGB"))
    rows = list(export.iter_rows(pixels, SIZE[1]))
    assert len(rows) == 3
    half = SIZE[0] // 2
    # Row 0 (frame 0) has equal halves outside the label; row 2 (frame 16) does not.
    assert np.any(rows[2][:, :half] != rows[2][:, half:])
    assert not np.any(rows[0][SIZE[1] // 2 :, :half] != rows[0][SIZE[1] // 2 :, half:])
    assert list(tmp_path.iterdir()) == [out], "no temporary files left"


@pytest.mark.gl
def test_mp4_has_every_frame_of_the_motion_and_decodes(gl_context: object, arch: EmphasisResult,
                                                       tmp_path: Path) -> None:
    seen: list[tuple[int, int]] = []
    out = export_video(arch, tmp_path / "clip.mp4", SIZE, progress=lambda d, t: seen.append((d, t)))
    expected = arch.motion.whole_frames().size
    reader = imageio.get_reader(out, format="FFMPEG")
    try:
        frames = [np.asarray(f) for f in reader]
        fps = reader.get_meta_data()["fps"]
    finally:
        reader.close()
    assert len(frames) == expected == 33
    assert frames[0].shape == (SIZE[1], SIZE[0], 3)
    assert fps == pytest.approx(arch.motion.fps)
    assert frames[16].std() > 10, "a picture, not a flat frame"
    assert seen[-1] == (expected, expected) and len(seen) == expected
    assert list(tmp_path.iterdir()) == [out]
    assert out.stat().st_mode & 0o044, "readable by others like any file ffmpeg creates (umask)"


@pytest.mark.gl
def test_gif_has_one_frame_per_motion_frame_with_rounded_delays(gl_context: object, punch: EmphasisResult,
                                                                tmp_path: Path) -> None:
    out = export_video(punch, tmp_path / "clip.gif", SIZE)
    with Image.open(out) as gif:
        assert gif.size == SIZE
        assert gif.n_frames == punch.motion.whole_frames().size == 25
        delays = []
        for i in range(gif.n_frames):
            gif.seek(i)
            delays.append(gif.info["duration"])
    assert delays == gif_delays(25, punch.motion.fps)


@pytest.mark.gl
@pytest.mark.parametrize("name", ["strip.png", "clip.mp4", "clip.gif"])
def test_an_export_interrupted_mid_way_leaves_no_file(gl_context: object, arch: EmphasisResult,
                                                      tmp_path: Path, name: str) -> None:
    def cancel_at_third(done: int, total: int) -> None:
        if done == 3:
            raise ExportCancelledError

    target = tmp_path / name
    with pytest.raises(ExportCancelledError):
        if name.endswith(".png"):
            export_filmstrip(arch, target, [0, 4, 8, 12, 16], SIZE, progress=cancel_at_third)
        else:
            export_video(arch, target, SIZE, progress=cancel_at_third)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.gl
def test_a_failure_inside_the_frame_loop_leaves_no_file_and_keeps_an_old_one(
    gl_context: object, arch: EmphasisResult, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "clip.mp4"
    target.write_bytes(b"previous export")
    calls = {"n": 0}
    real_draw = headless.MotionFrames.begin_draw

    def failing_draw(self: headless.MotionFrames, *args: object) -> object:
        calls["n"] += 1
        if calls["n"] == 5:
            raise RuntimeError("GPU fell over")
        return real_draw(self, *args)  # type: ignore[arg-type]

    monkeypatch.setattr(headless.MotionFrames, "begin_draw", failing_draw)
    with pytest.raises(RuntimeError, match="GPU fell over"):
        export_video(arch, target, SIZE)
    assert target.read_bytes() == b"previous export"
    assert [p.name for p in tmp_path.iterdir()] == ["clip.mp4"]


def test_a_filmstrip_too_tall_is_refused_before_rendering(arch: EmphasisResult, tmp_path: Path) -> None:
    frames = [float(f) for f in range(100)]
    with pytest.raises(FilmstripTooTallError) as caught:
        export_filmstrip(arch, tmp_path / "long.png", frames, (800, 400))
    # Shared by the CLI and the studio: names no command-line flag.
    assert str(caught.value) == ("a filmstrip of 100 rows of 400 pixels would be 40000 pixels tall "
                                 "(at most 32768); choose at most 81 frames or a smaller size")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.gl
def test_mp4_needs_even_sizes(gl_context: object, arch: EmphasisResult, tmp_path: Path) -> None:
    with pytest.raises(ExportError, match="even"):
        export_video(arch, tmp_path / "odd.mp4", (321, 160))
    assert list(tmp_path.iterdir()) == []
