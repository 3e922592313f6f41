"""``make screenshot``: the studio on arch-and-spread at frame 16, saved as a PNG.

``--open FILE`` shows a motion file instead (a BVH capture is read with the default
keys, key poses; ``--keys`` chooses others) and ``--select A,B`` the objects whose
curves are shown. ``--lesson STEP`` shows lesson mode (the presenter's layout) at step
STEP (1 = the first) on the first selected object (docs/studio.md names the command of
docs/lesson-mode.png). Runs under Xvfb (the Makefile uses xvfb-run); uses a throw-away settings file so
the user's dock layout is neither read nor changed.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

DEFAULT_OUTPUT = Path("docs/studio.png")
#: The objects whose curves the screenshot shows: the arching chest and the spreading arm.
SHOWN_OBJECTS = ("chest", "upper_arm_r")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("output", nargs="?", type=Path, default=DEFAULT_OUTPUT)
    parser.add_argument("--demo", default="arch-and-spread")
    parser.add_argument("--frame", type=float, default=16.0)
    parser.add_argument("--size", default="1600x1000", help="window size WxH")
    parser.add_argument("--open", type=Path, default=None, metavar="FILE",
                        help="show this motion file instead of a demo")
    parser.add_argument("--keys", default=None, help="keys mode for a capture file (e.g. poses:0.3)")
    parser.add_argument("--select", default=None, help="objects to select, comma-separated")
    parser.add_argument("--lesson", type=int, default=None, metavar="STEP",
                        help="lesson mode at this step (1 = the first)")
    parser.add_argument("--rates", default=None, metavar="T,A",
                        help="the figure's t_rate and a_rate (e.g. 0.5,0.5)")
    args = parser.parse_args(argv)
    width, height = (int(v) for v in args.size.lower().split("x"))

    from app.studio.main import configure_qt

    configure_qt()
    from PySide6.QtCore import QPoint, QSettings, Qt
    from PySide6.QtGui import QPainter
    from PySide6.QtWidgets import QApplication

    from app.studio.main_window import MainWindow
    from engine.demos import load_demo

    app = QApplication.instance() or QApplication([sys.argv[0]])
    with tempfile.TemporaryDirectory() as folder:
        settings = QSettings(str(Path(folder) / "studio.ini"), QSettings.Format.IniFormat)
        if args.open is not None:
            from engine.formats.io import load_motion

            motion = load_motion(args.open, args.keys) if args.keys else load_motion(args.open)
            window = MainWindow(motion, path=args.open.resolve(), settings=settings,
                                recovery_folder=Path(folder) / "recovery")
        else:
            window = MainWindow(load_demo(args.demo), name=args.demo, settings=settings,
                                recovery_folder=Path(folder) / "recovery")
        window.resize(width, height)
        window.show()
        window.resizeDocks([window.curves_dock], [int(height * 0.45)], Qt.Orientation.Vertical)
        names = window.document.motion.skeleton.names
        shown = args.select.split(",") if args.select else SHOWN_OBJECTS
        window.document.set_selection([n for n in shown if n in names])
        window.playhead.set_frame(args.frame)
        if args.rates:
            t_rate, a_rate = (float(v) for v in args.rates.split(","))
            motion = window.document.motion
            window.document.apply(motion.with_settings(motion.settings.updated(t_rate=t_rate, a_rate=a_rate)),
                                  "rates")
        if args.lesson is not None:
            window.lesson_mode.set_on(True)
            for _ in range(20):
                app.processEvents()
            window.lesson_mode.panel.go(args.lesson - 1)
        deadline = time.perf_counter() + 10.0
        while time.perf_counter() < deadline:
            app.processEvents()
            if window.viewport.paint_count > 0:
                break
            time.sleep(0.01)
        window.curve_editor.frame_all()
        for _ in range(20):
            app.processEvents()
            time.sleep(0.01)
        if args.lesson is not None:
            window.lesson_mode.panel.rebuild()  # drawn at the dock's final size
            previous = window.viewport.paint_count
            deadline = time.perf_counter() + 5.0
            while time.perf_counter() < deadline and window.viewport.paint_count == previous:
                app.processEvents()
                time.sleep(0.01)
        image = window.grab().toImage()
        # The viewport is a native GL window, which QWidget.grab does not capture: paint
        # its own read-back of the same frame where it sits.
        painter = QPainter(image)
        painter.drawImage(window.viewport.mapTo(window, QPoint(0, 0)), window.viewport.grabFramebuffer())
        painter.end()
        args.output.parent.mkdir(parents=True, exist_ok=True)
        from engine.formats.motion_json import write_atomic

        write_atomic(args.output, lambda tmp: _save(image, tmp))
        window.document.undo_stack.setClean()
        window.close()
    print(f"wrote {args.output} ({image.width()}x{image.height()})")
    return 0


def _save(image, path: Path) -> None:  # type: ignore[no-untyped-def]
    if not image.save(str(path), "PNG"):
        raise OSError(f"could not write {path}")


if __name__ == "__main__":
    sys.exit(main())
