"""Lesson mode: the paper's Fig. 3 procedure on one channel, as a sequence of steps to show.

Fig. 3 of Kobayashi and Kondo builds the emphasised curve in three stages, and a lesson
steps through them on the channel a teacher picks:

(a) ``keys``: every key of the unemphasised curve, classified (start, stop, reversal,
    pass-through, hold; :func:`engine.method.emphasis.classify_keys`) and labelled;
(b) ``point``: the control points appear one at a time, in time order, each with its
    time and angle equations and their numbers (:func:`engine.method.explain.site_equations`);
(c) ``curve``: the emphasised curve interpolated through keys and control points.

Only the sites that move the curve are stepped through (an effect switched off, or one
that is zero at the current rates, has no step): the lesson says what the emphasis does.
Every step records which effects are on, so that a picture can name them. Pure data;
drawing is the caller's (``app.render.lesson``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from engine.method.emphasis import EmphasisResult, KeyClass, Site, classify_keys
from engine.method.explain import PRINCIPLE_NAMES, site_equations
from engine.model.curves import Channel
from engine.model.loops import channel_wraps
from engine.model.settings import EFFECTS

StepKind = Literal["keys", "point", "curve"]

#: How each key class is labelled in a lesson.
KEY_LABELS: dict[str, str] = {
    "start": "start", "stop": "stop", "reversal": "reversal", "pass": "pass-through", "hold": "hold",
}
#: The marker of each control point kind, as the studio's curve editor and the lesson pictures draw it.
SITE_MARKERS: dict[str, str] = {"anticipation": "▲", "turn": "◆", "reaction": "■"}
#: The stage letters of the paper's Fig. 3.
STAGES: dict[str, str] = {"keys": "(a)", "point": "(b)", "curve": "(c)"}


@dataclass(frozen=True)
class LessonStep:
    """One picture of a lesson.

    ``kind`` the stage; ``points`` how many control points are shown (the first ones in
    time order); ``title`` the stage's line; ``equations`` the lines that explain the step
    (for a ``point`` step, the new control point's time and angle equations); ``frame``
    the frame whose pose the step explains (the first key; the new control point's time;
    for the curve, where the emphasis moves the channel most).
    """

    kind: StepKind
    points: int
    title: str
    equations: tuple[str, ...]
    frame: float = 0.0


@dataclass(frozen=True)
class Lesson:
    """A lesson on channel ``(object, axis)`` of ``result``.

    ``classes`` one key class per unemphasised key; ``sites`` the channel's effective
    control points in time order; ``effects`` whether each effect acts on the object
    (name -> on: its switch is on, and for stretch and squash its shape rate is above 0);
    ``steps`` what to show, in order.
    """

    result: EmphasisResult
    object: str
    axis: str
    classes: tuple[KeyClass, ...]
    sites: tuple[Site, ...]
    effects: tuple[tuple[str, bool], ...]
    steps: tuple[LessonStep, ...]


def effects_line(effects: tuple[tuple[str, bool], ...]) -> str:
    """The effects' names with their state, e.g. ``anticipation on · turn off · ...``
    (:attr:`Lesson.effects`: whether each changes the motion)."""
    return " · ".join(f"{name} {'on' if on else 'off'}" for name, on in effects)


def build_lesson(result: EmphasisResult, obj: str, axis: str) -> Lesson:
    """The steps of the Fig. 3 procedure on channel ``(obj, axis)`` of ``result``.

    Raises
    ------
    KeyError
        If the channel has no keys.
    """
    ch = result.channel(obj, axis)
    settings = result.motion.settings_for(obj)
    wrap = channel_wraps(result.motion, ch.original)
    classes = tuple(classify_keys(ch.original.values, wrap=wrap))
    arrays = result.site_arrays(obj, axis)
    live = [True] * len(ch.sites) if arrays.effective is None else arrays.effective.tolist()
    sites = tuple(sorted((s for s, on in zip(ch.sites, live, strict=True) if on), key=lambda s: s.time))
    # Stretch and squash change nothing at shape rate 0: the lesson does not call them on.
    shaping = settings.shape_rate > 0.0
    effects = tuple((name, bool(getattr(settings, name)) and (shaping or name not in ("stretch", "squash")))
                    for name in EFFECTS)
    first = float(ch.original.times[0])
    counts = {c: classes.count(c) for c in KEY_LABELS if classes.count(c)}
    steps = [LessonStep(
        "keys", 0, f"{STAGES['keys']} the keys, classified",
        (", ".join(f"{n} {KEY_LABELS[c]}" for c, n in counts.items()),
         f"t_rate {settings.t_rate:g}, a_rate {settings.a_rate:g}"),
        first,
    )]
    for i, site in enumerate(sites, start=1):
        time_eq, angle_eq = site_equations(ch.original, site, settings, wrap)
        steps.append(LessonStep(
            "point", i,
            f"{STAGES['point']} control point {i} of {len(sites)}: {SITE_MARKERS[site.kind]} "
            f"{PRINCIPLE_NAMES[site.kind]} at key {site.key}",
            (time_eq, angle_eq),
            float(site.time),
        ))
    steps.append(LessonStep(
        "curve", len(sites), f"{STAGES['curve']} the emphasised curve through keys and control points",
        (f"{len(ch.original)} keys + {len(sites)} control points, interpolated "
         f"({result.motion.interpolant})",),
        _most_changed_frame(result, ch.original, ch.emphasised),
    ))
    return Lesson(result, obj, axis, classes, sites, effects, tuple(steps))


def _most_changed_frame(result: EmphasisResult, original: Channel, emphasised: Channel) -> float:
    """The whole frame (within the keys) where the emphasised channel is furthest from the original."""
    first, last = float(original.times[0]), float(original.times[-1])
    frames = np.arange(np.ceil(first), np.floor(last) + 1.0) if last >= np.ceil(first) else np.array([first])
    interp = result.motion.interpolant
    change = np.abs(emphasised.evaluate(frames, interp) - original.evaluate(frames, interp))
    return float(frames[int(np.argmax(change))])
