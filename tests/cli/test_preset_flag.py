"""``--preset``: a strength preset for the figure or one object; rate flags win over it."""

from __future__ import annotations

from pathlib import Path

import pytest

from app.cli.common import CliError, apply_rate_flags
from app.cli.main import main
from engine.demos import load_demo
from engine.model.presets import PRESETS
from tests.cli.test_bake import ARCH, bake_json


class _Args:
    def __init__(self, **values: object) -> None:
        self.__dict__.update(values)


def test_preset_for_the_figure_and_one_object() -> None:
    motion = load_demo("arch-and-spread").with_override("head", load_demo("arch-and-spread").settings)
    out = apply_rate_flags(motion, _Args(preset=["subtle"]))  # type: ignore[arg-type]
    assert (out.settings.t_rate, out.settings.a_rate, out.settings.shape_rate) == PRESETS["subtle"]
    assert out.settings_for("head").a_rate == PRESETS["subtle"][1]  # overrides too
    out = apply_rate_flags(motion, _Args(preset=["chest:extreme"], a_rate=0.7))  # type: ignore[arg-type]
    assert out.settings_for("chest").t_rate == 1.0 and out.settings_for("chest").a_rate == 0.7
    assert out.settings_for("waist").t_rate == motion.settings.t_rate
    with pytest.raises(CliError, match="unknown preset"):
        apply_rate_flags(motion, _Args(preset=["loud"]))  # type: ignore[arg-type]
    with pytest.raises(CliError, match="no object"):
        apply_rate_flags(motion, _Args(preset=["tail:subtle"]))  # type: ignore[arg-type]


def test_bake_with_a_preset(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    def turn(*flags: str) -> float:
        return float(bake_json(tmp_path, capsys, ARCH, *flags)["objects"]["chest"]["emphasised"]["x"][16])

    paper, subtle, extreme = turn(), turn("--preset", "subtle"), turn("--preset", "extreme")
    assert -30.0 > subtle > paper > extreme  # the turn at -30 swings further with stronger presets
    assert main(["bake", ARCH, "-o", str(tmp_path / "x.json"), "--preset", "loud"]) == 2


def test_volume_and_beat_spacing_flags() -> None:
    motion = load_demo("punch")
    out = apply_rate_flags(motion, _Args(preserve_volume=True, beat_spacing=True))  # type: ignore[arg-type]
    assert out.settings.preserve_volume and out.settings.spacing == "beat"
    assert apply_rate_flags(motion, _Args()) is motion  # type: ignore[arg-type]


def test_free_heading_flag() -> None:
    motion = load_demo("punch")
    name = motion.skeleton.names[1]
    motion = motion.with_override(name, motion.settings)
    out = apply_rate_flags(motion, _Args(free_heading=True))  # type: ignore[arg-type]
    assert not out.settings.bound_heading and not out.settings_for(name).bound_heading
