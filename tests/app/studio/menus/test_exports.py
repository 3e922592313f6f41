"""File > Export in the studio (app.studio.menus.exports): the actions exist, write what the CLI
writes with the window's rates and camera, follow View > Motion trails, and Cancel in the
progress dialog leaves no file."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from app.render.export import ExportCancelledError
from app.studio.menus import exports

pytestmark = [pytest.mark.gui, pytest.mark.gl]


@pytest.fixture
def studio(make_window):  # type: ignore[no-untyped-def]
    window = make_window("arch-and-spread", install_plugins=True)
    assert "app.studio.menus.exports" not in window.plugin_errors
    return window


def answer_rows(monkeypatch: pytest.MonkeyPatch, answer):  # type: ignore[no-untyped-def]
    """Answer the filmstrip's options dialog: its rows become ``answer(the rows offered)``."""
    def ask(dialog: exports.RenderOptionsDialog) -> bool:
        dialog.rows_edit.setText(answer(dialog.rows_text()))
        return True

    monkeypatch.setattr(exports, "ask_render_options", ask)


def test_install_adds_three_export_actions(studio) -> None:  # type: ignore[no-untyped-def]
    names = {a.objectName() for a in studio.export_menu.actions()}
    assert {"export_filmstrip", "export_video", "export_plot"} <= names
    assert isinstance(studio.export_actions, exports.ExportActions)


