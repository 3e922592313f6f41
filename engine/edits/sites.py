"""Edits of single control points and baking emphasis into keys (issue 12).

:func:`set_site` switches one site off or on or scales it (a
:class:`~engine.model.site_controls.SiteControl`); :func:`site_id` names a site the
engine computed the way a control does (channel, kind, key time); :func:`off_sites`
lists the sites a motion's controls switch off, where they would be, so an editor can
draw them muted; :func:`bake_channels` turns channels' emphasised curves into plain keys.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, replace

from engine.errors import EditError
from engine.method.emphasis import EmphasisResult, Site, emphasize_channel
from engine.model.motion import ChannelKey, Motion
from engine.model.site_controls import MAX_SCALE, ControlKind, SiteControl, find, with_control


@dataclass(frozen=True)
class SiteId:
    """A site as a control names it: object, axis, kind and the time of its key."""

    object: str
    axis: str
    kind: ControlKind
    key_time: float


def site_id(motion: Motion, site: Site) -> SiteId:
    """The identity of ``site``, a site the engine computed for ``motion``."""
    channel = motion.rotations[(site.object, site.axis)]
    return SiteId(site.object, site.axis, site.kind, float(channel.times[site.key]))


def control_of(motion: Motion, which: SiteId) -> SiteControl:
    """The control of site ``which`` (a neutral one when it has none)."""
    found = find(motion.site_controls.get(which.object, ()), which.axis, which.kind, which.key_time)
    return found if found is not None else SiteControl(which.axis, which.kind, which.key_time)


def set_site(motion: Motion, which: SiteId, on: bool | None = None, scale: float | None = None) -> Motion:
    """``motion`` with site ``which`` switched on / off (``on``) and/or scaled (``scale``,
    0 to 2); None keeps that part. Returns ``motion`` itself when nothing changes.

    Raises
    ------
    EditError
        When ``scale`` is outside [0, 2] or not finite.
    """
    current = control_of(motion, which)
    if scale is not None and not 0.0 <= float(scale) <= MAX_SCALE:
        raise EditError(f"a site's scale must be from 0 to {MAX_SCALE:g}; {scale:g} is not taken")
    wanted = replace(current, on=current.on if on is None else bool(on),
                     scale=current.scale if scale is None else float(scale))
    if wanted == current:
        return motion
    controls = with_control(motion.site_controls.get(which.object, ()), wanted)
    return motion.with_site_controls(which.object, controls)


def off_sites(motion: Motion, channels: Iterable[ChannelKey]) -> list[tuple[SiteId, float, float]]:
    """The sites of ``channels`` that the motion's controls switch off (or scale to 0),
    with the time and angle they would have: ``(id, time, angle)``, by channel then time.

    Computed per controlled channel without its controls (one channel's emphasis
    each); channels without such a control cost nothing.
    """
    found = []
    for obj, axis in channels:
        idle = [c for c in motion.site_controls.get(obj, ()) if c.axis == axis and c.factor == 0.0]
        if not idle or (obj, axis) not in motion.rotations:
            continue
        channel = motion.rotations[(obj, axis)]
        for site in emphasize_channel(channel, motion.settings_for(obj), obj, axis).sites:
            key_time = float(channel.times[site.key])
            if find(idle, axis, site.kind, key_time) is not None:
                found.append((SiteId(obj, axis, site.kind, key_time), site.time, site.angle))
    return found


def bake_channels(motion: Motion, result: EmphasisResult, channels: Iterable[ChannelKey]) -> Motion:
    """``motion`` with the emphasised curves of ``channels`` as their keys.

    Each channel's keys become its emphasised keys (keys with turns applied, plus the
    anticipation and reaction points), so the curve stays where it is drawn; the
    objects of those channels get their own settings with ``t_rate`` and ``a_rate`` 0
    (an override: their other channels lose their angle emphasis too, so bake all of an
    object's channels to keep it), and their site controls on the baked channels go.
    Shape emphasis (equation 7) keeps its rate; it now reads the baked keys (the former
    control points are key times of the object), and planting takes the baked curve as
    the unemphasised one.

    With a capture, only the keys change and the layer keeps working: a baked channel's
    baseline (:attr:`~engine.model.motion.Capture.baseline`) stays the keys it had before
    (the extracted ones, or its keys before the bake when it had none), so the sampled
    result ``capture + keys - baseline`` is what it was (``capture + E - I``), and later
    edits of the baked keys show on top of the capture.

    Parameters
    ----------
    motion
        The motion (not modified).
    result
        ``emphasize(motion)`` (or an equal incremental result).
    channels
        Rotation channels of ``motion``.

    Raises
    ------
    EditError
        When no channel is given, or ``result`` is not of ``motion``.
    """
    chosen = list(dict.fromkeys(channels))
    if not chosen:
        raise EditError("no channels to bake: select keys or objects first")
    if result.motion is not motion:
        raise EditError("the emphasis result is not of this motion")
    baked = motion
    if motion.capture is not None:
        baseline = dict(motion.capture.baseline)
        for key in chosen:
            baseline.setdefault(key, motion.rotations[key])
        baked = replace(motion, capture=replace(motion.capture, baseline=baseline))
    for obj, axis in chosen:
        baked = baked.with_channel(obj, axis, result.channel(obj, axis).emphasised.with_extrapolation(
            motion.rotations[(obj, axis)].extrapolation))
    for obj in dict.fromkeys(obj for obj, _axis in chosen):
        axes = {axis for o, axis in chosen if o == obj}
        kept = tuple(c for c in baked.site_controls.get(obj, ()) if c.axis not in axes)
        if kept != baked.site_controls.get(obj, ()):
            baked = baked.with_site_controls(obj, kept)
        baked = baked.with_override(obj, baked.settings_for(obj).updated(t_rate=0.0, a_rate=0.0))
    return baked
