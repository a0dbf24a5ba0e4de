"""The WebSocket peers of a service, each with its `Outbox`: replies to one peer, events broadcast to all."""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable

from fastapi import WebSocket, WebSocketDisconnect

from mira_common.outbox import Outbox, send_until_closed


class Connections:
    def __init__(self, outbox_size: int, on_drop: Callable[[str], None] = lambda kind: None) -> None:
        self.outbox_size = outbox_size
        self.on_drop = on_drop
        self.open: set[Outbox] = set()

    def offer(self, outbox: Outbox, text: str) -> None:
        if not outbox.offer(text):
            self.open.discard(outbox)

    def broadcast(self, text: str) -> None:
        for outbox in list(self.open):
            self.offer(outbox, text)

    async def serve(self, websocket: WebSocket, on_text: Callable[[str, Outbox], Awaitable[None] | None]) -> None:
        """Accept, then hand every text message to `on_text` with this peer's outbox, until it leaves."""
        await websocket.accept()
        outbox = Outbox(self.outbox_size, self.on_drop)
        self.open.add(outbox)
        sender = asyncio.create_task(send_until_closed(websocket, outbox))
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
