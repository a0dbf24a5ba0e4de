"""A connection that never finishes its first request is closed; one whose request arrived is left alone."""

from __future__ import annotations

import asyncio
import contextlib
import socket
import time

import uvicorn
import websockets
from fastapi import FastAPI, WebSocket

from mira_common.request_deadline import with_request_deadline

DEADLINE_S = 0.5


def app() -> FastAPI:
    api = FastAPI()

    @api.get("/slow")
    async def slow() -> dict[str, str]:
        await asyncio.sleep(3 * DEADLINE_S)  # a response slower than the deadline
        return {"ok": "yes"}

    @api.websocket("/ws")
    async def echo(websocket: WebSocket) -> None:
        await websocket.accept()
        while True:
            await websocket.send_text(await websocket.receive_text())

    return api


@contextlib.asynccontextmanager
async def server():
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    config = uvicorn.Config(
        app(), host="127.0.0.1", port=port, log_level="error", http=with_request_deadline(DEADLINE_S)
    )
    served = uvicorn.Server(config)
    task = asyncio.create_task(served.serve())
    while not served.started:
        await asyncio.sleep(0.01)
    try:
        yield port
    finally:
        served.should_exit = True
        await task


async def closed_after(reader: asyncio.StreamReader) -> float:
    started = time.monotonic()
    assert await asyncio.wait_for(reader.read(100), timeout=5 * DEADLINE_S) == b""
    return time.monotonic() - started


async def test_a_silent_or_unfinished_request_is_closed_at_the_deadline() -> None:
    async with server() as port:
        silent, _ = await asyncio.open_connection("127.0.0.1", port)
        trickle, writer = await asyncio.open_connection("127.0.0.1", port)
        writer.write(b"GET /slow HTTP/1.1\r\nHost: x\r\n")  # the headers never end
        waited = await asyncio.gather(closed_after(silent), closed_after(trickle))
        assert all(0.8 * DEADLINE_S < seconds < 2 * DEADLINE_S for seconds in waited), waited


async def test_a_slow_response_and_a_websocket_outlive_the_deadline() -> None:
    async with server() as port:
        reader, writer = await asyncio.open_connection("127.0.0.1", port)
        writer.write(b"GET /slow HTTP/1.1\r\nHost: x\r\n\r\n")
        async with websockets.connect(f"ws://127.0.0.1:{port}/ws") as ws:
            await asyncio.sleep(2 * DEADLINE_S)
            await ws.send("still here")
            assert await ws.recv() == "still here"
        response = await asyncio.wait_for(reader.read(1000), timeout=5 * DEADLINE_S)
        assert response.startswith(b"HTTP/1.1 200") and b'"ok":"yes"' in response
        writer.close()
