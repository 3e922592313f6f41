from __future__ import annotations

import numpy as np

from app.render.poses import MAX_FRAMING_SAMPLES, framing_frames, motion_points, pose_frame, poses_at
from engine.formats.motion_json import motion_from_document
from engine.method.emphasis import EmphasisResult, emphasize, sample
from engine.model.skeleton import forward_kinematics


def test_poses_at_matches_the_engine_for_every_frame(punch: EmphasisResult) -> None:
    frames = [0.0, 8.0, 12.5]
    left, right = poses_at(punch, frames)
    s = sample(punch, frames)
    sk = punch.motion.skeleton
    expected_right = forward_kinematics(sk, s.emphasised, s.translation, s.size)
    np.testing.assert_array_equal(right.far_end, expected_right.far_end)
    np.testing.assert_array_equal(left.joint, forward_kinematics(sk, s.original, s.translation).joint)
    assert np.all(left.size == 1.0)
    assert right.size[1, sk.index("forearm_l")] > 1.1  # stretched at frame 8
    one = pose_frame(right, 1)
    assert one.joint.shape == (1, len(sk), 3)
    np.testing.assert_array_equal(one.size[0], right.size[1])


def test_framing_samples_are_bounded_and_keep_the_ends(arch: EmphasisResult) -> None:
    frames = framing_frames(arch)
    np.testing.assert_array_equal(frames, arch.motion.whole_frames())
    assert len(frames) <= MAX_FRAMING_SAMPLES
    points = motion_points(arch)
    assert points.shape == (4 * len(frames) * len(arch.motion.skeleton), 3)


def _one_channel(times: list[float]) -> EmphasisResult:
    doc = {"format": "emphasis-motion", "version": 1,
           "objects": [{"name": "a", "segment": {"length": 1}, "keys": {"x": [[t, 10.0 * i] for i, t in
                                                                         enumerate(times)]}}]}
    return emphasize(motion_from_document(doc))


def test_framing_a_long_motion_picks_frames_without_listing_them() -> None:
    long = framing_frames(_one_channel([0.0, 1000.0]))
    assert long[0] == 0.0 and long[-1] == 1000.0 and len(long) == MAX_FRAMING_SAMPLES
    assert np.all(long == np.round(long)) and np.all(np.diff(long) > 0)
    # A key at frame 1e9 is a valid file that no bake may list; framing it still works.
    huge = framing_frames(_one_channel([0.5, 1e9]))
    assert huge[0] == 1.0 and huge[-1] == 1e9 and len(huge) == MAX_FRAMING_SAMPLES
    assert framing_frames(_one_channel([0.25, 0.75])).tolist() == [0.25]


def test_a_gltf_files_animated_scale_is_drawn_on_both_figures(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from app.render.methods import caf_poses_at
    from engine.formats.gltf_import import load_gltf
    from engine.method.caf import cartoon_filter_motion
    from tests.engine.formats.gltf_helpers import Scene, chain, write
    from tests.engine.formats.test_gltf_import_exporters import squash_tracks

    t = np.arange(31) / 30.0
    motion = load_gltf(write(Scene(chain(), {"walk": squash_tracks(t)}), tmp_path / "squash"))
    still = emphasize(motion.with_settings(motion.settings.updated(t_rate=0.0, a_rate=0.0, shape_rate=0.0)))
    frames = np.array([0.0, 9.0, 15.0, 30.0])
    base = motion.base_scale_at(frames)
    assert base is not None and np.abs(base - 1.0).max() > 0.1
    left, right = poses_at(still, frames)
    # The unemphasised figure is the file's figure, scales and all; at rates 0 both are the same.
    np.testing.assert_array_equal(left.size, base)
    np.testing.assert_array_equal(right.size, left.size)
    np.testing.assert_array_equal(right.joint, left.joint)
    # The Cartoon Animation Filter's figures too (it changes angles, no size).
    caf_left, caf_right = caf_poses_at(cartoon_filter_motion(still), frames)
    np.testing.assert_array_equal(caf_left.size, base)
    np.testing.assert_array_equal(caf_right.size, base)
    np.testing.assert_allclose(caf_left.joint, left.joint, atol=1e-12)
