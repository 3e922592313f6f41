"""Motion documents: a skeleton, its keyed channels, the frame rate and emphasis settings.

A :class:`Motion` is immutable; every edit returns a new one, so the studio's undo
stack can hold motions directly and compare them exactly.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any, TypeVar, cast

import numpy as np
import numpy.typing as npt

from engine.errors import BakeError
from engine.model.curves import Channel, Interpolant
from engine.model.planting import Interval, Planting
from engine.model.settings import EmphasisSettings
from engine.model.site_controls import SiteControl, frozen_controls, moved_with_keys
from engine.model.skeleton import AXES, Skeleton
from engine.types import ChannelKey as ChannelKey
from engine.types import FloatArray as FloatArray

_T = TypeVar("_T")

#: Most whole frames :meth:`Motion.whole_frames` lists, and so a bake or an export
#: samples (``docs/cli.md``): 11.6 hours at 24 fps, 2.3 hours at 120 fps. Sampling
#: costs memory in proportion (an export of the 15-object punch at the limit takes
#: about 8 GB), and a key at frame 1e9 would otherwise ask for a billion frames.
MAX_BAKED_FRAMES = 1_000_000


@dataclass(frozen=True, eq=False)
class Capture:
    """Dense per-frame data a motion was extracted from (motion capture).

    ``frames`` ``(F,)`` are the sampled frame numbers; ``rotations`` maps
    ``(object, axis)`` to ``(F,)`` degrees (unwrapped) and ``translations`` the same
    for position channels. When present, emphasis is applied as an offset layer:
    ``out(t) = capture(t) + E(t) - B(t)`` (see :func:`engine.method.emphasis.sample`).

    ``baseline`` maps ``(object, axis)`` to the keys extracted from the capture (B
    interpolates them). While a channel's keys are still those keys, B = I and
    the layer is ``capture + E - I``; once the user edits them, the edit shows as
    a difference on top of the capture (``capture + I - B`` unemphasised) instead
    of being cancelled by it. A channel missing from ``baseline`` uses its current
    keys as its baseline.

    ``calibration_frames`` leading frames are a calibration pose the capture leaves
    with a jump: no key lies on them, so they bake unchanged. ``contacts`` maps
    effector objects (toes) to the frame intervals where the capture plants them
    (``engine.capture.contacts``); :attr:`Motion.planting` says which are held.
    """

    frames: FloatArray
    rotations: Mapping[ChannelKey, FloatArray]
    translations: Mapping[ChannelKey, FloatArray] = field(default_factory=dict)
    baseline: Mapping[ChannelKey, Channel] = field(default_factory=dict)
    calibration_frames: int = 0
    contacts: Mapping[str, tuple[Interval, ...]] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class Motion:
    """A keyframed motion.

    ``rotations`` maps ``(object, axis)`` to the channel's keys (degrees);
    ``translations`` the same for translation channels (scene units, added to the
    joint offset). ``overrides`` maps object names to settings that replace the
    global ``settings`` for that object. ``source`` carries format-specific data a
    writer needs to round-trip the file it came from (e.g. a BVH channel layout).
    ``planting`` says which limbs stay where the unemphasised motion has them
    (:class:`~engine.model.planting.Planting`: the capture's contacts and the user's holds).
    """

    skeleton: Skeleton
    rotations: Mapping[ChannelKey, Channel]
    fps: float = 24.0
    settings: EmphasisSettings = field(default_factory=EmphasisSettings)
    overrides: Mapping[str, EmphasisSettings] = field(default_factory=dict)
    translations: Mapping[ChannelKey, Channel] = field(default_factory=dict)
    interpolant: Interpolant = "pchip"
    capture: Capture | None = None
    source: Mapping[str, object] = field(default_factory=dict)
    planting: Planting = field(default_factory=Planting)
    #: Per object, the choices for single control points (switched off or scaled;
    #: :mod:`engine.model.site_controls`); neutral ones are dropped, the rest kept in order.
    site_controls: Mapping[str, tuple[SiteControl, ...]] = field(default_factory=dict)
    #: Per object, its base scale over time (a glTF file's animated scale, the product of
    #: its own and its ancestors' as glTF composes them): sampling multiplies it into the
    #: object's size, shape emphasis on top. Empty for every motion but such a file's.
    base_scales: Mapping[str, Channel] = field(default_factory=dict)
    #: Whether the clip loops: its last frame is its first again (``engine.model.loops``). Keys
    #: and emphasis then wrap around the seam (``docs/method.md``, "Loops").
    loop: bool = False
    #: Per object, the part of its own animated scale that differs between its axes (a glTF
    #: file's node scale over its uniform part, which :attr:`base_scales` carries), channels keyed
    #: ``(object, axis)`` as :attr:`rotations` are: forward kinematics applies it along the
    #: object's own axes after its rotation, as a rest scale (:attr:`SkeletonObject.scale`), so
    #: its children inherit it as glTF composes scales. Empty for every motion but such a file's.
    axis_scales: Mapping[ChannelKey, Channel] = field(default_factory=dict)
    #: Answers derived from the (immutable) channels, computed on first use and kept: the
    #: studio asks for them several times per edit. Not compared, not copied by
    #: ``dataclasses.replace`` (a copy starts empty; settings-only copies share it, see
    #: :meth:`_same_channels`).
    _derived_values: dict[str, Any] = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        names = set(self.skeleton.names)
        for (obj, axis) in (*self.rotations, *self.translations):
            if obj not in names:
                raise KeyError(f"channel for unknown object {obj!r}")
            if axis not in AXES:
                raise KeyError(f"unknown axis {axis!r} for object {obj!r}")
        for obj in self.overrides:
            if obj not in names:
                raise KeyError(f"settings override for unknown object {obj!r}")
        for hold in self.planting.holds:
            if hold.effector not in names:
                raise KeyError(f"hold on unknown object {hold.effector!r}")
        for obj in self.site_controls:
            if obj not in names:
                raise KeyError(f"site control for unknown object {obj!r}")
        for obj in self.base_scales:
            if obj not in names:
                raise KeyError(f"base scale for unknown object {obj!r}")
        for (obj, axis) in self.axis_scales:
            if obj not in names:
                raise KeyError(f"axis scale for unknown object {obj!r}")
            if axis not in AXES:
                raise KeyError(f"unknown axis {axis!r} for the axis scale of object {obj!r}")
        object.__setattr__(self, "site_controls", MappingProxyType(frozen_controls(self.site_controls)))
        object.__setattr__(self, "rotations", MappingProxyType(dict(self.rotations)))
        object.__setattr__(self, "translations", MappingProxyType(dict(self.translations)))
        object.__setattr__(self, "overrides", MappingProxyType(dict(self.overrides)))
        object.__setattr__(self, "base_scales", MappingProxyType(dict(self.base_scales)))
        object.__setattr__(self, "axis_scales", MappingProxyType(dict(self.axis_scales)))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Motion):
            return NotImplemented
        return (
            self.skeleton == other.skeleton
            and dict(self.rotations) == dict(other.rotations)
            and dict(self.translations) == dict(other.translations)
            and self.fps == other.fps
            and self.settings == other.settings
            and dict(self.overrides) == dict(other.overrides)
            and self.interpolant == other.interpolant
            and self.planting == other.planting
            and dict(self.site_controls) == dict(other.site_controls)
            and dict(self.base_scales) == dict(other.base_scales)
            and dict(self.axis_scales) == dict(other.axis_scales)
            and self.loop == other.loop
        )

    __hash__ = None  # type: ignore[assignment]

    def channel_keys(self) -> list[ChannelKey]:
        """Rotation channels in skeleton order, then x, y, z (a new list each call)."""
        return list(self._derived("channel_keys", lambda: tuple(self._in_skeleton_order(self.rotations))))

    def translation_keys(self) -> list[ChannelKey]:
        """Translation channels in skeleton order, then x, y, z."""
        return self._in_skeleton_order(self.translations)

    def _in_skeleton_order(self, channels: Mapping[ChannelKey, Channel]) -> list[ChannelKey]:
        order = {n: i for i, n in enumerate(self.skeleton.names)}
        return sorted(channels, key=lambda k: (order[k[0]], AXES.index(k[1])))

    def base_scale_at(self, frames: npt.ArrayLike) -> FloatArray | None:
        """``(F, N)`` base scales (:attr:`base_scales`, 1 for objects without) at ``frames``,
        objects in skeleton order; None when the motion has none.

        Each channel is evaluated with its own per-key modes (linear or constant, as the
        file's samplers), so the values at its keys are the keys.
        """
        if not self.base_scales:
            return None
        q = np.asarray(frames, dtype=np.float64).reshape(-1)
        out = np.ones((q.size, len(self.skeleton)))
        for name, channel in self.base_scales.items():
            out[:, self.skeleton.index(name)] = channel.evaluate(q, "linear")
        return out

    def axis_scale_at(self, frames: npt.ArrayLike) -> FloatArray | None:
        """``(F, N, 3)`` axis scales (:attr:`axis_scales`, 1 for objects and axes without) at
        ``frames``, objects in skeleton order; None when the motion has none. Each channel is
        evaluated with its own per-key modes, as :meth:`base_scale_at` evaluates."""
        if not self.axis_scales:
            return None
        q = np.asarray(frames, dtype=np.float64).reshape(-1)
        out = np.ones((q.size, len(self.skeleton), 3))
        for (name, axis), channel in self.axis_scales.items():
            out[:, self.skeleton.index(name), AXES.index(axis)] = channel.evaluate(q, "linear")
        return out

    def settings_for(self, obj: str) -> EmphasisSettings:
        """The settings that apply to object ``obj`` (its override, else the global ones)."""
        return self.overrides.get(obj, self.settings)

    def frame_range(self) -> tuple[float, float]:
        """First and last key time over every channel, widened to the capture's frames
        when there is one (its calibration frames have no keys but bake unchanged);
        (0, 0) for a motion with no keys and no capture."""
        def compute() -> tuple[float, float]:
            chans = [*self.rotations.values(), *self.translations.values()]
            ends = [(float(c.times[0]), float(c.times[-1])) for c in chans]
            if self.capture is not None and self.capture.frames.size:
                ends.append((float(self.capture.frames[0]), float(self.capture.frames[-1])))
            if not ends:
                return (0.0, 0.0)
            return (min(a for a, _ in ends), max(b for _, b in ends))

        return self._derived("frame_range", compute)

    def _derived(self, name: str, compute: Callable[[], _T]) -> _T:
        """``compute()``, remembered under ``name`` for this (immutable) motion; only for
        answers that depend on the channels alone (settings-only copies share them)."""
        memo = self._derived_values
        if name not in memo:
            memo[name] = compute()
        return cast(_T, memo[name])

    def whole_frame_count(self) -> int:
        """How many whole frames lie from the first key to the last (counted, not listed)."""
        lo, hi = self.frame_range()
        return max(0, int(np.floor(hi)) - int(np.ceil(lo)) + 1)

    def whole_frames(self) -> FloatArray:
        """Every whole frame from the first key to the last, as floats.

        Raises
        ------
        BakeError
            When there are more than :data:`MAX_BAKED_FRAMES` of them (the message
            gives the count); they are counted before anything is allocated.
        """
        count = self.whole_frame_count()
        lo, hi = self.frame_range()
        if count > MAX_BAKED_FRAMES:
            raise BakeError(f"the keys span {count:,} whole frames (frame {lo:g} to {hi:g}); "
                            f"a bake or an export samples at most {MAX_BAKED_FRAMES:,}")
        return np.arange(np.ceil(lo), np.floor(hi) + 1.0)

    def baked_frames(self) -> FloatArray:
        """The frames a bake or an export of the keys samples: :meth:`whole_frames`, never none.

        Returns
        -------
        FloatArray
            Every whole frame from the first key to the last, at least one.

        Raises
        ------
        BakeError
            When no whole frame lies between the first key and the last (keys at
            0.25 and 0.75, or a single key at 3.5), or too many (:meth:`whole_frames`).
        """
        frames = self.whole_frames()
        if frames.size == 0:
            lo, hi = self.frame_range()
            where = (f"the only key time ({lo:g})" if lo == hi
                     else f"the first key ({lo:g}) and the last ({hi:g})")
            raise BakeError(f"no whole frame {'at' if lo == hi else 'between'} {where}: nothing to bake")
        return frames

    def with_channel(self, obj: str, axis: str, channel: Channel | None) -> Motion:
        """A copy with channel ``(obj, axis)`` replaced, or removed when ``channel`` is None.

        The object's site controls on that channel follow its keys
        (:func:`engine.model.site_controls.moved_with_keys`)."""
        rot = dict(self.rotations)
        old = rot.get((obj, axis))
        controls = self.site_controls
        if channel is None:
            rot.pop((obj, axis), None)
        else:
            rot[(obj, axis)] = channel
            if old is not None and obj in controls:
                moved = moved_with_keys(controls[obj], axis, old.times, channel.times)
                if moved is not controls[obj]:
                    controls = {**controls, obj: moved}
        return replace(self, rotations=rot, site_controls=controls)

    def with_settings(self, settings: EmphasisSettings) -> Motion:
        """A copy with new global settings."""
        return self._same_channels(replace(self, settings=settings))

    def with_override(self, obj: str, settings: EmphasisSettings | None) -> Motion:
        """A copy where ``obj`` has its own settings, or follows the global ones (None)."""
        ov = dict(self.overrides)
        if settings is None:
            ov.pop(obj, None)
        else:
            ov[obj] = settings
        return self._same_channels(replace(self, overrides=ov))

    def with_site_controls(self, obj: str, controls: tuple[SiteControl, ...]) -> Motion:
        """A copy where object ``obj``'s site controls are ``controls`` (none: every site as computed)."""
        all_controls = dict(self.site_controls)
        all_controls[obj] = controls
        return self._same_channels(replace(self, site_controls=all_controls))

    def with_planting(self, planting: Planting) -> Motion:
        """A copy with new planting (which limbs stay planted)."""
        return self._same_channels(replace(self, planting=planting))

    def with_loop(self, loop: bool) -> Motion:
        """A copy that loops (True) or plays once (False); the channels are shared."""
        return self if bool(loop) == self.loop else self._same_channels(replace(self, loop=bool(loop)))

    def plant_intervals(self) -> dict[str, tuple[Interval, ...]]:
        """Planted frame intervals per effector: the capture's contacts that
        :attr:`planting` keeps, and the user's holds (empty when planting is off)."""
        contacts = self.capture.contacts if self.capture is not None else {}
        return self.planting.intervals(contacts)

    def _same_channels(self, copy: Motion) -> Motion:
        """``copy`` (a settings-only change of this motion) with the answers derived from
        the channels, which it shares, already remembered."""
        copy._derived_values.update(self._derived_values)
        return copy