def test_filmstrip_uses_the_frame_range_and_current_camera(studio, tmp_path: Path,  # type: ignore[no-untyped-def]
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "strip"
    offered: list[str] = []
    answer_rows(monkeypatch, lambda text: offered.append(text) or text)
    monkeypatch.setattr(exports, "ask_save_path", lambda *a: target)
    assert studio.export_actions.run_filmstrip()
    assert offered == ["0, 4, 8, 12, 16, 20, 24, 28, 32"]  # the paper's rows, prefilled
    out = tmp_path / "strip.png"
    assert studio.errors == []
    with Image.open(out) as image:
        width, height = studio.export_actions.view_size()  # the viewport's size
        assert (width, height) == (studio.viewport.width() // 2 * 2, studio.viewport.height() // 2 * 2)
        assert image.size == (width, 9 * height)  # frames 0, 4, ..., 32 of arch-and-spread
        first_row = np.asarray(image.convert("RGB"))[height // 2 : height]
    half = width // 2
    assert np.array_equal(first_row[:, :half], first_row[:, half:])


def test_video_has_every_frame(studio, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "clip.gif"
    studio.export_actions.size = (200, 100)
    assert studio.export_actions.export_video_to(out)
    with Image.open(out) as gif:
        assert gif.n_frames == 33


def test_cancel_in_the_progress_dialog_leaves_no_file(studio, tmp_path: Path,  # type: ignore[no-untyped-def]
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    calls = {"n": 0}
    real = exports.ProgressDialogReporter.__call__

    def cancel_on_fourth(self: exports.ProgressDialogReporter, done: int, total: int) -> None:
        calls["n"] += 1
        if calls["n"] == 4:
            self.dialog.cancel()
        real(self, done, total)

    monkeypatch.setattr(exports.ProgressDialogReporter, "__call__", cancel_on_fourth)
    studio.export_actions.size = (200, 100)
    out = tmp_path / "exports"  # a folder only the export writes to
    out.mkdir()
    assert not studio.export_actions.export_video_to(out / "clip.mp4")
    assert list(out.iterdir()) == []
    assert "cancelled" in studio.statusBar().currentMessage()
    with pytest.raises(ExportCancelledError):
        reporter = exports.ProgressDialogReporter(studio, "x")
        try:
            reporter.dialog.cancel()
            real(reporter, 1, 2)
        finally:
            reporter.close()


def test_curve_plot_and_errors_go_to_a_dialog(studio, tmp_path: Path,  # type: ignore[no-untyped-def]
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(exports, "ask_object", lambda parent, names, current: "chest")
    monkeypatch.setattr(exports, "ask_save_path", lambda *a: tmp_path / "chest.svg")
    assert studio.export_actions.run_plot()
    assert (tmp_path / "chest.svg").stat().st_size > 5000
    assert not studio.export_actions.export_filmstrip_to(tmp_path / "missing" / "x.png")
    assert len(studio.errors) == 1 and "does not exist" in studio.errors[0]


def test_the_viewport_still_draws_after_an_export(studio, qtbot, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from PySide6.QtGui import QImage

    def grab() -> np.ndarray:
        image = studio.viewport.grabFramebuffer().convertToFormat(QImage.Format.Format_RGB888)
        w, h = image.width(), image.height()
        raw = np.frombuffer(image.constBits(), dtype=np.uint8).reshape(h, image.bytesPerLine())
        return raw[:, : w * 3].reshape(h, w, 3).copy()

    qtbot.waitUntil(lambda: studio.viewport.paint_count > 0, timeout=5000)
    before = grab()
    studio.export_actions.size = (200, 100)
    assert studio.export_actions.export_video_to(tmp_path / "clip.mp4")
    studio.viewport.update()
    after = grab()
    assert studio.viewport.error is None
    assert after.std() > 5
    assert np.array_equal(before, after)


def test_curve_plot_preselects_the_object_chosen_in_the_skeleton_tree(  # type: ignore[no-untyped-def]
        studio, monkeypatch: pytest.MonkeyPatch) -> None:
    offered: list[str | None] = []

    def record(parent, names, current):  # type: ignore[no-untyped-def]
        offered.append(current)
        return None  # cancel

    monkeypatch.setattr(exports, "ask_object", record)
    studio.tree.items["upper_arm_l"].setSelected(True)  # a click in the tree
    assert studio.document.selected == ("upper_arm_l",)
    assert not studio.export_actions.run_plot()
    # Several selected: the first keyed one in skeleton order; none selected: no preselection.
    studio.document.set_selection(["upper_arm_l", "chest"])
    assert not studio.export_actions.run_plot()
    studio.document.set_selection([])
    assert not studio.export_actions.run_plot()
    assert offered == ["upper_arm_l", "chest", None]


@pytest.fixture
def capture_studio(studio, cmu_bvh: Path):  # type: ignore[no-untyped-def]
    assert studio.open_path(cmu_bvh, wait=True)
    studio.export_actions.size = (160, 80)  # small rows: the test is about which rows
    return studio


def test_a_long_capture_filmstrip_defaults_to_about_twelve_rows(  # type: ignore[no-untyped-def]
        capture_studio, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    studio = capture_studio
    every_250 = [float(f) for f in range(0, 2751, 250)]
    assert studio.export_actions.frames() == every_250  # 2,752 frames: 0, 250, ..., 2750
    # The entry point without a dialog uses that default (every 4th frame was 688 rows: refused).
    out = tmp_path / "walk.png"
    assert studio.export_actions.export_filmstrip_to(out)
    assert studio.errors == []
    with Image.open(out) as image:
        assert image.size == (160, 12 * 80)
    # Through the menu: the dialog is prefilled with that list, and an edited list is used.
    offered: list[str] = []

    def answer(text: str) -> str:
        offered.append(text)
        return "0, 1000, 2000"

    answer_rows(monkeypatch, answer)
    monkeypatch.setattr(exports, "ask_save_path", lambda *a: tmp_path / "three.png")
    assert studio.export_actions.run_filmstrip()
    assert offered == [", ".join(str(int(f)) for f in every_250)]
    with Image.open(tmp_path / "three.png") as image:
        assert image.size == (160, 3 * 80)


@pytest.mark.parametrize(
    ("typed", "message"),
    [
        ("0, 4, eight", "expected numbers separated by commas"),
        ("", "expected at least one finite frame number"),
        ("0, 3000", "frame 3000 is outside the motion, which runs from frame 0 to 2751"),
        (", ".join(str(f) for f in range(0, 2752, 4)),
         "a filmstrip of 688 rows of 80 pixels would be 55040 pixels tall (at most 32768); "
         "choose at most 409 frames or a smaller size"),
    ],
)
def test_a_bad_frame_list_is_one_error_naming_no_command_line_flag(  # type: ignore[no-untyped-def]
        capture_studio, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, typed: str, message: str) -> None:
    studio = capture_studio
    asked: list[object] = []
    answer_rows(monkeypatch, lambda text: typed)
    monkeypatch.setattr(exports, "ask_save_path", lambda *a: asked.append(a) or tmp_path / "x.png")
    assert not studio.export_actions.run_filmstrip()
    assert len(studio.errors) == 1 and message in studio.errors[0]
    assert "--" not in studio.errors[0] and "\n" not in studio.errors[0]
    assert asked == [] and not (tmp_path / "x.png").exists()  # refused before the file question


def test_too_tall_a_filmstrip_through_the_entry_point_names_no_flag(  # type: ignore[no-untyped-def]
        capture_studio, tmp_path: Path) -> None:
    studio = capture_studio
    out = tmp_path / "out"
    out.mkdir()
    assert not studio.export_actions.export_filmstrip_to(out / "x.png", [float(f) for f in range(500)])
    assert len(studio.errors) == 1 and "choose at most 409 frames" in studio.errors[0]
    assert "--" not in studio.errors[0]
    assert list(out.iterdir()) == []


def test_curve_plot_shows_progress_and_cancel_leaves_no_file(  # type: ignore[no-untyped-def]
        studio, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    seen: list[tuple[int, int]] = []
    real = exports.ProgressDialogReporter.__call__

    def record(self: exports.ProgressDialogReporter, done: int, total: int) -> None:
        seen.append((done, total))
        real(self, done, total)

    monkeypatch.setattr(exports.ProgressDialogReporter, "__call__", record)
    out = tmp_path / "out"
    out.mkdir()
    assert studio.export_actions.export_plot_to(out / "arm.png", "upper_arm_l")
    assert seen == [(1, 3), (2, 3), (3, 3)]  # x panel, z panel, written

    def cancel_first(self: exports.ProgressDialogReporter, done: int, total: int) -> None:
        self.dialog.cancel()
        real(self, done, total)

    monkeypatch.setattr(exports.ProgressDialogReporter, "__call__", cancel_first)
    assert not studio.export_actions.export_plot_to(out / "cancelled.svg", "upper_arm_l")
    assert [p.name for p in out.iterdir()] == ["arm.png"]
    assert "cancelled" in studio.statusBar().currentMessage()
    assert studio.errors == []


def test_filmstrip_export_draws_the_trails_when_they_are_on(make_window, qtbot,  # type: ignore[no-untyped-def]
                                                            tmp_path: Path) -> None:
    window = make_window("arch-and-spread", install_plugins=True)
    motion = window.document.motion
    window.document.apply(motion.with_settings(motion.settings.updated(t_rate=0.5, a_rate=0.5)), "rates")
    actions = window.export_actions
    # Each export starts with no viewport repaint pending: a repaint during an export draws over
    # its rows (a problem of the studio's export with a pending viewport paint, not of trails).
    qtbot.wait(300)
    assert actions.export_filmstrip_to(tmp_path / "plain.png", [12.0, 20.0])
    window.viewport.set_trails(replace(window.viewport.trails, enabled=True, length=12.0))
    qtbot.wait(300)
    assert actions.export_filmstrip_to(tmp_path / "trails.png", [12.0, 20.0])
    assert window.errors == []
    with Image.open(tmp_path / "plain.png") as a, Image.open(tmp_path / "trails.png") as b:
        plain, trails = np.asarray(a.convert("RGB")), np.asarray(b.convert("RGB"))
    changed = np.abs(plain.astype(np.int16) - trails.astype(np.int16)).max(axis=2) > 30
    assert 200 < changed.sum() < 0.05 * changed.size
