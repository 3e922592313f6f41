"""The engine's share of an edit step on every motion file of a corpus (default
``../shared/data``: BVH and glTF from several writers): a key drag, every rate slider, a tween
of three objects' keys and a modal grab of nine channels' keys. Each step is what the studio's
document asks of the engine (``EditSession.emphasize``, the shapes, a one-frame sample), CPU
time (``time.process_time``), the median after three warm-up steps. The rest of a studio step
is the repaint (``bench_studio``'s rows measure the whole step on the CMU capture).

A second line per file (``rules:``) gives the curve tools' rules alone on the same nine
channels (:func:`rule_steps`): a tween slider step on every other key and each filter dialog's
preview step on all their keys, as the studio calls them (the selection planned once per
gesture: ``plan_tween(...).apply``, ``FilterPlan``), then the Euler filter once.

A third line (``viewport pose:``, :func:`pose_steps`) gives the viewport's one-frame pose of each
step's new result alone (``app.render.poses.poses_at``: the sample plan and shapes, the one-frame
sample of both halves with planting, forward kinematics), for a drag of one key on each of
:func:`_nine`'s channels and an a_rate step.

Run: ``.venv/bin/python -m benchmarks.corpus_steps [FOLDER]``.
"""

from __future__ import annotations

import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

from app.render.poses import poses_at
from benchmarks.common import distinct_values
from engine.edits.drag import DragSession
from engine.edits.filters import FilterPlan, euler_filter
from engine.edits.selection import KeyRef
from engine.edits.transform import grab_keys
from engine.edits.tween import plan_tween, tween_keys
from engine.formats.io import load_motion
from engine.incremental.change import edit_change
from engine.incremental.session import EditSession
from engine.model.curves import Channel
from engine.model.motion import Motion

CORPUS = Path(__file__).resolve().parent.parent.parent / "shared" / "data"
SUFFIXES = (".bvh", ".glb", ".gltf")
STEPS = 15
WARMUP = 3


def _median_ms(step: Callable[[int], None], steps: int = STEPS) -> float:
    times = []
    for i in range(steps):
        start = time.process_time()
        step(i)
        times.append(time.process_time() - start)
    return statistics.median(times[WARMUP:]) * 1e3


def engine_steps(motion: Motion, steps: int = STEPS) -> dict[str, float]:
    """Milliseconds of engine CPU per step of each gesture on ``motion`` (not modified), at
    shape rate 0.01 (so equation 7 runs too)."""
    motion = motion.with_settings(motion.settings.updated(shape_rate=0.01))
    keys = sorted(motion.channel_keys(), key=lambda k: -len(motion.rotations[k]))
    key = keys[0]  # the channel with the most keys
    lo, hi = motion.frame_range()
    session = EditSession()

    def edit(m: Motion) -> None:
        result = session.emphasize(m)
        _ = result.shapes
        session.sample([lo + 0.4 * (hi - lo)])

    edit(motion)
    channel = motion.rotations[key]
    mid = len(channel) // 2

    def drag(i: int) -> None:
        values = channel.values.copy()
        values[mid] += 0.5 * (i % 7 + 1)
        edit(motion.with_channel(key[0], key[1], Channel.make(channel.times, values, channel.modes,
                                                              channel.handles, channel.extrapolation)))

    def slider(field: str, base: float) -> Callable[[int], None]:
        def step(i: int) -> None:
            edit(motion.with_settings(motion.settings.updated(**{field: base + 0.01 * (i % 5 + 1)})))

        return step

    objects = list(dict.fromkeys(k[0] for k in keys))[:3]
    nine = [k for k in keys if k[0] in objects][:9]
    every_other: set[KeyRef] = {(k, j) for k in nine for j in range(1, len(motion.rotations[k]) - 1, 2)}
    every: set[KeyRef] = {(k, j) for k in nine for j in range(len(motion.rotations[k]))}
    return {
        "key drag": _median_ms(drag, steps),
        "t_rate slider": _median_ms(slider("t_rate", 0.4), steps),
        "a_rate slider": _median_ms(slider("a_rate", 0.4), steps),
        "shape-rate slider": _median_ms(slider("shape_rate", 0.02), steps),
        "tween, 3 objects": _median_ms(lambda i: edit(tween_keys(motion, every_other, "tween",
                                                                 -0.5 + 0.1 * (i % 7)).motion), steps),
        "modal grab, 9 channels": _median_ms(lambda i: edit(grab_keys(motion, every, 0.0,
                                                                      0.3 * (i % 7 + 1)).motion), steps),
    }


#: Parameter values a filter's preview steps through (as ``bench_curve_tools.FILTER_VALUES``).
FILTER_VALUES = {
    "gaussian": (1.0, 1.5, 2.0, 3.0, 4.0, 2.5),
    "butterworth": (3.0, 4.0, 6.0, 8.0, 10.0, 5.0),
    "decimate": (0.2, 0.5, 1.0, 2.0, 3.0, 1.5),
    "clean": (0.5, 1.0, 2.0, 3.0, 5.0, 4.0),
}


