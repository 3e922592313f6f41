"""Capture quality: does the emphasis show on real motion capture, without harm?

Measured from the baked BVH, as a user gets it (``emphasis bake FILE -o OUT.bvh``):
the capture is read with the default import (key poses, planted feet), emphasised
at the default rates (t_rate 0.5, a_rate 0.5, shape rate 0), baked to BVH text,
and that text read back. Each figure compares the baked file with the source file:

(a) keys per second per channel: the most keys of any rotation channel, divided by
    the keyed span in seconds (first key to last);
(b) the 95th percentile, over joints x frames, of the geodesic angle between the
    source's and the bake's local joint rotation (the emphasis shows);
(c) the 99.9th percentile of per-frame joint angular speed (geodesic angle between
    consecutive frames' local rotations, over joints x frames), baked / source
    (no new pops or flips);
(d) the slide the emphasis adds to the feet during the capture's contacts, body
    heights per second (``engine.capture.contacts.foot_slide``: the mean, over the
    contact frames of every foot, of the horizontal speed of the toe's displacement
    bake - source; contacts as the import detects them on the source);
(e) with every rate 0, the largest geodesic angle between the source's and the
    bake's local rotations (compared as rotations: the numbers may be another
    triple of the same rotation).

Besides the CMU file, the same capture as another writer would save it: Mixamo-style
names (``mixamorig:`` prefix), every joint in XYZ order, Z up, 30 fps (every fourth
frame), so none of the figures depends on the one file's conventions.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from benchmarks.common import Row
from engine.capture.contacts import figure, foot_slide, limb_chain
from engine.capture.euler import (
    euler_from_matrices,
    matrices_from_euler,
    rotation_angles_between,
    rotation_steps,
)
from engine.capture.keying import per_joint
from engine.errors import EmphasisError
from engine.formats.bvh import (
    BvhLayout,
    BvhNode,
    baked_bvh_text,
    bvh_skeleton,
    bvh_text,
    dense_channels,
    motion_from_bvh,
    parse_bvh,
    read_bvh,
)
from engine.formats.io import load_motion
from engine.method.emphasis import emphasize, sample
from engine.model.motion import ChannelKey, Motion
from engine.model.settings import EmphasisSettings
from engine.model.skeleton import AXES, Skeleton, axis_rotation, forward_kinematics

TITLE = "Capture quality over the corpus (issues 9 and 19)"
COMMAND = "make quality  (.venv/bin/python -m benchmarks.run quality_capture [--corpus DIR])"
CMU = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "cmu-01_01.bvh"
FloatArray = npt.NDArray[np.float64]

KEYS_PER_SECOND_BUDGET = 3.0
SHOWS_DEGREES = 4.0
SPEED_RATIO_BUDGET = 1.3
SLIDE_BUDGET = 0.01
EXACT_DEGREES = 1e-6


@dataclass(frozen=True)
class Quality:
    """The five figures of one capture (see the module notes)."""

    keys_per_second: float
    shown_p95: float
    speed_ratio: float
    slide: float
    slide_unplanted: float
    rates_zero_error: float
    calibration_frames: int
    contact_frames: int


def _angles_and_orders(layout: BvhLayout) -> tuple[FloatArray, FloatArray | None, list[str]]:
    skeleton = bvh_skeleton(layout)
    rotations, translations = dense_channels(layout)
    f = layout.values.shape[0]
    angles = per_joint(skeleton, rotations, f)
    trans = None
    if translations:
        trans = per_joint(skeleton, translations, f)
    return angles, trans, [o.rotation_order for o in skeleton.objects]


def _toes(layout: BvhLayout, names: list[str], angles: FloatArray, translation: FloatArray | None
          ) -> FloatArray:
    """The far ends of ``names`` with angles in the file's own rotation orders."""
    sk = bvh_skeleton(layout)
    pose = forward_kinematics(sk, angles, translation)
    return pose.far_end[:, [sk.index(name) for name in names]]


