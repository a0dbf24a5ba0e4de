"""A peer's bounded outbox, with the one overflow policy every service applies to every WebSocket peer.

Nothing a service sends may wait on a slow peer (the same event loop drives motion) or pile up without
bound. So each peer gets an `Outbox`, and `send_until_closed` drains it onto the socket:

- bulk items (binary frames: reply audio) are taken only while the outbox is below `bulk_share` of its
  size, and dropped above it: lost audio is a gap, and the room left keeps control messages flowing;
- a message (text) that finds the outbox full closes the peer (1013, "too slow"): a peer that silently
  missed a control message (an abort, a response's end) would act on a wrong picture of the session;
  closed, it knows, and reconnects.

Both are reported through `on_drop(kind)`: ``"bulk"`` or ``"overflow"``. `finish` ends an outbox
normally: what is queued is still sent, then the socket closes.
"""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import Callable
from dataclasses import dataclass

from fastapi import WebSocket, WebSocketDisconnect


@dataclass(frozen=True)
class Closing:
    """Queued last: the sender closes the socket with this code and reason."""

    code: int
    reason: str


OVERFLOWED = Closing(1013, "too slow: outbox overflowed")  # 1013: try again later
FINISHED = Closing(1000, "")


class Outbox:
    def __init__(self, size: int, on_drop: Callable[[str], None] = lambda kind: None, bulk_share: float = 0.75):
        if size < 1 or not 0.0 < bulk_share <= 1.0:
            raise ValueError(f"an outbox needs size >= 1 and 0 < bulk_share <= 1, got {size}, {bulk_share}")
        self.size = size
        self.closed = False
        self._bulk_limit = int(size * bulk_share)
        self._on_drop = on_drop
        self._queue: asyncio.Queue[str | bytes | Closing] = asyncio.Queue()  # bounded by `offer`
        self._items = 0  # queued items, not counting a closing marker

    def offer(self, item: str | bytes) -> bool:
        """Queue ``item`` if the policy admits it; never blocks. False when it was dropped."""
        if self.closed:
            return False
        if isinstance(item, bytes) and self._items >= self._bulk_limit:
            self._on_drop("bulk")
            return False
        if self._items >= self.size:
            self._on_drop("overflow")
            while not self._queue.empty():  # what is queued would arrive after a gap the peer cannot see
                self._queue.get_nowait()
            self._items = 0
            self._close(OVERFLOWED)
            return False
        self._queue.put_nowait(item)
        self._items += 1
        return True

    def pending(self) -> int:
        """Items still to send."""
        return self._items

    def finish(self, closing: Closing = FINISHED) -> None:
        """No more items: what is queued is still sent, then the socket closes (normally, unless `closing` says)."""
        if not self.closed:
            self._close(closing)

    async def next(self) -> str | bytes | Closing:
        """The next item to send, or how to close once the outbox has closed."""
        item = await self._queue.get()
        if not isinstance(item, Closing):
            self._items -= 1
        return item

    def _close(self, closing: Closing) -> None:
        self.closed = True
        self._queue.put_nowait(closing)


async def send_until_closed(websocket: WebSocket, outbox: Outbox) -> None:
    """Send what ``outbox`` yields, text or binary, until it closes (then close the socket) or the peer leaves."""
    with contextlib.suppress(WebSocketDisconnect, RuntimeError):
        while not isinstance(item := await outbox.next(), Closing):
            if isinstance(item, bytes):
                await websocket.send_bytes(item)
            else:
                await websocket.send_text(item)
        await websocket.close(code=item.code, reason=item.reason)
