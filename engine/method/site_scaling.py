"""Site controls applied to emphasised keys: single control points switched off or scaled.

A separate step after :func:`engine.method.emphasis.emphasize_packed` (whose result it
takes, unchanged, and copies): for each :class:`~engine.model.site_controls.SiteControl`
that names a site the filter produced, with factor ``s`` (its scale, 0 when off):

- ``s > 0``: the site's angle becomes ``theta_i + s * (Theta - theta_i)``, where
  ``theta_i`` is its key's (unemphasised) angle and ``Theta`` the angle of equations
  2, 4 or 6. It is the same as running that one site with ``a_rate * s``; its time
  (equations 1 and 3) stays.
- ``s = 0``: the site is removed. An anticipation or reaction point leaves the
  emphasised keys; a turn's key goes back to ``theta_i``. The emphasised curve is then
  what it would be with that effect switched off for that key alone (the other sites
  keep their places: the shared-interval cap does not depend on the switches).

Controls naming no site (its key was moved off its time, deleted, or no longer has
that class) do nothing. See ``docs/method.md``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from engine.model.curves import FloatArray, PackedCurves
from engine.model.site_controls import CONTROL_KINDS, SiteControl
from engine.types import BoolArray, IntArray


@dataclass(frozen=True, eq=False)
class ControlArrays:
    """Site controls of packed channels: per control its ``channel`` (index into the
    packed channels), ``kind`` (index into the kinds), ``key_time`` and ``factor``."""

    channel: IntArray
    kind: npt.NDArray[np.int8]
    key_time: FloatArray
    factor: FloatArray

    def __len__(self) -> int:
        return int(self.channel.size)


def control_arrays(controls: Mapping[str, Sequence[SiteControl]],
                   keys: Sequence[tuple[str, str]]) -> ControlArrays:
    """The controls of the channels ``keys`` (object, axis), in arrays; neutral ones left out.

    Parameters
    ----------
    controls
        Per object, its controls (:attr:`engine.model.motion.Motion.site_controls`).
    keys
        The packed channels, in order.
    """
    channel, kind, key_time, factor = [], [], [], []
    if controls:
        for c, (obj, axis) in enumerate(keys):
            for control in controls.get(obj, ()):
                if control.axis == axis and not control.neutral:
                    channel.append(c)
                    kind.append(CONTROL_KINDS.index(control.kind))
                    key_time.append(control.key_time)
                    factor.append(control.factor)
    return ControlArrays(np.array(channel, dtype=np.intp), np.array(kind, dtype=np.int8),
                         np.array(key_time, dtype=np.float64), np.array(factor, dtype=np.float64))


def apply_site_controls(
    original: PackedCurves,
    emphasised: PackedCurves,
    site_channel: IntArray,
    site_kind: npt.NDArray[np.int8],
    site_key: IntArray,
    site_time: FloatArray,
    site_angle: FloatArray,
    controls: ControlArrays,
) -> tuple[PackedCurves, BoolArray, FloatArray]:
    """The emphasised keys and sites with ``controls`` applied (see the module docstring).

    Parameters
    ----------
    original
        The unemphasised keys the sites were computed from.
    emphasised
        :func:`~engine.method.emphasis.emphasize_packed`'s emphasised keys of ``original``.
    site_channel, site_kind, site_key, site_time, site_angle
        Its sites (ordered by channel, then key; kinds indexed like ``CONTROL_KINDS``).
    controls
        The controls, their channels indexing ``original``'s (:func:`control_arrays`).

    Returns
    -------
    PackedCurves, BoolArray, FloatArray
        The emphasised keys (``emphasised`` itself when no control names a site), which
        sites stay, and every site's angle (scaled where a control says so). Nothing
        passed in is modified.
    """
    n_sites = site_channel.size
    keep = np.ones(n_sites, dtype=bool)
    if len(controls) == 0 or n_sites == 0:
        return emphasised, keep, site_angle
    off = original.offsets
    # The key index of each control's key time (-1 when its channel has no key there).
    lo, hi = off[controls.channel], off[controls.channel + 1]
    key = np.full(len(controls), -1, dtype=np.intp)
    for j in range(len(controls)):
        times = original.times[lo[j]:hi[j]]
        i = int(np.searchsorted(times, controls.key_time[j]))
        if i < times.size and times[i] == controls.key_time[j]:
            key[j] = i
    # The site at (channel, key): sites are ordered by channel then key, one per key.
    width = int(np.max(np.diff(off))) + 1
    site_code = site_channel.astype(np.int64) * width + site_key
    control_code = controls.channel.astype(np.int64) * width + key
    at = np.minimum(np.searchsorted(site_code, control_code), n_sites - 1)
    hit = (key >= 0) & (site_code[at] == control_code) & (site_kind[at] == controls.kind)
    if not np.any(hit):
        return emphasised, keep, site_angle
    sites, factor = at[hit], controls.factor[hit]
    theta_key = original.values[off[site_channel[sites]] + site_key[sites]]
    angle = site_angle.copy()
    angle[sites] = theta_key + factor * (site_angle[sites] - theta_key)
    e_off = emphasised.offsets
    position = np.empty(sites.size, dtype=np.intp)
    for j, s in enumerate(sites.tolist()):
        c = int(site_channel[s])
        position[j] = e_off[c] + int(np.searchsorted(emphasised.times[e_off[c]:e_off[c + 1]], site_time[s]))
    values = emphasised.values.copy()
    values[position] = angle[sites]
    off_sites = factor == 0.0
    keep[sites[off_sites]] = False
    # A turn's key stays (at theta_i, set above); an anticipation or reaction point goes.
    is_turn = site_kind[sites] == CONTROL_KINDS.index("turn")
    drop = position[off_sites & ~is_turn]
    if drop.size == 0:
        same_keys = PackedCurves(emphasised.times, values, e_off, emphasised.modes, emphasised.handles)
        return same_keys, keep, angle
    removed = np.bincount(site_channel[sites[off_sites & ~is_turn]], minlength=e_off.size - 1)
    new_off = e_off.copy()
    new_off[1:] -= np.cumsum(removed)
    modes = None if emphasised.modes is None else np.delete(emphasised.modes, drop)
    handles = None if emphasised.handles is None else np.delete(emphasised.handles, drop, axis=0)
    return (PackedCurves(np.delete(emphasised.times, drop), np.delete(values, drop), new_off, modes, handles),
            keep, angle)
