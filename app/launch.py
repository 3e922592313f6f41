"""``make run``: open the studio on the bundled paper demo, or explain why not."""

from __future__ import annotations

import os
import sys


def has_display() -> bool:
    """Whether a Qt window can open here (an X or Wayland display, or an explicit platform)."""
    return bool(
        os.environ.get("DISPLAY")
        or os.environ.get("WAYLAND_DISPLAY")
        or os.environ.get("QT_QPA_PLATFORM")
    )


def main() -> int:
    if not has_display():
        print(
            "emphasis studio: no display here (DISPLAY is not set); headless, use "
            "`.venv/bin/emphasis demos`, `emphasis sites FILE`, `emphasis render FILE -o OUT.png`."
        )
        return 0
    from app.studio.main import main as studio_main

    return studio_main(sys.argv[1:])


if __name__ == "__main__":
    sys.exit(main())