def measure(layout: BvhLayout) -> Quality:
    """The figures (a)-(e) for one parsed capture (see the module notes)."""
    motion = motion_from_bvh(layout)
    cap = motion.capture
    assert cap is not None
    fps = motion.fps
    spans = [(len(c), float(c.times[-1] - c.times[0])) for c in motion.rotations.values()]
    keys_per_second = max((n / (span / fps) if span > 0 else 0.0) for n, span in spans)
    source, source_trans, orders = _angles_and_orders(layout)

    def bake(m: Motion) -> tuple[FloatArray, FloatArray | None]:
        baked = parse_bvh(baked_bvh_text(emphasize(m), cap.frames))
        angles, trans, _ = _angles_and_orders(baked)
        return angles, trans

    emphasised, emphasised_trans = bake(motion)
    shown = rotation_angles_between(source, emphasised, orders)
    speed_source = rotation_steps(source, orders)
    speed_emphasised = rotation_steps(emphasised, orders)
    ratio = float(np.percentile(speed_emphasised, 99.9) / max(np.percentile(speed_source, 99.9), 1e-12))
    fig = figure(bvh_skeleton(layout), forward_kinematics(bvh_skeleton(layout), source, source_trans),
                 fps, cap.calibration_frames)
    feet = list(cap.contacts)
    contact = np.zeros((cap.frames.size, len(cap.contacts)), dtype=bool)
    for e, spans_of in enumerate(cap.contacts.values()):
        for a, b in spans_of:
            contact[int(a): int(b) + 1, e] = True

    def slide_of(angles: FloatArray, trans: FloatArray | None) -> float:
        if not cap.contacts:
            return 0.0
        return float(foot_slide(_toes(layout, feet, source, source_trans), _toes(layout, feet, angles, trans),
                                contact, fps, fig))

    slide = slide_of(emphasised, emphasised_trans)
    unplanted = slide_of(*bake(motion.with_planting(motion.planting.with_enabled(False))))
    still = motion.with_settings(EmphasisSettings(t_rate=0.0, a_rate=0.0, shape_rate=0.0))
    zero, _ = bake(still)
    error = float(rotation_angles_between(source, zero, orders).max())
    for name in motion.capture.contacts if motion.capture else ():
        limb_chain(motion.skeleton, name)  # every contact has a chain to plant it with
    return Quality(keys_per_second, float(np.percentile(shown, 95)), ratio, slide, unplanted, error,
                   cap.calibration_frames, int(contact.sum()))


def other_writer(layout: BvhLayout, order: str = "XYZ", step: int = 4, prefix: str = "mixamorig:",
                 z_up: bool = True) -> BvhLayout:
    """``layout``'s capture as another writer would save it: every joint in rotation
    ``order``, every ``step``-th frame, names prefixed, and Z up instead of Y up."""
    angles, _trans, orders = _angles_and_orders(layout)
    world = axis_rotation("x", 90.0) if z_up else np.eye(3)
    columns = layout.columns()
    values = layout.values[::step]
    angles = angles[::step]
    skeleton = bvh_skeleton(layout)
    nodes: list[BvhNode] = []
    out_columns: list[FloatArray] = []
    for node in layout.nodes:
        name = None if node.name is None else prefix + node.name
        offset = node.offset
        if node.kind == "ROOT" and z_up:
            offset = tuple(float(v) for v in world @ np.asarray(node.offset))  # type: ignore[assignment]
        if node.kind == "End":
            nodes.append(BvhNode(node.kind, name, node.parent, offset))
            continue
        i = skeleton.index(str(node.name))
        positions = [c for c in node.channels if c.lower().endswith("position")]
        channels = (*(f"{a}position" for a in "XYZ" if positions), *(f"{a}rotation" for a in order))
        nodes.append(BvhNode(node.kind, name, node.parent, offset, channels))
        if positions:
            p = np.zeros((values.shape[0], 3))
            position_column = {ax: c for c, (owner, kind, ax) in enumerate(columns)
                               if owner == node.name and kind == "position"}
            for a, axis in enumerate(AXES):
                p[:, a] = values[:, position_column[axis]] if axis in position_column else node.offset[a]
            if node.kind == "ROOT" and z_up:
                p = p @ world.T
            out_columns.append(p)
        r = matrices_from_euler(angles[:, i], orders[i])
        if node.kind == "ROOT":
            r = world @ r
        triple = euler_from_matrices(r, order)
        out_columns.append(np.stack([triple[:, AXES.index(a.lower())] for a in order], axis=1))
    fps = 1.0 / layout.frame_time
    frame_time = f"{step / fps:.8g}"
    new_values = np.concatenate(out_columns, axis=1)
    text = bvh_text(BvhLayout(tuple(nodes), step / fps, frame_time, new_values), new_values, frame_time)
    return parse_bvh(text, "<other writer>")


