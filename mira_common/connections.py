"""The WebSocket peers of a service, each with its `Outbox` and a number that is never reused.

Nothing is broadcast: a reply goes to the peer that asked, an event about a response to the peer that opened it
(its number, which the cores keep as the response's owner), so no peer hears of another's responses.

Every peer of a service-to-service socket must present the deployment's credential (`control_auth`) in the
handshake: one that does not is accepted only to be closed with 1008 and a reason, so it knows why.
"""

from __future__ import annotations

import asyncio
import itertools
import logging
from collections.abc import Awaitable, Callable

from fastapi import WebSocket, WebSocketDisconnect

from mira_common.control_auth import HEADER, check_authorization
from mira_common.outbox import Outbox, send_until_closed
from mira_common.protocol import encode
from mira_common.protocol.base import ErrorMessage

log = logging.getLogger("mira.connections")

POLICY_VIOLATION = 1008  # RFC 6455: the peer broke the endpoint's policy (here: no valid credential)


async def accept_authorized(websocket: WebSocket, key: bytes, service: str) -> bool:
    """Accept the peer; if its handshake lacks `service`'s credential, close it (1008) and return False."""
    await websocket.accept()
    if check_authorization(key, service, websocket.headers.get(HEADER)):
        return True
    client = websocket.client
    log.warning("%s: refused a peer without a valid credential (%s)", service, client.host if client else "?")
    await websocket.close(code=POLICY_VIOLATION, reason="unauthorized: missing or bad credential")
    return False


class Connections:
    """The authenticated peers of one service endpoint.

    `on_refused(code)` counts what the endpoint refused before any message handler saw it: ``unauthorized``
    (a peer without the credential) and ``binary_not_supported`` (a binary frame on a text-only socket)."""

    def __init__(
        self,
        outbox_size: int,
        key: bytes,
        service: str,
        on_drop: Callable[[str], None] = lambda kind: None,
        on_refused: Callable[[str], None] = lambda code: None,
    ) -> None:
        self.outbox_size = outbox_size
        self.on_drop = on_drop
        self.key = key
        self.service = service
        self.on_refused = on_refused
        self.open: set[Outbox] = set()
        self._peer_ids: dict[Outbox, int] = {}
        self._by_id: dict[int, Outbox] = {}
        self._next_id = itertools.count(1)  # never reused: a new peer cannot inherit a departed one's responses

    def peer_id(self, outbox: Outbox) -> int:
        """The connection's number, for cores that tie a response to the peer that opened it (0: not a peer)."""
        return self._peer_ids.get(outbox, 0)

    def offer(self, outbox: Outbox, text: str) -> None:
        if not outbox.offer(text):
            self.open.discard(outbox)

    def register(self, outbox: Outbox) -> int:
        """A new peer's number: what cores record as the owner of what it opens."""
        peer_id = next(self._next_id)
        self.open.add(outbox)
        self._peer_ids[outbox] = peer_id
        self._by_id[peer_id] = outbox
        return peer_id

    def unregister(self, peer_id: int) -> None:
        outbox = self._by_id.pop(peer_id, None)
        if outbox is not None:
            self.open.discard(outbox)
            self._peer_ids.pop(outbox, None)

    def send_to(self, peer_id: int, text: str) -> bool:
        """Offer `text` to the peer numbered `peer_id`; False when it is gone (what was meant for it is dropped)."""
        outbox = self._by_id.get(peer_id)
        if outbox is None or outbox not in self.open:
            return False
        self.offer(outbox, text)
        return True

    async def serve(
        self,
        websocket: WebSocket,
        on_text: Callable[[str, Outbox], Awaitable[None] | None],
        on_close: Callable[[int], None] = lambda peer_id: None,
    ) -> None:
        """Accept an authenticated peer, then hand every text message to `on_text` with its outbox, until it leaves;
        then `on_close(peer_id)`, so the core can end what the peer owned.

        A binary frame gets an `error` and the connection goes on: these sockets carry JSON only."""
        if not await accept_authorized(websocket, self.key, self.service):
            self.on_refused("unauthorized")
            return
        outbox = Outbox(self.outbox_size, self.on_drop)
        peer_id = self.register(outbox)
        sender = asyncio.create_task(send_until_closed(websocket, outbox))
        try:
            while True:
                received = await websocket.receive()
                if received["type"] == "websocket.disconnect":
                    break
                text = received.get("text")
                if text is None:
                    self.on_refused("binary_not_supported")
                    refusal = ErrorMessage(code="binary_not_supported", message="this socket takes JSON text only")
                    self.offer(outbox, encode(refusal))
                    continue
                result = on_text(text, outbox)
                if result is not None:
                    await result
        except WebSocketDisconnect:
            pass
        finally:
            self.unregister(peer_id)
            sender.cancel()
            on_close(peer_id)
