"""The window's layout rules: the curve editor's share of the window, docks that would squeeze it.

- The angle plot never gets less than :func:`curves_share` of the window's height (35 % at
  1500x950 and above, 30 % from 1280x720, 25 % below): it is the plot's minimum height,
  set again on every resize of the window, so neither a dock separator, the splitter, the
  channel list nor a larger font can squeeze it; the viewport (the central widget) gives
  way instead.
- The emphasis panel scrolls (:func:`scrolling`) instead of holding the window's height up.
- A dock put in the curves' (bottom or top) area is tabbed with the curves rather than
  stacked over them.
"""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QDockWidget, QFrame, QMainWindow, QScrollArea, QWidget

#: (window height at least, share of the window's height the angle plot always gets).
CURVES_SHARES = ((950, 0.35), (720, 0.30), (0, 0.25))
#: The curves dock's default height, as a share of the window's height (View > Reset layout).
DEFAULT_CURVES_DOCK_SHARE = 0.52
#: Areas where a dock would stack over (and squeeze) the curves dock.
STACKING_AREAS = (Qt.DockWidgetArea.BottomDockWidgetArea, Qt.DockWidgetArea.TopDockWidgetArea)


def curves_share(height: int) -> float:
    """The share of a ``height``-pixel window the angle plot always gets (:data:`CURVES_SHARES`)."""
    return next(share for least, share in CURVES_SHARES if height >= least)


def keep_curves_share(window: QMainWindow, plot: QWidget) -> None:
    """Make the plot's minimum height its share of the window's height."""
    wanted = round(curves_share(window.height()) * window.height())
    if plot.minimumHeight() != wanted:
        plot.setMinimumHeight(wanted)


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
