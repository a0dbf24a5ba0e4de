"""The one outbox policy: audio goes first when a peer falls behind; a control message that finds the
outbox full closes the peer; a finished outbox still sends what it holds."""

from __future__ import annotations

import asyncio

import pytest

from mira_common.connections import Connections
from mira_common.outbox import FINISHED, OVERFLOWED, Outbox


async def drain(outbox: Outbox) -> list[object]:
    items = []
    while outbox.pending() or outbox.closed:
        item = await outbox.next()
        items.append(item)
        if item in (FINISHED, OVERFLOWED):
            break
    return items


async def test_audio_is_dropped_above_three_quarters_so_control_messages_still_fit() -> None:
    drops: list[str] = []
    outbox = Outbox(8, drops.append)
    assert all(outbox.offer(b"pcm") for _ in range(6))
    assert not outbox.offer(b"pcm") and drops == ["bulk"]
    assert outbox.offer("response_end") and outbox.offer("tts_stop")
    assert outbox.pending() == 8 and not outbox.closed
    assert await drain(outbox) == [b"pcm"] * 6 + ["response_end", "tts_stop"]


async def test_a_control_message_that_finds_the_outbox_full_closes_the_peer_and_discards_the_rest() -> None:
    drops: list[str] = []
    outbox = Outbox(4, drops.append)
    for i in range(4):
        assert outbox.offer(f"event {i}")
    assert not outbox.offer("event 4")
    assert drops == ["overflow"] and outbox.closed and outbox.pending() == 0
    assert not outbox.offer("event 5") and drops == ["overflow"]  # closed: nothing more, counted once
    assert await outbox.next() == OVERFLOWED


async def test_a_finished_outbox_sends_what_it_holds_then_closes_normally() -> None:
    outbox = Outbox(4)
    outbox.offer("error: not ready")
    outbox.finish()
    assert not outbox.offer("late")
    assert await drain(outbox) == ["error: not ready", FINISHED]
    assert FINISHED.code == 1000 and OVERFLOWED.code == 1013


def test_sizes_and_shares_out_of_range_are_refused() -> None:
    for size, share in ((0, 0.75), (8, 0.0), (8, 1.5)):
        with pytest.raises(ValueError):
            Outbox(size, bulk_share=share)


async def test_a_peer_that_does_not_read_is_dropped_and_one_that_does_is_not() -> None:
    drops: list[str] = []
    connections = Connections(outbox_size=8, key=b"k", service="demo", on_drop=drops.append)
    slow, fast = Outbox(8, drops.append), Outbox(8, drops.append)
    slow_id, fast_id = connections.register(slow), connections.register(fast)
    assert slow_id != fast_id and connections.peer_id(fast) == fast_id
    sent = []
    for i in range(12):
        sent.append(connections.send_to(slow_id, f"event {i}"))
        assert connections.send_to(fast_id, f"event {i}")
        while fast.pending():  # this peer keeps up
            await fast.next()
    assert slow not in connections.open and fast in connections.open
    assert sent[-1] is False  # what was meant for a dropped peer goes nowhere
    assert drops == ["overflow"]
    assert await asyncio.wait_for(slow.next(), 1) == OVERFLOWED
    connections.unregister(fast_id)
    assert not connections.send_to(fast_id, "after it left") and connections.peer_id(fast) == 0
