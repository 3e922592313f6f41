"""benchmarks.bench_render's synthetic character (what its viewport row draws; nothing timed here)."""

from __future__ import annotations

from benchmarks.bench_render import CHARACTER_TRIANGLES, _motion, synthetic_character


def test_the_synthetic_character_has_about_ten_thousand_triangles_on_every_bone() -> None:
    motion = _motion()
    character = synthetic_character(motion)
    assert abs(character.triangle_count - CHARACTER_TRIANGLES) < 0.05 * CHARACTER_TRIANGLES
    assert character.joint_count == len(motion.skeleton)
    (part,) = character.parts
    assert part.texture is not None and part.texture.shape == (512, 512, 4)
    assert character.shadow is not None and character.shadow.triangles.shape[0] < character.triangle_count / 4
