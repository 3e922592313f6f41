"""``emphasis render``, ``plot`` and ``figures`` end to end through the CLI entry point."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import pytest
from PIL import Image

from app.cli import render as render_cli
from engine.demos import demo_path
from tests.cli.helpers import run

ARCH = str(demo_path("arch-and-spread"))
PUNCH = str(demo_path("punch"))


@pytest.mark.gl
def test_default_filmstrip_is_every_fourth_frame_at_the_default_row_size(
    needs_gl: None, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "fig.png"
    status, stdout, stderr = run(capsys, "render", ARCH, "-o", str(out))
    assert (status, stdout, stderr) == (0, f"wrote {out} (filmstrip of 9 frames, 800x400 each)\n", "")
    with Image.open(out) as image:
        assert image.size == (800, 9 * 400)  # frames 0, 4, ..., 32


@pytest.mark.gl
def test_size_is_one_row_and_frames_choose_the_rows(needs_gl: None, tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "fig.png"
    status, _, stderr = run(capsys, "render", PUNCH, "-o", str(out), "--frames", "0,8,16",
                            "--size", "300x120", "--shape-rate", "0.03", "--yaw", "70")
    assert status == 0, stderr
    with Image.open(out) as image:
        assert image.size == (300, 3 * 120)


@pytest.mark.gl
def test_a_long_capture_without_frames_renders_about_twelve_rows(
    needs_gl: None, cmu_bvh: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "walk.png"
    # Every 4th of 2,752 frames would be 688 rows of 80 pixels: too tall, so 0, 250, ..., 2750.
    status, stdout, stderr = run(capsys, "render", str(cmu_bvh), "-o", str(out), "--size", "160x80")
    assert (status, stdout) == (0, f"wrote {out} (filmstrip of 12 frames, 160x80 each)\n")
    assert stderr == ("emphasis render: note: every 4th frame would be 688 rows, too tall; rendering "
                      "12 frames, 0 to 2750 every 250 (choose others with --frames)\n")
    with Image.open(out) as image:
        assert image.size == (160, 12 * 80)
    # Rows that fit keep the paper's every-4th-frame layout (no note).
    status, _, stderr = run(capsys, "render", str(cmu_bvh), "-o", str(out), "--size", "32x16",
                            "--msaa", "0")
    assert (status, stderr) == (0, "")
    with Image.open(out) as image:
        assert image.size == (32, 688 * 16)


@pytest.mark.gl
def test_a_key_at_frame_1e9_still_renders_a_twelve_row_default(
    needs_gl: None, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import json

    data = json.loads(Path(ARCH).read_text(encoding="utf-8"))
    keys = data["objects"][0]["keys"]["x"]  # the waist's x keys: [[time, value], ...]
    keys.append([1e9, keys[-1][1]])
    source = tmp_path / "far.json"
    source.write_text(json.dumps(data), encoding="utf-8")
    out = tmp_path / "far.png"
    status, stdout, stderr = run(capsys, "render", str(source), "-o", str(out), "--size", "64x32",
                                 "--msaa", "0")
    assert (status, stdout) == (0, f"wrote {out} (filmstrip of 11 frames, 64x32 each)\n"), stderr
    assert "every 4th frame would be 250,000,001 rows, too tall; rendering 11 frames, 0 to 1e+09" in stderr
    with Image.open(out) as image:
        assert image.size == (64, 11 * 32)


def test_too_many_explicit_frames_stay_an_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    frames = ",".join(str(f % 33) for f in range(100))
    status, out, err = run(capsys, "render", ARCH, "-o", str(tmp_path / "x.png"), "--frames", frames)
    assert (status, out) == (2, "")
    assert err == ("emphasis render: error: a filmstrip of 100 rows of 400 pixels would be 40000 pixels "
                   "tall (at most 32768); choose at most 81 frames or a smaller size "
                   "(--frames LIST, --size WxH)\n")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.gl
def test_video_plays_the_whole_motion(needs_gl: None, tmp_path: Path,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "clip.mp4"
    status, _, stderr = run(capsys, "render", PUNCH, "-o", str(out), "--size", "256x128", "--msaa", "0")
    assert status == 0, stderr
    reader = imageio.get_reader(out, format="FFMPEG")
    try:
        assert sum(1 for _ in reader) == 25
    finally:
        reader.close()
    gif = tmp_path / "clip.gif"
    status, _, stderr = run(capsys, "render", PUNCH, "-o", str(gif), "--size", "256x128", "--fps", "12")
    assert status == 0, stderr
    with Image.open(gif) as image:
        assert image.n_frames == 13  # 24 frames at 24 fps = 1 s; at 12 fps every 2nd frame


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["render", ARCH, "-o", "{tmp}/out.txt"], "unknown output type '.txt'"),
        (["render", ARCH, "-o", "{tmp}/missing/out.png"], "does not exist"),
        (["render", ARCH, "-o", "/proc/emphasis-out.png"], "not writable"),
        (["render", ARCH, "-o", "{tmp}/out.png", "--size", "big"], "expected WIDTHxHEIGHT"),
        (["render", ARCH, "-o", "{tmp}/out.mp4", "--frames", "0,4"], "--frames LIST applies to a .png"),
        (["render", ARCH, "-o", "{tmp}/out.mp4", "--frames", "4..40"],
         "--frames 4..40: the range reaches outside the motion, which runs from frame 0 to 32"),
        (["render", ARCH, "-o", "{tmp}/out.mp4", "--frames", "8..4"], "the first at most the last"),
        (["render", ARCH, "-o", "{tmp}/out.mp4", "--frames", "a..4"], "expected FIRST..LAST"),
        (["render", ARCH, "-o", "{tmp}/out.mp4", "--distance", "3"], "--distance and --target go together"),
        (["render", ARCH, "-o", "{tmp}/out.mp4", "--distance", "3", "--target", "0,1,0"],
         "apply with --camera fixed"),
        (["render", ARCH, "-o", "{tmp}/out.mp4", "--camera", "fixed", "--distance", "3", "--target", "0,1"],
         "--target '0,1': expected X,Y,Z"),
        (["render", ARCH, "-o", "{tmp}/out.png", "--frames", "0,33"],
         "--frames 0,33: frame 33 is outside the motion, which runs from frame 0 to 32"),
        (["render", ARCH, "-o", "{tmp}/out.png", "--frames", "-1"], "frame -1 is outside the motion"),
        (["render", ARCH, "-o", "{tmp}/out.png", "--yaw", "nan"], "--yaw nan: expected a finite angle"),
        (["render", ARCH, "-o", "{tmp}/out.png", "--yaw", "inf"], "--yaw inf: expected a finite angle"),
        (["render", ARCH, "-o", "{tmp}/out.png", "--pitch", "nan"], "--pitch nan: expected -89 to 89"),
        (["render", ARCH, "-o", "{tmp}/out.png", "--fps", "10"], "--fps applies to .mp4"),
        (["render", ARCH, "-o", "{tmp}/out.mp4", "--size", "301x100"], "even width and height"),
        (["render", "{tmp}/nothing.json", "-o", "{tmp}/out.png"], "no such file"),
        (["plot", ARCH, "-o", "{tmp}/p.png", "--object", "tail"], "no object 'tail'"),
        (["plot", ARCH, "-o", "{tmp}/p.jpg", "--object", "chest"], "unknown output type '.jpg'"),
    ],
)
def test_user_errors_are_one_line_and_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                             argv: list[str], message: str) -> None:
    status, out, err = run(capsys, *[a.replace("{tmp}", str(tmp_path)) for a in argv])
    assert status == 2
    assert out == ""
    assert err.count("\n") == 1 and message in err and "Traceback" not in err
    assert [p for p in tmp_path.iterdir()] == []


def test_plot_writes_png_and_svg(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for name in ("chest.png", "chest.svg"):
        status, _, stderr = run(capsys, "plot", ARCH, "-o", str(tmp_path / name), "--object", "chest",
                                "--axis", "x", "--a-rate", "0.8")
        assert status == 0, stderr
        assert (tmp_path / name).stat().st_size > 5000


@pytest.mark.gl
def test_figures_regenerates_every_paper_figure(needs_gl: None, tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = run(capsys, "figures", str(tmp_path / "figs"))
    assert status == 0, err
    written = sorted(p.name for p in (tmp_path / "figs").iterdir())
    expected = sorted([f.file for f in render_cli.FIGURES]
                      + [name for f in render_cli.FIGURES for name, _, _ in f.plots])
    assert written == expected
    assert {"fig7.png", "fig8.png"} <= set(written)
    with Image.open(tmp_path / "figs" / "fig7.png") as fig7:
        assert fig7.size == (800, 9 * 400)
    with Image.open(tmp_path / "figs" / "fig8.png") as fig8:
        assert fig8.size == (640, 7 * 400)
    assert sorted(out.splitlines()) == sorted(f"wrote {tmp_path / 'figs' / name}" for name in expected)


def test_progress_bar_draws_only_on_a_terminal() -> None:
    import io

    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True

    quiet = io.StringIO()
    bar = render_cli.TerminalProgress("render x", quiet)
    bar(1, 2)
    bar(2, 2)
    bar.finish()
    assert quiet.getvalue() == ""
    tty = Tty()
    bar = render_cli.TerminalProgress("render x", tty)
    bar(2, 2)
    bar.finish()
    assert tty.getvalue().startswith("\rrender x [") and tty.getvalue().endswith("] 2/2\n")
