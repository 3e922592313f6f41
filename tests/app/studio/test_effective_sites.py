"""At rates 0 nothing claims emphasis: the curve editor mutes and leaves unlabelled the sites whose
point stays on the curve, and the skeleton tree does not mark their objects."""

from __future__ import annotations

from PySide6.QtWidgets import QApplication

from app.studio.curves.curve_editor import AXIS_COLOURS, MUTED_SITE

WAIST = ("waist", "x")



def _fills(editor) -> list[tuple[int, ...]]:  # type: ignore[no-untyped-def]
    return [p.brush().color().getRgb() for p in editor.site_markers.points() if p.data()[0] == WAIST]


def _set_rates(window, t_rate: float, a_rate: float) -> None:  # type: ignore[no-untyped-def]
    document = window.document
    settings = document.motion.settings.updated(t_rate=t_rate, a_rate=a_rate)
    document.apply(document.motion.with_settings(settings), "rates")
    QApplication.processEvents()
    window.curve_editor.layout_labels()


def test_rates_zero_mute_the_sites_and_clear_the_marks(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor, tree = window.curve_editor, window.tree
    assert tree.marks()["waist"] == "ATR"
    assert all(fill[:3] == AXIS_COLOURS["x"] for fill in _fills(editor))
    labels = [label.toPlainText() for label in editor.items[WAIST].labels]
    assert labels == ["anticipation", "turn", "reaction"]

    _set_rates(window, 0.0, 0.0)
    # The turn is still classified (a marker), but drawn muted, unlabelled and not marked.
    assert len(_fills(editor)) == 1
    assert _fills(editor) == [MUTED_SITE]
    assert editor.items[WAIST].labels == []
    assert "waist" not in tree.marks()
    assert tree.items["waist"].text(1) == ""

    _set_rates(window, 0.0, 0.4)  # a_rate alone: the turn moves its key
    assert _fills(editor) == [(*AXIS_COLOURS["x"], 255)]
    assert tree.marks()["waist"] == "T"
    assert [label.toPlainText() for label in editor.items[WAIST].labels] == ["turn"]
