"""The window's layout rules: the curve editor's share of the window, docks that would squeeze it.

- The angle plot never gets less than :func:`curves_share` of the window's height (35 % at
  1500x950 and above, 30 % from 1280x720, 25 % below): whenever the window, a dock or the
  curves' splitter changed size, :func:`keep_curves_share` grows the curves dock (the
  viewport, the central widget, gives way) and the curve editor's side of the splitter by
  what the plot lacks. A hard minimum would keep the window from being made smaller, so
  the plot's own minimum is only :data:`MIN_PLOT_HEIGHT`; the channel list is at most
  :data:`CHANNEL_LIST_SHARE` of the window's height (it scrolls).
- The emphasis panel scrolls (:func:`scrolling`) instead of holding the window's height up.
- A dock put in the curves' (bottom or top) area is tabbed with the curves rather than
  stacked over them.
"""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QDockWidget, QFrame, QMainWindow, QScrollArea, QSplitter, QWidget

#: (window height at least, share of the window's height the angle plot always gets).
CURVES_SHARES = ((950, 0.35), (720, 0.30), (0, 0.25))
#: The angle plot's own minimum height, pixels.
MIN_PLOT_HEIGHT = 100
#: The channel list's largest height: this share of the window's height, at most 160 px.
CHANNEL_LIST_SHARE = 0.11
#: The curves dock's default height, as a share of the window's height (View > Reset layout).
DEFAULT_CURVES_DOCK_SHARE = 0.52
#: Areas where a dock would stack over (and squeeze) the curves dock.
STACKING_AREAS = (Qt.DockWidgetArea.BottomDockWidgetArea, Qt.DockWidgetArea.TopDockWidgetArea)


def curves_share(height: int) -> float:
    """The share of a ``height``-pixel window the angle plot always gets (:data:`CURVES_SHARES`)."""
    return next(share for least, share in CURVES_SHARES if height >= least)


def keep_curves_share(window: QMainWindow, curves: QDockWidget, splitter: QSplitter, plot: QWidget,
                      channel_list: QWidget) -> None:
    """Give the plot its share of the window's height (see the module docstring): grow the
    docked, shown curves dock and the splitter's first pane by what the plot lacks."""
    if plot.minimumHeight() != MIN_PLOT_HEIGHT:
        plot.setMinimumHeight(MIN_PLOT_HEIGHT)
    listed = max(60, min(160, round(CHANNEL_LIST_SHARE * window.height())))
    if channel_list.maximumHeight() != listed:
        channel_list.setMaximumHeight(listed)
    if curves.isHidden() or curves.isFloating() or not plot.isVisible():
        return
    lacking = round(curves_share(window.height()) * window.height()) - plot.height()
    if lacking <= 0:
        return
    sizes = splitter.sizes()
    if len(sizes) == 2 and sizes[1] > 0:
        # The size plot's pane gives first, down to its own minimum.
        pane = splitter.widget(1)
        other = pane.minimumSizeHint().height() if pane is not None else 0
        given = min(lacking, max(0, sizes[1] - other))
        if given > 0:
            splitter.setSizes([sizes[0] + given, sizes[1] - given])
            lacking -= given
    if lacking > 0:
        window.resizeDocks([curves], [curves.height() + lacking], Qt.Orientation.Vertical)


def scrolling(widget: QWidget) -> QScrollArea:
    """``widget`` in a frameless scroll area that scrolls it vertically only (it keeps its width)."""
    area = QScrollArea()
    area.setObjectName(f"{widget.objectName() or 'panel'}_scroll")
    area.setFrameShape(QFrame.Shape.NoFrame)
    area.setWidgetResizable(True)
    area.setHorizontalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
    area.setWidget(widget)
    # As wide as the widget wants plus a scroll bar: a scrolled panel is never cut at the side.
    area.setMinimumWidth(widget.minimumSizeHint().width() + area.verticalScrollBar().sizeHint().width())
    return area


def tab_with_curves(window: QMainWindow, curves: QDockWidget, dock: QDockWidget,
                    area: Qt.DockWidgetArea) -> None:
    """Tab ``dock`` with the curves when it was docked in the curves' area (not floating)."""
    if dock is curves or dock.isFloating() or area not in STACKING_AREAS:
        return
    if window.dockWidgetArea(curves) != area or dock in window.tabifiedDockWidgets(curves):
        return
    window.tabifyDockWidget(curves, dock)
