"""engine.method.lesson: the Fig. 3 steps on one channel."""

from __future__ import annotations

import pytest

from engine.demos import demo_names, load_demo
from engine.method.emphasis import emphasize
from engine.method.lesson import build_lesson, effects_line


def arch(**changes: object) -> object:
    m = load_demo("arch-and-spread")
    return emphasize(m.with_settings(m.settings.updated(**{"t_rate": 0.5, "a_rate": 0.5, **changes})))


def test_fig3_steps_on_the_chest() -> None:
    lesson = build_lesson(arch(), "chest", "x")  # type: ignore[arg-type]
    assert lesson.classes == ("start", "reversal", "stop")
    assert [s.kind for s in lesson.steps] == ["keys", "point", "point", "point", "curve"]
    assert [s.points for s in lesson.steps] == [0, 1, 2, 3, 3]
    assert [s.kind for s in lesson.sites] == ["anticipation", "turn", "reaction"]
    first = lesson.steps[1]
    assert first.title.startswith("(b) control point 1 of 3: ▲ anticipation")
    assert [s.title.split(": ")[1][0] for s in lesson.steps[1:4]] == ["▲", "◆", "■"]  # the studio's markers
    # The paper's numbers: T_p = 4, Theta_p = 7.5 (docs/method.md), the last number of each line.
    assert first.equations[0].endswith("= 4") and first.equations[1].endswith("= 7.5")
    assert lesson.steps[0].title.startswith("(a)") and lesson.steps[-1].title.startswith("(c)")
    assert "1 start, 1 stop, 1 reversal" in lesson.steps[0].equations[0]


def test_a_switched_off_effect_has_no_step_and_is_named_off() -> None:
    lesson = build_lesson(arch(turn=False), "chest", "x")  # type: ignore[arg-type]
    assert [s.kind for s in lesson.sites] == ["anticipation", "reaction"]
    assert "turn off" in effects_line(lesson.effects) and "anticipation on" in effects_line(lesson.effects)


def test_at_rates_zero_no_point_is_stepped_through() -> None:
    lesson = build_lesson(arch(t_rate=0.0, a_rate=0.0), "chest", "x")  # type: ignore[arg-type]
    assert [s.kind for s in lesson.steps] == ["keys", "curve"]


@pytest.mark.parametrize("name", demo_names())
def test_every_channel_of_every_demo_builds(name: str) -> None:
    result = emphasize(load_demo(name))
    for obj, axis in result.keys:
        lesson = build_lesson(result, obj, axis)
        assert len(lesson.classes) == len(result.channel(obj, axis).original)
        assert lesson.steps[-1].points == len(lesson.sites)
    with pytest.raises(KeyError):
        build_lesson(result, "no-such-object", "x")


def test_each_step_names_the_frame_it_explains() -> None:
    lesson = build_lesson(arch(), "chest", "x")  # type: ignore[arg-type]
    assert lesson.steps[0].frame == 0.0  # the first key
    assert [s.frame for s in lesson.steps[1:4]] == [site.time for site in lesson.sites]  # 4, 16, 28
    assert lesson.steps[-1].frame == 26.0  # a whole frame: where the emphasis moves the chest most


def test_stretch_and_squash_are_not_called_on_at_shape_rate_zero() -> None:
    lesson = build_lesson(arch(shape_rate=0.0), "chest", "x")  # type: ignore[arg-type]
    line = effects_line(lesson.effects)
    assert "stretch off" in line and "squash off" in line and "stretch on" not in line
    shaped = effects_line(build_lesson(arch(shape_rate=0.02), "chest", "x").effects)  # type: ignore[arg-type]
    assert "stretch on" in shaped and "squash on" in shaped
