"""What every service shell shares: process set-up, `/healthz`, Prometheus `/metrics`, and serving."""

from __future__ import annotations

import asyncio
import contextlib
import logging
import socket
import time
from collections.abc import AsyncIterator, Awaitable, Callable
from contextlib import asynccontextmanager
from typing import Any

import uvicorn
from fastapi import FastAPI, Response
from fastapi.responses import JSONResponse
from prometheus_client import CONTENT_TYPE_LATEST, CollectorRegistry, generate_latest

from mira_common.config import Endpoint
from mira_common.udp import Packet, UdpCodec

LOG_FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"

HealthCheck = Callable[[], dict[str, Any]]


def configure_logging(level: str = "INFO") -> None:
    logging.basicConfig(level=level, format=LOG_FORMAT)


Hook = Callable[[], Awaitable[None]]


def create_app(
    service: str,
    registry: CollectorRegistry,
    health: HealthCheck | None = None,
    on_start: Hook | None = None,
    on_stop: Hook | None = None,
    stats: Callable[[], dict[str, Any]] | None = None,
) -> FastAPI:
    """A FastAPI app with `/healthz` (JSON, 200 when healthy, 503 otherwise), `/metrics` and, given `stats`, `/stats`.

    `on_start`/`on_stop` run inside the server's event loop, before it serves and after it stops.
    """

    @asynccontextmanager
    async def lifespan(_: FastAPI) -> AsyncIterator[None]:
        if on_start is not None:
            await on_start()
        try:
            yield
        finally:
            if on_stop is not None:
                await on_stop()

    app = FastAPI(title=f"mira-{service}", docs_url=None, redoc_url=None, lifespan=lifespan)
    started = time.monotonic()

    @app.get("/healthz")
    def healthz() -> Response:
        details = health() if health is not None else {}
        healthy = bool(details.pop("healthy", True))
        body = {"service": service, "healthy": healthy, "uptime_s": round(time.monotonic() - started, 3)}
        body.update(details)
        return JSONResponse(body, status_code=200 if healthy else 503)

    @app.get("/metrics")
    def metrics() -> Response:
        return Response(generate_latest(registry), media_type=CONTENT_TYPE_LATEST)

    if stats is not None:
        app.get("/stats")(stats)  # the service's counters as JSON, for people and `mira <service> stats`
    return app


def serve(app: FastAPI, endpoint: Endpoint, log_level: str = "warning") -> None:
    """Run the app until SIGINT/SIGTERM (uvicorn handles both and shuts down gracefully)."""
    uvicorn.run(app, host=endpoint.host, port=endpoint.port, log_level=log_level, lifespan="on")


class _DatagramReceiver(asyncio.DatagramProtocol):
    def __init__(self, on_datagram: Callable[[bytes], None]) -> None:
        self.on_datagram = on_datagram

    def datagram_received(self, data: bytes, addr: tuple[str, int]) -> None:
        self.on_datagram(data)


async def bind_udp(endpoint: Endpoint, on_datagram: Callable[[bytes], None]) -> asyncio.DatagramTransport:
    """Receive datagrams on `endpoint`, each handed to `on_datagram` on the event loop."""
    transport, _ = await asyncio.get_running_loop().create_datagram_endpoint(
        lambda: _DatagramReceiver(on_datagram), local_addr=(endpoint.host, endpoint.port)
    )
    return transport


async def udp_sender() -> asyncio.DatagramTransport:
    """An unbound UDP socket for sending (`transport.sendto(data, (host, port))`)."""
    transport, _ = await asyncio.get_running_loop().create_datagram_endpoint(
        asyncio.DatagramProtocol, family=socket.AF_INET
    )
    return transport


class MotionSender:
    """Authenticated motion datagrams to the bridge: what ROSCO and the behavior library both send.

    Packets sent before `open()` or after `close()` are dropped (the service is starting or stopping)."""

    def __init__(self, codec: UdpCodec, bridge: Endpoint) -> None:
        self.codec = codec
        self.address = (bridge.host, bridge.port)
        self._tx: asyncio.DatagramTransport | None = None

    async def open(self) -> None:
        self._tx = await udp_sender()

    def send(self, packet: Packet) -> None:
        if self._tx is not None:
            self._tx.sendto(self.codec.encode(packet), self.address)

    def close(self) -> None:
        if self._tx is not None:
            self._tx.close()
            self._tx = None


async def cancel_tasks(tasks: list[asyncio.Task[None]]) -> None:
    """Cancel a shell's background loops and wait until each has stopped."""
    for task in tasks:
        task.cancel()
        with contextlib.suppress(asyncio.CancelledError):
            await task
