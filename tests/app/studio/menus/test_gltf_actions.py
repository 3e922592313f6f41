"""Studio File > Import > glTF: the animation dialog, the keys mode for dense files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from app.studio.menus import gltf_actions, mocap_actions
from engine.capture.key_extraction import KeySpec
from tests.engine.formats.gltf_helpers import write
from tests.engine.formats.test_gltf_import import dense_scene, sparse_scene

pytestmark = pytest.mark.gui


def test_menu_item_is_installed_beside_bvh(make_window) -> None:  # type: ignore[no-untyped-def]
    window = make_window()
    mocap_actions.install(window)
    names = [a.objectName() for a in window.import_menu.actions()]
    assert "import_bvh" in names and "import_gltf" in names


def test_import_asks_for_the_animation_and_keys(make_window, tmp_path: Path,  # type: ignore[no-untyped-def]
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    window = make_window()
    mocap_actions.install(window)
    path = write(dense_scene(), tmp_path / "walk")
    asked: list[list[str]] = []
    monkeypatch.setattr(mocap_actions, "ask_open_path", lambda *a: path)
    monkeypatch.setattr(gltf_actions, "ask_animation", lambda parent, names: asked.append(names) or 1)
    monkeypatch.setattr(mocap_actions, "ask_keys_mode", lambda *a: KeySpec("every", 5))
    window.gltf_actions.import_gltf.trigger()
    window.io.wait()  # the file is read on a worker thread
    assert asked == [["walk", "other"]]
    motion = window.document.motion
    assert motion.source["gltf"]["animation"] == "other"
    np.testing.assert_allclose(motion.rotations[("hips", "y")].times, [0, 5, 10, 15, 20, 25, 30, 35, 39])
    assert window.document.path == path.resolve()
    assert window.errors == []


def test_cancelled_animation_dialog_keeps_the_document(make_window, tmp_path: Path,  # type: ignore[no-untyped-def]
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    window = make_window()
    mocap_actions.install(window)
    before = window.document.motion
    monkeypatch.setattr(gltf_actions, "ask_animation", lambda *a: None)
    assert not window.gltf_actions.import_path(write(dense_scene(), tmp_path / "walk"), wait=True)
    assert window.document.motion is before


def test_sparse_file_opens_without_questions(make_window, tmp_path: Path,  # type: ignore[no-untyped-def]
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    window = make_window()
    mocap_actions.install(window)

    def never(*a: object) -> None:
        raise AssertionError("no question for a single sparse animation")

    monkeypatch.setattr(gltf_actions, "ask_animation", never)
    monkeypatch.setattr(mocap_actions, "ask_keys_mode", never)
    assert window.gltf_actions.import_path(write(sparse_scene(), tmp_path / "keys"), wait=True)
    assert len(window.document.motion.rotations[("arm", "x")]) == 4


def test_bad_file_is_one_error(make_window, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    window = make_window()
    mocap_actions.install(window)
    bad = tmp_path / "bad.glb"
    bad.write_bytes(b"glTF\x02\x00\x00\x00\x10\x00\x00\x00")
    assert not window.gltf_actions.import_path(bad, wait=True)
    assert len(window.errors) == 1 and "bad.glb" in str(window.errors[0])


def test_reader_notes_show_in_the_status_bar(make_window, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    window = make_window()
    mocap_actions.install(window)
    scene = sparse_scene()
    scene.nodes[1]["scale"] = [1.0 + 5e-5, 1.0, 1.0]  # an exporter's float noise
    assert window.gltf_actions.import_path(write(scene, tmp_path / "noisy"), wait=True)
    message = window.statusBar().currentMessage()
    assert "imported noisy.glb" in message and "note: 1 node scale within 0.0001" in message
    assert window.errors == []