def _nine(motion: Motion) -> list[tuple[str, str]]:
    """Nine channels of three objects, those with the most keys first (as :func:`engine_steps`)."""
    keys = sorted(motion.channel_keys(), key=lambda k: -len(motion.rotations[k]))
    objects = list(dict.fromkeys(k[0] for k in keys))[:3]
    return [k for k in keys if k[0] in objects][:9]


def rule_steps(motion: Motion, steps: int = STEPS) -> dict[str, float]:
    """Milliseconds of CPU per step of each curve tool's rule on ``motion`` (not modified): a
    tween slider step on every other key of :func:`_nine`'s channels, each filter's preview
    step on all their keys (the plan made once, before the timed steps, as the studio's gesture
    does), and the Euler filter."""
    nine = _nine(motion)
    every_other: set[KeyRef] = {(k, j) for k in nine for j in range(1, len(motion.rotations[k]) - 1, 2)}
    every: set[KeyRef] = {(k, j) for k in nine for j in range(len(motion.rotations[k]))}
    out: dict[str, float] = {}
    if every_other:
        tween = plan_tween(motion, every_other)

        def tween_step(i: int) -> None:
            tween.apply("push", -0.5 + 0.1 * (i % 7))

        out["tween"] = _median_ms(tween_step, steps)
    plan = FilterPlan(motion, every)
    for kind, values in FILTER_VALUES.items():
        usable = distinct_values(tuple(v for v in values if kind != "butterworth" or v < motion.fps / 2.0),
                                 steps)  # a value not shown before on every step
        rule: Callable[[float], object] = getattr(plan, kind)

        def filter_step(i: int, rule: Callable[[float], object] = rule, usable: list[float] = usable) -> None:
            rule(usable[i])

        out[kind] = _median_ms(filter_step, steps)

    def euler_step(_i: int) -> None:
        euler_filter(motion, every)

    out["euler"] = _median_ms(euler_step, steps)
    return out


def pose_steps(motion: Motion, steps: int = STEPS) -> dict[str, float]:
    """Milliseconds of CPU per step of the viewport's one-frame pose (``poses_at`` of the step's
    new result at the frame 36% into the clip, the studio's playhead in ``bench_studio``) on
    ``motion`` (not modified), at shape rate 0.01: a drag of one key on each of :func:`_nine`'s
    channels (the keys nearest 55% of the clip, as ``bench_gestures``' 9-channel drag) and an
    a_rate slider step. The step's ``EditSession.emphasize`` (the document's result) runs first,
    untimed."""
    motion = motion.with_settings(motion.settings.updated(shape_rate=0.01))
    nine = _nine(motion)
    lo, hi = motion.frame_range()
    frame = [float(round(lo + 0.36 * (hi - lo)))]
    first = motion.rotations[nine[0]]
    index = int(abs(first.times - (lo + 0.55 * (hi - lo))).argmin())
    chosen = {(k, int(abs(motion.rotations[k].times - first.times[index]).argmin())) for k in nine}
    drag = DragSession.start(motion, chosen, (nine[0], index))

    def measured(edit: Callable[[int], Motion]) -> float:
        session = EditSession()
        poses_at(session.emphasize(motion), frame)
        current = [motion]

        def step(i: int) -> None:
            new = edit(i)
            result = session.emphasize(new, edit_change(current[0], new))
            current[0] = new
            start = time.process_time()
            poses_at(result, frame)
            times.append(time.process_time() - start)

        times: list[float] = []
        for i in range(steps):
            step(i)
        return statistics.median(times[WARMUP:]) * 1e3

    return {
        "key drag, 9 channels": measured(lambda i: drag.moved(0.0, 1.0 + 0.3 * (i % 9))),
        "a_rate slider": measured(lambda i: motion.with_settings(
            motion.settings.updated(a_rate=0.4 + 0.01 * (i % 5 + 1)))),
    }


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    folder = Path(args[0]) if args else CORPUS
    for path in sorted(p for p in folder.iterdir() if p.suffix.lower() in SUFFIXES):
        motion = load_motion(path)
        row = engine_steps(motion)
        print(f"{path.name:26s} " + "  ".join(f"{name} {ms:.2f} ms" for name, ms in row.items()), flush=True)
        rules = rule_steps(motion)
        keys = sum(len(motion.rotations[k]) for k in _nine(motion))
        cells = "  ".join(f"{name} {ms:.2f} ms" for name, ms in rules.items())
        print(f"{'':26s} rules ({keys:,} keys): {cells}", flush=True)
        cells = "  ".join(f"{name} {ms:.2f} ms" for name, ms in pose_steps(motion).items())
        print(f"{'':26s} viewport pose: {cells}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
