"""The lesson pictures draw control points with the studio's markers (▲ ◆ ■), not all as diamonds."""

from __future__ import annotations

from app.render.lesson import KIND_MARKERS, lesson_figure
from app.studio.curves.curve_editor import SITE_SYMBOLS
from engine.demos import load_demo
from engine.method.emphasis import emphasize
from engine.method.lesson import SITE_MARKERS, build_lesson


def test_the_lesson_picture_uses_the_studios_markers() -> None:
    motion = load_demo("arch-and-spread")
    lesson = build_lesson(emphasize(motion.with_settings(motion.settings.updated(t_rate=0.5, a_rate=0.5))),
                          "chest", "x")
    figure = lesson_figure(lesson, lesson.steps[3])  # all three control points shown
    drawn = {line.get_marker() for line in figure.axes[0].get_lines() if line.get_linestyle() == "None"}
    assert {KIND_MARKERS[s.kind] for s in lesson.sites} <= drawn
    assert KIND_MARKERS == {"anticipation": "^", "turn": "D", "reaction": "s"}
    # The same shapes as the curve editor's (pyqtgraph: t1 an upward triangle, d a diamond, s a square).
    assert SITE_SYMBOLS == {"anticipation": "t1", "turn": "d", "reaction": "s"}
    assert SITE_MARKERS == {"anticipation": "▲", "turn": "◆", "reaction": "■"}
    texts = " ".join(t.get_text() for t in figure.axes[0].texts)
    assert "▲ anticipation" in texts and "◆ turn" in texts and "■ reaction" in texts
