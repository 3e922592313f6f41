"""Site controls in the curve editor with synthetic events: a right click on a control
point opens its menu, a left click inspects it in the site row; switching off and scaling
are one undo step each, drawn muted / sized, counted in the tree; Bake emphasis to keys."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication, QMenu

from app.studio.curves.site_controls_ui import SiteControlsUi
from engine.edits.sites import SiteId
from tests.app.ui_events import mouse_press, mouse_release, plot_pixel

WAIST = ("waist", "x")
TURN = SiteId("waist", "x", "turn", 16.0)



def _site_pixel(window, kind: str):  # type: ignore[no-untyped-def]
    site = next(s for s in window.document.result().channel(*WAIST).sites if s.kind == kind)
    return plot_pixel(window.curve_editor.plot, site.time, site.angle)


def _click(window, pos, button=Qt.MouseButton.LeftButton) -> None:  # type: ignore[no-untyped-def]
    viewport = window.curve_editor.plot.viewport()
    mouse_press(viewport, pos, button)
    mouse_release(viewport, pos, button)
    QApplication.processEvents()


def test_left_click_inspects_a_site_and_the_row_switches_and_scales_it(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor, document = window.curve_editor, window.document
    ui: SiteControlsUi = editor.site_controls
    assert not ui.overlay.isVisible()  # no controls: the empty overlay is not painted
    _click(window, _site_pixel(window, "anticipation"))
    assert ui.inspected == SiteId("waist", "x", "anticipation", 0.0)
    assert "anticipation" in editor.site_row.name.text() and editor.site_row.on_box.isEnabled()
    before = document.motion
    editor.site_row.on_box.setChecked(False)  # as a click on the box
    kinds = [s.kind for s in document.result().channel(*WAIST).sites]
    assert kinds == ["turn", "reaction"]
    assert len(ui.overlay.data) == 1 and ui.overlay.isVisible()  # drawn muted where it would be
    assert "A" not in window.tree.marks()["waist"] and "T" in window.tree.marks()["waist"]
    document.undo_stack.undo()
    assert document.motion is before and editor.site_row.on_box.isChecked()
    plain = next(s for s in document.result().channel(*WAIST).sites if s.kind == "anticipation")
    editor.site_row.scale_box.setValue(1.5)
    site = next(s for s in document.result().channel(*WAIST).sites if s.kind == "anticipation")
    assert site.angle == pytest.approx(0.0 + 1.5 * (plain.angle - 0.0))  # theta_i = 0
    assert document.motion.site_controls["waist"][0].scale == 1.5
    assert float(ui.overlay.data["size"][0]) == pytest.approx(13.0 * 2.0)  # a ring sized by the scale
    document.undo_stack.undo()
    assert document.motion is before and len(ui.overlay.data) == 0


def test_right_click_on_a_site_opens_its_menu_and_each_entry_is_one_undo_step(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor, document = window.curve_editor, window.document
    ui: SiteControlsUi = editor.site_controls
    opened: list[object] = []
    editor.site_markers.site_menu.connect(lambda data, pos: opened.append(data))
    _click(window, _site_pixel(window, "turn"), Qt.MouseButton.RightButton)
    assert len(opened) == 1 and ui.inspected == TURN
    popup = QApplication.activePopupWidget()
    assert isinstance(popup, QMenu) and "turn" in popup.actions()[0].text()
    popup.close()
    menu = ui.menu(TURN)
    count = document.undo_stack.count()
    next(a for a in menu.actions() if a.text() == "Switch off").trigger()
    assert document.undo_stack.count() == count + 1
    waist_x = document.result().channel(*WAIST)
    assert [s.kind for s in waist_x.sites] == ["anticipation", "reaction"]
    assert waist_x.emphasised.values[waist_x.emphasised.times.tolist().index(16.0)] == -10.0
    assert ui.menu(TURN).actions()[1].text() == "Switch on"
    next(a for a in ui.menu(TURN).actions() if a.text() == "Scale 2x").trigger()
    assert document.undo_stack.count() == count + 2
    turn = next(s for s in document.result().channel(*WAIST).sites if s.kind == "turn")
    document.undo_stack.undo()
    document.undo_stack.undo()
    plain = next(s for s in document.result().channel(*WAIST).sites if s.kind == "turn")
    assert turn.angle == pytest.approx(-10.0 + 2.0 * (plain.angle + 10.0))


def test_a_control_survives_a_key_drag_of_its_key(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor, document = window.curve_editor, window.document
    editor.site_controls.set_site(TURN, scale=2.0)
    editor.begin_key_drag((WAIST, 1))
    editor.drag_keys_to(2.0, 0.0)
    editor.end_key_drag()
    assert document.motion.site_controls["waist"][0].key_time == 18.0
    assert "T" in window.tree.marks()["waist"]


def test_bake_emphasis_to_keys_makes_plain_keys_in_one_undo_step(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor, document = window.curve_editor, window.document
    before = document.motion
    emphasised = document.result().channel(*WAIST).emphasised
    frames = np.arange(0.0, 32.0, 0.5)
    curve = emphasised.evaluate(frames, before.interpolant)
    editor.set_key_selection({(WAIST, 1)})
    count = document.undo_stack.count()
    window.bake_action.trigger()
    assert document.undo_stack.count() == count + 1
    assert document.motion.rotations[WAIST] == emphasised  # the control points are keys now
    settings = document.motion.settings_for("waist")
    assert (settings.t_rate, settings.a_rate) == (0.0, 0.0)
    after = document.result().channel(*WAIST).emphasised
    np.testing.assert_allclose(after.evaluate(frames, before.interpolant), curve)
    assert "waist" not in window.tree.marks() or not set("ATR") & set(window.tree.marks()["waist"])
    document.undo_stack.undo()
    assert document.motion is before


def test_the_tooltip_of_a_scaled_site_shows_the_scaled_angle(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    _click(window, _site_pixel(window, "turn"))
    assert editor.site_controls.inspected == TURN
    plain = next(s for s in window.document.result().channel(*WAIST).sites if s.kind == "turn")
    editor.site_row.scale_box.setValue(2.0)
    scaled = next(s for s in window.document.result().channel(*WAIST).sites if s.kind == "turn")
    assert scaled.angle == pytest.approx(-10.0 + 2.0 * (plain.angle + 10.0))  # theta_i = -10
    index = [s.kind for s in window.document.result().channel(*WAIST).sites].index("turn")
    tip = editor.site_tooltip(WAIST, index)
    last = tip.splitlines()[-1]
    assert last.startswith("scaled x2: ") and last.endswith(f"= {scaled.angle:g}")


def test_opening_another_file_drops_the_inspected_site(editor_window) -> None:  # type: ignore[no-untyped-def]
    window = editor_window
    editor = window.curve_editor
    _click(window, _site_pixel(window, "turn"))
    assert editor.site_controls.inspected == TURN and editor.site_row.on_box.isEnabled()
    assert window.open_demo("arch-and-spread")  # the same object names: the site must still go
    assert editor.site_controls.inspected is None
    assert not editor.site_row.on_box.isEnabled()
