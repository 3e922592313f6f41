"""The engine's array and key type aliases, defined once (every module imports them from here)."""

from __future__ import annotations

from typing import TypeAlias

import numpy as np
import numpy.typing as npt

#: Angles, times, values: float64 arrays.
FloatArray: TypeAlias = npt.NDArray[np.float64]
#: Indices.
IntArray: TypeAlias = npt.NDArray[np.intp]
#: Masks and switches.
BoolArray: TypeAlias = npt.NDArray[np.bool_]
#: Per-key interpolation codes (indices into ``engine.model.curves.KEY_MODES``).
ModeArray: TypeAlias = npt.NDArray[np.int8]
#: A rotation or translation channel: (object name, axis ``"x"`` | ``"y"`` | ``"z"``).
ChannelKey: TypeAlias = tuple[str, str]
