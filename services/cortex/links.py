"""CORTEX's WebSocket links to ROSCO, the behavior library and the bridge.

Each link keeps reconnecting in the background. While it is down, what CORTEX sends on it is dropped
and counted, and the owner is told once per outage — speech goes on without that part of the body.
A bounded outbox keeps a stalled peer from growing memory; when full, the newest message is dropped.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
from collections import Counter
from collections.abc import Callable

from websockets.asyncio.client import ClientConnection, connect
from websockets.exceptions import WebSocketException

log = logging.getLogger("mira.cortex.links")

Payload = str | bytes


class Link:
    def __init__(
        self,
        name: str,
        url: str,
        retry_s: float,
        on_message: Callable[[Payload], None],
        on_state: Callable[[Link], None],
        outbox: int = 512,
    ) -> None:
        self.name = name
        self.url = url
        self.retry_s = retry_s
        self.on_message = on_message
        self.on_state = on_state
        self.up = False
        self.counters: Counter[str] = Counter()
        self.last_error = ""
        self._outage_reported = False
        self._outbox: asyncio.Queue[Payload] = asyncio.Queue(maxsize=outbox)
        self._task: asyncio.Task[None] | None = None

    def start(self) -> None:
        self._task = asyncio.create_task(self._run(), name=f"link-{self.name}")

    async def close(self) -> None:
        if self._task is not None:
            self._task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await self._task

    def send(self, payload: Payload) -> bool:
        if not self.up:
            self.counters["dropped_link_down"] += 1
            return False
        try:
            self._outbox.put_nowait(payload)
        except asyncio.QueueFull:
            self.counters["dropped_outbox_full"] += 1
            return False
        return True

    async def _run(self) -> None:
        while True:
            try:
                async with connect(self.url, open_timeout=self.retry_s * 2, max_size=2**20) as ws:
                    self._set_up(True, "")
                    await self._pump(ws)
            except (OSError, TimeoutError, WebSocketException) as exc:
                self._set_up(False, f"{type(exc).__name__}: {exc}")
            await asyncio.sleep(self.retry_s)

    async def _pump(self, ws: ClientConnection) -> None:
        sender = asyncio.create_task(self._send_all(ws))
        try:
            async for payload in ws:
                self.on_message(payload)
        finally:
            sender.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await sender
            self._set_up(False, "connection closed")

    async def _send_all(self, ws: ClientConnection) -> None:
        while True:
            await ws.send(await self._outbox.get())

    def _set_up(self, up: bool, error: str) -> None:
        """Record the link state; the owner hears of each change, and of each outage once."""
        while not up and not self._outbox.empty():
            self._outbox.get_nowait()
            self.counters["dropped_link_down"] += 1
        if up == self.up and (up or self._outage_reported):
            return
        self.up, self.last_error, self._outage_reported = up, error, not up
        if up:
            log.info("%s link up (%s)", self.name, self.url)
        else:
            log.warning("%s link down (%s): %s", self.name, self.url, error)
        self.on_state(self)
