"""A command's freed memory kept for its next arrays (glibc's allocator), for a short process.

``emphasis import`` builds and drops many arrays the size of the capture (each angle, pose
and contact step makes a few). By default glibc's ``malloc`` gives the top of its heap back
to the system whenever a megabyte or so of it is free, and serves larger arrays with fresh
mappings; the next array then faults its pages in again, which cost a 23 s clip's import
about a sixth of its CPU time (31,000 page faults against 12,000 with the thresholds
raised). :func:`keep_freed_memory` raises them for the rest of the process: the pages freed
are reused, not handed back and faulted in again. The peak resident size barely changes
(what is kept was resident at the peak; arrays above :data:`MMAP_BYTES` keep their own
mappings).

It changes no result; on a platform without glibc's ``mallopt`` it does nothing.
"""

from __future__ import annotations

import sys

#: glibc's mallopt parameters (malloc.h).
M_TRIM_THRESHOLD = -1
M_TOP_PAD = -2
M_MMAP_THRESHOLD = -3
#: Arrays larger than this get their own mapping (glibc's largest allowed threshold).
MMAP_BYTES = 32 * 2**20
#: Free memory at the heap's top is given back to the system past this much.
TRIM_BYTES = 2**30
#: The heap grows this much beyond each request (fewer, larger steps).
TOP_PAD_BYTES = 64 * 2**20


def keep_freed_memory() -> bool:
    """Raise glibc's trim and mapping thresholds for this process; whether it could.

    For a process that ends when its work does (a command line run): a long-lived one
    (the studio) keeps the default, which gives memory back.
    """
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes  # numpy has imported it already: no start-up cost

        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):  # no C library to ask, or not glibc's
        return False
    mallopt.argtypes = [ctypes.c_int, ctypes.c_int]
    mallopt.restype = ctypes.c_int
    done = [mallopt(M_MMAP_THRESHOLD, MMAP_BYTES), mallopt(M_TRIM_THRESHOLD, TRIM_BYTES),
            mallopt(M_TOP_PAD, TOP_PAD_BYTES)]
    return all(done)
