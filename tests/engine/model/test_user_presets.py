"""User presets (files of rates, switches and overrides) and body-part presets."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from engine.demos import load_demo
from engine.errors import MotionFileError, SettingsError
from engine.formats.io import load_motion
from engine.model.presets import (
    BODY_PART_NAMES,
    UserPreset,
    body_part_objects,
    body_part_of,
    load_preset_file,
    name_words,
    preset_file_name,
    preset_of,
    save_preset_file,
    with_rates_on,
    with_user_preset,
)
from engine.model.settings import EmphasisSettings

DATA = Path(__file__).resolve().parents[3].parent / "shared" / "data"


def test_round_trip_through_a_file(tmp_path: Path) -> None:
    motion = load_demo("punch")
    own = EmphasisSettings(a_rate=0.9, turn=False, spacing="beat")
    motion = motion.with_settings(EmphasisSettings(t_rate=0.2, shape_rate=0.02, squash=False,
                                                   preserve_volume=True, bound_heading=False))
    motion = motion.with_override("chest", own)
    preset = preset_of(motion, " punchy ")
    path = tmp_path / "presets" / preset_file_name(preset.name)
    save_preset_file(path, preset)
    back = load_preset_file(path)
    assert back == preset and back.name == "punchy"
    plain = load_demo("punch")
    applied = with_user_preset(plain, back)
    assert applied.settings == motion.settings and dict(applied.overrides) == {"chest": own}
    assert with_user_preset(applied, back) is applied
    # Objects with own rates the preset does not name lose them; unknown objects are skipped.
    other = UserPreset("x", EmphasisSettings(), {"nobody": own})
    assert dict(with_user_preset(applied, other).overrides) == {}


def test_file_names_are_safe() -> None:
    assert preset_file_name("big / loud:1") == "big _ loud_1.preset.json"
    assert preset_file_name("   ") == "preset.preset.json"
    with pytest.raises(SettingsError):
        UserPreset(" ", EmphasisSettings())


@pytest.mark.parametrize(("text", "place"), [
    ("{", "line 1"),
    ('{"format": "motion"}', "format"),
    ('{"format": "emphasis-preset", "version": 9}', "version"),
    ('{"format": "emphasis-preset", "version": 1, "name": ""}', "name"),
    ('{"format": "emphasis-preset", "version": 1, "name": "a", "settings": {"a_rate": 5}}', "settings"),
    ('{"format": "emphasis-preset", "version": 1, "name": "a", "settings": {"a_rate": "x"}}',
     "settings.a_rate"),
    ('{"format": "emphasis-preset", "version": 1, "name": "a", "settings": {"loud": 1}}', "settings.loud"),
    ('{"format": "emphasis-preset", "version": 1, "name": "a", '
     '"overrides": {"arm": {"effects": {"jump": true}}}}', "overrides.arm.effects.jump"),
    ('{"format": "emphasis-preset", "version": 1, "name": "a", "extra": 1}', "unknown field"),
])
def test_bad_files_name_the_file_and_place(tmp_path: Path, text: str, place: str) -> None:
    path = tmp_path / "bad.preset.json"
    path.write_text(text)
    with pytest.raises(MotionFileError) as info:
        load_preset_file(path)
    assert str(path) in str(info.value) and place in str(info.value)


def test_words_and_parts() -> None:
    assert name_words("LeftForeArm") == ("left", "fore", "arm")
    assert name_words("LHipJoint") == ("l", "hip", "joint")
    assert name_words("Skeleton_arm_joint_L__4_") == ("skeleton", "arm", "joint", "l", "4")
    assert body_part_of("LHipJoint") == "legs" and body_part_of("Hips") == "root"
    assert body_part_of("b_Tail01") is None
    with pytest.raises(SettingsError, match="unknown body part"):
        body_part_objects(load_demo("punch"), "tail")


def test_parts_on_the_demos() -> None:
    motion = load_demo("arch-and-spread")
    parts = {part: body_part_objects(motion, part) for part in BODY_PART_NAMES}
    assert parts["arms"] == ("upper_arm_l", "forearm_l", "hand_l", "upper_arm_r", "forearm_r", "hand_r")
    assert parts["legs"] == ("thigh_l", "shin_l", "foot_l", "thigh_r", "shin_r", "foot_r")
    assert parts["spine"] == ("chest", "head") and parts["root"] == ("waist",)


@pytest.mark.parametrize(("name", "expected"), [
    ("cmu-01_01.bvh", {"arms": 14, "legs": 10, "spine": 6, "root": ("Hips",)}),
    ("pymo-walk.bvh", {"arms": 12, "legs": 8, "spine": 2, "root": ("Hips",)}),
    ("cesium-man.glb", {"arms": 6, "legs": 8, "spine": 5, "root": ("Skeleton_torso_joint_1",)}),
    ("fox.glb", {"arms": 6, "legs": 8, "spine": 4, "root": ("b_Root", "b_Hip")}),
])
def test_parts_on_real_rigs(name: str, expected: dict[str, object]) -> None:
    path = DATA / name
    if not path.exists():
        pytest.skip(f"{path} is not here")
    motion = load_motion(path)
    for part, want in expected.items():
        got = body_part_objects(motion, part)
        assert (len(got) if isinstance(want, int) else got) == want, part


def test_rates_on_a_part() -> None:
    motion = load_demo("punch")
    wanted = EmphasisSettings(a_rate=1.0)
    arms = body_part_objects(motion, "arms")
    motion = motion.with_override("chest", EmphasisSettings(a_rate=0.3))
    out = with_rates_on(motion, arms, wanted)
    assert set(out.overrides) == {*arms, "chest"} and all(out.settings_for(n) == wanted for n in arms)
    assert out.settings == wanted.updated(t_rate=0.0, a_rate=0.0) and out.settings_for("chest").a_rate == 0.3
    assert with_rates_on(out, arms, wanted) is out
    out = out.with_override("chest", None)
    legs = body_part_objects(motion, "legs")
    both = with_rates_on(out, legs, wanted)
    assert set(both.overrides) == {*arms, *legs}  # parts add up
    # Only the arms move: the emphasised legs are the unemphasised ones.
    from engine.method.emphasis import emphasize

    result = emphasize(with_rates_on(load_demo("punch"), arms, wanted))
    grid = np.linspace(*out.frame_range(), 97)
    for obj, moved in (("thigh_l", False), ("upper_arm_l", True)):
        c = result.channel(obj, "x")
        gap = np.abs(c.emphasised.evaluate(grid, out.interpolant)
                     - c.original.evaluate(grid, out.interpolant))
        assert (gap.max() > 0.1) == moved, obj
