"""CORTEX's WebSocket links to ROSCO, the behavior library and the bridge.

Each link keeps reconnecting in the background. While it is down, what CORTEX sends on it is dropped
and counted, and the owner is told once per outage — speech goes on without that part of the body.
Each connection has an `Outbox` with the policy of every peer (mira_common/outbox.py): audio is dropped
first when the peer falls behind, and a control message that finds it full closes the link, which
reconnects.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
from collections import Counter
from collections.abc import Callable

from websockets.asyncio.client import ClientConnection, connect
from websockets.exceptions import WebSocketException

from mira_common.outbox import Closing, Outbox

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
        outbox_size: int,
        headers: dict[str, str],
    ) -> None:
        self.name = name
        self.url = url
        self.headers = headers  # the service's credential (mira_common/control_auth.py): it refuses a link without
        self.retry_s = retry_s
        self.on_message = on_message
        self.on_state = on_state
        self.up = False
        self.counters: Counter[str] = Counter()
        self.last_error = ""
        self._outage_reported = False
        self._outbox_size = outbox_size
        self._outbox = self._new_outbox()

    def send(self, payload: Payload) -> bool:
        if not self.up:
            self.counters["dropped_link_down"] += 1
            return False
        return self._outbox.offer(payload)

    def _new_outbox(self) -> Outbox:
        return Outbox(self._outbox_size, lambda kind: self.counters.update([f"dropped_outbox_{kind}"]))

    async def run(self) -> None:
        """Connect and keep reconnecting, forever: the owner runs it as a supervised task and cancels it."""
        while True:
            try:
                async with connect(
                    self.url, additional_headers=self.headers, open_timeout=self.retry_s * 2, max_size=2**20
                ) as ws:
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
        while not isinstance(item := await self._outbox.next(), Closing):
            await ws.send(item)
        await ws.close(item.code, item.reason)

    def _set_up(self, up: bool, error: str) -> None:
        """Record the link state; the owner hears of each change, and of each outage once."""
        if not up and (self._outbox.closed or self._outbox.pending()):  # a connection's outbox dies with it
            self.counters["dropped_link_down"] += self._outbox.pending()
            self._outbox = self._new_outbox()
        if up == self.up and (up or self._outage_reported):
            return
        self.up, self.last_error, self._outage_reported = up, error, not up
        if up:
            log.info("%s link up (%s)", self.name, self.url)
        else:
            log.warning("%s link down (%s): %s", self.name, self.url, error)
        self.on_state(self)
