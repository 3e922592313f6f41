"""The playhead's measured rate: distinct frames shown per second, not timer ticks (on a fake clock)."""

from __future__ import annotations

import pytest

import app.studio.panels.transport as transport
from app.studio.panels.transport import Playhead


class FakeClock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


@pytest.fixture(autouse=True)
def _application(qapp: object) -> None:
    """The playhead's timer needs a QApplication."""


def _play(monkeypatch: pytest.MonkeyPatch, fps: float, ticks: int, show_every: int = 1) -> Playhead:
    """Play a 10-second motion for ``ticks`` timer ticks 10 ms apart; a view shows the
    current frame after every ``show_every``-th tick (a slow view skips the others)."""
    clock = FakeClock()
    monkeypatch.setattr(transport.time, "perf_counter", clock)
    playhead = Playhead()
    playhead.set_range(0.0, 10.0 * fps, fps)
    playhead.play()
    for i in range(ticks):
        clock.now += 0.010
        playhead.tick()
        if i % show_every == 0:
            playhead.frame_shown(playhead.frame)
    return playhead


def test_a_24_fps_motion_shows_24_frames_a_second_however_fast_the_timer_ticks(
        monkeypatch: pytest.MonkeyPatch) -> None:
    playhead = _play(monkeypatch, 24.0, 300)
    assert playhead.measured_rate() == pytest.approx(24.0, rel=0.05)  # not the timer's 100 ticks/s
    playhead.pause()
    assert playhead.measured_rate() == 0.0


def test_the_rate_counts_frames_a_view_drew_not_frames_the_playhead_passed(
        monkeypatch: pytest.MonkeyPatch) -> None:
    # A 120 fps capture: the playhead moves on every tick (100 a second), a view that
    # paints every third tick shows about 33 distinct frames a second.
    assert _play(monkeypatch, 120.0, 300).measured_rate() == pytest.approx(100.0, rel=0.05)
    assert _play(monkeypatch, 120.0, 300, show_every=3).measured_rate() == pytest.approx(100.0 / 3, rel=0.05)


def test_repainting_the_same_frame_is_not_a_new_frame(monkeypatch: pytest.MonkeyPatch) -> None:
    playhead = _play(monkeypatch, 24.0, 10)
    count = len(playhead._shown)
    for _ in range(5):
        playhead.frame_shown(playhead.frame)
    assert len(playhead._shown) == count


def test_a_frame_being_drawn_is_not_replaced_until_shown_or_timed_out(
        monkeypatch: pytest.MonkeyPatch) -> None:
    clock = FakeClock()
    monkeypatch.setattr(transport.time, "perf_counter", clock)
    playhead = Playhead()
    playhead.set_range(0.0, 1200.0, 120.0)
    playhead.play()
    clock.now += 0.010
    playhead.tick()
    assert playhead.frame == 1.0  # no view has reported yet: every tick moves on
    playhead.frame_shown(playhead.frame)
    clock.now += 0.010
    playhead.tick()
    set_at = playhead.frame
    for _ in range(5):  # the view is still drawing it
        clock.now += 0.010
        playhead.tick()
    assert playhead.frame == set_at
    playhead.frame_shown(playhead.frame)
    clock.now += 0.010
    playhead.tick()
    assert playhead.frame == pytest.approx(set_at + 6.0, abs=1.0)  # on the wall clock: frames skipped
    for _ in range(20):  # a view that never shows it: playback goes on after the timeout
        clock.now += 0.010
        playhead.tick()
    assert playhead.frame > set_at + 6.0
