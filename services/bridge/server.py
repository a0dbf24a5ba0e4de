"""The execution bridge's shell: UDP motion and state in, UDP commands to the controller, control WebSocket."""

from __future__ import annotations

import asyncio
import logging
import time

from fastapi import FastAPI, WebSocket
from prometheus_client import CollectorRegistry, Counter, Histogram

from mira_common.config import MiraConfig
from mira_common.connections import Connections, Outbox
from mira_common.protocol import ProtocolError, encode, parse
from mira_common.protocol.base import ErrorMessage
from mira_common.protocol.bridge import TO_BRIDGE, BridgeAck
from mira_common.robot import load_robot
from mira_common.service import (
    Supervisor,
    TaskMetrics,
    TaskPolicy,
    bind_udp,
    configure_logging,
    create_app,
    serve,
    udp_sender,
)
from mira_common.tracing import Trace, TraceWriter
from mira_common.udp import UdpCodec
from services.bridge.core import BridgeCore, Command, ToCortex, ToSim

log = logging.getLogger("mira.bridge")


class BridgeMetrics:
    def __init__(self, registry: CollectorRegistry) -> None:
        self.events = Counter("mira_bridge_events", "bridge decisions by kind", ["kind"], registry=registry)
        self.projection = Histogram(
            "mira_bridge_projection_seconds",
            "validate + project time per frame",
            buckets=(1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2),
            registry=registry,
        )
        self.control_errors = Counter("mira_bridge_control_errors", "refused control messages", registry=registry)


