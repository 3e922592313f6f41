"""The viewport's follow-the-root camera: :mod:`app.render.follow`, which the exports share."""

from __future__ import annotations

from app.render.follow import MAX_PATH_SAMPLES, SMOOTH_SECONDS, RootFollower, root_positions

__all__ = ["MAX_PATH_SAMPLES", "RootFollower", "SMOOTH_SECONDS", "root_positions"]
