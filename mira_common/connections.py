"""WebSocket peers of a service, each with a bounded outbox: a slow peer is dropped, never buffered
without bound, and never allowed to stall the event loop that also drives motion."""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import Awaitable, Callable

from fastapi import WebSocket, WebSocketDisconnect

Outbox = asyncio.Queue[str]
CLOSE = ""  # the sentinel that tells a connection's sender to close it


class Connections:
    def __init__(self, outbox_size: int, on_overflow: Callable[[], None] = lambda: None) -> None:
        self.outbox_size = outbox_size
        self.on_overflow = on_overflow
        self.open: set[Outbox] = set()

    def offer(self, outbox: Outbox, text: str) -> None:
        if outbox.full():
            self.on_overflow()
            self.open.discard(outbox)
            while not outbox.empty():
                outbox.get_nowait()
            outbox.put_nowait(CLOSE)
            return
        outbox.put_nowait(text)

    def broadcast(self, text: str) -> None:
        for outbox in list(self.open):
            self.offer(outbox, text)

    async def serve(self, websocket: WebSocket, on_text: Callable[[str, Outbox], Awaitable[None] | None]) -> None:
        """Accept, then hand every text message to `on_text` with this peer's outbox, until it leaves."""
        await websocket.accept()
        outbox: Outbox = asyncio.Queue(maxsize=self.outbox_size)
        self.open.add(outbox)
        sender = asyncio.create_task(self._send(websocket, outbox))
        try:
            while True:
                result = on_text(await websocket.receive_text(), outbox)
                if result is not None:
                    await result
        except WebSocketDisconnect:
            pass
        finally:
            self.open.discard(outbox)
            sender.cancel()

    @staticmethod
    async def _send(websocket: WebSocket, outbox: Outbox) -> None:
        with contextlib.suppress(WebSocketDisconnect, RuntimeError):
            while (text := await outbox.get()) != CLOSE:
                await websocket.send_text(text)
            await websocket.close(code=1013, reason="too slow: outbox overflowed")
