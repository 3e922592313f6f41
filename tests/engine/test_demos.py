"""The bundled motions: listed, loadable, regenerable, and between them every effect."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from types import ModuleType

import pytest

from engine.demos import (
    DEFAULT_DEMO,
    MOTIONS_DIR,
    InputNotFoundError,
    demo_named,
    demo_names,
    demo_path,
    load_demo,
    resolve_input,
)
from engine.formats.motion_json import motion_to_document
from engine.method.emphasis import emphasize


def make_demos() -> ModuleType:
    spec = importlib.util.spec_from_file_location("make_demos", MOTIONS_DIR.parent / "make_demos.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_names_put_the_papers_examples_first() -> None:
    names = demo_names()
    assert names[:2] == ["arch-and-spread", "punch"]
    assert len(names) >= 4 and DEFAULT_DEMO in names
    with pytest.raises(KeyError, match="no demo 'nope'; known: arch-and-spread, punch"):
        demo_path("nope")


@pytest.mark.parametrize("name", demo_names())
def test_files_are_what_make_demos_writes(name: str) -> None:
    make, title = make_demos().DEMOS[name]
    on_disk = json.loads(demo_path(name).read_text(encoding="utf-8"))
    assert on_disk == json.loads(json.dumps(motion_to_document(make(), name, title)))


def test_the_humanoid_has_the_block_figure_parts() -> None:
    names = set(load_demo("punch").skeleton.names)
    for part in ("waist", "chest", "head", "upper_arm_l", "forearm_r", "hand_l", "thigh_r", "shin_l",
                 "foot_r"):
        assert part in names
    assert load_demo("punch").skeleton.objects[0].name == "waist"


def test_our_own_demos_exercise_every_effect_on_several_joints() -> None:
    own = [n for n in demo_names() if n not in ("arch-and-spread", "punch")]
    effects = ("anticipation", "turn", "reaction", "stretch", "squash")
    joints: dict[str, set[str]] = {k: set() for k in effects}
    for name in own:
        result = emphasize(load_demo(name))
        assert result.sites, name
        assert load_demo(name).settings.t_rate > 0 and load_demo(name).settings.a_rate > 0
        for s in result.sites:
            joints[s.kind].add(s.object)
        for obj, shape in result.shapes.items():
            for k in shape.keys[1:-1]:
                if k.size > 1.0:
                    joints["stretch"].add(obj)
                elif k.size < 1.0:
                    joints["squash"].add(obj)
    for effect, where in joints.items():
        assert len(where) >= 2, (effect, where)


def test_one_resolver_reads_a_demo_name_or_a_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    assert resolve_input("punch") == demo_path("punch")
    assert demo_named("punch") == "punch"
    with pytest.raises(InputNotFoundError, match="nor a bundled demo"):
        resolve_input("no-such-demo")
    with pytest.raises(InputNotFoundError, match="no such file$"):
        resolve_input("missing/file.json")
    # A file of a demo's name in the working folder wins over the demo.
    monkeypatch.chdir(tmp_path)
    (tmp_path / "punch").write_text("{}")
    assert demo_named("punch") is None
    assert resolve_input("punch") == Path("punch")
