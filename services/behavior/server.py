"""The behavior library's shell: the CORTEX WebSocket, frames to the bridge over UDP, the frame clock."""

from __future__ import annotations

import asyncio
import logging
import time

from fastapi import FastAPI, WebSocket
from prometheus_client import CollectorRegistry, Counter

from mira_common.config import MiraConfig
from mira_common.connections import Connections, Outbox
from mira_common.protocol import ProtocolError, encode, parse
from mira_common.protocol.base import ErrorMessage
from mira_common.protocol.behavior import TO_BEHAVIOR, BehaviorCatalog, BehaviorList, BehaviorPlay, BehaviorStop
from mira_common.robot import load_robot
from mira_common.service import (
    FleetSender,
    Supervisor,
    TaskMetrics,
    TaskPolicy,
    configure_logging,
    create_app,
    serve,
)
from mira_common.udp import UdpCodec
from services.behavior.core import BehaviorCore, Command, ToBridge, ToCortex
from services.behavior.library import check_library

log = logging.getLogger("mira.behavior")


class BehaviorService:
    def __init__(self, config: MiraConfig, registry: CollectorRegistry) -> None:
        self.config = config
        robot = load_robot()
        # An invalid clip refuses the whole service at start, with the clip and the reason.
        library = check_library(config.behavior, robot).require_valid()
        self.core = BehaviorCore(library, config.behavior, tuple(config.services.fleet()))
        self.events = Counter("mira_behavior_events", "behavior decisions by kind", ["kind"], registry=registry)
        codec = UdpCodec(config.udp.key_bytes, robot.nq)
        self.motion = FleetSender(
            config.services, codec, lambda reason: self.events.labels(kind=f"unsendable_{reason}").inc()
        )
        self.connections = Connections(
            config.behavior.outbox_messages,
            config.udp.key_bytes,
            "behavior",
            on_drop=lambda kind: self.events.labels(kind=f"outbox_{kind}").inc(),
            on_refused=lambda code: self.events.labels(kind=f"refused_{code}").inc(),
        )
        self.supervisor = Supervisor(TaskMetrics(registry), config.supervision, log)

    def execute(self, commands: list[Command]) -> None:
        """Each message for CORTEX goes to the one connection the core named (a clip's owner, or a refused sender)."""
        for command in commands:
            if isinstance(command, ToBridge):
                self.motion.send(command.robot, command.packet)
                self.events.labels(kind=f"datagram_{command.packet.kind.name.lower()}").inc()
            elif isinstance(command, ToCortex):
                if isinstance(command.message, ErrorMessage):
                    self.events.labels(kind=f"refused_{command.message.code}").inc()
                    log.warning("refused: %s %s", command.message.code, command.message.message)
                if not self.connections.send_to(command.connection, encode(command.message)):
                    self.events.labels(kind="event_owner_gone").inc()

    async def start(self) -> None:
        await self.motion.open()
        # Restarted: the playback lives in the core; the clip playing at a crash is ended as failed first.
        self.supervisor.spawn(
            "behavior-clock",
            self._clock,
            TaskPolicy.RESTART,
            on_crash=lambda error: self.execute(self.core.fail(time.monotonic_ns())),
        )
        log.info("%d families, %d clips", len(self.core.library), sum(map(len, self.core.library.values())))

    async def stop(self) -> None:
        await self.supervisor.stop()
        self.motion.close()

    async def _clock(self) -> None:
        while True:
            await asyncio.sleep(self.config.behavior.tick_s)
            self.execute(self.core.on_tick(time.monotonic_ns()))

    def on_text(self, raw: str, outbox: Outbox) -> None:
        try:
            message = parse(TO_BEHAVIOR, raw)
        except ProtocolError as exc:
            self.events.labels(kind="refused_message").inc()
            self.connections.offer(outbox, encode(exc.to_message()))
            return
        now, owner = time.monotonic_ns(), self.connections.peer_id(outbox)
        if isinstance(message, BehaviorPlay):
            self.execute(
                self.core.play(message.cue, message.session_id, message.response_id, now, owner, message.robot)
            )
        elif isinstance(message, BehaviorStop):
            self.execute(self.core.stop(message.session_id, message.response_id, now, owner))
        elif isinstance(message, BehaviorList):
            self.execute([ToCortex(owner, BehaviorCatalog(cues=self.core.families()))])

    def on_closed(self, owner: int) -> None:
        self.execute(self.core.disconnect(owner, time.monotonic_ns()))


def build_app(config: MiraConfig) -> FastAPI:
    registry = CollectorRegistry()
    service = BehaviorService(config, registry)
    app = create_app(
        "behavior",
        registry,
        health=lambda: {"playing": {robot: p.clip.name for robot, p in service.core.playing.items()}},
        on_start=service.start,
        on_stop=service.stop,
        supervisor=service.supervisor,
    )

    @app.websocket("/v1/behavior")
    async def behavior(websocket: WebSocket) -> None:
        closed = service.supervisor.guard("behavior-close", service.on_closed)
        await service.connections.serve(websocket, service.on_text, closed)

    return app


def main(config: MiraConfig) -> None:
    configure_logging()
    serve(build_app(config), config.services.behavior, config.services.request_deadline_s)
