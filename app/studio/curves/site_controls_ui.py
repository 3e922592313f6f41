"""The curve editor's control over single control points, and "Bake emphasis to keys".

- :class:`SiteMarkers`: the site markers' scatter item; it only emits signals (a left
  click makes a site the inspected one, a right click asks for its menu).
- :class:`SiteRow`: the inspector row of the inspected site (on, scale 0..2).
- :class:`SiteControlsUi`: maps those onto :mod:`engine.edits.sites` (each change one
  undo step), draws the switched-off sites muted where they would be (hollow, grey)
  and a ring sized by the scale around scaled ones, and bakes the selected channels.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QPoint, Qt, Signal
from PySide6.QtGui import QAction
from PySide6.QtWidgets import QCheckBox, QDoubleSpinBox, QHBoxLayout, QLabel, QMenu, QWidget

from app.studio.curves.pg_scatter import CachedBoundsScatter
from app.studio.curves.site_symbols import SITE_SYMBOLS  # the markers' own shapes (▲ ◆ ■)
from engine.edits.sites import SiteId, bake_channels, control_of, off_sites, set_site, site_id
from engine.errors import EmphasisError
from engine.model.motion import ChannelKey
from engine.model.site_controls import MAX_SCALE

if TYPE_CHECKING:
    from app.studio.curves.curve_editor import CurveEditor

#: Scales offered in a site's menu.
MENU_SCALES = (0.0, 0.5, 1.0, 1.5, 2.0)
#: Fill and outline of a switched-off site.
OFF_BRUSH, OFF_PEN = (0, 0, 0, 0), (150, 150, 150, 200)
#: Size (px) of a site marker at scale 1; a scaled site's ring is this times its scale.
MARKER_SIZE = 13.0


class SiteMarkers(CachedBoundsScatter):
    """A scatter of site markers whose points' ``data`` name a site; emits signals only.

    Signals
    -------
    site_clicked(data)
        Left click on a marker.
    site_menu(data, screen_pos)
        Right click on a marker (``screen_pos`` a ``QPoint`` for the menu).
    """

    site_clicked = Signal(object)
    site_menu = Signal(object, object)

    def mouseClickEvent(self, ev: Any) -> None:  # noqa: N802 (Qt override)
        hits = self.pointsAt(ev.pos()) if len(self.data) else []
        if not len(hits) or ev.button() not in (Qt.MouseButton.LeftButton, Qt.MouseButton.RightButton):
            ev.ignore()
            return
        ev.accept()
        data = hits[-1].data()
        if ev.button() == Qt.MouseButton.RightButton:
            self.site_menu.emit(data, ev.screenPos().toPoint())
        else:
            self.site_clicked.emit(data)


class SiteRow(QWidget):
    """The inspected site: its name, an on switch and its scale (0 to 2).

    Signals
    -------
    edited(on, scale)
        The switch or the scale was changed by the user.
    """

    edited = Signal(bool, float)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        layout = QHBoxLayout(self)
        layout.setContentsMargins(4, 0, 4, 2)
        self.name = QLabel("no site: click a control point (right-click for its menu)")
        self.name.setStyleSheet("color: gray")
        self.on_box = QCheckBox("on")
        self.on_box.setObjectName("site_on_box")
        self.on_box.setToolTip("Off removes this one control point, as if its effect were off for this key")
        self.scale_box = QDoubleSpinBox()
        self.scale_box.setObjectName("site_scale_box")
        self.scale_box.setRange(0.0, MAX_SCALE)
        self.scale_box.setSingleStep(0.1)
        self.scale_box.setDecimals(2)
        self.scale_box.setKeyboardTracking(False)
        self.scale_box.setSuffix(" x")
        self.scale_box.setToolTip("Scale of this control point's offset from its key (0 to 2; 0 is off)")
        for w in (self.name, self.on_box, self.scale_box):
            layout.addWidget(w)
        layout.addStretch(1)
        self.on_box.toggled.connect(lambda on: self.edited.emit(bool(on), float(self.scale_box.value())))
        self.scale_box.valueChanged.connect(lambda s: self.edited.emit(self.on_box.isChecked(), float(s)))
        self.show_site(None, True, 1.0)

    def show_site(self, text: str | None, on: bool, scale: float) -> None:
        """Show a site (``text`` its name) or none (None), without emitting ``edited``."""
        for w in (self.on_box, self.scale_box):
            w.blockSignals(True)
            w.setEnabled(text is not None)
        self.on_box.setChecked(on)
        if scale != self.scale_box.value():  # the same value repaints the box and the dock under it
            self.scale_box.setValue(scale)
        for w in (self.on_box, self.scale_box):
            w.blockSignals(False)
        if text is not None:
            self.name.setText(text)
            self.name.setStyleSheet("")


def describe(which: SiteId) -> str:
    """A site's name for the user, e.g. ``waist.x anticipation (key at frame 0)``."""
    return f"{which.object}.{which.axis} {which.kind} (key at frame {which.key_time:g})"


