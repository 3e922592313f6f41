"""Blender's Ease Keys (Graph Editor > Key > Blend > Ease; ``ease_fcurve_segment`` in its
``keyframes_general.cc``) as a rule, without Qt (issue 26).

Unlike the tween bar's Ease in / out (:mod:`engine.edits.tween`, a blend from each key's value
towards a cubic between its neighbours), Blender's Ease *places* the keys of each run
(:mod:`engine.edits.blend_tools`' segments: left key L, right key R) on a sigmoid from L to R,
whatever their values were: with ``x = 2 (t - t_L) / (t_R - t_L) - 1`` (-1 at L, 1 at R),

``g(x) = (z / sqrt(1 + z^2) + 1) / 2``, ``z = (x + f) w``

(``f`` the factor, -1 .. 1 from 0, Blender's "Curve Bend"; ``w`` the sharpness, Blender's
default 2) and the key's value ``v = v_L + (v_R - v_L) (g(x) - g(-1)) / (g(1) - g(-1))``, so
the curve meets L and R. At ``f = 0`` the keys lie on a symmetric S; ``f > 0`` shifts the S
towards L (the keys leave L fast and ease into R: an ease in towards R), ``f < 0`` towards R.
Larger ``w`` makes the change more abrupt. A run whose L and R share a time is left alone.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from engine.errors import EditError
from engine.types import FloatArray

#: Blender's default sharpness ("Sharpness", 0.001 .. 10 on its slider).
SHARPNESS = 2.0
SHARPNESS_LOW, SHARPNESS_HIGH = 0.001, 10.0


def _sigmoid(x: FloatArray | float, width: float, shift: float) -> FloatArray:
    z = (np.asarray(x, dtype=np.float64) - shift) * width
    out: FloatArray = (z / np.sqrt(1.0 + z * z) + 1.0) * 0.5
    return out


def ease_fraction(x: npt.ArrayLike, factor: float, sharpness: float = SHARPNESS) -> FloatArray:
    """How far from L to R a key at ``x`` (-1 at L, 1 at R) goes: ``(g(x) - g(-1)) / (g(1) -
    g(-1))`` (the module docstring), 0 at L and 1 at R.

    Raises
    ------
    EditError
        When ``factor`` or ``sharpness`` is not finite or the sharpness is not positive.
    """
    if not math.isfinite(factor):
        raise EditError(f"an ease factor must be a finite number; {factor!r} is not taken")
    if not (math.isfinite(sharpness) and sharpness > 0.0):
        raise EditError(f"an ease sharpness must be a positive number; {sharpness!r} is not taken")
    shift = -float(factor)
    low = float(_sigmoid(-1.0, sharpness, shift))
    high = float(_sigmoid(1.0, sharpness, shift))
    out: FloatArray = (_sigmoid(np.asarray(x, dtype=np.float64), sharpness, shift) - low) / (high - low)
    return out


def ease_run(times: npt.ArrayLike, t_left: float, v_left: float, t_right: float, v_right: float,
             factor: float, sharpness: float = SHARPNESS) -> FloatArray | None:
    """The new values of a run's keys at ``times`` between L ``(t_left, v_left)`` and R
    ``(t_right, v_right)``; None when L and R share a time (the run is left alone).

    Raises
    ------
    EditError
        As :func:`ease_fraction`.
    """
    span = float(t_right) - float(t_left)
    if not span > 0.0:
        return None
    x = (np.asarray(times, dtype=np.float64) - float(t_left)) / span * 2.0 - 1.0
    out: FloatArray = float(v_left) + (float(v_right) - float(v_left)) * ease_fraction(x, factor, sharpness)
    return out


__all__ = ["SHARPNESS", "SHARPNESS_HIGH", "SHARPNESS_LOW", "ease_fraction", "ease_run"]