def _rows(label: str, q: Quality) -> list[Row]:
    return [
        Row(f"{label}: (a) keys per second per channel (most of any channel)", q.keys_per_second, "/s",
            f"<= {KEYS_PER_SECOND_BUDGET:g}", q.keys_per_second <= KEYS_PER_SECOND_BUDGET),
        Row(f"{label}: (b) p95 rotation change, joints x frames", q.shown_p95, "deg",
            f">= {SHOWS_DEGREES:g}", q.shown_p95 >= SHOWS_DEGREES),
        Row(f"{label}: (c) p99.9 joint angular speed, emphasised / capture", q.speed_ratio, "x",
            f"<= {SPEED_RATIO_BUDGET:g}", q.speed_ratio <= SPEED_RATIO_BUDGET),
        Row(f"{label}: (d) slide added to the feet in contacts", q.slide, "body heights/s",
            f"<= {SLIDE_BUDGET:g}", q.slide <= SLIDE_BUDGET,
            note=f"{q.contact_frames} foot-contact frames; {q.slide_unplanted:.3g} with planting off"),
        Row(f"{label}: (e) rates 0, largest rotation difference", q.rates_zero_error, "deg",
            f"<= {EXACT_DEGREES:g}", q.rates_zero_error <= EXACT_DEGREES,
            note=f"{q.calibration_frames} calibration frame(s) detected and kept out of the keys"),
    ]


CORPUS = CMU.parent
#: The motion files the corpus run reads (a folder's files with these endings, sorted).
MOTION_SUFFIXES = (".bvh", ".glb", ".gltf")
#: Budgets apply to clips of at least this many seconds (a shorter clip has too few
#: frames for a percentile or a speed to mean much).
BUDGET_SECONDS = 2.0
#: The figure never faces further than this from the capture's heading (issue 19, item 2).
HEADING_BOUND_DEGREES = 30.0
#: A clip with at least this many footfalls (contact starts after its first frame) is
#: locomotion, and gets the key-poses-per-step figure.
LOCOMOTION_FOOTFALLS = 4
KEY_POSES_PER_STEP_BUDGET = 1.0


@dataclass(frozen=True)
class CorpusQuality:
    """The corpus figures of one motion file, measured on the sampled motion (the engine's
    output at the file's own frames, which every writer bakes from)."""

    seconds: float
    keys_per_second: float
    key_poses: int
    footfalls: int
    shown_p95: float
    speed_ratio: float
    slide: float
    slide_unplanted: float
    heading_deviation: float
    rates_zero_error: float
    contact_frames: int

    @property
    def key_poses_per_step(self) -> float | None:
        """Key poses per footfall on locomotion, None on other motion."""
        if self.footfalls < LOCOMOTION_FOOTFALLS:
            return None
        return self.key_poses / self.footfalls


def corpus_files(folders: Sequence[Path]) -> list[Path]:
    """Every motion file directly in ``folders`` (BVH and glTF), sorted by folder then name."""
    out: list[Path] = []
    for folder in folders:
        out += sorted(p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in MOTION_SUFFIXES)
    return out


