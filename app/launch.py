"""The studio's programs: ``emphasis studio``, ``emphasis-studio`` and ``make run``.

Each opens the studio on a motion file or a bundled demo's name (the default demo
without one), or, where no window can open, says so and what to run instead.
"""

from __future__ import annotations

import os
import sys

from engine.demos import demo_named


def has_display() -> bool:
    """Whether a Qt window can open here (an X or Wayland display, or an explicit platform)."""
    return bool(
        os.environ.get("DISPLAY")
        or os.environ.get("WAYLAND_DISPLAY")
        or os.environ.get("QT_QPA_PLATFORM")
    )


def with_demo_names(argv: list[str]) -> list[str]:
    """``argv`` for :func:`app.studio.main.main` with a positional word that is no file here
    but a bundled demo's name turned into ``--demo NAME``."""
    out = list(argv)
    takes_value = {"--frame", "--demo"}
    for i, word in enumerate(out):
        if word.startswith("-") or (i > 0 and out[i - 1] in takes_value):
            continue
        if demo_named(word) is not None:
            out[i:i + 1] = ["--demo", word]
        break
    return out


def launch(argv: list[str]) -> int:
    """Open the studio with ``argv`` (the studio's options); 0 with a note when there is no display."""
    if not has_display():
        print(
            "emphasis studio: no display here (DISPLAY is not set); headless, use "
            "`emphasis demos`, `emphasis sites FILE`, `emphasis render FILE -o OUT.png`."
        )
        return 0
    from app.studio.main import main as studio_main

    return studio_main(with_demo_names(argv))


def main() -> int:
    """Entry point of the ``emphasis-studio`` program (``emphasis-studio [FILE] [--frame N]``)."""
    return launch(sys.argv[1:])


if __name__ == "__main__":
    sys.exit(main())
