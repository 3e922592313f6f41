"""Issue 9's outcome, measured from the baked BVH (benchmarks/quality_capture.py): on the
CMU capture and on the same capture as another writer saves it (Mixamo-style names,
XYZ order, Z up, 30 fps), at the default rates and the default import."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from benchmarks.quality_capture import (
    EXACT_DEGREES,
    KEYS_PER_SECOND_BUDGET,
    SHOWS_DEGREES,
    SLIDE_BUDGET,
    SPEED_RATIO_BUDGET,
    Quality,
    corpus_files,
    heading_change,
    measure,
    measure_corpus,
    other_writer,
    run,
)
from engine.capture.euler import matrices_from_euler_many
from engine.capture.keying import per_joint
from engine.formats.bvh import bvh_skeleton, dense_channels, read_bvh
from engine.model.skeleton import axis_rotation
from tests.engine.bvh_samples import bvh_text, random_values, small_figure


def _assert_budgets(q: Quality) -> None:
    assert q.keys_per_second <= KEYS_PER_SECOND_BUDGET  # (a)
    assert q.shown_p95 >= SHOWS_DEGREES  # (b)
    assert q.speed_ratio <= SPEED_RATIO_BUDGET  # (c)
    assert q.slide <= SLIDE_BUDGET  # (d)
    assert q.rates_zero_error <= EXACT_DEGREES  # (e)
    assert q.calibration_frames == 1
    # Planting does the work in (d): without it the emphasis slides the feet.
    assert q.contact_frames > 0 and q.slide_unplanted > 3 * SLIDE_BUDGET


def test_cmu_capture_meets_every_figure(cmu_bvh: Path) -> None:
    _assert_budgets(measure(read_bvh(cmu_bvh)))


def test_the_same_capture_from_another_writer_meets_every_figure(cmu_bvh: Path) -> None:
    source = read_bvh(cmu_bvh)
    variant = measure(other_writer(source))
    _assert_budgets(variant)
    # The same contacts are found at a quarter of the frames, Z up (a rest pose along Y
    # whose root channels turn it upright): the up axis comes from the motion.
    assert abs(variant.contact_frames - measure(source).contact_frames / 4) < 0.1 * variant.contact_frames


def test_the_other_writer_variant_is_the_same_motion(cmu_bvh: Path) -> None:
    # Guards the guard: the variant must hold the same local rotations (every 4th
    # frame), only in other numbers, or the test above would prove nothing.
    source = read_bvh(cmu_bvh)
    variant = other_writer(source)
    assert {str(n.name) for n in variant.joints} == {f"mixamorig:{n.name}" for n in source.joints}
    assert variant.frame_time == pytest.approx(4 * source.frame_time)
    a_sk, b_sk = bvh_skeleton(source), bvh_skeleton(variant)
    assert {o.rotation_order for o in b_sk.objects} == {"XYZ"}
    a = per_joint(a_sk, dense_channels(source)[0], source.values.shape[0])[::4]
    b = per_joint(b_sk, dense_channels(variant)[0], variant.values.shape[0])
    orders_a = [o.rotation_order for o in a_sk.objects]
    # Non-root joints: same local rotation in another order; the root is turned by 90 degrees.
    ra, rb = matrices_from_euler_many(a, orders_a), matrices_from_euler_many(b, ["XYZ"] * len(b_sk))
    np.testing.assert_allclose(rb[:, 1:], ra[:, 1:], atol=1e-5)
    np.testing.assert_allclose(rb[:, 0], axis_rotation("x", 90.0) @ ra[:, 0], atol=1e-5)


def test_run_measures_every_corpus_file_then_the_cmu_bake(cmu_bvh: Path) -> None:
    rows = run()
    files = corpus_files([cmu_bvh.parent])
    assert {r.name.split(":")[0] for r in rows[:-10]} == {p.name for p in files}
    assert all(r.passed for r in rows[-10:])  # the CMU bake read back, and its other-writer variant
    cmu = [r for r in rows if r.name.startswith("cmu-01_01.bvh: ")]
    assert {r.name.split(": ", 1)[1].split(",")[0] for r in cmu} >= {
        "keys per second per channel (most of any channel)", "p95 rotation change",
        "p99.9 joint angular speed", "slide added to the feet in contacts",
        "heading deviation from the capture's (largest)", "rates 0"}


def test_corpus_files_are_the_motion_files_of_each_folder(tmp_path: Path) -> None:
    for name in ("b.bvh", "a.GLB", "c.gltf", "notes.txt", "d.json"):
        (tmp_path / name).write_text("x")
    (tmp_path / "sub.bvh").mkdir()
    assert [p.name for p in corpus_files([tmp_path])] == ["a.GLB", "b.bvh", "c.gltf"]


def test_a_file_that_does_not_load_gets_one_failed_row_naming_it(tmp_path: Path) -> None:
    (tmp_path / "broken.bvh").write_text("HIERARCHY\nROOT\n")
    rows = measure_corpus([tmp_path])
    assert len(rows) == 1 and rows[0].passed is False
    assert str(tmp_path / "broken.bvh") in rows[0].note


def test_a_short_keyframed_clip_is_measured_but_not_judged(tmp_path: Path) -> None:
    roots = small_figure()
    values = random_values(roots, 20, seed=3, spread=40.0)
    (tmp_path / "short.bvh").write_text(bvh_text(roots, values))
    rows = measure_corpus([tmp_path])
    assert rows and all(r.passed is None and "clip < 2 s" in r.budget for r in rows)
    zero = next(r for r in rows if "rates 0" in r.name)
    assert zero.value <= EXACT_DEGREES


@pytest.mark.parametrize("angle", [-170.0, -30.0, 0.0, 12.5, 90.0, 179.0])
def test_heading_change_is_the_turn_about_up(angle: float) -> None:
    up = np.array([0.0, 1.0, 0.0])
    source = np.stack([axis_rotation("x", 20.0), axis_rotation("z", -35.0) @ axis_rotation("y", 50.0)])
    moved = axis_rotation("y", angle) @ source  # a turn about world up, after the source pose
    np.testing.assert_allclose(heading_change(source, moved, up), [angle, angle], atol=1e-9)
    # A tilt about a horizontal axis turns nothing about up.
    tilted = axis_rotation("x", 25.0) @ source
    np.testing.assert_allclose(heading_change(source, tilted, up), [0.0, 0.0], atol=1e-9)
