"""Bounded per-peer outboxes: a peer too slow to read is dropped, not buffered forever."""

from __future__ import annotations

import asyncio

from mira_common.connections import CLOSE, Connections


def test_a_peer_too_slow_to_read_is_dropped_with_a_close_sentinel() -> None:
    overflows = []
    connections = Connections(outbox_size=8, on_overflow=lambda: overflows.append(1))
    slow: asyncio.Queue[str] = asyncio.Queue(maxsize=8)
    fast: asyncio.Queue[str] = asyncio.Queue(maxsize=8)
    connections.open |= {slow, fast}
    for i in range(12):
        connections.broadcast(f"event {i}")
        while not fast.empty():  # this peer keeps up
            fast.get_nowait()
    assert slow not in connections.open and fast in connections.open
    assert overflows == [1]
    assert [slow.get_nowait() for _ in range(slow.qsize())] == [CLOSE]
