"""The curve editor: angle curves of the selected objects, draggable keys, emphasis sites.

For every shown channel (object, axis) it draws the unemphasised curve dashed and
the emphasised curve solid over it (paper Figs. 4 and 5), x/y/z in fixed colours,
the keys as draggable handles and the control points the engine computed
(anticipation, turn, reaction) with their own symbols, a label naming the
principle and a hover tooltip with the equation and its numbers
(:mod:`engine.method.explain`). All numbers come from the engine; this module only maps
mouse gestures to key edits (``Channel`` copies) and engine results to plot items.

Mouse and keys
--------------
- drag a key: moves it (and every selected key) in time and angle; time snaps to
  whole frames, Ctrl frees it; Shift locks the drag to the axis it moves most along;
  a key never passes its neighbours in time; Escape or a right click cancels. The
  emphasised curve follows live; the whole drag is one undo step. Keys sit above
  the playhead, so a key under it is still dragged.
- click selects a key, Shift-click adds/removes one, Ctrl-click removes one;
  left-drag on empty space box-selects (Shift adds, Ctrl removes); a click on
  empty space clears the selection; middle-drag pans, right-drag and the wheel
  zoom (Ctrl+wheel: time only, Shift+wheel: angle only).
- A / Ctrl+A select all, Alt+A deselects, Ctrl+I inverts, K selects the keys at the
  selected keys' frames; F frames the selection, Home everything.
- Delete / Backspace removes the selected keys; double-click on a curve inserts a
  key there, I one at the playhead on every shown channel; Ctrl+C / Ctrl+V copy and
  paste at the playhead (Ctrl+Shift+V: keeping the offset from it); the arrow keys
  nudge (a frame, or a degree; Shift: ten); G / S / R grab, scale and rotate the selection
  (modal, :mod:`app.studio.curves.modal_transform`); T cycles the selected
  keys' interpolation (pchip, linear, constant, Bézier); V sets their handle type; Shift+E
  their channels' extrapolation (pre and post infinity); a right click on a key opens its menu.
- click or drag the time ruler (or the yellow line) to scrub.
- Up / Down with no key selected (Ctrl+Up / Ctrl+Down always) jump to the next / previous key,
  Ctrl+P / Alt+P set and clear the preview range (app.studio.curves.key_navigation); Ctrl+F
  types in the channel filter, H / Shift+H / Alt+H hide and reveal channels
  (app.studio.curves.channel_tools); the dope strip under the plot (app.studio.curves.dope_strip).

The rules are :mod:`engine.edits`; the input items are :mod:`app.studio.curves.key_items`
and only emit signals, which this module connects.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import cache
from itertools import repeat
from typing import Any

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QEvent, QPointF, QRectF, Qt, QTimer, Signal
from PySide6.QtGui import QKeyEvent
from PySide6.QtWidgets import QGraphicsItem, QVBoxLayout, QWidget

from app.studio.curves.capture_lines import CaptureLayer, CaptureLines
from app.studio.curves.channel_colours import channel_colours
from app.studio.curves.curve_set import CurveSet, dash_mask
from app.studio.curves.key_items import CTRL, SHIFT, EditorViewBox, KeyHandles, TimeRuler
from app.studio.curves.pg_scatter import (
    CachedBoundsScatter,
    move_points,
    replace_points,
    restyle_points,
    set_styled_points,
    show_points,
    styled_like,
)
from app.studio.curves.playhead_line import PlayheadLine
from app.studio.curves.site_labels import SiteLabel, SiteLabelLayer
from app.studio.curves.site_symbols import SITE_SYMBOLS
from app.studio.curves.static_layer import StaticLayerPlot
from app.studio.document import Document
from app.studio.panels.transport import Playhead
from engine.edits import selection as sel
from engine.edits.channel_filter import filtered
from engine.edits.channels import ChannelFlags
from engine.edits.drag import DragSession
from engine.edits.keys import (
    Clipboard,
    EditResult,
    copy_keys,
    delete_keys,
    insert_keys,
    nudge_keys,
    paste_keys,
    scale_keys,
    set_key,
)
from engine.edits.renumber import renumbered_keys
from engine.errors import EditError
from engine.method.emphasis import SITE_KINDS, EmphasisResult, SiteArrays
from engine.method.explain import PRINCIPLE_NAMES, number, site_explanation
from engine.model.curve_spans import changed_span
from engine.model.curves import Channel, PackedCurves
from engine.model.loops import channel_wraps
from engine.model.motion import ChannelKey, Motion
from engine.model.settings import EmphasisSettings

#: Fixed axis colours (red, green, blue family, distinct for colour-blind viewers too).
AXIS_COLOURS: dict[str, tuple[int, int, int]] = {
    "x": (235, 80, 70),
    "y": (70, 190, 90),
    "z": (80, 140, 255),
}
#: Home (frame all) shows at least this many frames and degrees (a one-frame, flat motion).
MIN_FRAMED_FRAMES, MIN_FRAMED_DEGREES = 2.0, 2.0


def _at_least(low: float, high: float, span: float) -> tuple[float, float]:
    """``(low, high)`` widened about its middle to at least ``span``."""
    if high - low >= span:
        return low, high
    middle = (low + high) / 2.0
    return middle - span / 2.0, middle + span / 2.0


#: F frames the selected keys in at least this share of the motion's frames and of their
#: channels' angle range (a single key: context around it, not a fraction of a frame).
FRAME_MIN_SPAN = 0.2
SELECTED_BRUSH = pg.mkBrush(255, 220, 40)
KEY_BRUSH = pg.mkBrush(30, 30, 34)
#: At most this many principle labels are shown (those of the sites in view; markers always).
MAX_LABELS = 60
#: With no object selected, all channels are shown when there are at most this many.
MAX_UNSELECTED_CHANNELS = 30
#: With more sites than this in view, no principle labels are drawn.
MAX_LABEL_CANDIDATES = 400
#: Emphasised curves are drawn 2 px wide up to this many shown channels, 1 px beyond
#: (wide polylines are the costliest thing the editor paints; many curves clutter anyway).
WIDE_CURVES_UP_TO = 6
#: Pixel distance from a curve within which a double-click inserts a key on it.
PICK_PIXELS = 12.0
#: Value step of the Up/Down arrows (degrees; Shift: ten times it).
NUDGE_VALUE = 1.0

KeyRef = sel.KeyRef
Selection = sel.Selection


def sample_grid(first: float, last: float) -> np.ndarray:
    """Times at which curves are drawn: four samples a frame, between 200 and 4000 points
    (the plot draws only the part in view, downsampled to its pixels)."""
    count = int(min(max((last - first) * 4.0 + 1.0, 200.0), 4000.0))
    return np.linspace(first, last, count)


def _axis_pen(axis: str, dashed: bool, width: float) -> Any:
    style = Qt.PenStyle.DashLine if dashed else Qt.PenStyle.SolidLine
    return pg.mkPen(AXIS_COLOURS.get(axis, (200, 200, 200)), width=width, style=style)


@cache
def _handle_pen(axis: str) -> Any:
    """The outline of the key handles of an ``axis`` channel (one pen object per axis,
    so pyqtgraph's symbol atlas renders each style once)."""
    return _axis_pen(axis, False, 2.0)


@cache
def _site_brush(axis: str) -> Any:
    """The fill of the site markers of an ``axis`` channel (one brush object per axis)."""
    return pg.mkBrush(*AXIS_COLOURS.get(axis, (200, 200, 200)))


#: The fill of a site that does not move the curve (its effect is zero at the current rates).
MUTED_SITE = (110, 110, 110, 140)
_MUTED_BRUSH = pg.mkBrush(*MUTED_SITE)


def _effective(sites: SiteArrays) -> np.ndarray:
    """Per site, whether it moves the curve (all, for arrays without the flag)."""
    return sites.effective if sites.effective is not None else np.ones(len(sites), dtype=bool)


def _site_brushes(axis: str, sites: SiteArrays) -> np.ndarray:
    """The marker fills of ``sites``: the axis colour, muted where the site has no effect."""
    brushes = _filled(len(sites), _site_brush(axis))
    brushes[~_effective(sites)] = _MUTED_BRUSH
    return brushes


#: The marker symbol of each site kind, indexed like :data:`SITE_KINDS`.
_KIND_SYMBOLS = np.array([SITE_SYMBOLS[kind] for kind in SITE_KINDS], dtype=object)


def _filled(count: int, value: object) -> np.ndarray:
    """An object array of ``count`` references to ``value``."""
    array = np.empty(count, dtype=object)
    array.fill(value)
    return array


def _refs(key: ChannelKey, count: int) -> np.ndarray:
    """The point data ``(key, 0) .. (key, count - 1)`` as an object array."""
    return np.fromiter(zip(repeat(key, count), range(count), strict=True), dtype=object, count=count)


class LiveHandles(CachedBoundsScatter):
    """The key handles of the channels being dragged, for the duration of the drag (empty
    otherwise; see ``CurveEditor._begin_live``). Not hoverable, no point data."""


class LiveSites(CachedBoundsScatter):
    """The site markers of the channels being dragged, for the duration of the drag (empty
    otherwise; see ``CurveEditor._begin_live``). Not hoverable, no point data."""


class _PlotWidget(StaticLayerPlot):
    """The plot, forwarding editing keys to the editor before pyqtgraph sees them.

    Its static layer (app.studio.curves.static_layer) holds the axes with their grid, the
    unemphasised curves and their names, so that a rate drag repaints only the
    emphasised curves and the sites over one copied pixmap.
    """

    def __init__(self, editor: CurveEditor, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._editor = editor
        self.setFocusPolicy(Qt.FocusPolicy.StrongFocus)

    def event(self, ev: QEvent) -> bool:
        if (ev.type() == QEvent.Type.ShortcutOverride and isinstance(ev, QKeyEvent)
                and self._editor.takes_key(ev)):
            ev.accept()  # the editor's key, not a window shortcut (the arrows nudge keys)
            return True
        return bool(super().event(ev))  # PlotWidget's (untyped pyqtgraph)

    def keyPressEvent(self, ev: QKeyEvent) -> None:  # noqa: N802 (Qt override)
        if self._editor.handle_key(ev):
            ev.accept()
            return
        super().keyPressEvent(ev)


@dataclass
class _ChannelItems:
    """The plot items of one shown channel and the engine data they currently show
    (its curves are rows of the editor's shared ``original_curves`` and
    ``emphasised_curves``, its key handles and site markers points of the shared
    ``key_handles`` and ``site_markers``)."""

    key: ChannelKey
    labels: list[SiteLabel] = field(default_factory=list)  # the principle labels showing now
    original: Channel | None = None
    settings: EmphasisSettings | None = None
    emphasised: Channel | None = None
    shown_sites: SiteArrays | None = None  # the sites the markers show (arrays; records on hover)
    grid_id: int = -1


#: A channel whose sites changed: its items, the new sites and the settings they come from.
_SiteChange = tuple[_ChannelItems, SiteArrays, EmphasisSettings]
#: A curve to sample on the grid: its channel key, the keys drawn now (None: unknown), the new
#: keys and the samples drawn now (see CurveEditor._sampled).
_Resample = tuple[ChannelKey, Channel | None, Channel, np.ndarray | None]


class CurveEditor(QWidget):
    """The curve editor widget (see the module docstring for the gestures).

    ``plot`` is the pyqtgraph PlotWidget; ``items[channel_key]`` the items and data of
    each shown channel; ``original_curves`` and ``emphasised_curves`` the two
    :class:`CurveSet` items holding every shown channel's curves (tests read them by
    channel key); ``key_handles`` and ``site_markers`` the two scatter items holding
    every shown channel's keys and sites (each point's ``data`` is its
    ``(channel_key, index)``); ``selected_keys`` the selected keys as
    ``((object, axis), key_index)``.
    """

    #: A user-facing message for the status bar (e.g. why a delete was refused).
    message = Signal(str)
    #: The key selection or the shown channels changed (the dope strip follows).
    keys_selected = Signal()

    def __init__(self, document: Document, playhead: Playhead, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.document = document
        self.playhead = playhead
        self.view_box = EditorViewBox()
        self.time_ruler = TimeRuler()  # a click or drag on it scrubs
        self.plot = _PlotWidget(self, viewBox=self.view_box, axisItems={"bottom": self.time_ruler},
                                background=(24, 24, 28))
        self.plot.showGrid(x=True, y=True, alpha=0.18)
        self.plot.setLabel("bottom", "frame")
        self.plot.setLabel("left", "angle", units="°")
        # Frames and degrees are never "x0.001" or "m°" (a one-frame or flat motion's tiny range).
        for side in ("bottom", "left"):
            self.plot.getAxis(side).enableAutoSIPrefix(False)
        self.plot.getPlotItem().setMenuEnabled(False)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.plot)
        self.playhead_line = PlayheadLine(self.plot, playhead, z=30, hover=True)
        self.hint = pg.TextItem("select objects in the skeleton tree", color=(160, 160, 160),
                                anchor=(0.5, 0.5))
        self.items: dict[ChannelKey, _ChannelItems] = {}
        self._own_key_selection = False  # the editor is writing the document's key selection
        #: The document's key selection grouped by channel (see _selection_groups).
        self._selection_by_channel: tuple[frozenset[KeyRef], dict[ChannelKey, list[int]]] | None = None
        # Sites above the curves, handles above the sites.
        self.key_handles = KeyHandles()
        self.channel_flags = ChannelFlags()  # show/hide, solo, lock (app.studio.curves.channel_list)
        self.clipboard = Clipboard()
        self.active_key: KeyRef | None = None  # the key the typed time and value edit
        self.name_filter = ""  # the channel filter box's pattern (app.studio.curves.channel_tools)
        self._connect_input()
        from app.studio.curves.site_controls_ui import SiteMarkers  # emits signals only (site menu, inspect)

        self.site_markers = SiteMarkers(size=13, pen=pg.mkPen(255, 255, 255, width=1.2),
                                               brush=_site_brush("x"), hoverable=True,
                                               tip=lambda x, y, data: self.site_tooltip(*data), pxMode=True)
        self.site_markers.setZValue(15)
        # All shown curves in two items (see app.studio.curves.curve_set), emphasised over original.
        # The key handles do not change while a rate slider moves: Qt keeps them as one
        # pixmap of the view and repaints them by copying (the originals are in the
        # plot's static layer, see _PlotWidget).
        self.original_curves = CurveSet()
        self.original_curves.setZValue(5)
        # While keys are dragged, the dragged channels' originals and key handles are drawn
        # by these two (hidden in original_curves and key_handles), so that the static
        # layer and the handle pixmap stay as they are for the whole drag; its end puts
        # them back (see _begin_live, _end_live).
        self.live_originals = CurveSet()
        self.live_originals.setZValue(5)
        self.live_handles = LiveHandles(size=11, pen=_handle_pen("x"), brush=KEY_BRUSH, pxMode=True)
        self.live_handles.setZValue(20)
        self._live: list[ChannelKey] = []
        self._sites_live = False  # the dragged channels' sites are in live_sites (hidden in site_markers)
        self.emphasised_curves = CurveSet()
        self.emphasised_curves.setZValue(6)
        # The same for the dragged channels' emphasised curves and sites: only the dragged
        # channels are redone by the engine, so the other curves and markers are kept as
        # pixmaps for the drag (see _begin_live) and only these are painted per step.
        self.live_emphasised = CurveSet()
        self.live_emphasised.setZValue(6)
        self.live_sites = LiveSites(size=13, pen=pg.mkPen(255, 255, 255, width=1.2), pxMode=True)
        self.live_sites.setZValue(15)
        # Motion capture: the dense capture faint under everything (static layer), and
        # the offset layer that makes both curves the figure's angles (app.studio.curves.capture_lines).
        self.capture_lines = CaptureLines(lambda key: AXIS_COLOURS.get(key[1], (200, 200, 200)))
        self.capture_lines.setZValue(4)
        self.capture_layer = CaptureLayer()
        self._capture_seen: object = None
        self.key_handles.setCacheMode(QGraphicsItem.CacheMode.DeviceCoordinateCache)
        for item in (self.capture_lines, self.original_curves, self.live_originals, self.emphasised_curves,
                     self.live_emphasised, self.key_handles, self.live_handles, self.site_markers,
                     self.live_sites):
            self.plot.addItem(item)
        from app.studio.curves.site_controls_ui import SiteControlsUi

        self.site_controls = SiteControlsUi(self, self.site_row)  # site menu, muted / sized sites, bake
        from app.studio.curves.normalize_view import NormalizedView

        self.normalize = NormalizedView(self)  # N: every curve in -1..1, editable in those units
        from app.studio.curves.modal_transform import ModalTransform

        self.transform = ModalTransform(self)  # G / S / R, pivot, snapping, Shift+S, Ctrl+G, Shift+Tab
        from app.studio.curves.curve_tools import CurveTools

        self.curve_tools = CurveTools(self)  # the tween bar above the plot, filters (Curve tools menu)
        from app.studio.curves.modal_tween import ModalTween

        self.modal_tween = ModalTween(self)  # Alt+D, Shift+Alt+1..4: the tween tools with the mouse, modal
        # The originals (with the curve names) and the axes (with the grid) in the plot's
        # static layer, in the order pyqtgraph stacks them (the axes over the view).
        plot_item = self.plot.getPlotItem()
        self._static_items: list[tuple[QGraphicsItem, QGraphicsItem | None]] = [
            (self.capture_lines, self.view_box), (self.original_curves, self.view_box),
            (plot_item.getAxis("left"), None), (plot_item.getAxis("bottom"), None)]
        self.plot.set_static_items(self._static_items)
        self.original_curves.on_change = self.plot.invalidate_static
        self.capture_lines.on_change = self.plot.invalidate_static
        # A new width keeps the view range but changes the samples per pixel and the dashes.
        self.view_box.sigResized.connect(lambda *_args: self._on_range_changed())
        # (channel, key count) of each channel in key_handles, in point order; None: rebuild.
        self._key_layout: list[tuple[ChannelKey, int]] | None = None
        self._key_offsets: dict[ChannelKey, int] = {}
        self._sites_laid_out = False  # site_markers holds every shown channel's shown_sites
        self._drag: DragSession | None = None
        self._live_wanted: frozenset[ChannelKey] = frozenset()  # preview_live(): a slider gesture's channels
        self._grid = np.zeros(0)
        self._grid_id = 0
        self._dashes = np.ones(0, dtype=bool)
        self._grid_range: tuple[float, float, int, float] | None = None
        self._labels_dirty = False
        self._layout_pending = False
        # The principle labels: records drawn by one item (app.studio.curves.site_labels), reused
        # across updates, so a drag creates nothing.
        self.site_labels = SiteLabelLayer()
        self.site_labels.setZValue(16)
        self.plot.addItem(self.site_labels, ignoreBounds=True)
        # During a key drag the dragged channels' labels move to this layer; the others stay
        # still, and their layer is kept as a pixmap for the drag.
        self.live_labels = SiteLabelLayer()
        self.live_labels.setZValue(16)
        self.plot.addItem(self.live_labels, ignoreBounds=True)
        self._label_pool: list[SiteLabel] = []
        #: Each shown channel's curve colour (set by refresh; the normalized view draws in them too).
        self.channel_colours: dict[ChannelKey, tuple[int, int, int]] = {}
        # The placed labels: (label, channel items, site index, site kind index), for
        # _follow_labels during a gesture.
        self._label_sites: list[tuple[SiteLabel, _ChannelItems, int, int]] = []
        # The sites (and grid) the placed labels were last put at, per channel: a key drag
        # moves one channel's sites, and only its labels need moving.
        self._labelled_sites: dict[ChannelKey, tuple[SiteArrays | None, Channel | None, int]] = {}
        self._resample_pending = False
        self._drawn_motion: Motion | None = None  # the motion refresh() last drew (Document.change_from)
        self.view_box.sigRangeChanged.connect(lambda *_args: self._on_range_changed())
        self._skip_hover_scan_mid_drag()
        document.changed.connect(self.refresh)
        document.selection_changed.connect(self._on_selection)
        document.replaced.connect(self._on_replaced)
        document.gesture_ended.connect(self._on_gesture_ended)
        document.key_selection_changed.connect(self._on_key_selection_changed)
        from app.studio.curves.handle_items import BezierHandles  # Bézier handles: drawn, dragged, V

        self.bezier_handles = BezierHandles(self)
        self.keys_selected.connect(self.bezier_handles.refresh)
        from app.studio.curves.handle_selection import HandleSelection  # selected handles move together

        self.handle_selection = HandleSelection(self)
        from app.studio.curves.extrapolation_menu import ExtrapolationMenu  # pre/post infinity, Shift+E

        self.extrapolation = ExtrapolationMenu(self)
        from app.studio.curves.extrapolation_lines import ExtrapolationLines  # beyond a cyclic capture

        self.extrapolation_lines = ExtrapolationLines(self)
        self.rebuild()
        # A fixed view (no auto-range): edits then redraw the curves without re-fitting the axes.
        self.frame_all()
        from app.studio.curves.channel_tools import ChannelTools
        from app.studio.curves.dope_strip import DopeStrip
        from app.studio.curves.key_navigation import KeyNavigation

        self.navigation = KeyNavigation(self)  # Up/Down jump to keys; Ctrl+P / Alt+P preview range
        self.channel_tools = ChannelTools(self)  # the channel filter box; H / Shift+H / Alt+H
        self.dope_strip = DopeStrip(self)  # one tick per key frame (the window puts it under the plot)

    # -- which channels are shown -----------------------------------------------------
    def candidate_channels(self) -> list[ChannelKey]:
        """The channels of the selected objects; with nothing selected, every keyed channel
        when there are at most :data:`MAX_UNSELECTED_CHANNELS` of them (a small rig), else none
        (the channel list lists them)."""
        motion = self.document.motion
        keys = motion.channel_keys()
        if self.name_filter:  # the filter box: the selected objects' channels, or every channel
            chosen = set(self.document.selected)
            return filtered([k for k in keys if not chosen or k[0] in chosen], self.name_filter)
        if self.document.selected:
            chosen = set(self.document.selected)
            return [k for k in keys if k[0] in chosen]
        return keys if len(keys) <= MAX_UNSELECTED_CHANNELS else []

    def shown_channels(self) -> list[ChannelKey]:
        """The :meth:`candidate_channels` the channel list's show and solo switches let through."""
        return self.channel_flags.shown(self.candidate_channels())

    def _on_selection(self) -> None:
        self.rebuild()
        self.frame_all()

    @property
    def selected_keys(self) -> Selection:
        """The selected keys: the document's one key selection (:attr:`Document.selected_keys`)."""
        return self.document.selected_keys

    @selected_keys.setter
    def selected_keys(self, keys: Iterable[KeyRef]) -> None:
        self._own_key_selection = True  # the editor redraws what it changes itself
        try:
            self.document.set_key_selection(keys)
        finally:
            self._own_key_selection = False

    def _on_key_selection_changed(self, previous: Selection) -> None:
        """Another view changed the document's key selection: restyle the keys it touched."""
        if self._own_key_selection:
            return
        if self.active_key not in self.selected_keys:
            self.active_key = min(self.selected_keys) if len(self.selected_keys) == 1 else None
            self._show_active_key()
        self._restyle_keys({k[0] for k in previous ^ self.selected_keys})
        self.keys_selected.emit()

    def _on_replaced(self) -> None:
        self.selected_keys = frozenset()
        self.active_key = None
        self.channel_flags = self.channel_flags.restricted_to(self.document.motion.rotations)
        self._drag = None
        # The new view first (frame_all's, from the capture lines it draws and the shown curves),
        # so the rebuild samples the curves once, for it, not for the old view and then again.
        shown = self.shown_channels()
        self.capture_lines.show(self.document.motion.capture, shown)
        self._frame(shown)
        self.rebuild()

    def rebuild(self) -> None:
        """Recreate the plot items for the shown channels."""
        self.items.clear()
        self._key_layout = None
        self._key_offsets = {}
        self._sites_laid_out = False
        self._live = []
        self._clear_live_items()
        shown = self.shown_channels()
        if not shown:
            for scatter in (self.key_handles, self.site_markers):
                scatter.setData(x=np.zeros(0), y=np.zeros(0))
            self.hide_site_labels()  # refresh() lays out no labels without channels
        self.selected_keys = {k for k in self.selected_keys if k[0] in shown}
        for key in shown:
            self.items[key] = _ChannelItems(key)
        # The dashes of the originals are gaps in the sampled polyline (see dash_mask): Qt's
        # dashed pens cost tens of milliseconds a repaint on long curves.
        # A colour per channel (app.studio.curves.channel_colours), chosen once per channel set.
        colours = channel_colours(shown, AXIS_COLOURS)
        self.channel_colours = colours
        self.original_curves.set_curves(shown, [pg.mkPen(colours[k], width=1.0) for k in shown])
        width = self._emphasised_width()
        self.emphasised_curves.set_curves(shown, [pg.mkPen(colours[k], width=width) for k in shown])
        if hasattr(self, "channel_list"):  # rows in their curve's colour
            listed: dict[ChannelKey | str, tuple[int, int, int]] = dict(AXIS_COLOURS.items())
            listed.update(colours.items())  # a channel's own colour over its axis's
            if listed != self.channel_list.colours:
                self.channel_list.colours = listed
                self._list_channels()
        self._grid_range = None  # every curve is resampled by refresh()
        self.capture_layer.forget(shown)
        if shown:
            self.plot.removeItem(self.hint)
        elif self.hint.scene() is None:
            self.plot.addItem(self.hint, ignoreBounds=True)
        self.refresh()
        self.extrapolation_lines.refresh()  # the shown channels beyond a cyclic capture

    def _emphasised_width(self) -> float:
        return 2.0 if len(self.shown_channels()) <= WIDE_CURVES_UP_TO else 1.0

    # -- showing the engine's data --------------------------------------------------------
    def refresh(self) -> None:
        """Bring the shown channels up to date with the document (redraws only what changed)."""
        motion = self.document.motion
        if set(self.shown_channels()) != set(self.items):
            self.rebuild()
            return
        self.capture_lines.show(motion.capture, list(self.items))
        if not self.items:
            return
        if motion.capture is not self._capture_seen:
            self._capture_seen = motion.capture
            self._grid_range = None  # a new capture layer: resample every curve
        result = self.document.result()
        # Mid-drag (or G / S / R) the grid spans the frames at the gesture's start: moving the
        # first or last key does not resample every curve at every step; beyond the keys when
        # extrapolating.
        frame_range = self.extrapolation.drawn_range(motion if self._drag is None else self._drag.base)
        grid_key = self._visible_grid_key(frame_range)
        if grid_key != self._grid_range:
            self._grid_range = grid_key
            first, last, count, width = grid_key
            self._grid = np.linspace(first, last, count)
            self._dashes = dash_mask(self._grid.size, self._grid[-1] - self._grid[0], width)
            self._grid_id += 1
            self.original_curves.set_grid(self._grid, self._dashes)
            self.live_originals.set_grid(self._grid, self._dashes)
            self.emphasised_curves.set_grid(self._grid)
        if (self._drag is not None or self._live_wanted) and not self._live:
            self._begin_live()
        index = {key: i for i, key in enumerate(result.keys)}
        redraw: list[tuple[_ChannelItems, Channel]] = []
        moved_keys: list[ChannelKey] = []
        moved_sites: list[_SiteChange] = []
        names: dict[ChannelKey, tuple[float, float, str]] = {}
        regridded = {key for key, items in self.items.items() if items.grid_id != self._grid_id}
        # The channels the document's record of the edit says it left alone: not compared again.
        change = self.document.change_from(self._drawn_motion)
        self._drawn_motion = motion
        untouched = frozenset() if change is None else change.untouched_channels()
        # Only their object's shape settings changed (a shape-rate slider): the same curves and
        # sites; the tooltips explain them with the settings in force.
        unangled = frozenset() if change is None else change.unangled_channels() - untouched
        requests: list[_Resample] = []  # the changed originals', then emphasised curves' samples
        for items in self.items.values():
            self.capture_layer.offset(motion, items.key, self._grid, self._grid_id)
            if items.key in untouched and items.key not in regridded and items.emphasised is not None:
                continue
            if items.key in unangled and items.key not in regridded and items.emphasised is not None:
                items.settings = motion.settings_for(items.key[0])
                continue
            emphasised = self._refresh_channel(items, motion, result, index[items.key],
                                               moved_keys, moved_sites, requests, names)
            if emphasised is not None:
                redraw.append((items, emphasised))
        count = len(requests)
        for items, emphasised in redraw:
            # A dragged channel's curve changed only around the dragged keys: resampled there.
            known = items.key in self._live and items.emphasised is not None and items.key not in regridded
            requests.append((items.key, items.emphasised if known else None, emphasised,
                             self.live_emphasised.values_of(items.key) if known else None))
        # Every changed curve, original or emphasised, in at most two packed evaluations.
        sampled = self._sampled(motion, requests)
        originals = {request[0]: values
                     for request, values in zip(requests[:count], sampled[:count], strict=True)}
        live = {key: originals.pop(key) for key in self._live if key in originals}
        if live:
            self.live_originals.set_values(live)
            self.live_originals.set_labels({key: names.pop(key) for key in live if key in names})
        if originals:
            self.original_curves.set_values(originals)
            self.original_curves.set_labels(names)
        self._show_keys(moved_keys)
        self._show_sites(moved_sites)
        if redraw:
            drawn = {items.key: values for (items, _c), values in zip(redraw, sampled[count:], strict=True)}
            for items, emphasised in redraw:
                items.emphasised = emphasised
            live_drawn = {key: drawn.pop(key) for key in self._live if key in drawn}
            if live_drawn:
                self.live_emphasised.set_values(live_drawn)
            if drawn:
                self.emphasised_curves.set_values(drawn)
                self._still_changed()
        if self._labels_dirty and not (self.document.in_gesture() and self._follow_labels()):
            self.layout_labels()  # now, so the labels move in the same repaint as the curves

    def _sampled(self, motion: Motion, requests: list[_Resample]) -> list[np.ndarray]:
        """Each request's channel sampled on the grid as drawn (:meth:`_layered`). A request is
        ``(key, previous, channel, drawn)``, ``drawn`` the samples of ``previous`` on the same
        grid (None: unknown): where ``channel`` differs from ``previous`` over less than half of
        the grid (:func:`~engine.model.curve_spans.changed_span`: a drag), only that part is
        evaluated and the rest copied. All the parts are one evaluation of the packed channels
        over the grid times their parts span, all the whole curves another (one pass over packed
        keys instead of one call per curve); the same values, bit for bit, as evaluating each
        channel on the whole grid (the evaluation is pointwise)."""
        grid = self._grid
        out: list[np.ndarray | None] = [None] * len(requests)
        parts: list[tuple[int, int, int]] = []  # (request, lo, hi): only grid[lo:hi] may differ
        whole: list[int] = []
        for i, (_key, previous, channel, drawn) in enumerate(requests):
            if previous is not None and drawn is not None and drawn.shape == grid.shape:
                span = changed_span(previous, channel)
                if span is None:
                    out[i] = drawn
                    continue
                lo = int(np.searchsorted(grid, span[0], side="left"))
                hi = int(np.searchsorted(grid, span[1], side="right"))
                if hi - lo < grid.size // 2:
                    parts.append((i, lo, hi))
                    continue
            whole.append(i)
        if whole:
            rows = PackedCurves.from_channels([requests[i][2] for i in whole]).evaluate(
                grid, motion.interpolant)
            for i, values in zip(whole, rows, strict=True):
                out[i] = self._layered(motion, requests[i][0], values)
        if parts:
            first, last = min(lo for _i, lo, _hi in parts), max(hi for _i, _lo, hi in parts)
            rows = PackedCurves.from_channels([requests[i][2] for i, _lo, _hi in parts]).evaluate(
                grid[first:last], motion.interpolant) if last > first else np.zeros((len(parts), 0))
            for (i, lo, hi), values in zip(parts, rows, strict=True):
                key, drawn = requests[i][0], requests[i][3]
                assert drawn is not None
                sampled = drawn.copy()
                part = values[lo - first:hi - first]
                offset = self.capture_layer.offset(motion, key, grid, self._grid_id)
                sampled[lo:hi] = part if offset is None else part + offset[lo:hi]
                out[i] = sampled
        done = [values for values in out if values is not None]
        assert len(done) == len(requests)
        return done

    def _layered(self, motion: Motion, key: ChannelKey, values: np.ndarray) -> np.ndarray:
        """Keyed-curve samples on the grid as the figure shows them: plus the capture
        offset layer for a capture channel (see app.studio.curves.capture_lines)."""
        offset = self.capture_layer.offset(motion, key, self._grid, self._grid_id)
        return values if offset is None else values + offset

    def _visible_grid_key(self, frame_range: tuple[float, float]) -> tuple[float, float, int, float]:
        """(first, last, count) of the sample times: the motion's frames in view, about one
        sample a pixel (at least four a frame when zoomed in), so only what is visible is
        evaluated and drawn; and the view's width in pixels, which the dashes depend on."""
        lo, hi = frame_range
        (x0, x1), _ = self.view_box.viewRange()
        a, b = max(lo, x0), min(hi, x1)
        if not b > a:
            a, b = lo, hi
        pixels = max(int(self.view_box.width()), 100)
        count = int(max(min((b - a) * 4.0, float(pixels)), 200.0)) + 1
        return (float(a), float(b), count, max(float(self.view_box.width()), 1.0))

    def _on_range_changed(self) -> None:
        self.plot.invalidate_static()  # the axes and the originals move with the view
        if not self._resample_pending:
            self._resample_pending = True
            QTimer.singleShot(0, self._resample)

    def _resample(self) -> None:
        self._resample_pending = False
        self._labels_dirty = True
        self.refresh()

    def layout_labels(self) -> None:
        """Place the principle labels of the sites in view (at most :data:`MAX_LABELS`),
        skipping any that would overlap a curve name or an earlier label on screen.

        With more than :data:`MAX_LABEL_CANDIDATES` sites in view none is labelled (too
        dense to read; zoom in). Overlaps are judged on estimated pixel boxes, and the
        labels come from a pool reused across updates, so a drag creates no items.
        """
        self._layout_pending = False
        self._labels_dirty = False
        self._label_sites = []
        self._labelled_sites = self._label_sources()
        (x0, x1), (_y0, y1) = self.view_box.viewRange()
        pixel_w, pixel_h = self.view_box.viewPixelSize()
        if not (pixel_w > 0 and pixel_h > 0):
            return

        def box(x: float, y: float, text: str, anchor_x: float, anchor_y: float) -> tuple[float, ...]:
            # Text about 7 px a character and 16 px high, placed by its anchor like TextItem.
            w, h = 7.0 * len(text) + 6.0, 16.0
            left = (x - x0) / pixel_w - anchor_x * w
            top = (y1 - y) / pixel_h - anchor_y * h
            return (left, top, left + w, top + h)

        def overlaps(a: tuple[float, ...], boxes: list[tuple[float, ...]]) -> bool:
            return any(a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3] for b in boxes)

        placed = []
        in_view: list[tuple[_ChannelItems, SiteArrays, np.ndarray]] = []
        for items in self.items.values():
            items.labels = []
            name = self.original_curves.label(items.key)
            if name is not None:
                placed.append(box(name[0], name[1], name[2], *CurveSet.LABEL_ANCHOR))
            sites = items.shown_sites
            if sites is not None:
                in_view.append((items, sites, np.flatnonzero((sites.time >= x0) & (sites.time <= x1))))
        used = 0
        if sum(chosen.size for _, _, chosen in in_view) <= MAX_LABEL_CANDIDATES:
            # Sites whose point stays on the curve (rates 0) are drawn muted and never labelled.
            # (Made as they are looked at: the loop stops at MAX_LABELS placed.)
            candidates = ((items, i, sites.record(i)) for items, sites, chosen in in_view
                          for i in chosen[_effective(sites)[chosen]].tolist())
            for items, site_index, site in candidates:
                if used >= MAX_LABELS:
                    break
                assert items.original is not None
                # Above a peak, below a trough, judged against the key the site belongs to.
                anchor = (0.5, 1.25 if site.angle >= float(items.original.values[site.key]) else -0.25)
                layer = self.capture_layer.at(items.key, self._grid, self._grid_id, site.time)
                angle = site.angle + float(layer)  # on the drawn curve (capture layer)
                rect = box(site.time, angle, site.kind, *anchor)
                if overlaps(rect, placed):
                    continue
                placed.append(rect)
                label = self._pooled_label(used)
                if label.toPlainText() != site.kind:
                    label.setText(site.kind)
                    label.setToolTip(PRINCIPLE_NAMES[site.kind])
                label.place(float(site.time), float(angle), anchor)
                label.show()
                items.labels.append(label)
                self._label_sites.append((label, items, site_index, SITE_KINDS.index(site.kind)))
                used += 1
        for label in self._label_pool[used:]:
            if label.isVisible():
                label.hide()

    def _label_sources(self) -> dict[ChannelKey, tuple[SiteArrays | None, Channel | None, int]]:
        """What each channel's labels are placed from: its sites, its keys, the grid."""
        return {key: (items.shown_sites, items.original, self._grid_id) for key, items in self.items.items()}

    def _follow_labels(self) -> bool:
        """During a gesture: move the placed labels with their sites instead of placing them
        again (no overlap tests; a full :meth:`layout_labels` follows when the gesture ends).

        Returns False, changing nothing, when a labelled site is gone (its channel's sites
        were renumbered), so the caller places the labels afresh.
        """
        # The labels of each channel whose sites or keys changed, worked out together.
        groups: dict[ChannelKey, tuple[_ChannelItems, list[tuple[SiteLabel, int, int]]]] = {}
        for label, items, index, kind in self._label_sites:
            placed = self._labelled_sites.get(items.key)
            if (placed is not None and placed[0] is items.shown_sites and placed[1] is items.original
                    and placed[2] == self._grid_id):
                continue  # this channel's sites and keys did not change: its labels stay
            groups.setdefault(items.key, (items, []))[1].append((label, index, kind))
        moves: list[tuple[SiteLabel, float, float, tuple[float, float]]] = []
        for key, (items, entries) in groups.items():
            sites, original = items.shown_sites, items.original
            if sites is None or original is None or self.items.get(key) is not items:
                return False
            indices = np.array([i for _label, i, _kind in entries], dtype=np.intp)
            if int(indices.max()) >= len(sites) or not np.array_equal(
                    sites.kind[indices], np.array([k for _label, _i, k in entries])):
                return False
            keys = sites.key[indices]
            if int(keys.max()) >= len(original):
                return False
            times, angles = sites.time[indices], sites.angle[indices]
            above = (angles >= original.values[keys]).tolist()
            shown = (angles + self.capture_layer.at(key, self._grid, self._grid_id, times)).tolist()
            for entry, time, angle, up in zip(entries, times.tolist(), shown, above, strict=True):
                moves.append((entry[0], time, angle, (0.5, 1.25) if up else (0.5, -0.25)))
        self._labels_dirty = False
        self._labelled_sites = self._label_sources()
        for label, time, angle, anchor in moves:
            label.place(time, angle, anchor)
        return True

    def _on_gesture_ended(self) -> None:
        """A gesture closed: the dragged channels back in place, the labels placed afresh
        (they only followed their sites)."""
        self._live_wanted = frozenset()
        if self._live:
            self._end_live()  # refreshes, which places the labels
        if self.items:
            self.layout_labels()

    def preview_live(self, channels: Iterable[ChannelKey]) -> None:
        """A gesture other than a key drag (the tween slider, a filter's preview) will change
        ``channels`` until the document's gesture ends: they are drawn by the live items, as
        dragged channels are (call after ``document.begin_gesture()``)."""
        self._live_wanted = frozenset(channels)

    @property
    def live_channels(self) -> list[ChannelKey]:
        """The channels a key drag is redrawing live (empty between gestures)."""
        return list(self._live)

    def shown_site_labels(self) -> list[SiteLabel]:
        """The principle labels on the curves now."""
        return [label for label in self._label_pool if label.isVisible()]

    def hide_site_labels(self) -> None:
        """Hide every principle label (the normalized view shows none: they sit at the editable
        curves' values)."""
        for label in self._label_pool:
            label.hide()

    def _pooled_label(self, index: int) -> SiteLabel:
        while len(self._label_pool) <= index:
            self._label_pool.append(self.site_labels.new_label())
        return self._label_pool[index]

    def _refresh_channel(self, items: _ChannelItems, motion: Motion, result: EmphasisResult, index: int,
                         moved_keys: list[ChannelKey], moved_sites: list[_SiteChange],
                         requests: list[_Resample],
                         names: dict[ChannelKey, tuple[float, float, str]]) -> Channel | None:
        """Ask in ``requests`` for one channel's original curve samples (for the caller to
        evaluate with the others', :meth:`_sampled`; its name, placed at the curve's most
        distinctive key, in ``names``) when they changed and
        note in ``moved_keys`` / ``moved_sites`` whether its keys / sites changed (the caller
        updates the shared items once for all channels); returns its new emphasised keys
        when that curve must be redrawn (the caller evaluates them all at once)."""
        channel = motion.rotations[items.key]
        grid_changed = items.grid_id != self._grid_id
        if grid_changed or channel is not items.original:
            if channel is not items.original and self._drag is None:
                # Undo/redo, an insert or a re-key may have renumbered the keys: selected
                # and active keys follow their frames (or go), never another key's index.
                self._renumber_selection(items.key, items.original, channel)
            previous = None if grid_changed else items.original
            shown = self.live_originals if items.key in self._live else self.original_curves
            requests.append((items.key, previous, channel, shown.values_of(items.key)))
            if channel is not items.original:
                moved_keys.append(items.key)
            items.original = channel
            # Name the curve at its most distinctive key: the one farthest from its start.
            far = int(np.argmax(np.abs(channel.values - channel.values[0])))
            obj, axis = items.key
            names[items.key] = (float(channel.times[far]), float(channel.values[far]), f"{obj}.{axis}")
            self._labels_dirty = True
        emphasised = result.emphasised.channel(index)
        if emphasised.extrapolation != channel.extrapolation:  # drawn on beyond its keys as sampled
            emphasised = emphasised.with_extrapolation(channel.extrapolation)
        changed = grid_changed or items.emphasised is None or emphasised != items.emphasised
        items.grid_id = self._grid_id
        settings = motion.settings_for(items.key[0])
        sites = result.site_arrays(*items.key)
        if not sites.same_as(items.shown_sites):
            moved_sites.append((items, sites, settings))
        else:
            # Same sites (a shape-rate change, say): nothing to redraw; the tooltips
            # explain them with the settings in force.
            items.settings = settings
        return emphasised if changed else None

    def _key_brushes(self, key: ChannelKey, count: int) -> np.ndarray:
        """The fill of each of the ``count`` key handles of channel ``key``."""
        brushes = _filled(count, KEY_BRUSH)
        selected = [i for k, i in self.selected_keys if k == key and i < count]
        brushes[selected] = SELECTED_BRUSH
        return brushes

    def _show_keys(self, changed: list[ChannelKey]) -> None:
        """Key handles after the keys of the ``changed`` channels changed: moved in place
        while every shown channel keeps its key count (a drag), else rebuilt."""
        if self._live and any(key in self._live for key in changed):
            self._show_live_handles()
            changed = [key for key in changed if key not in self._live]
        if not changed:
            return
        self._still_changed()
        channels = [items.original for items in self.items.values() if items.original is not None]
        assert len(channels) == len(self.items)
        layout = [(key, len(channel)) for key, channel in zip(self.items, channels, strict=True)]
        times = np.concatenate([channel.times for channel in channels])
        values = np.concatenate([channel.values for channel in channels])
        if layout == self._key_layout:
            # Only the changed channels' brushes are checked (a drag keeps the selection).
            move_points(self.key_handles, times, values)
            self._restyle_keys(changed)
            return
        self._key_layout = layout
        self._key_offsets = {}
        start = 0
        for key, count in layout:
            self._key_offsets[key] = start
            start += count
        set_styled_points(  # setData's points; the few shared styles looked up once each
            self.key_handles, times, values,
            data=np.concatenate([_refs(key, count) for key, count in layout]),
            pens=np.concatenate([_filled(count, _handle_pen(key[1])) for key, count in layout]),
            brushes=np.concatenate([self._key_brushes(key, count) for key, count in layout]))

    def _begin_live(self) -> None:
        """A key drag's first step: the dragged channels' originals and handles move to the
        live items (drawn over the static layer and the cached handle pixmap, which are
        redrawn once without them and then left alone until the drag ends)."""
        drag = self._drag
        moving = drag.moving if drag is not None else self._live_wanted  # a drag, or preview_live()
        if not moving or self._key_layout is None:
            return
        keys = [key for key in self.items if key in moving]
        if not keys:
            return
        self._live = keys
        self.live_originals.set_curves(keys, [self.original_curves.pen(key) for key in keys])
        self.live_originals.set_grid(self._grid, self._dashes)
        self.live_originals.set_values({key: values for key in keys
                                        if (values := self.original_curves.values_of(key)) is not None})
        self.live_originals.set_labels({key: label for key in keys
                                        if (label := self.original_curves.label(key)) is not None})
        self.original_curves.set_hidden(keys)
        self.live_emphasised.set_curves(keys, [self.emphasised_curves.pen(key) for key in keys])
        self.live_emphasised.set_grid(self._grid)
        self.live_emphasised.set_values({key: values for key in keys
                                         if (values := self.emphasised_curves.values_of(key)) is not None})
        self.emphasised_curves.set_hidden(keys)
        # The curves and markers of the other channels do not change until the drag ends:
        # Qt repaints them by copying a pixmap of each.
        visible = np.ones(len(self.key_handles.data), dtype=bool)
        counts = dict(self._key_layout)
        for key in keys:
            start = self._key_offsets[key]
            visible[start:start + counts[key]] = False
        show_points(self.key_handles, visible)
        self._show_live_handles()
        for site_label, items, _index, _kind in self._label_sites:
            if items.key in keys:
                site_label.move_to(self.live_labels)
        if self._sites_laid_out:
            shown = np.ones(len(self.site_markers.data), dtype=bool)
            start = 0
            for key, items in self.items.items():
                count = 0 if items.shown_sites is None else len(items.shown_sites)
                if key in keys:
                    shown[start:start + count] = False
                start += count
            if start == shown.size:
                show_points(self.site_markers, shown)
                self._sites_live = True
                self._show_live_sites(keys)
        # What the drag does not change (the other channels' emphasised curves, key handles,
        # site markers and labels) joins the static layer for the drag: each step then copies
        # one pixmap and paints only the live items over it. Every change to one of them
        # mid-drag redraws the layer (_still_changed).
        view = self.view_box
        self.plot.set_static_items([*self._static_items[:2], (self.emphasised_curves, view),
                                    (self.site_markers, view), (self.site_labels, view),
                                    (self.key_handles, view), *self._static_items[2:]])
        self.site_labels.on_change = self.plot.invalidate_static

    def _show_live_handles(self) -> None:
        """The dragged channels' key handles where their keys are now."""
        channels = [(key, self.items[key].original) for key in self._live]
        times = np.concatenate([c.times for _k, c in channels if c is not None])
        values = np.concatenate([c.values for _k, c in channels if c is not None])
        if len(self.live_handles.data) == times.size:
            move_points(self.live_handles, times, values)
            return
        self.live_handles.setData(
            x=times, y=values,
            pen=np.concatenate([_filled(len(c), _handle_pen(k[1])) for k, c in channels if c is not None]),
            brush=np.concatenate([self._key_brushes(k, len(c)) for k, c in channels if c is not None]))

    def _end_live(self) -> None:
        """The drag ended: the dragged channels go back to the static layer and the handle
        pixmap (each redrawn once), the live items are emptied."""
        if not self._live:
            return
        keys, self._live = self._live, []
        self._clear_live_items()
        self.original_curves.set_hidden(())
        self.emphasised_curves.set_hidden(())
        show_points(self.key_handles, np.ones(len(self.key_handles.data), dtype=bool))
        for key in keys:
            if key in self.items:
                self.items[key].original = None  # redrawn from the document by refresh()
                self.items[key].emphasised = None
                self.items[key].shown_sites = None
        self._sites_laid_out = False  # every marker back in site_markers
        self.refresh()

    def _still_changed(self) -> None:
        """An item the live drag keeps in the static layer changed: redraw the layer."""
        if self._live:
            self.plot.invalidate_static()

    def drawn_emphasised(self, key: ChannelKey) -> tuple[np.ndarray, np.ndarray]:
        """``(times, angles)`` of channel ``key``'s emphasised curve as drawn now (by the
        live item while the channel is dragged)."""
        curves = self.live_emphasised if key in self._live else self.emphasised_curves
        return curves.curve_data(key)

    def _clear_live_items(self) -> None:
        """Empty the live items and stop caching the ones they stood in for."""
        self.live_originals.set_curves([], [])
        self.live_emphasised.set_curves([], [])
        self.live_handles.setData(x=np.zeros(0), y=np.zeros(0))
        self.live_sites.setData(x=np.zeros(0), y=np.zeros(0))
        self._sites_live = False
        for label in list(self.live_labels.labels):
            label.move_to(self.site_labels)
        self.site_labels.on_change = None
        if len(self.plot.static_items()) != len(self._static_items):
            self.plot.set_static_items(self._static_items)

    def _show_live_sites(self, keys: list[ChannelKey]) -> None:
        """The dragged channels' site markers where their sites are now (their points in
        ``site_markers`` hidden)."""
        shown = [(key, items.shown_sites) for key in keys
                 if (items := self.items.get(key)) is not None and items.shown_sites is not None]
        if not shown:
            self.live_sites.setData(x=np.zeros(0), y=np.zeros(0))
            return
        layer = self.capture_layer
        times = np.concatenate([sites.time for _key, sites in shown])
        angles = np.concatenate([sites.angle + layer.at(key, self._grid, self._grid_id, sites.time)
                                 for key, sites in shown])
        kinds = np.concatenate([sites.kind for _key, sites in shown]).astype(np.intp)
        symbols = _KIND_SYMBOLS[kinds]
        brushes = np.concatenate([_site_brushes(key[1], sites) for key, sites in shown])
        current = self.live_sites.data
        if (len(current) == times.size and np.array_equal(current["symbol"], symbols)
                and all(a is b for a, b in zip(current["brush"], brushes, strict=True))):
            move_points(self.live_sites, times, angles)  # same markers, moved: no restyling
        else:
            self.live_sites.setData(x=times, y=angles, symbol=symbols, brush=brushes)

    def _restyle_keys(self, channels: Iterable[ChannelKey]) -> None:
        """Give the handles of ``channels`` the brushes of the current selection (only
        the points whose brush changes are restyled)."""
        if self._key_layout is None:
            return
        counts = dict(self._key_layout)
        index: list[np.ndarray] = []
        brushes: list[np.ndarray] = []
        for key in set(channels):
            if key not in counts:
                continue
            start, count = self._key_offsets[key], counts[key]
            wanted = self._key_brushes(key, count)
            current = self.key_handles.data["brush"][start:start + count]
            differ = np.flatnonzero(np.fromiter((a is not b for a, b in zip(current, wanted, strict=True)),
                                                dtype=bool, count=count))
            index.append(differ + start)
            brushes.append(wanted[differ])
        if index:
            restyle_points(self.key_handles, np.concatenate(index), np.concatenate(brushes))

    def _show_sites(self, changed: list[_SiteChange]) -> None:
        """Site markers after the sites of the ``changed`` channels changed; their tooltips
        (the equations) are written only when hovered."""
        if not changed:
            return
        if self._sites_live and all(items.key in self._live for items, _sites, _settings in changed):
            # A key drag: only the dragged channels' sites change, and they are drawn live.
            for items, sites, settings in changed:
                items.shown_sites = sites
                items.settings = settings
            self._show_live_sites(self._live)
            self._labels_dirty = True
            return
        self._still_changed()
        # The same sites in the same order on every channel, moved (a rate drag): move
        # the markers in place. pyqtgraph's setData restyles every point (thousands of
        # symbol-atlas lookups on a capture-sized motion) on each slider step.
        in_place = self._sites_laid_out and all(
            items.shown_sites is not None and np.array_equal(items.shown_sites.kind, sites.kind)
            and np.array_equal(_effective(items.shown_sites), _effective(sites))
            for items, sites, _settings in changed)
        for items, sites, settings in changed:
            items.shown_sites = sites
            items.settings = settings
        shown = [items.shown_sites for items in self.items.values() if items.shown_sites is not None]
        assert len(shown) == len(self.items)
        times = np.concatenate([sites.time for sites in shown])
        layer = self.capture_layer
        angles = np.concatenate([sites.angle + layer.at(key, self._grid, self._grid_id, sites.time)
                                 for key, sites in zip(self.items, shown, strict=True)])
        if in_place:
            move_points(self.site_markers, times, angles)
        else:
            kinds = np.concatenate([sites.kind for sites in shown]).astype(np.intp)
            pairs = list(zip(self.items, shown, strict=True))
            symbols = _KIND_SYMBOLS[kinds]
            brushes = np.concatenate([_site_brushes(key[1], sites) for key, sites in pairs])
            refs = np.concatenate([_refs(key, len(sites)) for key, sites in pairs])
            # New sites (a preset, a rate: sites come and go) in styles already drawn: the
            # markers laid out again from drawn ones; setData restyles every marker.
            if self._sites_laid_out and len(self.site_markers.data):
                like = styled_like(self.site_markers, symbols, brushes)
                replace_points(self.site_markers, times, angles, like, refs, symbols, brushes)
            else:
                set_styled_points(self.site_markers, times, angles, refs, brushes=brushes, symbols=symbols)
            self._sites_laid_out = True
        self._labels_dirty = True

    def site_tooltip(self, key: ChannelKey, index: int) -> str:
        """The hover text of site ``index`` of channel ``key``: the principle and its equations."""
        items = self.items[key]
        assert items.shown_sites is not None and items.original is not None
        site = items.shown_sites.record(int(index))
        motion = self.document.motion
        settings = items.settings or motion.settings_for(key[0])
        from engine.edits.sites import control_of, site_id

        # A scaled site: the marker sits at the scaled angle, and so does the tooltip's last number.
        scale = control_of(motion, site_id(motion, site)).scale if motion.site_controls else 1.0
        return site_explanation(items.original, site, settings, channel_wraps(motion, items.original), scale)


    def frame_all(self) -> None:
        """Zoom to show every shown curve and site (F / Home)."""
        self._frame(list(self.items))

    def _frame(self, keys: list[ChannelKey]) -> None:
        """Zoom to show the curves of ``keys`` and the capture lines drawn."""
        motion = self.document.motion
        if keys:
            # Bounds of the whole curves (the plotted data covers only what is in view).
            grid = sample_grid(*motion.frame_range())
            result = self.document.result()
            # One packed evaluation of every curve (the same values, bit for bit, as one per curve).
            channels = [motion.rotations[k] for k in keys]
            index = {key: i for i, key in enumerate(result.keys)}  # no site records (result.channel's)
            channels += [result.emphasised.channel(index[k]) for k in keys]
            y_all = PackedCurves.from_channels(channels).evaluate(grid, motion.interpolant)
            x0, x1 = float(grid[0]), float(grid[-1])
            y0, y1 = float(y_all.min()), float(y_all.max())
            captured = self.capture_lines.value_range()
            if captured is not None:
                y0, y1 = min(y0, captured[0]), max(y1, captured[1])
            # Room above and below for the principle labels, a little at the ends for the handles.
            # A one-frame or flat motion still gets a readable range around it.
            x0, x1 = _at_least(x0, x1, MIN_FRAMED_FRAMES)
            y0, y1 = _at_least(y0, y1, MIN_FRAMED_DEGREES)
            dy = (y1 - y0) * 0.16
            dx = (x1 - x0) * 0.03
            self.view_box.setRange(xRange=(x0 - dx, x1 + dx), yRange=(y0 - dy, y1 + dy), padding=0)
        else:
            lo, hi = self.document.motion.frame_range()
            self.view_box.setRange(xRange=(lo, max(hi, lo + 1)), yRange=(-10, 10))
        rect = self.view_box.viewRect()
        self.hint.setPos(rect.center())

    # -- input items: signals in, engine.edits rules out ----------------------------------
    def _connect_input(self) -> None:
        """Connect the input items' signals (they never call the editor) and add the key
        inspector (typed time and value of the active key) above the plot."""
        handles, box = self.key_handles, self.view_box
        handles.key_clicked.connect(self._on_key_clicked)
        handles.drag_started.connect(self.begin_key_drag)
        handles.drag_moved.connect(self.drag_keys_to)
        handles.drag_finished.connect(self.end_key_drag)
        handles.drag_cancelled.connect(self.cancel_key_drag)
        from app.studio.curves.key_menus import KeyInterpolation  # per-key interpolation, the key's menu

        self.interpolation = KeyInterpolation(self)
        handles.menu_requested.connect(self.interpolation.open_key_menu)
        box.box_selected.connect(self.select_in_rect)
        box.background_clicked.connect(self._on_background_clicked)
        box.double_clicked.connect(self.insert_key_near)
        self.time_ruler.scrubbed.connect(self.scrub_to)
        from app.studio.curves.key_inspector import KeyInspector

        self.inspector = KeyInspector()
        self.inspector.typed.connect(self.set_active_key)
        layout = self.layout()
        assert isinstance(layout, QVBoxLayout)
        layout.insertWidget(0, self.inspector)
        self.document.changed.connect(self._show_active_key)
        # The channel list (show / solo / lock; selecting rows selects keys) between the
        # inspector and the plot, shown by the inspector's Channels button: beside the plot it
        # would narrow it, and its time axis would no longer line up with the size plot's.
        from app.studio.curves.channel_list import ChannelList

        self.channel_list = ChannelList(AXIS_COLOURS)
        self.channel_list.flags_changed.connect(self.set_channel_flags)
        self.channel_list.channels_chosen.connect(
            lambda keys: self.set_key_selection(sel.all_keys(self.document.motion, keys)))
        self.channel_list.setMaximumHeight(160)
        self.channel_list.setVisible(False)
        self.inspector.channels_button.toggled.connect(self.channel_list.setVisible)
        layout.insertWidget(1, self.channel_list)
        # The inspected control point (on, scale) under the key inspector: app.studio.curves.site_controls_ui.
        from app.studio.curves.site_controls_ui import SiteRow

        self.site_row = SiteRow()
        layout.insertWidget(1, self.site_row)
        self.document.selection_changed.connect(self._list_channels)
        self.document.replaced.connect(self._list_channels)
        self._list_channels()

    def _list_channels(self) -> None:
        self.channel_list.show_channels(self.candidate_channels(), self.channel_flags)

    def scrub_to(self, frame: float) -> None:
        """Move the playhead to the whole frame nearest ``frame`` (the time ruler)."""
        self.playhead.pause()
        self.playhead.set_frame(round(frame))

    # -- selection --------------------------------------------------------------------------
    def editable_channels(self) -> list[ChannelKey]:
        """The shown channels whose keys may be selected and moved (not locked)."""
        return self.channel_flags.editable(self.items)

    def set_channel_flags(self, flags: ChannelFlags) -> None:
        """Show, hide, solo or lock channels (the channel list); locked keys leave the selection."""
        if flags == self.channel_flags:
            return
        self.channel_flags = flags
        self.rebuild()
        self.set_key_selection(self.selected_keys)
        if hasattr(self, "channel_list"):
            self._list_channels()
        self.keys_selected.emit()

    def set_key_selection(self, keys: Iterable[KeyRef]) -> None:
        """Select exactly ``keys`` (keys of hidden or locked channels are left out)."""
        new = set(sel.valid(self.document.motion, keys, self.editable_channels()))
        if self.active_key not in new:
            self.active_key = min(new) if len(new) == 1 else None
            self._show_active_key()
        if new == self.selected_keys:
            return
        touched = {k[0] for k in new ^ self.selected_keys}
        self.selected_keys = new
        self._restyle_keys(touched)
        self.keys_selected.emit()

    def click_key(self, ref: KeyRef, extend: bool, remove: bool = False) -> None:
        """A click on a key: select it alone, toggle it (``extend``, Shift) or drop it
        (``remove``, Ctrl); it becomes the active key the inspector edits."""
        mode: sel.BoxMode = "remove" if remove else "toggle" if extend else "replace"
        self.set_key_selection(sel.combine(self.selected_keys, {ref}, mode))
        if ref in self.selected_keys:
            self.active_key = ref
            self._show_active_key()

    def _on_key_clicked(self, ref: KeyRef, modifiers: Qt.KeyboardModifier) -> None:
        self.click_key(ref, bool(modifiers & SHIFT), bool(modifiers & CTRL))

    def _on_background_clicked(self, modifiers: Qt.KeyboardModifier) -> None:
        if not modifiers & (SHIFT | CTRL):
            self.set_key_selection(set())

    def select_in_rect(self, rect: QRectF, mode: str = "replace") -> None:
        """Select the keys inside ``rect`` (view coordinates): replace the selection,
        ``add`` to it or ``remove`` from it (:func:`engine.edits.selection.combine`)."""
        boxed = self.handle_selection.boxed(rect)  # the drawn handle ends inside (handle_selection)
        hits = sel.in_box(self.document.motion, self.editable_channels(),
                          (rect.left(), rect.right()), (rect.top(), rect.bottom()),
                          self.normalize.shown_key_values())
        self.set_key_selection(sel.combine(self.selected_keys, hits, mode))  # type: ignore[arg-type]
        self.handle_selection.boxed_select(boxed, mode)

    def select_all(self) -> None:
        """Select every key of the editable shown channels (A, Ctrl+A)."""
        self.set_key_selection(sel.all_keys(self.document.motion, self.editable_channels()))

    def invert_selection(self) -> None:
        """Select the keys that are not selected (Ctrl+I)."""
        self.set_key_selection(sel.invert(self.document.motion, self.editable_channels(), self.selected_keys))

    def select_columns(self) -> None:
        """Add every key at the selected keys' frames (K)."""
        motion, channels = self.document.motion, self.editable_channels()
        self.set_key_selection(sel.columns(motion, channels, self.selected_keys))

    def frame_selected(self) -> None:
        """Zoom to the selected keys (F); to everything when none is selected."""
        motion = self.document.motion
        if not self.selected_keys:
            self.frame_all()
            return
        times = np.array([motion.rotations[k].times[i] for k, i in self.selected_keys])
        values = np.array([motion.rotations[k].values[i] for k, i in self.selected_keys])
        # A single key (or keys close together) is framed in context: at least
        # FRAME_MIN_SPAN of the motion's frames and of its channels' angle range.
        first, last = motion.frame_range()
        channels = {k for k, _i in self.selected_keys}
        spread = max(float(np.ptp(motion.rotations[k].values)) for k in channels)
        span_x = max(float(np.ptp(times)), FRAME_MIN_SPAN * (last - first), 8.0)
        span_y = max(float(np.ptp(values)), FRAME_MIN_SPAN * spread, 2.0)
        cx, cy = (times.min() + times.max()) / 2.0, (values.min() + values.max()) / 2.0
        dx, dy = span_x * 0.65, span_y * 0.7  # half the span and 15 % / 20 % padding each side
        self.view_box.setRange(xRange=(cx - dx, cx + dx), yRange=(cy - dy, cy + dy), padding=0)

    # -- dragging keys ------------------------------------------------------------------------
    def dragging(self) -> bool:
        return self._drag is not None

    def _skip_hover_scan_mid_drag(self) -> None:
        """pyqtgraph's scene looks for the hoverable items under the mouse at every move
        (a hit test over the plot's items); mid-drag no item may accept a hover, so while
        keys are dragged the scan is skipped. The release sends one, which brings the
        hovered items up to date."""
        scene = self.plot.scene()
        send = scene.sendHoverEvents

        def send_hover_events(ev: Any, exitOnly: bool = False) -> None:  # noqa: N803 (pyqtgraph's name)
            if self._drag is not None and not exitOnly:
                return
            send(ev, exitOnly)

        scene.sendHoverEvents = send_hover_events

    def begin_key_drag(self, grabbed: KeyRef) -> None:
        """Start dragging: the grabbed key joins the selection (alone if it was not in it).
        A key of a locked channel is not dragged."""
        if grabbed[0] not in self.editable_channels():
            self.message.emit(f"{grabbed[0][0]}.{grabbed[0][1]} is locked")
            return
        if grabbed not in self.selected_keys:
            self.set_key_selection({grabbed})
        self.active_key = grabbed
        self._drag = DragSession.start(self.document.motion, self.selected_keys, grabbed)
        self.document.begin_gesture()

    def drag_keys_to(self, dt: float, dv: float, free_time: bool = False, lock_axis: bool = False,
                     screen_dx: float | None = None, screen_dy: float | None = None) -> None:
        """Move the dragged keys by ``(dt, dv)`` from where the drag started (live preview;
        the rules are :class:`engine.edits.drag.DragSession`)."""
        if self._drag is not None:
            dv = self.transform.drag_value(self._drag, dv)  # the Snap toggle: values on whole steps
            self.document.preview(self._drag.moved(dt, dv, free_time, lock_axis, screen_dx, screen_dy))

    def begin_transform(self, session: DragSession) -> None:
        """A modal transform (app.studio.curves.modal_transform) starts on ``session``'s keys:
        they are drawn live as a drag's, and it ends as one (end_key_drag, cancel_key_drag)."""
        self._drag = session
        self.document.begin_gesture()

    def end_key_drag(self, label: str | None = None) -> None:
        """Finish the drag: one undo step for the whole gesture."""
        drag, self._drag = self._drag, None
        if drag is None:
            return
        count = len(self.selected_keys)
        self.document.end_gesture(label or f"Move {count} key{'s' if count != 1 else ''}")
        self._show_active_key()

    def live_drag(self, drag: DragSession | None) -> None:
        """Draw the channels ``drag`` moves in the live items until the open gesture ends, as
        a key drag does (a handle drag, app.studio.curves.handle_items); None: no longer."""
        self._drag = drag

    def cancel_key_drag(self) -> bool:
        """Abandon the drag (Escape, a right click): the keys go back. Returns whether one was open."""
        if self._drag is None:
            return False
        self._drag = None
        self.document.cancel_gesture()
        return True

    # -- key commands (each one undo step) ------------------------------------------------
    def apply_edit(self, result: EditResult, label: str) -> bool:
        """Make an engine edit current as one undo step (named ``label``) and select what it
        says; True when it changed something (the key menus' commands end here too)."""
        if result.note:
            self.message.emit(result.note)
        if result.motion is not self.document.motion:
            self.document.apply(result.motion, label)
        self.set_key_selection(result.selection)
        return result.count > 0

    def insert_key_near(self, view_pos: QPointF, scene_pos: QPointF, free_time: bool = False) -> bool:
        """Insert a key on the shown curve nearest to ``view_pos`` (within a few pixels).

        The key goes at the clicked time (snapped to a whole frame unless ``free_time``)
        on the unemphasised curve, so the curve keeps its shape. Returns whether a key
        was inserted.
        """
        if self.normalize.on:  # on the normalized curves
            return self.normalize.insert_key_near(view_pos, scene_pos, free_time)
        motion = self.document.motion
        time = float(view_pos.x()) if free_time else float(round(view_pos.x()))
        best: tuple[float, ChannelKey] | None = None
        for key in self.editable_channels():
            channel = motion.rotations[key]
            value = float(channel.evaluate(np.array([float(view_pos.x())]), motion.interpolant)[0])
            value += float(self.capture_layer.at(key, self._grid, self._grid_id, float(view_pos.x())))
            on_scene = self.view_box.mapViewToScene(QPointF(float(view_pos.x()), value))
            distance = abs(on_scene.y() - scene_pos.y())
            if best is None or distance < best[0]:
                best = (distance, key)
        if best is None or best[0] > PICK_PIXELS:
            return False
        key = best[1]
        return self.apply_edit(insert_keys(motion, [key], time), f"Insert key on {key[0]}.{key[1]}")

    def insert_at_playhead(self) -> int:
        """A key at the playhead's frame on every shown, unlocked channel (I); returns how many."""
        result = insert_keys(self.document.motion, self.editable_channels(), float(self.playhead.frame))
        self.apply_edit(result, f"Insert keys at frame {number(self.playhead.frame)}")
        return result.count

    def delete_selected(self) -> int:
        """Delete the selected keys (one undo step); a channel keeps at least one key.

        Returns the number of keys deleted.
        """
        result = delete_keys(self.document.motion, self.selected_keys)
        self.selected_keys = set()
        self.apply_edit(result, f"Delete {result.count} key{'s' if result.count != 1 else ''}")
        self.rebuild()
        return result.count

    def copy_selected(self) -> int:
        """Copy the selected keys (Ctrl+C); returns how many."""
        self.clipboard = copy_keys(self.document.motion, self.selected_keys, float(self.playhead.frame))
        self.message.emit(f"copied {len(self.clipboard)} key{'s' if len(self.clipboard) != 1 else ''}")
        return len(self.clipboard)

    def paste(self, relative: bool = False) -> int:
        """Paste the copied keys at the playhead (Ctrl+V), or keeping their offset from
        it (``relative``, Ctrl+Shift+V); returns how many keys were pasted."""
        result = paste_keys(self.document.motion, self.clipboard, float(self.playhead.frame), relative,
                            channels=self.channel_flags.editable(self.document.motion.rotations))
        self.apply_edit(result, f"Paste {result.count} key{'s' if result.count != 1 else ''}")
        return result.count

    def nudge(self, dt: float, dv: float) -> bool:
        """Move the selected keys by ``dt`` frames and ``dv`` degrees (the arrow keys)."""
        result = nudge_keys(self.document.motion, self.selected_keys, dt, dv)
        return self.apply_edit(result, "Nudge keys")

    def scale_selected(self, time_factor: float, value_factor: float) -> bool:
        """Scale the selected keys in time about the playhead and in value about their
        centre (S); a refused scale is said in the status bar."""
        try:
            result = scale_keys(self.document.motion, self.selected_keys, time_factor, value_factor,
                                pivot_time=float(self.playhead.frame))
        except EditError as exc:
            self.message.emit(str(exc))
            return False
        return self.apply_edit(result, f"Scale keys ({time_factor:g} x time, {value_factor:g} x value)")

    def set_active_key(self, time: float | None, value: float | None) -> bool:
        """The active key at a typed frame and/or value (the inspector); refused with a message
        when the frame is not between its neighbours."""
        if self.active_key is None:
            return False
        try:
            result = set_key(self.document.motion, self.active_key, time, value)
        except EditError as exc:
            self.message.emit(str(exc))
            self._show_active_key()
            return False
        return self.apply_edit(result, "Set key")

    def _renumber_selection(self, key: ChannelKey, old: Channel | None, new: Channel) -> None:
        """Channel ``key``'s keys were replaced by ``new``: with the same count (or no ``old``
        keys known) the selected keys keep their indices (a typed or nudged key); otherwise
        each selected (and the active) key becomes the new key at its frame, or leaves the
        selection."""
        if old is not None and len(old) == len(new):
            return  # the same count: every selected (and the active) key keeps its index

        # Every selected key of this channel at once (engine.edits.renumber), the others as they
        # are; the selection grouped by channel once for all the channels of a refresh.
        selected = self.selected_keys
        groups = self._selection_groups(selected)
        mine = groups.get(key, [])
        active = self.active_key if self.active_key is not None and self.active_key[0] == key else None
        if not mine and active is None:
            return
        old_times = None if old is None else old.times
        if mine:
            moved = renumbered_keys(old_times, new.times, mine)
            now = [j for j in moved.tolist() if j >= 0]
            self.selected_keys = selected.difference([(key, i) for i in mine]).union([(key, j) for j in now])
            groups = dict(groups)
            if now:
                groups[key] = now
            else:
                del groups[key]
            self._selection_by_channel = (self.selected_keys, groups)
        if active is not None:
            j = int(renumbered_keys(old_times, new.times, [active[1]])[0])
            self.active_key = (key, j) if j >= 0 and (key, j) in self.selected_keys else None
            self._show_active_key()

    def _selection_groups(self, selected: frozenset[KeyRef]) -> dict[ChannelKey, list[int]]:
        """The indices of the selected keys ``selected`` (the document's selection) per channel,
        kept while the document's selection is that very set (a frozenset, replaced on change)."""
        known = self._selection_by_channel
        if known is not None and known[0] is selected:
            return known[1]
        groups: dict[ChannelKey, list[int]] = {}
        for k, i in selected:
            groups.setdefault(k, []).append(i)
        self._selection_by_channel = (selected, groups)
        return groups

    def _show_active_key(self) -> None:
        """Show the active key's frame and value in the inspector (not during a drag)."""
        if self.document.in_gesture():
            return
        ref = self.active_key
        motion = self.document.motion
        if ref is not None and (ref[0] not in motion.rotations or ref[1] >= len(motion.rotations[ref[0]])):
            ref = self.active_key = None
        if ref is None:
            self.inspector.show_key(None, 0.0, 0.0)
            return
        channel = motion.rotations[ref[0]]
        self.inspector.show_key(f"{ref[0][0]}.{ref[0][1]} key {ref[1]}",
                                float(channel.times[ref[1]]), float(channel.values[ref[1]]))

    def open_scale_dialog(self) -> None:
        """Ask for the time and value factors and scale the selected keys (S)."""
        if not self.selected_keys:
            self.message.emit("select keys to scale")
            return
        from app.studio.curves.key_inspector import ScaleDialog

        dialog = ScaleDialog(self)
        if dialog.exec():
            self.scale_selected(*dialog.factors())

    # -- shortcuts ----------------------------------------------------------------------------
    def takes_key(self, ev: QKeyEvent) -> bool:
        """Whether the editor uses ``ev`` itself rather than a window shortcut: the arrows
        while keys are selected (nudge; otherwise they step the playhead)."""
        arrows = (Qt.Key.Key_Left, Qt.Key.Key_Right, Qt.Key.Key_Up, Qt.Key.Key_Down)
        if ev.key() == Qt.Key.Key_H and ev.modifiers() & Qt.KeyboardModifier.AltModifier:
            return True  # Alt+H reveals the hidden channels here, not the Help menu's mnemonic
        return ev.key() in arrows and bool(self.selected_keys)

    def handle_key(self, ev: QKeyEvent) -> bool:
        """The editor's shortcuts (see the module docstring); True when one was used."""
        key = ev.key()
        mods = ev.modifiers() & ~Qt.KeyboardModifier.KeypadModifier
        ctrl = bool(mods & CTRL)
        shift = bool(mods & SHIFT)
        alt = bool(mods & Qt.KeyboardModifier.AltModifier)
        step = 10.0 if shift else 1.0
        nudges = {Qt.Key.Key_Left: (-step, 0.0), Qt.Key.Key_Right: (step, 0.0),
                  Qt.Key.Key_Up: (0.0, step * NUDGE_VALUE), Qt.Key.Key_Down: (0.0, -step * NUDGE_VALUE)}
        if key in (Qt.Key.Key_Delete, Qt.Key.Key_Backspace):
            self.delete_selected()
        elif key == Qt.Key.Key_Home:
            self.frame_all()
        elif key == Qt.Key.Key_F and not (ctrl or alt):
            self.frame_selected()
        elif key == Qt.Key.Key_F and ctrl:
            self.channel_tools.focus_filter()
        elif key in (Qt.Key.Key_Up, Qt.Key.Key_Down) and (ctrl or not self.selected_keys) and not alt:
            self.navigation.jump(1 if key == Qt.Key.Key_Up else -1)  # with keys selected: nudge
        elif key == Qt.Key.Key_H and not ctrl:
            self.channel_tools.hide("reveal" if alt else "unselected" if shift else "selected")
        elif key == Qt.Key.Key_Escape and self.bezier_handles.drag is not None:
            self.bezier_handles.cancel_drag()
        elif key == Qt.Key.Key_Escape and self._drag is not None:
            self.cancel_key_drag()
        elif key == Qt.Key.Key_A and alt:
            self.set_key_selection(set())
        elif key == Qt.Key.Key_A:
            self.select_all()
        elif key == Qt.Key.Key_I and ctrl:
            self.invert_selection()
        elif key == Qt.Key.Key_I and not alt:
            self.insert_at_playhead()
        elif key == Qt.Key.Key_K and not (ctrl or alt):
            self.select_columns()
        elif key == Qt.Key.Key_C and ctrl:
            self.copy_selected()
        elif key == Qt.Key.Key_V and ctrl:
            self.paste(relative=shift)
        elif key == Qt.Key.Key_V and not alt:
            self.bezier_handles.open_type_menu()
        elif key == Qt.Key.Key_E and shift and not (ctrl or alt):
            self.extrapolation.open_menu()
        elif key == Qt.Key.Key_T and not (ctrl or alt):
            self.interpolation.cycle()
        elif key == Qt.Key.Key_N and not (ctrl or alt):
            self.normalize.toggle()
        elif key in nudges and self.selected_keys and not (ctrl or alt):
            self.nudge(*nudges[Qt.Key(key)])
        elif not self.curve_tools.handle_key(ev):  # Alt+1..4 tween tools, Alt+O smooth
            return False
        return True


__all__ = ["AXIS_COLOURS", "CurveEditor", "EditorViewBox", "KeyHandles", "SITE_SYMBOLS", "TimeRuler",
           "sample_grid"]
