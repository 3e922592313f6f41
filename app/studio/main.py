"""Start the studio: ``main(argv)`` opens a motion file (or the default demo) in a window."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from engine.demos import DEFAULT_DEMO, demo_names


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="emphasis-studio", description="Emphasis Studio")
    parser.add_argument("file", nargs="?", type=Path, help="a motion file to open")
    parser.add_argument("--demo", choices=demo_names(), help="open a bundled demo")
    parser.add_argument("--frame", type=float, default=None, help="start at this frame")
    parser.add_argument("--first-paint-exit", action="store_true",
                        help="print the seconds until the window is painted, then exit (benchmark)")
    return parser


def configure_qt() -> None:
    """Settings Qt needs before the QApplication exists (the viewport's GL 3.3 core
    surface; shared GL contexts).

    Qt's GL integration for X is left to Qt (GLX, else EGL; ``QT_XCB_GL_INTEGRATION``
    overrides it): with Mesa's software rasteriser GLX presents a frame through shared
    memory, several times faster than EGL's copy through the X connection. The
    viewport is a QOpenGLWindow, so the standalone EGL contexts of the exports can
    live beside it in one process (a QOpenGLWidget's context cannot).
    """
    from PySide6.QtCore import QCoreApplication, Qt
    from PySide6.QtGui import QSurfaceFormat

    from app.studio.viewport.viewport import gl_format

    QSurfaceFormat.setDefaultFormat(gl_format())
    QCoreApplication.setAttribute(Qt.ApplicationAttribute.AA_ShareOpenGLContexts)


def main(argv: list[str] | None = None) -> int:
    """Open the studio; returns the application's exit status (2 for bad arguments)."""
    import time

    started = time.perf_counter()
    args = _parser().parse_args(sys.argv[1:] if argv is None else argv)
    configure_qt()
    from PySide6.QtCore import QTimer
    from PySide6.QtWidgets import QApplication

    from app.studio.main_window import MainWindow, load_motion_file
    from engine.demos import load_demo
    from engine.errors import EmphasisError

    if args.file is not None:
        try:
            motion, path, name = load_motion_file(args.file), args.file.resolve(), None
        except (EmphasisError, OSError) as exc:
            print(f"emphasis studio: {exc}", file=sys.stderr)
            return 2
    else:
        motion, path, name = load_demo(args.demo or DEFAULT_DEMO), None, args.demo or DEFAULT_DEMO
    app = QApplication.instance() or QApplication([sys.argv[0]])
    app.setApplicationName("Emphasis Studio")
    app.setOrganizationName("EmphasisStudio")
    # Plug-in menus are installed right after the first paint, so their imports
    # (format readers, encoders) do not hold up the window.
    window = MainWindow(motion=motion, path=path, name=name, install_plugins=False)
    if path is not None:
        window.add_recent(path)
    if args.frame is not None:
        window.playhead.set_frame(args.frame)
    if args.first_paint_exit:
        # Benchmark mode: the time from process start to the viewport's first finished paint.
        def report(_seconds: float) -> None:
            if window.viewport.paint_count == 1:
                print(f"first-paint {time.perf_counter() - started:.4f}", flush=True)
                QTimer.singleShot(0, lambda: app.exit(0))

        window.viewport.painted.connect(report)
    window.show()
    # Plug-ins after the first paint (or after 3 s when the viewport cannot paint, no GL).
    plugins_pending = [True]

    def install_plugins_once() -> None:
        if plugins_pending:
            plugins_pending.clear()
            window.install_plugins()

    window.viewport.painted.connect(lambda _s: QTimer.singleShot(0, install_plugins_once))
    QTimer.singleShot(3000, install_plugins_once)
    if not args.first_paint_exit:
        # Documents a crashed studio left unsaved: offered once the window is up.
        QTimer.singleShot(0, window.offer_recovery)
    status = int(app.exec())
    # Delete the window while the application still exists: a window left for
    # QApplication's destructor crashes it there, in QWindowContainer's teardown.
    import shiboken6

    shiboken6.delete(window)
    return status


if __name__ == "__main__":
    sys.exit(main())
