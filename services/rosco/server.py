"""ROSCO's shell: the CORTEX WebSocket (`/v1/cospeech`), the scheduler, batched denoising, UDP to the bridge.

One inference thread (torch at `rosco.threads` intra-op threads) denoises the windows of every session
that is due, in one batch; the event loop keeps receiving audio and sending datagrams meanwhile.
"""

from __future__ import annotations

import asyncio
import contextlib
import itertools
import logging
import time
import zlib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import torch
from fastapi import FastAPI, WebSocket, WebSocketDisconnect
from prometheus_client import CollectorRegistry, Counter

from mira_common.config import MiraConfig
from mira_common.connections import accept_authorized
from mira_common.outbox import Outbox, send_until_closed
from mira_common.protocol import ProtocolError, encode, parse
from mira_common.protocol.audio_frame import decode_audio_frame
from mira_common.protocol.base import ErrorMessage
from mira_common.protocol.rosco import TO_ROSCO
from mira_common.rejection import Rejection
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
from mira_common.tracing import Trace, TraceWriter
from mira_common.udp import UdpCodec
from models.rosco.features import StreamingFeatureExtractor
from models.rosco.inference import RoscoModel
from models.rosco.rhpc import RecedingHorizon
from models.rosco.sampling import SamplingSettings
from services.rosco.core import Command, Due, RoscoCore, ToBridge, ToCortex

log = logging.getLogger("mira.rosco")


