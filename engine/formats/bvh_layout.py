"""A BVH file's layout (:class:`BvhLayout`: its hierarchy's nodes, frame time and values as
read), kept by a motion read from BVH so a writer can reproduce the file.

Its own module, apart from the reader and writer in :mod:`engine.formats.bvh` (which
re-exports it): a motion that carries a layout is handed from the studio's reading process
(``app.studio.child_read``) as a pickle, and unpickling it imports the layout's module; the
reader's module with its imports (the capture's keying, the number parser) took tens of
milliseconds to compile where there is no bytecode cache, on a worker thread holding the
interpreter lock (the window waited).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from engine.types import FloatArray

NodeKind = Literal["ROOT", "JOINT", "End"]

#: Channel names the reader knows, lower case -> (kind, axis).
_CHANNEL_NAMES = {
    f"{a}{kind}": (kind, a.lower()) for a in "xyz" for kind in ("position", "rotation")
}


@dataclass(frozen=True)
class BvhNode:
    """One ``ROOT``, ``JOINT`` or ``End Site`` of a BVH hierarchy.

    ``parent`` indexes :attr:`BvhLayout.nodes` (-1 for a root); ``name`` is None
    for an End Site written without one; ``channels`` keeps the file's spelling.
    """

    kind: NodeKind
    name: str | None
    parent: int
    offset: tuple[float, float, float]
    channels: tuple[str, ...] = ()
    line: int = 0


@dataclass(frozen=True, eq=False)
class BvhLayout:
    """Everything a writer needs to reproduce a BVH file's layout.

    ``nodes`` in file order (parents before children, each subtree contiguous);
    ``frame_time`` in seconds and the text it was written as; ``values`` the
    ``(F, C)`` channel values as read (read-only), used by the writer to express
    each angle as the equivalent (modulo 360) nearest the source's.
    """

    nodes: tuple[BvhNode, ...]
    frame_time: float
    frame_time_text: str
    values: FloatArray

    @property
    def joints(self) -> tuple[BvhNode, ...]:
        """The ROOT and JOINT nodes (End Sites left out), in file order."""
        return tuple(n for n in self.nodes if n.kind != "End")

    def columns(self) -> list[tuple[str, str, str]]:
        """Per column of the MOTION block: (joint name, "position" | "rotation", axis)."""
        out = []
        for n in self.joints:
            for c in n.channels:
                kind, axis = _CHANNEL_NAMES[c.lower()]
                out.append((str(n.name), kind, axis))
        return out

    @property
    def channel_count(self) -> int:
        """Numbers per frame line."""
        return sum(len(n.channels) for n in self.joints)
