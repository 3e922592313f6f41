"""The marker symbol of each site kind (pyqtgraph symbol names): the curve editor's site
markers, the site controls' overlay and the lesson's markers draw the same shapes."""

from __future__ import annotations

#: Anticipation ▲, turn ◆, reaction ■.
SITE_SYMBOLS: dict[str, str] = {"anticipation": "t1", "turn": "d", "reaction": "s"}

__all__ = ["SITE_SYMBOLS"]
