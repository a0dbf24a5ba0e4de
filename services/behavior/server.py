"""The behavior library's shell: the CORTEX WebSocket, frames to the bridge over UDP, the frame clock."""

from __future__ import annotations

import asyncio
import contextlib
import logging
import time

from fastapi import FastAPI, WebSocket, WebSocketDisconnect
from prometheus_client import CollectorRegistry, Counter

from mira_common.config import MiraConfig
from mira_common.protocol import ProtocolError, encode, parse
from mira_common.protocol.behavior import TO_BEHAVIOR, BehaviorCatalog, BehaviorList, BehaviorPlay, BehaviorStop
from mira_common.robot import load_robot
from mira_common.service import cancel_tasks, configure_logging, create_app, serve, udp_sender
from mira_common.udp import UdpCodec
from services.behavior.core import BehaviorCore, Command, ToBridge, ToCortex
from services.behavior.library import check_library

log = logging.getLogger("mira.behavior")
TICK_S = 0.005  # frame clock: 30 Hz frames leave within 5 ms of their send time


class BehaviorService:
    def __init__(self, config: MiraConfig, registry: CollectorRegistry) -> None:
        self.config = config
        robot = load_robot()
        # An invalid clip refuses the whole service at start, with the clip and the reason.
        self.core = BehaviorCore(check_library(config.behavior, robot).require_valid(), config.behavior)
        self.codec = UdpCodec(config.udp.key_bytes, robot.nq)
        self.events = Counter("mira_behavior_events", "behavior decisions by kind", ["kind"], registry=registry)
        self.connections: set[WebSocket] = set()
        self._tx: asyncio.DatagramTransport | None = None
        self._tasks: list[asyncio.Task[None]] = []

    async def execute(self, commands: list[Command], reply: WebSocket | None = None) -> None:
        bridge = self.config.services.bridge_motion_udp
        for command in commands:
            if isinstance(command, ToBridge):
                if self._tx is not None:
                    self._tx.sendto(self.codec.encode(command.packet), (bridge.host, bridge.port))
                self.events.labels(kind=f"datagram_{command.packet.kind.name.lower()}").inc()
            elif isinstance(command, ToCortex):
                targets = [reply] if reply is not None else list(self.connections)
                for websocket in targets:
                    with contextlib.suppress(RuntimeError, WebSocketDisconnect):
                        await websocket.send_text(encode(command.message))

    async def start(self) -> None:
        self._tx = await udp_sender()
        self._tasks.append(asyncio.create_task(self._clock(), name="behavior-clock"))
        log.info("%d families, %d clips", len(self.core.library), sum(map(len, self.core.library.values())))

    async def stop(self) -> None:
        await cancel_tasks(self._tasks)
        if self._tx is not None:
            self._tx.close()

    async def _clock(self) -> None:
        while True:
            await asyncio.sleep(TICK_S)
            await self.execute(self.core.on_tick(time.monotonic_ns()))

    async def connection(self, websocket: WebSocket) -> None:
        await websocket.accept()
        self.connections.add(websocket)
        try:
            while True:
                raw = await websocket.receive_text()
                try:
                    message = parse(TO_BEHAVIOR, raw)
                except ProtocolError as exc:
                    self.events.labels(kind="refused_message").inc()
                    await websocket.send_text(encode(exc.to_message()))
                    continue
                now = time.monotonic_ns()
                if isinstance(message, BehaviorPlay):
                    await self.execute(self.core.play(message.cue, message.session_id, message.response_id, now))
                elif isinstance(message, BehaviorStop):
                    await self.execute(self.core.stop(message.session_id, message.response_id, now))
                elif isinstance(message, BehaviorList):
                    await self.execute([ToCortex(BehaviorCatalog(cues=self.core.families()))], reply=websocket)
        except WebSocketDisconnect:
            pass
        finally:
            self.connections.discard(websocket)


def build_app(config: MiraConfig) -> FastAPI:
    registry = CollectorRegistry()
    service = BehaviorService(config, registry)
    app = create_app(
        "behavior",
        registry,
        health=lambda: {"playing": None if service.core.playing is None else service.core.playing.clip.name},
        on_start=service.start,
        on_stop=service.stop,
    )
    app.add_api_websocket_route("/v1/behavior", service.connection)
    return app


def main(config: MiraConfig) -> None:
    configure_logging()
    serve(build_app(config), config.services.behavior)
