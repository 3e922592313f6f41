"""Studio motion-capture menu items: Import BVH with a keys mode, Export BVH, Export glTF."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pygltflib
import pytest

from app.studio.menus import mocap_actions
from app.studio.menus.mocap_actions import KeysModeDialog
from engine.capture.key_extraction import KeySpec, parse_keys_mode
from engine.formats.bvh import read_bvh

pytestmark = pytest.mark.gui


def actions_of(menu):  # type: ignore[no-untyped-def]
    return {a.objectName(): a for a in menu.actions()}


def test_install_adds_the_menu_items(make_window) -> None:  # type: ignore[no-untyped-def]
    window = make_window(install_plugins=True)
    assert "app.studio.menus.mocap_actions" not in window.plugin_errors
    assert "import_bvh" in actions_of(window.import_menu)
    exports = actions_of(window.export_menu)
    assert {"export_bvh", "export_gltf"} <= set(exports)


def test_keys_mode_dialog(qtbot) -> None:  # type: ignore[no-untyped-def]
    dialog = KeysModeDialog(None, frames=2752)
    qtbot.addWidget(dialog)
    assert dialog.spec() == KeySpec("poses", density=0.5), "key poses by default"
    assert dialog.density.isEnabled() and not dialog.step.isEnabled()
    dialog.density.setValue(0)
    assert dialog.spec() == KeySpec("poses", density=0.0) == parse_keys_mode("poses:0")
    dialog.density.setValue(dialog.density.maximum())
    assert dialog.spec() == KeySpec("poses", density=1.0)
    dialog.density.setValue(30)
    assert dialog.spec() == parse_keys_mode("poses:0.3")
    assert dialog.density_value.text() == "0.30"
    dialog.mode.setCurrentIndex(dialog.mode.findData("auto"))
    assert dialog.spec() == KeySpec("auto")
    assert not dialog.step.isEnabled() and not dialog.density.isEnabled()
    dialog.mode.setCurrentIndex(dialog.mode.findData("every"))
    assert dialog.step.isEnabled()
    dialog.step.setValue(5)
    assert dialog.spec() == KeySpec("every", 5)
    dialog.mode.setCurrentIndex(dialog.mode.findData("all"))
    assert dialog.spec() == KeySpec("all")


def test_keys_mode_dialog_starts_from_a_given_mode(qtbot) -> None:  # type: ignore[no-untyped-def]
    for spec in (KeySpec("poses", density=0.8), KeySpec("every", 12), KeySpec("all")):
        dialog = KeysModeDialog(None, title="Re-key capture", initial=spec)
        qtbot.addWidget(dialog)
        assert dialog.windowTitle() == "Re-key capture"
        assert dialog.spec() == spec


def test_import_bvh_through_the_menu(make_window, cmu_bvh: Path,  # type: ignore[no-untyped-def]
                                     monkeypatch: pytest.MonkeyPatch) -> None:
    window = make_window()
    actions = mocap_actions.install(window)
    monkeypatch.setattr(mocap_actions, "ask_open_path", lambda *a: cmu_bvh)
    monkeypatch.setattr(mocap_actions, "ask_keys_mode", lambda *a: KeySpec("every", 20))
    actions.import_bvh.trigger()
    window.io.wait()  # the file is read on a worker thread
    motion = window.document.motion
    assert len(motion.skeleton) == 31 and motion.fps == 120.0
    assert len(motion.rotations[("Hips", "z")]) == 139  # 0, 20, ..., 2740 and 2751
    assert window.document.path == cmu_bvh.resolve()
    assert window.frame_range() == (0.0, 2751.0)
    assert window.errors == []


def test_cancelling_the_keys_dialog_keeps_the_document(make_window, cmu_bvh: Path,  # type: ignore[no-untyped-def]
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    window = make_window()
    actions = mocap_actions.install(window)
    before = window.document.motion
    monkeypatch.setattr(mocap_actions, "ask_open_path", lambda *a: cmu_bvh)
    monkeypatch.setattr(mocap_actions, "ask_keys_mode", lambda *a: None)
    assert actions.run_import(wait=True) is False
    assert window.document.motion is before


def test_import_of_a_broken_file_shows_the_line(make_window, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    window = make_window()
    actions = mocap_actions.install(window)
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT a\n{\nOFFSET 0 0\n}\n")
    assert actions.import_path(bad, KeySpec("auto"), wait=True) is False
    assert len(window.errors) == 1 and "line 4: OFFSET needs 3 numbers" in window.errors[0]


def test_export_bvh_and_gltf_of_an_imported_capture(make_window, cmu_bvh: Path,  # type: ignore[no-untyped-def]
                                                    tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    window = make_window()
    actions = mocap_actions.install(window)
    assert actions.import_path(cmu_bvh, KeySpec("auto"), wait=True)
    motion = window.document.motion
    window.document.apply(motion.with_settings(motion.settings.updated(t_rate=0.0, a_rate=0.0)), "rates")
    out = tmp_path / "out"
    monkeypatch.setattr(mocap_actions, "ask_save_path", lambda *a: out)  # no suffix: one is added
    actions.export_bvh.trigger()
    baked = read_bvh(out.with_suffix(".bvh"))
    assert np.abs(baked.values - read_bvh(cmu_bvh).values).max() <= 1e-4
    actions.export_gltf.trigger()
    gltf = pygltflib.GLTF2().load(str(out.with_suffix(".glb")))
    assert gltf is not None and len(gltf.animations) == 2
    assert {n.name for n in gltf.nodes} >= set(motion.skeleton.names)
    assert window.errors == []


def test_export_of_a_keyframed_demo(make_window, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    window = make_window("punch")
    actions = mocap_actions.install(window)
    assert actions.export_bvh_to(tmp_path / "punch.bvh")
    layout = read_bvh(tmp_path / "punch.bvh")
    assert {n.name for n in layout.joints} == set(window.document.motion.skeleton.names)
    assert actions.export_gltf_to(tmp_path / "punch.glb")
    assert (tmp_path / "punch.glb").stat().st_size > 1000
    assert not actions.export_gltf_to(tmp_path / "missing-folder" / "x.glb")
    assert window.errors and "Cannot" not in window.errors[-1] and "x.glb" in window.errors[-1]


def test_export_gltf_of_an_imported_gltf_gives_the_file_back(  # type: ignore[no-untyped-def]
        make_window, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from tests.engine.formats.gltf_skinned import write_character
    from tests.engine.formats.test_gltf_export_keeps import parse

    window = make_window(install_plugins=True)
    source = write_character(tmp_path / "char")
    assert window.gltf_actions.import_path(source, animation=0, spec=parse_keys_mode("every:4"), wait=True)
    actions = window.mocap_actions
    assert actions.gltf_source() == source.resolve()
    asked: list[str] = []

    def ask(parent, title, default, pattern):  # type: ignore[no-untyped-def]
        asked.append(default)
        return tmp_path / "back"

    monkeypatch.setattr(mocap_actions, "ask_save_path", ask)
    assert actions.run_export_gltf()
    assert asked[0].endswith("char-emphasised.glb")  # never the input itself by default
    before, _ = parse(source)
    after, _ = parse(tmp_path / "back.glb")
    assert after["meshes"] == before["meshes"] and after["skins"] == before["skins"]
    assert [a["name"] for a in after["animations"]] == ["walk", "wave", "walk (emphasised)"]
    assert window.errors == []
