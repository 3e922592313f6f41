"""A small memo of values computed from an emphasis result, shared by threads.

A studio worker that prepares a document to open (``app.studio.document.prepared_session``)
computes what the viewport's first frame of it needs (its framing poses, the follow camera's
root path); the GUI thread finds them here when the document opens instead of computing them
while the window waits. Results are immutable, so a value made from one stays true; entries
are found by the result's identity and hold it weakly (a result that is gone is never matched,
and the memo never keeps one alive).
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Callable
from typing import Generic, TypeVar

from engine.method.emphasis import EmphasisResult

T = TypeVar("T")


class ResultMemo(Generic[T]):
    """The values of the last ``size`` results (see the module docstring); any thread may use it."""

    def __init__(self, size: int) -> None:
        self.size = size
        self._entries: list[tuple[weakref.ref[EmphasisResult], T]] = []
        self._lock = threading.Lock()

    def get(self, result: EmphasisResult, make: Callable[[EmphasisResult], T]) -> T:
        """The value kept for ``result``, else ``make(result)`` (called outside the lock; the
        caller guarantees that it depends on ``result`` alone), kept."""
        with self._lock:
            for held, value in self._entries:
                if held() is result:
                    return value
        made = make(result)
        with self._lock:
            self._entries[:] = [(ref, v) for ref, v in self._entries
                                if ref() is not None and ref() is not result]
            self._entries.insert(0, (weakref.ref(result), made))
            del self._entries[self.size:]
        return made

    def held(self) -> list[EmphasisResult | None]:
        """The results kept, most recent first (None for one that is gone): for tests."""
        with self._lock:
            return [ref() for ref, _ in self._entries]