class SiteControlsUi:
    """The site controls of one curve editor (see the module docstring)."""

    def __init__(self, editor: CurveEditor, row: SiteRow) -> None:
        self.editor = editor
        self.row = row
        self.inspected: SiteId | None = None
        self.overlay = SiteMarkers(pxMode=True, hoverable=True, tip=lambda x, y, data: self._tip(data))
        self.overlay.setZValue(16)  # over the site markers, under the key handles
        editor.plot.addItem(self.overlay)
        self._shown: object = None  # what the overlay shows (controls and channels)
        markers = editor.site_markers
        assert isinstance(markers, SiteMarkers)
        markers.site_clicked.connect(lambda data: self.inspect(self._id_of_marker(data)))
        markers.site_menu.connect(lambda data, pos: self.open_menu(self._id_of_marker(data), pos))
        self.overlay.site_clicked.connect(self.inspect)
        self.overlay.site_menu.connect(self.open_menu)
        row.edited.connect(self._typed)
        editor.document.changed.connect(self.refresh)
        editor.document.replaced.connect(self._on_replaced)
        editor.document.selection_changed.connect(self.refresh)

    def _on_replaced(self) -> None:
        """Another file: no site of the previous one stays inspected (its names may recur)."""
        self.inspected = None
        self.refresh()

    def _id_of_marker(self, data: Any) -> SiteId | None:
        key, index = data
        items = self.editor.items.get(key)
        if items is None or items.shown_sites is None or int(index) >= len(items.shown_sites):
            return None
        return site_id(self.editor.document.motion, items.shown_sites.record(int(index)))

    def _tip(self, which: SiteId) -> str:
        control = control_of(self.editor.document.motion, which)
        state = "switched off" if control.factor == 0.0 else f"scaled {control.scale:g}x"
        return f"{describe(which)}: {state}\n(click to inspect, right-click for its menu)"

    def inspect(self, which: SiteId | None) -> None:
        """Make ``which`` the site the inspector row shows."""
        self.inspected = which
        self._show_row()

    def _show_row(self) -> None:
        which = self.inspected
        if which is None:
            self.row.show_site(None, True, 1.0)
            return
        control = control_of(self.editor.document.motion, which)
        self.row.show_site(describe(which), control.on, control.scale)

    def set_site(self, which: SiteId, on: bool | None = None, scale: float | None = None) -> bool:
        """Switch or scale site ``which``: one undo step; whether anything changed."""
        document = self.editor.document
        try:
            motion = set_site(document.motion, which, on, scale)
        except EmphasisError as exc:
            self.editor.message.emit(str(exc))
            return False
        if motion is document.motion:
            return False
        what = ("off" if on is False else "on") if on is not None else f"x{scale:g}"
        document.apply(motion, f"{which.kind} {what}")
        return True

    def _typed(self, on: bool, scale: float) -> None:
        if self.inspected is not None:
            self.set_site(self.inspected, on, scale)

    def menu(self, which: SiteId) -> QMenu:
        """The right-click menu of site ``which`` (its actions set it; one undo step each)."""
        control = control_of(self.editor.document.motion, which)
        menu = QMenu(self.editor)
        title = menu.addAction(describe(which))
        title.setEnabled(False)
        toggle = QAction("Switch off" if control.on else "Switch on", menu)
        toggle.triggered.connect(lambda: self.set_site(which, on=not control.on))
        menu.addAction(toggle)
        for scale in MENU_SCALES:
            action = QAction(f"Scale {scale:g}x" + (" (off)" if scale == 0.0 else ""), menu)
            action.setCheckable(True)
            action.setChecked(control.on and control.scale == scale)
            action.triggered.connect(lambda _checked=False, s=scale: self.set_site(which, on=True, scale=s))
            menu.addAction(action)
        reset = QAction("Reset (on, 1x)", menu)
        reset.triggered.connect(lambda: self.set_site(which, on=True, scale=1.0))
        menu.addAction(reset)
        return menu

    def open_menu(self, which: SiteId | None, pos: QPoint) -> None:
        if which is None:
            return
        self.inspect(which)
        self.menu(which).popup(pos)

    def refresh(self) -> None:
        """Redraw the overlay when the controls or the shown channels changed (cheap otherwise)."""
        editor = self.editor
        motion = editor.document.motion
        channels = list(editor.items)
        controlled = [k for k in channels if k[0] in motion.site_controls]
        state = (dict(motion.site_controls), tuple(channels),
                 tuple(id(motion.rotations[k]) for k in controlled),
                 tuple(id(motion.settings_for(k[0])) for k in controlled))
        if self.inspected is not None and self.inspected.object not in motion.skeleton.names:
            self.inspected = None
        self._show_row()
        if state == self._shown:
            return
        self._shown = state
        if not controlled:
            self.overlay.setData(x=np.zeros(0), y=np.zeros(0))
            self.overlay.setVisible(False)  # nothing to draw: no paint call per repaint (issue 10)
            return
        xs, ys, sizes, pens, brushes, data = [], [], [], [], [], []
        for which, time, angle in off_sites(motion, controlled):
            xs.append(time)
            ys.append(angle)
            sizes.append(MARKER_SIZE)
            pens.append(pg.mkPen(*OFF_PEN, width=1.5, style=Qt.PenStyle.DashLine))
            brushes.append(pg.mkBrush(*OFF_BRUSH))
            data.append(which)
        result = editor.document.result()
        for key in controlled:
            arrays = result.site_arrays(*key)
            for i in range(len(arrays)):
                which = site_id(motion, arrays.record(i))
                control = control_of(motion, which)
                if control.on and control.scale not in (0.0, 1.0):
                    xs.append(float(arrays.time[i]))
                    ys.append(float(arrays.angle[i]))
                    sizes.append(MARKER_SIZE * (0.5 + control.scale))
                    pens.append(pg.mkPen(255, 220, 80, 220, width=1.5))
                    brushes.append(pg.mkBrush(0, 0, 0, 0))
                    data.append(which)
        self.overlay.setData(x=np.array(xs), y=np.array(ys), size=np.array(sizes), pen=pens, brush=brushes,
                             symbol=[SITE_SYMBOLS[d.kind] for d in data], data=data)
        self.overlay.setVisible(bool(xs) and not editor.normalize.on)  # normalized: a reading view

    def bake_selected(self) -> bool:
        """Bake the emphasis of the channels with selected keys (every shown channel when no key
        is selected) into keys, whole objects at a time; one undo step."""
        editor = self.editor
        chosen: list[ChannelKey] = list(dict.fromkeys(key for key, _i in editor.selected_keys))
        if not chosen:
            chosen = editor.editable_channels()
        motion = editor.document.motion
        objects = set(obj for obj, _axis in chosen)
        channels = [k for k in motion.channel_keys() if k[0] in objects]
        try:
            baked = bake_channels(motion, editor.document.result(), channels)
        except EmphasisError as exc:
            editor.message.emit(str(exc))
            return False
        editor.document.apply(baked, "bake emphasis to keys")
        editor.message.emit(f"baked {len(channels)} channel{'s' if len(channels) != 1 else ''} of "
                      f"{', '.join(sorted(objects))} into keys (their angle rates are now 0)")
        return True
