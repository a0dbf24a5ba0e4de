"""Freed memory goes back to the OS when a session ends.

A session's turns allocate and free hundreds of MB of native buffers on CORTEX's worker threads (whisper's decodes,
llama.cpp's batches, onnxruntime's VAD, numpy audio). glibc keeps what is freed in its per-thread arenas, and
reuses it badly across threads: CORTEX's RSS grew with every session, 741 → 1,064 MB over 50 short sessions
(`mira bench sessions`), although nothing of them was still referenced (tracemalloc's Python heap stayed flat).
`malloc_trim(0)` returns the free pages of every arena (measured: 625 → 490 MB). It takes the arenas' locks for
20–50 ms on a busy 2-core machine, so it runs on a thread, not the event loop, and one at a time.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import threading
from functools import cache

_trimming = threading.Lock()


@cache
def _libc() -> ctypes.CDLL | None:
    name = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(name) if name else None
    except OSError:
        return None
    return libc if libc is not None and hasattr(libc, "malloc_trim") else None  # glibc only (not musl, macOS)


def trim() -> bool:
    """Return freed heap memory to the OS; False where the C library cannot, or a trim is under way already."""
    libc = _libc()
    if libc is None or not _trimming.acquire(blocking=False):
        return False
    try:
        libc.malloc_trim(0)
    finally:
        _trimming.release()
    return True
