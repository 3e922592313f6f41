"""GUI test setup: Qt configured like the studio, temporary settings, mouse helpers.

pytest-xvfb starts a virtual X display; the GL viewport runs on Mesa through Qt's
default GL integration for X (GLX, else EGL), never the offscreen platform.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pyqtgraph as pg
import pytest
from PySide6.QtCore import QCoreApplication, QEvent, QSettings
from PySide6.QtWidgets import QMessageBox

from app.studio.main import configure_qt

# Before the QApplication exists: GL surface format and shared contexts.
configure_qt()
# Deliver every synthesised mouse move (pyqtgraph rate-limits them by default).
pg.setConfigOption("mouseRateLimit", -1)


@pytest.fixture(autouse=True)
def _private_settings(tmp_path_factory: pytest.TempPathFactory) -> Iterator[None]:
    """Point QSettings' user scope at a temporary folder so no test touches the user's settings."""
    folder = tmp_path_factory.mktemp("qsettings")
    for fmt in (QSettings.Format.NativeFormat, QSettings.Format.IniFormat):
        QSettings.setPath(fmt, QSettings.Scope.UserScope, str(folder))
    yield


@pytest.fixture(autouse=True)
def _private_recovery_folder(tmp_path_factory: pytest.TempPathFactory,
                             monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """Recovery files go to a temporary folder, never the user's application data."""
    from app.studio.recovery import FOLDER_VARIABLE

    folder = tmp_path_factory.mktemp("recovery")
    monkeypatch.setenv(FOLDER_VARIABLE, str(folder))
    yield folder


@pytest.fixture(autouse=True)
def _private_presets_folder(tmp_path_factory: pytest.TempPathFactory,
                            monkeypatch: pytest.MonkeyPatch) -> Path:
    """User emphasis presets go to a temporary folder, never the user's config folder."""
    from app.studio.panels.user_presets import FOLDER_VARIABLE

    folder = tmp_path_factory.mktemp("presets")
    monkeypatch.setenv(FOLDER_VARIABLE, str(folder))
    return folder


@pytest.fixture
def recovery_folder(_private_recovery_folder: Path) -> Path:
    return _private_recovery_folder


@pytest.fixture(autouse=True)
def _delete_closed_windows() -> Iterator[None]:
    """Delete the windows pytest-qt closed (it only calls ``deleteLater``, and processing
    events does not run deferred deletes), so no studio window outlives its test: one
    left for QApplication's destructor crashes it at exit, in QWindowContainer."""
    yield
    QCoreApplication.sendPostedEvents(None, QEvent.Type.DeferredDelete)


@pytest.fixture
def settings_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A settings file in a folder of its own: QSettings syncs it on a timer, so in a test's
    ``tmp_path`` it would appear whenever the event loop ran under load (a flaky listing)."""
    return tmp_path_factory.mktemp("studio-settings") / "studio.ini"


def make_settings(path: Path) -> QSettings:
    return QSettings(str(path), QSettings.Format.IniFormat)


@pytest.fixture
def make_window(qtbot, settings_file: Path):  # type: ignore[no-untyped-def]
    """A factory for shown studio windows on a demo, with temporary settings and no
    modal questions (closing discards; errors are recorded in ``window.errors``)."""
    from app.studio.main_window import MainWindow
    from engine.demos import load_demo

    def make(demo: str = "arch-and-spread", settings: QSettings | None = None,
             install_plugins: bool = False) -> MainWindow:
        window = MainWindow(load_demo(demo), name=demo,
                            settings=settings if settings is not None else make_settings(settings_file),
                            install_plugins=install_plugins)
        window.errors = []  # type: ignore[attr-defined]
        window.show_error = lambda title, text: window.errors.append(text)  # type: ignore[attr-defined]
        window.ask_save_changes = lambda: QMessageBox.StandardButton.Discard  # type: ignore[method-assign]
        qtbot.addWidget(window)
        window.resize(1400, 900)
        window.show()
        qtbot.waitExposed(window)
        window.activateWindow()
        qtbot.waitUntil(window.isActiveWindow, timeout=3000)  # window shortcuts need it
        return window

    return make


@pytest.fixture
def window(make_window):  # type: ignore[no-untyped-def]
    return make_window()


@pytest.fixture
def editor_window(window):  # type: ignore[no-untyped-def]
    """The studio showing only the waist's x curve (keys 0/0, 16/-10, 32/0), framed."""
    from PySide6.QtWidgets import QApplication

    window.document.set_selection(["waist"])
    window.curve_editor.frame_all()
    QApplication.processEvents()
    return window


@pytest.fixture
def viewport(window, qtbot):  # type: ignore[no-untyped-def]
    """The studio's viewport once it has painted, with GL working."""
    qtbot.waitUntil(lambda: window.viewport.paint_count > 0, timeout=5000)
    assert window.viewport.error is None
    return window.viewport
