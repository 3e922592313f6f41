"""benchmarks.corpus_steps: every gesture's engine step is measured on a motion."""

from __future__ import annotations

from benchmarks.corpus_steps import engine_steps, pose_steps, rule_steps
from engine.demos import load_demo


def test_every_gesture_is_measured_on_a_demo() -> None:
    row = engine_steps(load_demo("arch-and-spread"), steps=4)
    assert list(row) == ["key drag", "t_rate slider", "a_rate slider", "shape-rate slider",
                         "tween, 3 objects", "modal grab, 9 channels"]
    assert all(ms >= 0.0 for ms in row.values())


def test_every_curve_tool_rule_is_measured_on_a_demo() -> None:
    row = rule_steps(load_demo("arch-and-spread"), steps=4)
    assert list(row) == ["tween", "gaussian", "butterworth", "decimate", "clean", "euler"]
    assert all(ms >= 0.0 for ms in row.values())


def test_the_viewport_pose_is_measured_per_step_on_a_demo() -> None:
    row = pose_steps(load_demo("arch-and-spread"), steps=5)
    assert list(row) == ["key drag, 9 channels", "a_rate slider"]
    assert all(ms >= 0.0 for ms in row.values())