class ExecutionBridge:
    def __init__(self, config: MiraConfig, registry: CollectorRegistry) -> None:
        self.config = config
        robot = load_robot()
        codec = UdpCodec(config.udp.key_bytes, robot.nq)
        controller = UdpCodec(config.udp.controller_key_bytes, robot.nq)
        self.core = BridgeCore(
            robot,
            config.bridge,
            codec,
            config.motion.source_rate_hz,
            controller_codec=controller,
            control_rate_hz=config.motion.control_rate_hz,
            hold_decel_s=config.sim.hold_decel_s,
        )
        self.metrics = BridgeMetrics(registry)
        self.tracer = TraceWriter(config.tracing.runs_dir, "bridge", config.tracing.enabled)
        self.connections = Connections(
            config.bridge.outbox_messages,
            config.udp.key_bytes,
            "bridge",
            on_drop=lambda kind: self.metrics.events.labels(kind=f"control_outbox_{kind}").inc(),
            on_refused=self._refused,
        )
        self._sim_tx: asyncio.DatagramTransport | None = None
        self._transports: list[asyncio.BaseTransport] = []
        self.supervisor = Supervisor(TaskMetrics(registry), config.supervision, log)
        self._counted: dict[str, int] = {}

    def execute(self, commands: list[Command], reply: Outbox | None = None) -> None:
        sim = self.config.services.sim_command_udp
        for command in commands:
            if isinstance(command, ToSim):
                data = self.core.encode_for_sim(command.packet)
                if data is None:
                    log.error("a command for the controller could not be encoded: %s", command.packet)
                elif self._sim_tx is not None:
                    self._sim_tx.sendto(data, (sim.host, sim.port))
            elif isinstance(command, ToCortex):
                text = encode(command.message)
                if command.owner is not None:  # an event: to its response's owner, if still connected
                    if not self.connections.send_to(command.owner, text):
                        self.metrics.events.labels(kind="event_owner_gone").inc()
                elif reply is not None:
                    if isinstance(ack := command.message, BridgeAck) and not ack.ok:
                        log.warning("refused %s of response %d: %s", ack.command, ack.response_id, ack.reason)
                    self.connections.offer(reply, text)
            elif isinstance(command, Trace):
                self.tracer.record(command)
        self._sync_counters()

    def _sync_counters(self) -> None:
        """Mirror the core's counters into Prometheus (the core stays free of metrics libraries)."""
        for name, value in self.core.counters.items():
            delta = value - self._counted.get(name, 0)
            if delta:
                self.metrics.events.labels(kind=name).inc(delta)
                self._counted[name] = value
        while self.core.projection_s:
            self.metrics.projection.observe(self.core.projection_s.popleft())

    # --- sockets -------------------------------------------------------------------------------

    async def start(self) -> None:
        services = self.config.services
        motion, state = services.bridge_motion_udp, services.bridge_state_udp
        # The receivers are guarded: a datagram the core fails on is logged and counted, and the next is read.
        on_motion = self.supervisor.guard(
            "bridge-motion-udp", lambda data: self.execute(self.core.on_motion(data, time.monotonic_ns()))
        )
        on_state = self.supervisor.guard(
            "bridge-state-udp", lambda data: self.execute(self.core.on_state(data, time.monotonic_ns()))
        )
        self._transports.append(await bind_udp(motion, on_motion))
        self._transports.append(await bind_udp(state, on_state))
        self._sim_tx = await udp_sender()
        self._transports.append(self._sim_tx)
        # Restarted: the ticker only checks the core's timeline (starvation, motion_finished), which a crash leaves
        # intact, so a fresh run picks up where the last one stopped.
        self.supervisor.spawn("bridge-ticker", self._ticker, TaskPolicy.RESTART)
        log.info("motion on udp %s:%d, state on udp %s:%d", motion.host, motion.port, state.host, state.port)

    async def _ticker(self) -> None:
        while True:
            await asyncio.sleep(self.config.bridge.tick_s)
            self.execute(self.core.on_tick(time.monotonic_ns()))

    async def stop(self) -> None:
        await self.supervisor.stop()
        for transport in self._transports:
            transport.close()
        self.tracer.close()

    def _refused(self, code: str) -> None:
        """A peer or frame the control endpoint refused before parsing (unauthorized, binary)."""
        self.metrics.control_errors.inc()
        self.metrics.events.labels(kind=f"control_refused_{code}").inc()

    def on_control_text(self, raw: str, outbox: Outbox) -> None:
        try:
            message = parse(TO_BRIDGE, raw, self.config.bridge.max_control_message_bytes)
        except ProtocolError as exc:
            self.metrics.control_errors.inc()
            log.warning("refused control message: %s", exc)
            self.connections.offer(outbox, encode(exc.to_message()))
            return
        if isinstance(message, ErrorMessage):
            log.warning("peer reported an error: %s %s", message.code, message.message)
            return
        owner = self.connections.peer_id(outbox)
        self.execute(self.core.on_control(message, time.monotonic_ns(), owner), reply=outbox)

    def on_control_closed(self, owner: int) -> None:
        self.execute(self.core.on_disconnect(owner, time.monotonic_ns()))

    def stats(self) -> dict[str, object]:
        return {"counters": dict(self.core.counters), "gate_rejected": dict(self.core.gate.rejected)}

    def health(self) -> dict[str, object]:
        active = self.core.gate.active
        return {
            "active_response": None if active is None else active.response_id,
            "accepted": self.core.gate.accepted,
            "rejected": sum(self.core.gate.rejected.values()),
        }


def build_app(config: MiraConfig) -> FastAPI:
    registry = CollectorRegistry()
    bridge = ExecutionBridge(config, registry)
    app = create_app(
        "bridge",
        registry,
        health=bridge.health,
        on_start=bridge.start,
        on_stop=bridge.stop,
        stats=bridge.stats,
        supervisor=bridge.supervisor,
    )

    @app.websocket("/v1/control")
    async def control(websocket: WebSocket) -> None:
        closed = bridge.supervisor.guard("bridge-control-close", bridge.on_control_closed)
        await bridge.connections.serve(websocket, bridge.on_control_text, closed)

    return app


def main(config: MiraConfig) -> None:
    configure_logging()
    serve(build_app(config), config.services.bridge, config.services.request_deadline_s)
