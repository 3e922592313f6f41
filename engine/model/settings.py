"""Emphasis settings: the rates and the effect switches, global or per object."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

from engine.errors import SettingsError

EFFECTS: tuple[str, ...] = ("anticipation", "turn", "reaction", "stretch", "squash")
RATE_FIELDS: tuple[str, ...] = ("t_rate", "a_rate", "shape_rate")
#: Where the control points' offsets come from: "keys", the neighbouring key interval (the
#: paper's), or "beat", the local beat between starts, stops and reversals (``engine.method.beat``).
SPACINGS: tuple[str, ...] = ("keys", "beat")
#: Largest magnitude of any number in a motion file (``engine.formats.motion_json`` and
#: ``engine.formats.bvh`` reject larger ones) and so the largest ``shape_rate``: beyond it
#: equation 7 overflows to infinity and the bakes to NaN.
MAX_MAGNITUDE = 1e9


@dataclass(frozen=True)
class EmphasisSettings:
    """Rates and switches of the emphasis filter.

    ``t_rate`` and ``a_rate`` lie in [0, 1] (paper section 3.1); ``shape_rate`` is
    in [0, 1e9] (:data:`MAX_MAGNITUDE`, the motion file's limit for any number), in
    units per (degree per reference frame of 1/24 s, whatever the motion's frame rate)
    (paper Fig. 8 uses 0.02). Each effect can
    be switched off. Out-of-range or non-finite values raise :class:`SettingsError`
    when the record is made: nothing is clamped silently.
    """

    t_rate: float = 0.5
    a_rate: float = 0.5
    shape_rate: float = 0.0
    anticipation: bool = True
    turn: bool = True
    reaction: bool = True
    stretch: bool = True
    squash: bool = True
    #: Volume-preserving squash and stretch (beyond the paper): when the bone scales by s,
    #: its cross-section scales by 1/sqrt(s) (``engine.method.volume``). Off: the paper's
    #: uniform scale.
    preserve_volume: bool = False
    #: "keys" (the paper's) or "beat": spacing-independent emphasis (``engine.method.beat``).
    spacing: str = "keys"
    #: On a capture, the root's heading stays within 30 degrees of the capture's
    #: (``engine.method.heading``; read from the root object's settings). Off: the paper's
    #: emphasis on the root's heading too.
    bound_heading: bool = True

    def __post_init__(self) -> None:
        for name in RATE_FIELDS:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise SettingsError(f"{name} must be a number, got {value!r}")
            if not math.isfinite(value):
                raise SettingsError(f"{name} must be finite, got {value!r}")
        for name in ("t_rate", "a_rate"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise SettingsError(f"{name} must lie in [0, 1], got {value:g}")
        if self.shape_rate < 0.0:
            raise SettingsError(f"shape_rate must be >= 0, got {self.shape_rate:g}")
        if self.shape_rate > MAX_MAGNITUDE:
            raise SettingsError(f"shape_rate must be at most {MAX_MAGNITUDE:g} (the limit for "
                                f"numbers in motion files), got {self.shape_rate:.8g}")
        for name in (*EFFECTS, "preserve_volume", "bound_heading"):
            if not isinstance(getattr(self, name), bool):
                raise SettingsError(f"{name} must be true or false, got {getattr(self, name)!r}")
        if self.spacing not in SPACINGS:
            raise SettingsError(f"spacing must be one of {', '.join(SPACINGS)}, got {self.spacing!r}")

    def updated(self, **changes: Any) -> EmphasisSettings:
        """A copy with ``changes`` applied (validated)."""
        unknown = set(changes) - {f.name for f in fields(self)}
        if unknown:
            raise SettingsError("unknown settings: " + ", ".join(sorted(unknown)))
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form: rates at top level, switches under ``effects``; ``preserve_volume``
        only when on (files without it read as off), ``bound_heading`` only when off (files
        without it read as on)."""
        doc: dict[str, Any] = {
            "t_rate": self.t_rate,
            "a_rate": self.a_rate,
            "shape_rate": self.shape_rate,
            "effects": {name: getattr(self, name) for name in EFFECTS},
        }
        if self.preserve_volume:
            doc["preserve_volume"] = True
        if self.spacing != "keys":
            doc["spacing"] = self.spacing
        if not self.bound_heading:
            doc["bound_heading"] = False
        return doc