class RoscoService:
    def __init__(self, config: MiraConfig, registry: CollectorRegistry) -> None:
        self.config = config
        self.model: RoscoModel | None = None
        self.core: RoscoCore | None = None
        codec = UdpCodec(config.udp.key_bytes, load_robot().nq)
        self.motion = FleetSender(
            config.services, codec, lambda reason: self.events.labels(kind=f"unsendable_{reason}").inc()
        )
        self.tracer = TraceWriter(Path(config.tracing.runs_dir), "rosco", config.tracing.enabled)
        self.events = Counter("mira_rosco_events", "ROSCO decisions by kind", ["kind"], registry=registry)
        self.outboxes: dict[int, Outbox] = {}
        self._connections = itertools.count(1)
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="rosco-inference")
        self.supervisor = Supervisor(TaskMetrics(registry), config.supervision, log)
        self.load_error = ""

    async def start(self) -> None:
        torch.set_num_threads(self.config.rosco.threads)
        rosco = self.config.rosco
        try:
            self.model = await asyncio.to_thread(RoscoModel.from_config, rosco)
        except Exception as exc:  # reported by /healthz; the service stays up to say why
            self.load_error = f"{type(exc).__name__}: {exc}"
            log.exception("ROSCO checkpoint failed to load")
            return
        self.core = RoscoCore(
            self._new_horizon,
            StreamingFeatureExtractor,
            self.config.motion.source_rate_hz,
            self.config.audio.sample_rate_hz,
            rosco.max_lead_s,
            rosco.deadline_margin_s,
            rosco.max_clock_ahead_s,
            rosco.max_clock_behind_s,
            self.motion.robots,
        )
        await self.motion.open()
        # Restarted: the scheduler keeps no state of its own (the sessions live in the core). The sessions open
        # at the crash are closed as failed first (CORTEX hears `cospeech_closed`), whatever state it left them
        # in, so the one that caused it cannot crash every run; later responses move as usual. Crashes in a
        # row turn /healthz 503 (the supervisor): never again a dead scheduler behind a 200.
        self.supervisor.spawn("rosco-schedule", self._schedule, TaskPolicy.RESTART, on_crash=self._scheduler_crashed)
        log.info("model %s ready", self.model.describe())

    async def stop(self) -> None:
        await self.supervisor.stop()
        self._pool.shutdown(wait=False, cancel_futures=True)
        self.motion.close()
        self.tracer.close()

    def _scheduler_crashed(self, error: BaseException) -> None:
        assert self.core is not None
        reason = f"the scheduler crashed: {type(error).__name__}: {error}"
        self.execute(self.core.fail_all(reason, time.monotonic_ns()))

    def _new_horizon(self, session_id: str, response_id: int) -> RecedingHorizon:
        assert self.model is not None
        rosco = self.config.rosco
        seed = zlib.crc32(f"{rosco.seed}:{session_id}:{response_id}".encode())  # stable across processes
        return self.model.horizon(self.config.rhpc, seed, rosco.settle_frames, self.config.first_window_audio_frames)

    def health(self) -> dict[str, Any]:
        if self.core is None or self.model is None:
            return {"healthy": False, "error": self.load_error or "loading the checkpoint"}
        return {"sessions": len(self.core.sessions), "model": self.model.describe()}

    def stats(self) -> dict[str, Any]:
        return {"counters": dict(self.core.counters) if self.core else {}, "sessions": len(self.outboxes)}

    # --- I/O ---------------------------------------------------------------------------------

    def execute(self, commands: list[Command]) -> None:
        for command in commands:
            if isinstance(command, ToBridge):
                self.motion.send(command.robot, command.packet)
                self.events.labels(kind=f"datagram_{command.packet.kind.name.lower()}").inc()
            elif isinstance(command, ToCortex):
                if isinstance(command.message, ErrorMessage):
                    log.warning("refused: %s %s", command.message.code, command.message.message)
                outbox = self.outboxes.get(command.connection)
                if outbox is not None:
                    outbox.offer(encode(command.message))
            elif isinstance(command, Trace):
                self.tracer.record(command)

    async def _schedule(self) -> None:
        assert self.core is not None and self.model is not None
        loop = asyncio.get_running_loop()
        while True:
            await asyncio.sleep(self.config.rosco.schedule_s)
            due, commands = self.core.due(time.monotonic_ns())
            self.execute(commands)
            # A response's first window may take fewer denoising steps (`first_window_steps`) so that motion
            # starts with its speech: windows are batched with those that sample alike, first windows first.
            groups: dict[SamplingSettings, list[Due]] = {}
            for item in sorted(due, key=lambda d: d.step != 0):
                groups.setdefault(self.model.settings.for_step(item.step), []).append(item)
            for settings, group in groups.items():
                for batch in _batches(group, self.config.rosco.max_batch):
                    started = time.monotonic_ns()
                    requests = [d.request for d in batch]
                    windows = await loop.run_in_executor(self._pool, self.model.sample, requests, None, settings)
                    results = list(zip(batch, windows, strict=True))
                    self.execute(self.core.on_windows(results, started, time.monotonic_ns()))

    async def serve(self, websocket: WebSocket) -> None:
        if not await accept_authorized(websocket, self.config.udp.key_bytes, "rosco"):
            self.events.labels(kind="refused_unauthorized").inc()
            return
        if self.core is None:
            await websocket.close(code=1013, reason=self.load_error or "loading")
            return
        connection = next(self._connections)
        outbox = Outbox(self.config.rosco.outbox_messages, lambda kind: self.events.labels(kind=f"outbox_{kind}").inc())
        self.outboxes[connection] = outbox
        sender = asyncio.create_task(send_until_closed(websocket, outbox))
        try:
            while True:
                received = await websocket.receive()
                if received["type"] == "websocket.disconnect":
                    break
                now = time.monotonic_ns()
                if (data := received.get("bytes")) is not None:
                    frame = decode_audio_frame(data)
                    if isinstance(frame, Rejection):
                        self.events.labels(kind=f"bad_audio_{frame.reason}").inc()
                        continue
                    self.execute(self.core.on_audio(frame, connection, now))
                    continue
                try:
                    message = parse(TO_ROSCO, received.get("text") or "")
                except ProtocolError as exc:
                    self.events.labels(kind="refused_message").inc()
                    outbox.offer(encode(exc.to_message()))
                    continue
                self.execute(self.core.on_control(message, connection, now))
        except WebSocketDisconnect:
            pass
        finally:
            self.execute(self.core.on_disconnect(connection, time.monotonic_ns()))
            self.outboxes.pop(connection, None)
            sender.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await sender


def _batches(due: list[Due], size: int) -> list[list[Due]]:
    return [due[i : i + size] for i in range(0, len(due), size)]


def build_app(config: MiraConfig) -> FastAPI:
    registry = CollectorRegistry()
    service = RoscoService(config, registry)
    app = create_app(
        "rosco",
        registry,
        health=service.health,
        on_start=service.start,
        on_stop=service.stop,
        stats=service.stats,
        supervisor=service.supervisor,
    )

    @app.websocket("/v1/cospeech")
    async def cospeech(websocket: WebSocket) -> None:
        await service.serve(websocket)

    return app


def main(config: MiraConfig) -> None:
    configure_logging()
    serve(build_app(config), config.services.rosco, config.services.request_deadline_s)
