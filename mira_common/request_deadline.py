"""A deadline for a connection's first request, which uvicorn does not have.

uvicorn closes a keep-alive connection left idle between requests, but never one that has not finished
sending its first request: a TCP handshake with nothing after it, or headers trickled a byte at a time, keeps
a connection (and its memory) for good — 120 s and counting here, on every service (uvicorn issue #160). This
protocol closes such a connection `request_deadline_s` after it opened, with a log line. A connection whose
request has arrived is never touched: a slow response, a long stream or an upgraded WebSocket (the transport
has another protocol by then) runs as long as it needs.
"""

from __future__ import annotations

import asyncio
import logging

from uvicorn.protocols.http.h11_impl import H11Protocol

log = logging.getLogger(__name__)


class DeadlineH11Protocol(H11Protocol):
    request_deadline_s = 10.0  # set per service by `with_request_deadline`

    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        super().connection_made(transport)
        self._request_timer = self.loop.call_later(self.request_deadline_s, self._request_overdue)

    def connection_lost(self, exc: Exception | None) -> None:
        self._request_timer.cancel()
        super().connection_lost(exc)

    def _request_overdue(self) -> None:
        transport = self.transport
        if self.cycle is not None or transport.is_closing() or transport.get_protocol() is not self:
            return  # its request arrived (or it became a WebSocket): not ours to close
        log.warning("closing %s: no complete request within %.0f s", self.client, self.request_deadline_s)
        transport.close()


def with_request_deadline(seconds: float) -> type[H11Protocol]:
    if seconds <= 0:
        raise ValueError("the request deadline must be positive")
    return type("DeadlineH11Protocol", (DeadlineH11Protocol,), {"request_deadline_s": seconds})
