"""A CPU load for benchmarks: every core busy, so a latency is also measured on a machine doing other work."""

from __future__ import annotations

import contextlib
import multiprocessing
import os
from collections.abc import Iterator


def _spin() -> None:
    while True:
        pass


@contextlib.contextmanager
def cpu_load(busy: bool) -> Iterator[None]:
    """Keep every core busy (one spinning process per core) while the block runs."""
    workers = [multiprocessing.Process(target=_spin, daemon=True) for _ in range(os.cpu_count() or 1)] if busy else []
    for worker in workers:
        worker.start()
    try:
        yield
    finally:
        for worker in workers:
            worker.kill()  # SIGKILL: a forked child inherits the event loop's SIGTERM handler
            worker.join()
