"""Keep freed memory in the process heap (glibc): the estimator's passes allocate and free many
arrays of about a megabyte; by default glibc maps each from the OS and unmaps it when freed, so
every such temporary costs its pages' faults and zeroing again (~5000 faults, several ms of CPU per
``gaitc check`` of the chapter's case). Raising the mmap and trim thresholds makes later
allocations reuse the freed heap. A no-op where the C library has no ``mallopt`` (not glibc)."""

from __future__ import annotations

import ctypes
import sys

_M_TRIM_THRESHOLD = -1
_M_MMAP_THRESHOLD = -3
#: bytes: blocks below this come from the heap (glibc's own dynamic ceiling is 32 MiB)
MMAP_THRESHOLD = 32 << 20
#: bytes of free heap kept before it is given back to the OS
TRIM_THRESHOLD = 128 << 20

_done = False


def keep_freed_memory() -> bool:
    """Set the thresholds once per process; True where they could be set."""
    global _done
    if _done:
        return True
    if not sys.platform.startswith("linux"):
        return False
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes = [ctypes.c_int, ctypes.c_int]
    mallopt.restype = ctypes.c_int
    _done = bool(mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD)) and bool(mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD))
    return _done