def heading_change(source: FloatArray, moved: FloatArray, up: FloatArray) -> FloatArray:
    """Degrees by which ``moved`` ``(F, 3, 3)`` world rotations turn about ``up`` away from
    ``source``'s: the twist about ``up`` of ``moved @ source.T`` (swing-twist), in (-180, 180]."""
    m = moved @ np.swapaxes(source, -1, -2)
    axial = np.stack([m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0],
                      m[..., 1, 0] - m[..., 0, 1]], axis=-1)
    trace = m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2]
    # The quaternion's (w, v) give twist = 2 atan2(v . up, w) = 2 atan2(axial . up, 1 + trace).
    twist = 2.0 * np.degrees(np.arctan2(axial @ up, 1.0 + trace))
    out: FloatArray = (twist + 180.0) % 360.0 - 180.0
    return out


def _dense(skeleton: Skeleton, channels: Mapping[ChannelKey, FloatArray], frames: int) -> FloatArray | None:
    return per_joint(skeleton, dict(channels), frames) if channels else None


def measure_motion(motion: Motion) -> CorpusQuality:
    """The corpus figures of a loaded motion at its default settings (see the module notes)."""
    skeleton = motion.skeleton
    cap = motion.capture
    fps = motion.fps
    spans = [(len(c), float(c.times[-1] - c.times[0])) for c in motion.rotations.values()]
    keys_per_second = max((n / (span / fps) if span > 0 else 0.0) for n, span in spans)
    key_times = {float(t) for c in motion.rotations.values() for t in c.times}
    orders = [o.rotation_order for o in skeleton.objects]
    if cap is not None:
        frames = cap.frames
        source = _dense(skeleton, cap.rotations, frames.size)
        assert source is not None
        source_trans = _dense(skeleton, cap.translations, frames.size)
    else:
        frames = np.arange(math.floor(min(c.times[0] for c in motion.rotations.values())),
                           math.ceil(max(c.times[-1] for c in motion.rotations.values())) + 1.0)
        unemphasised = sample(emphasize(motion), frames)
        source, source_trans = unemphasised.original, unemphasised.translation

    def run(m: Motion) -> tuple[FloatArray, FloatArray]:
        sampled = sample(emphasize(m), frames)
        return sampled.emphasised, sampled.translation

    emphasised, emphasised_trans = run(motion)
    shown = rotation_angles_between(source, emphasised, orders)
    speed_source = rotation_steps(source, orders)
    speed_emphasised = rotation_steps(emphasised, orders)
    ratio = float(np.percentile(speed_emphasised, 99.9) / max(np.percentile(speed_source, 99.9), 1e-12))
    source_pose = forward_kinematics(skeleton, source, source_trans)
    fig = figure(skeleton, source_pose, fps, cap.calibration_frames if cap is not None else 0)
    emphasised_pose = forward_kinematics(skeleton, emphasised, emphasised_trans)
    root = 0
    heading = heading_change(source_pose.rotation[:, root], emphasised_pose.rotation[:, root], fig.up)
    contacts = dict(cap.contacts) if cap is not None else {}
    feet = list(contacts)
    contact = np.zeros((frames.size, len(feet)), dtype=bool)
    footfalls = 0
    for e, spans_of in enumerate(contacts.values()):
        for a, b in spans_of:
            first = int(np.searchsorted(frames, a))
            last = int(np.searchsorted(frames, b, side="right"))
            contact[first:last, e] = True
            footfalls += int(first > 0)

    def toes(pose_angles: FloatArray, trans: FloatArray | None) -> FloatArray:
        pose = forward_kinematics(skeleton, pose_angles, trans)
        return pose.far_end[:, [skeleton.index(name) for name in feet]]

    def slide_of(pose_angles: FloatArray, trans: FloatArray | None) -> float:
        if not feet:
            return 0.0
        return float(foot_slide(toes(source, source_trans), toes(pose_angles, trans), contact, fps, fig))

    slide = slide_of(emphasised, emphasised_trans)
    unplanted = slide_of(*run(motion.with_planting(motion.planting.with_enabled(False))))
    zero, _ = run(motion.with_settings(EmphasisSettings(t_rate=0.0, a_rate=0.0, shape_rate=0.0)))
    error = float(rotation_angles_between(source, zero, orders).max())
    seconds = float(frames[-1] - frames[0]) / fps if frames.size > 1 else 0.0
    return CorpusQuality(seconds, keys_per_second, len(key_times), footfalls,
                         float(np.percentile(shown, 95)), ratio, slide, unplanted,
                         float(np.abs(heading).max()), error, int(contact.sum()))


