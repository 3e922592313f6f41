"""Linux: a process dies when the process that started it dies (``PR_SET_PDEATHSIG``).

A batch's workers are children of multiprocessing's fork server, which is a child of the
batch: imported in the fork server (``set_forkserver_preload``) this module has the kernel
kill it when the batch dies, and :func:`die_with_parent` in each worker's initializer has
the kernel kill the worker when the fork server dies, so a batch killed by any signal
(SIGKILL included) takes every helper process with it, and none writes another file or
holds the caller's pipes. Elsewhere it does nothing (a documented best effort: the workers
end when their queue closes).

The parent may die between a process's start and its ``prctl``; the signal is then never
sent, so after asking, a process whose parent is no longer the one it had exits at once.
"""

from __future__ import annotations

import os
import signal
import sys


def die_with_parent(expected_parent: int | None = None) -> bool:
    """Ask the kernel to SIGKILL this process when its parent dies; whether it could.

    Parameters
    ----------
    expected_parent
        The parent's PID as the caller knows it (default: the current parent): if the
        parent is another process by the time the request is made, it already died, and
        this process exits with status 1.
    """
    if not sys.platform.startswith("linux"):
        return False
    parent = os.getppid() if expected_parent is None else expected_parent
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(1, int(signal.SIGKILL), 0, 0, 0) != 0:  # PR_SET_PDEATHSIG
            return False
    except (OSError, AttributeError):
        return False
    if os.getppid() != parent:
        os._exit(1)
    return True


# Imported in the fork server (preloaded): it dies with the batch that started it.
if __name__ != "__main__" and os.environ.get("EMPHASIS_FORKSERVER_PARENT"):
    die_with_parent(int(os.environ["EMPHASIS_FORKSERVER_PARENT"]))
