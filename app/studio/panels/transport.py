"""The playhead (current frame, shared by curve editor and viewport) and the transport bar."""

from __future__ import annotations

import math
import time

from PySide6.QtCore import QObject, Qt, QTimer, Signal
from PySide6.QtGui import QAction, QKeySequence
from PySide6.QtWidgets import QDoubleSpinBox, QLabel, QStyle, QToolBar, QWidget

from engine.edits.navigation import PreviewRange, playback_span

#: Longest wait (seconds) for a view to show the frame set last before playback moves on.
SHOW_TIMEOUT = 0.1


class Playhead(QObject):
    """The current frame within ``[first, last]``, and playback at the motion's fps.

    Playback follows the wall clock (frame = start + elapsed * fps), so a slow
    repaint drops frames instead of slowing the motion down. Views that draw the
    frame report it (:meth:`frame_shown`); :meth:`measured_rate` counts those, so
    it is the rate of distinct frames on screen, never more than the motion's fps
    nor more than the views could paint. Once a view reports, the next frame is set
    only after the last one was shown (or :data:`SHOW_TIMEOUT` passed): a frame a view
    has begun to draw is not replaced before it reaches the screen, which would make
    the view draw it again for the newer frame.
    """

    frame_changed = Signal(float)
    playing_changed = Signal(bool)
    #: The preview range changed (its new value, or None): app.studio.curves.key_navigation.
    preview_changed = Signal(object)

    def __init__(self, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.frame = 0.0
        self.first = 0.0
        self.last = 0.0
        self.fps = 24.0
        self.loop = True
        #: Playback loops within this range when set (Ctrl+P / Alt+P; kept for the session).
        self.preview: PreviewRange | None = None
        self._timer = QTimer(self)
        self._timer.setInterval(10)
        self._timer.setTimerType(Qt.TimerType.PreciseTimer)
        self._timer.timeout.connect(self.tick)
        self._play_start = 0.0
        self._play_from = 0.0
        self._shown: list[float] = []  # wall times distinct frames were shown, over the last second
        self._last_shown: float | None = None
        self._reported = False  # a view reports the frames it shows (frame_shown)
        self._waiting_since: float | None = None  # a frame was set and not yet shown

    def set_range(self, first: float, last: float, fps: float) -> None:
        """Set the frame range and rate (a new motion); keeps the frame inside."""
        self.first, self.last, self.fps = float(first), float(max(first, last)), float(fps)
        self.set_frame(min(max(self.frame, self.first), self.last))

    def set_frame(self, frame: float) -> None:
        """Move to ``frame`` (clamped to the range)."""
        frame = min(max(float(frame), self.first), self.last)
        if frame != self.frame:
            self.frame = frame
            self.frame_changed.emit(frame)

    def set_preview(self, preview: PreviewRange | None) -> None:
        """Play within ``preview`` (None: the whole motion)."""
        if preview != self.preview:
            self.preview = preview
            self.preview_changed.emit(preview)

    def span(self) -> tuple[float, float]:
        """The frames playback runs over (:func:`engine.edits.navigation.playback_span`)."""
        return playback_span((self.first, self.last), self.preview)

    def go_to(self, frame: float) -> None:
        """Stop playback and move to ``frame``."""
        self.pause()
        self.set_frame(frame)

    def step(self, frames: int) -> None:
        """Step by whole frames from the nearest whole frame (stops playback)."""
        self.pause()
        self.set_frame(round(self.frame) + frames)

    def is_playing(self) -> bool:
        return self._timer.isActive()

    def play(self) -> None:
        if self.is_playing():
            return
        first, last = self.span()
        if (self.frame >= last and not self.loop) or not first <= self.frame <= last:
            self.set_frame(first)
        self._play_start = time.perf_counter()
        self._play_from = self.frame
        self._shown.clear()
        self._last_shown = None
        self._waiting_since = None
        self._timer.start()
        self.playing_changed.emit(True)

    def pause(self) -> None:
        if self.is_playing():
            self._timer.stop()
            self.playing_changed.emit(False)

    def toggle(self) -> None:
        self.pause() if self.is_playing() else self.play()

    def frame_shown(self, frame: float) -> None:
        """A view has drawn ``frame`` on screen (counted while playing when it differs from the
        frame shown before it: repainting the same frame is not a new frame)."""
        self._reported = True
        if frame == self.frame:
            self._waiting_since = None
        if not self.is_playing() or frame == self._last_shown:
            return
        self._last_shown = frame
        now = time.perf_counter()
        self._shown.append(now)
        while now - self._shown[0] > 1.0:
            self._shown.pop(0)

    def measured_rate(self) -> float:
        """Distinct frames shown per second (:meth:`frame_shown`) over the last second of
        playback (0 when not playing or before two were shown)."""
        if not self.is_playing() or len(self._shown) < 2:
            return 0.0
        span = self._shown[-1] - self._shown[0]
        return (len(self._shown) - 1) / span if span > 0 else 0.0

    def tick(self) -> None:
        """One step of the play timer: the frame the clock has reached, unless the last one
        is still being drawn."""
        now = time.perf_counter()
        if self._waiting_since is not None and now - self._waiting_since < SHOW_TIMEOUT:
            return  # the frame set last is still being drawn
        frame = self._play_from + (now - self._play_start) * self.fps
        first, last = self.span()
        length = last - first
        if frame > last:
            if self.loop and length > 0:
                frame = first + math.fmod(frame - first, length + 1.0)
                if frame > last:
                    frame = first
                self._play_start, self._play_from = now, frame
            else:
                self.set_frame(last)
                self.pause()
                return
        # Show whole frames, as the motion's fps defines them.
        before = self.frame
        self.set_frame(math.floor(frame + 1e-9))
        if self._reported and self.frame != before:
            self._waiting_since = now


class TransportBar(QToolBar):
    """Play/pause, loop, step and first/last buttons, and the frame box."""

    def __init__(self, playhead: Playhead, parent: QWidget | None = None) -> None:
        super().__init__("Transport", parent)
        self.setObjectName("transport")
        self.playhead = playhead
        style = self.style()
        self.first_action = QAction(style.standardIcon(QStyle.StandardPixmap.SP_MediaSkipBackward),
                                    "First frame", self)
        self.first_action.triggered.connect(lambda: playhead.go_to(playhead.first))
        self.back_action = QAction(style.standardIcon(QStyle.StandardPixmap.SP_MediaSeekBackward),
                                   "Step back (Left)", self)
        self.back_action.setShortcut(QKeySequence(Qt.Key.Key_Left))
        self.back_action.triggered.connect(lambda: playhead.step(-1))
        self.play_action = QAction(style.standardIcon(QStyle.StandardPixmap.SP_MediaPlay),
                                   "Play / pause (Space)", self)
        self.play_action.setShortcut(QKeySequence(Qt.Key.Key_Space))
        self.play_action.setCheckable(True)
        self.play_action.triggered.connect(lambda _checked: playhead.toggle())
        self.forward_action = QAction(style.standardIcon(QStyle.StandardPixmap.SP_MediaSeekForward),
                                      "Step forward (Right)", self)
        self.forward_action.setShortcut(QKeySequence(Qt.Key.Key_Right))
        self.forward_action.triggered.connect(lambda: playhead.step(1))
        self.last_action = QAction(style.standardIcon(QStyle.StandardPixmap.SP_MediaSkipForward),
                                   "Last frame", self)
        self.last_action.triggered.connect(lambda: playhead.go_to(playhead.last))
        self.loop_action = QAction("Loop", self)
        self.loop_action.setCheckable(True)
        self.loop_action.setChecked(playhead.loop)
        self.loop_action.toggled.connect(lambda on: setattr(playhead, "loop", on))
        for action in (self.first_action, self.back_action, self.play_action, self.forward_action,
                       self.last_action, self.loop_action):
            # Window-wide shortcuts, so Space and the arrows work whichever panel has focus.
            action.setShortcutContext(Qt.ShortcutContext.WindowShortcut)
            self.addAction(action)
        self.addSeparator()
        self.addWidget(QLabel(" frame "))
        self.frame_box = QDoubleSpinBox()
        self.frame_box.setDecimals(0)
        self.frame_box.setKeyboardTracking(False)
        self.frame_box.setToolTip("Current frame")
        self.frame_box.valueChanged.connect(playhead.set_frame)
        self.addWidget(self.frame_box)
        # The preview range (Ctrl+P sets it, Alt+P clears it), shown while one is set.
        self.range_label = QLabel()
        self.range_label.setObjectName("preview_range_label")
        self.range_label.setToolTip("Playback loops within the preview range "
                                    "(Ctrl+P sets it, Alt+P clears it)")
        self.range_action = self.addWidget(self.range_label)
        self.range_action.setVisible(False)
        playhead.preview_changed.connect(self._show_preview)
        playhead.frame_changed.connect(self._show_frame)
        playhead.playing_changed.connect(self._show_playing)

    def sync_range(self) -> None:
        """Update the frame box limits after the playhead's range changed."""
        self.frame_box.blockSignals(True)
        self.frame_box.setRange(self.playhead.first, self.playhead.last)
        self.frame_box.setValue(self.playhead.frame)
        self.frame_box.blockSignals(False)

    def _show_preview(self, preview: PreviewRange | None) -> None:
        self.range_label.setText(f"  range {preview.label()} " if preview is not None else "")
        self.range_action.setVisible(preview is not None)

    def _show_frame(self, frame: float) -> None:
        self.frame_box.blockSignals(True)
        self.frame_box.setValue(frame)
        self.frame_box.blockSignals(False)

    def _show_playing(self, playing: bool) -> None:
        icon = QStyle.StandardPixmap.SP_MediaPause if playing else QStyle.StandardPixmap.SP_MediaPlay
        self.play_action.setIcon(self.style().standardIcon(icon))
        self.play_action.setChecked(playing)