def _corpus_rows(label: str, q: CorpusQuality) -> list[Row]:
    judged = q.seconds >= BUDGET_SECONDS

    def row(name: str, value: float, unit: str, budget: str, met: bool, note: str = "") -> Row:
        return Row(f"{label}: {name}", value, unit, budget if judged else f"({budget}: clip < 2 s)",
                   met if judged else None, note)

    rows = [
        row("keys per second per channel (most of any channel)", q.keys_per_second, "/s",
            f"<= {KEYS_PER_SECOND_BUDGET:g}", q.keys_per_second <= KEYS_PER_SECOND_BUDGET,
            f"{q.key_poses} key times over {q.seconds:.1f} s"),
    ]
    per_step = q.key_poses_per_step
    if per_step is not None:
        rows.append(row("key poses per step (locomotion)", per_step, "",
                        f">= {KEY_POSES_PER_STEP_BUDGET:g}", per_step >= KEY_POSES_PER_STEP_BUDGET,
                        f"{q.key_poses} key poses, {q.footfalls} footfalls"))
    rows += [
        row("p95 rotation change, joints x frames", q.shown_p95, "deg", f">= {SHOWS_DEGREES:g}",
            q.shown_p95 >= SHOWS_DEGREES),
        row("p99.9 joint angular speed, emphasised / capture", q.speed_ratio, "x",
            f"<= {SPEED_RATIO_BUDGET:g}", q.speed_ratio <= SPEED_RATIO_BUDGET),
        row("slide added to the feet in contacts", q.slide, "body heights/s", f"<= {SLIDE_BUDGET:g}",
            q.slide <= SLIDE_BUDGET,
            f"{q.contact_frames} foot-contact frames; {q.slide_unplanted:.3g} with planting off"),
        row("heading deviation from the capture's (largest)", q.heading_deviation, "deg",
            f"<= {HEADING_BOUND_DEGREES:g}", q.heading_deviation <= HEADING_BOUND_DEGREES),
        row("rates 0, largest rotation difference", q.rates_zero_error, "deg", f"<= {EXACT_DEGREES:g}",
            q.rates_zero_error <= EXACT_DEGREES),
    ]
    return rows


def measure_corpus(folders: Sequence[Path]) -> list[Row]:
    """One block of rows per motion file in ``folders``; a file that does not load, or whose
    measurement fails, gets one failed row saying why (the corpus run never stops on it)."""
    rows: list[Row] = []
    for path in corpus_files(folders):
        label = path.name if path.parent == CORPUS else str(path)
        try:
            q = measure_motion(load_motion(path))
        except EmphasisError as exc:
            rows.append(Row(f"{label}: imports", 0.0, "", "imports", False, note=str(exc).splitlines()[0]))
            continue
        rows += _corpus_rows(label, q)
    return rows


def run(corpus: Sequence[Path] = ()) -> list[Row]:
    """``make quality``: the figures on every motion file in ../shared/data and in ``corpus``
    (folders), then the CMU capture's BVH bake (read back as a user gets it) and its
    other-writer variant."""
    if not CMU.exists():
        raise RuntimeError(f"{CMU} is absent (see ../shared/data/README.md)")
    layout = read_bvh(CMU)
    return [*measure_corpus([CORPUS, *corpus]),
            *_rows("cmu-01_01.bvh baked to BVH", measure(layout)),
            *_rows("cmu-01_01 as Mixamo-style XYZ, Z up, 30 fps", measure(other_writer(layout)))]
