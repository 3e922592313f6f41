"""One format table: the reader load_motion picks and the flags that apply, by extension."""

from __future__ import annotations

from engine.formats.io import KEYED, READABLE, motion_format, takes_animation, takes_keys


def test_each_extension_has_one_format() -> None:
    assert [motion_format(f"a{s}") for s in (".json", ".BVH", ".gltf", ".glb", ".txt")] == [
        "json", "bvh", "gltf", "gltf", None]
    assert READABLE == (".json", ".bvh", ".gltf", ".glb")
    assert KEYED == (".bvh", ".gltf", ".glb")


def test_keys_apply_to_dense_input_and_animations_to_gltf() -> None:
    assert takes_keys("walk.bvh") and takes_keys("fox.glb") and not takes_keys("m.json")
    assert takes_animation("fox.GLB") and not takes_animation("walk.bvh")
