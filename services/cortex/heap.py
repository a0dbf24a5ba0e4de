"""A closed session's memory goes back to the OS.

Two things kept it (CORTEX's RSS grew by ~5 MB a session, 740 → 975 MB over 50 short sessions, `mira bench
sessions`):

- A session is a web of references (links and supervised tasks calling back into it), so it is freed only by
  Python's cyclic collector, whose full collections come rarely: closed sessions, each with its VAD's
  onnxruntime session and audio buffers, piled up until one did (RSS fell by 320 MB at the 80th session).
  `release` collects at once. So that a collection need not walk the models and modules (166,000 objects,
  ~100 ms), `freeze` moves what exists once the models are loaded out of the collector's sight: it lives as long
  as the service anyway. A collection then takes what the sessions' garbage takes to free (~30–50 ms).
- glibc keeps memory freed on CORTEX's worker threads (whisper's decodes, llama.cpp's batches, numpy audio) in
  its per-thread arenas. `malloc_trim(0)` returns the free pages of every arena (measured: 625 → 490 MB).

Both hold the GIL or the arenas' locks for tens of milliseconds, so `release` runs on a thread after a session
has ended, one release at a time.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import gc
import threading
from functools import cache

_releasing = threading.Lock()


@cache
def _libc() -> ctypes.CDLL | None:
    name = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(name) if name else None
    except OSError:
        return None
    return libc if libc is not None and hasattr(libc, "malloc_trim") else None  # glibc only (not musl, macOS)


def freeze() -> None:
    """Everything alive now (the models, the modules) lives as long as the service: later collections skip it."""
    gc.collect()
    gc.freeze()


def release() -> None:
    """Free what ended sessions left and return freed heap memory to the OS (after any release under way)."""
    with _releasing:
        gc.collect()
        libc = _libc()
        if libc is not None:
            libc.malloc_trim(0)
