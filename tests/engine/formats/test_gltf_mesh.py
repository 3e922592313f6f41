"""engine.formats.gltf_mesh: the skinned meshes of a glTF file, and what it does with bad ones."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from engine.errors import MotionFileError
from engine.formats.gltf_import import load_gltf, read_gltf
from engine.formats.gltf_mesh import (
    MAX_INFLUENCES,
    node_names,
    read_skinned_meshes,
    vertex_normals,
)
from tests.conftest import PROJECT_ROOT
from tests.engine.formats.skinned_gltf import JOINT_NAMES, png_bytes, tube, write_skinned_gltf

DATA = PROJECT_ROOT.parent / "shared" / "data"


def _real(name: str) -> Path:
    path = DATA / name
    if not path.is_file():
        pytest.skip(f"{path} not found (see ../shared/data/README.md)")
    return path


def _edit(path: Path, change) -> Path:  # type: ignore[no-untyped-def]
    doc = json.loads(path.read_text(encoding="utf-8"))
    change(doc)
    path.write_text(json.dumps(doc), encoding="utf-8")
    return path


def test_the_tube_is_read_with_its_skin_and_material(tmp_path: Path) -> None:
    found = read_skinned_meshes(write_skinned_gltf(tmp_path / "tube.glb"))
    assert found.notes == ()
    (mesh,) = found.meshes
    positions, triangles, joints, weights = tube()
    (prim,) = mesh.primitives
    np.testing.assert_allclose(prim.positions, positions, atol=1e-6)
    np.testing.assert_array_equal(prim.triangles, triangles)
    np.testing.assert_array_equal(prim.joints, joints.astype(int))
    np.testing.assert_allclose(prim.weights.sum(axis=1), 1.0)
    assert mesh.joint_names == JOINT_NAMES and mesh.joint_nodes == (0, 1, 2)
    np.testing.assert_allclose(mesh.inverse_bind[1][:3, 3], [0.0, -1.0, 0.0], atol=1e-6)
    np.testing.assert_allclose(mesh.joint_scales, 1.0)
    assert prim.material.base_color == pytest.approx((0.9, 0.1, 0.1, 1.0), abs=1e-6)
    assert prim.material.texture is None and prim.uvs is not None
    assert mesh.triangle_count == triangles.shape[0]


def test_joint_names_are_the_objects_the_motion_reader_makes(tmp_path: Path) -> None:
    # Blank, duplicated and missing names: the reader's rule (strip, node<i>, .2) in both readers.
    def rename(doc: dict) -> None:  # type: ignore[type-arg]
        doc["nodes"][1]["name"] = "  hip "
        del doc["nodes"][2]["name"]

    path = _edit(write_skinned_gltf(tmp_path / "tube.gltf"), rename)
    (mesh,) = read_skinned_meshes(path).meshes
    assert mesh.joint_names == ("hip", "hip.2", "node2")
    assert set(mesh.joint_names) <= set(load_gltf(path).skeleton.names)
    assert node_names(read_gltf(path).document) == ["hip", "hip.2", "node2", "tube"]


def test_a_rest_scale_is_the_joints_world_scale(tmp_path: Path) -> None:
    (mesh,) = read_skinned_meshes(write_skinned_gltf(tmp_path / "tube.glb", hip_scale=2.0)).meshes
    np.testing.assert_allclose(mesh.joint_scales, 2.0)


def test_missing_normals_are_computed_from_the_triangles(tmp_path: Path) -> None:
    found = read_skinned_meshes(write_skinned_gltf(tmp_path / "tube.glb", normals=False))
    assert any("no NORMAL" in n for n in found.notes)
    prim = found.meshes[0].primitives[0]
    radial = prim.positions * [1.0, 0.0, 1.0]
    radial /= np.linalg.norm(radial, axis=1, keepdims=True)
    middle = (prim.positions[:, 1] > 0.05) & (prim.positions[:, 1] < 1.95)  # not the open ends
    assert np.min(np.einsum("vi,vi->v", prim.normals[middle], radial[middle])) > 0.98


def test_vertex_normals_of_one_triangle() -> None:
    normals = vertex_normals(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]]), np.array([[0, 1, 2]]))
    np.testing.assert_allclose(normals, [[0, 0, 1], [0, 0, 1], [0, 0, 1], [0, 1, 0]])


def test_more_than_four_influences_keep_the_four_largest(tmp_path: Path) -> None:
    found = read_skinned_meshes(write_skinned_gltf(tmp_path / "tube.glb", influences=8))
    assert any(f"more than {MAX_INFLUENCES} influences" in n for n in found.notes)
    prim = found.meshes[0].primitives[0]
    assert prim.joints.shape == (prim.positions.shape[0], 4)
    np.testing.assert_allclose(prim.weights.sum(axis=1), 1.0)
    # The two real weights stay the largest: a vertex at the knee is still half hip, half knee.
    v = int(np.flatnonzero(np.isclose(prim.positions[:, 1], 1.0))[0])
    big = prim.weights[v].argsort()[-2:]
    assert sorted(prim.joints[v, big].tolist()) == [0, 1]
    np.testing.assert_allclose(prim.weights[v, big], 0.5 / 1.02, rtol=1e-6)  # 0.5, 0.5 and two of 0.01 kept


def test_weights_that_do_not_sum_to_one_are_renormalised_with_a_note(tmp_path: Path) -> None:
    found = read_skinned_meshes(write_skinned_gltf(tmp_path / "tube.glb", weight_scale=0.8))
    assert any("do not sum to 1" in n and "renormalised" in n for n in found.notes)
    np.testing.assert_allclose(found.meshes[0].primitives[0].weights.sum(axis=1), 1.0)


def test_vertices_with_no_weight_follow_the_first_joint(tmp_path: Path) -> None:
    found = read_skinned_meshes(write_skinned_gltf(tmp_path / "tube.glb", weight_scale=0.0))
    assert any("no weight" in n for n in found.notes)
    prim = found.meshes[0].primitives[0]
    assert np.all(prim.joints[:, 0] == 0) and np.all(prim.weights[:, 0] == 1.0)


def test_a_joint_the_skin_does_not_list_is_one_clear_error(tmp_path: Path) -> None:
    path = write_skinned_gltf(tmp_path / "tube.glb", bad_joint=True)
    with pytest.raises(MotionFileError) as info:
        read_skinned_meshes(path)
    text = str(info.value)
    assert text.startswith(str(path)) and "meshes[0].primitives[0].attributes.JOINTS_0" in text
    assert "vertex 5 names joint 7, which the skin does not list (it has 3 joints" in text
    assert "\n" not in text


def test_a_texture_in_a_buffer_view_is_handed_over_undecoded(tmp_path: Path) -> None:
    png = png_bytes()
    found = read_skinned_meshes(write_skinned_gltf(tmp_path / "tube.glb", texture=png))
    texture = found.meshes[0].primitives[0].material.texture
    assert texture is not None and texture.data == png and texture.mime_type == "image/png"
    assert "PNG" not in repr(texture)  # the bytes are not in messages


def test_an_image_file_inside_the_folder_is_read(tmp_path: Path) -> None:
    (tmp_path / "maps").mkdir()
    (tmp_path / "maps" / "skin tone.png").write_bytes(png_bytes())
    found = read_skinned_meshes(write_skinned_gltf(tmp_path / "tube.gltf", image_uri="maps/skin%20tone.png"))
    texture = found.meshes[0].primitives[0].material.texture
    assert found.notes == () and texture is not None and texture.data == png_bytes()


@pytest.mark.parametrize("uri", ["../outside.png", "maps/%2E%2E/%2E%2E/outside.png", "/dev/zero",
                                 "file:///etc/passwd", "maps/link.png", "http://example.com/a.png"])
def test_an_image_outside_the_folder_is_never_read(tmp_path: Path, uri: str) -> None:
    inside = tmp_path / "model"
    (inside / "maps").mkdir(parents=True)
    (tmp_path / "outside.png").write_bytes(png_bytes())
    os.symlink(tmp_path / "outside.png", inside / "maps" / "link.png")
    found = read_skinned_meshes(write_skinned_gltf(inside / "tube.gltf", image_uri=uri))
    assert found.meshes[0].primitives[0].material.texture is None
    (note,) = found.notes
    assert note.startswith("images[0].uri: ") and "the base colour is drawn instead" in note


def test_a_buffer_outside_the_folder_is_one_clear_error(tmp_path: Path) -> None:
    inside = tmp_path / "model"
    inside.mkdir()
    write_skinned_gltf(inside / "tube.gltf", buffer_uri="tube.bin")
    os.replace(inside / "tube.bin", tmp_path / "tube.bin")
    path = _edit(inside / "tube.gltf", lambda doc: doc["buffers"][0].update(uri="../tube.bin"))
    with pytest.raises(MotionFileError, match=r"buffers\[0\]\.uri: '\.\./tube\.bin' leads outside the glTF "
                                              r"file's folder; not read"):
        read_skinned_meshes(path)


def test_a_missing_buffer_is_one_clear_error(tmp_path: Path) -> None:
    path = write_skinned_gltf(tmp_path / "tube.gltf", buffer_uri="tube.bin")
    (tmp_path / "tube.bin").unlink()
    with pytest.raises(MotionFileError, match=r"buffers\[0\]\.uri: file 'tube\.bin': cannot read the file"):
        read_skinned_meshes(path)


def test_points_and_lines_are_left_out_with_a_note(tmp_path: Path) -> None:
    path = _edit(write_skinned_gltf(tmp_path / "tube.gltf"),
                 lambda doc: doc["meshes"][0]["primitives"][0].update(mode=1))
    found = read_skinned_meshes(path)
    assert found.meshes == () and any("is not drawn" in n for n in found.notes)


def test_a_file_without_a_skin_has_no_meshes_to_skin(tmp_path: Path) -> None:
    def unskin(doc: dict) -> None:  # type: ignore[type-arg]
        del doc["nodes"][3]["skin"]

    found = read_skinned_meshes(_edit(write_skinned_gltf(tmp_path / "tube.gltf"), unskin))
    assert found.meshes == () and found.notes == ("nodes[3]: mesh without a skin ('tube') is not drawn",)


def test_cesium_man_reads_with_its_texture() -> None:
    path = _real("cesium-man.glb")
    found = read_skinned_meshes(path)
    (mesh,) = found.meshes
    assert found.notes == ()
    assert len(mesh.joint_names) == 19 and mesh.joint_names[0] == "Skeleton_torso_joint_1"
    assert set(mesh.joint_names) <= set(node_names(read_gltf(path).document))
    (prim,) = mesh.primitives
    assert prim.positions.shape == (3273, 3) and prim.triangles.shape == (4672, 3)
    np.testing.assert_allclose(prim.weights.sum(axis=1), 1.0)
    assert prim.material.texture is not None and prim.material.texture.data[:4] == b"\x89PNG"
    np.testing.assert_allclose(mesh.joint_scales, 1.0, atol=1e-6)


def test_fox_reads_its_skinned_mesh_and_notes_the_others() -> None:
    found = read_skinned_meshes(_real("fox.glb"))
    (mesh,) = found.meshes
    assert len(mesh.joint_names) == 23 and "b_Hip" in mesh.joint_names
    assert mesh.primitives[0].material.double_sided and mesh.primitives[0].material.texture is None
    np.testing.assert_allclose(mesh.joint_scales, 0.0254, rtol=1e-5)  # the armature's scale
    assert len(found.notes) == 4 and all("mesh without a skin" in n for n in found.notes)
