"""The simulated controller's shell: the 250 Hz loop, UDP commands and state, the viewer WebSocket.

The loop runs on absolute deadlines (tick k is due at t0 + k·dt); a tick that comes too late is
counted as missed and the loop skips to the next due tick instead of running ticks back to back.
"""

from __future__ import annotations

import asyncio
import logging
import math
import time
from dataclasses import asdict

import numpy as np
from fastapi import FastAPI, Request, WebSocket, WebSocketDisconnect
from fastapi.responses import JSONResponse
from prometheus_client import CollectorRegistry, Counter, Gauge

from mira_common.collision import SelfCollisionChecker
from mira_common.config import MiraConfig
from mira_common.control_auth import HEADER, check_authorization
from mira_common.protocol import encode
from mira_common.protocol.sim import SimHello, SimState
from mira_common.rejection import Rejection
from mira_common.robot import RobotDescription, load_robot
from mira_common.service import Supervisor, TaskMetrics, TaskPolicy, bind_udp, configure_logging, create_app, serve
from mira_common.tracing import TraceWriter
from mira_common.udp import NO_PLAY_TIME, Packet, PacketKind, UdpCodec
from services.sim.core import ControllerCore
from services.sim.plant import Plant
from services.sim.telemetry import TickTelemetry

log = logging.getLogger("mira.sim")


class SimMetrics:
    def __init__(self, registry: CollectorRegistry) -> None:
        self.datagrams = Counter("mira_sim_datagrams", "command datagrams accepted", ["kind"], registry=registry)
        self.rejected = Counter("mira_sim_rejected", "command datagrams rejected", ["reason"], registry=registry)
        self.ticks = Counter("mira_sim_ticks", "control ticks run", registry=registry)
        self.missed = Counter("mira_sim_missed_ticks", "control ticks skipped (loop late)", registry=registry)
        self.period_p99 = Gauge("mira_sim_period_error_p99_ms", "tick period error p99", registry=registry)
        self.step_ratio = Gauge("mira_sim_max_step_ratio", "largest |dq| / per-tick limit", registry=registry)
        self.tracking = Gauge("mira_sim_tracking_error_rad", "max |q_cmd - q_measured|", registry=registry)
        self.contacts = Counter("mira_sim_self_contacts", "self-contacts seen at ticks", registry=registry)
        self.viewer_drops = Counter("mira_sim_viewer_dropped", "state messages dropped", registry=registry)


class SimulatedController:
    """Owns the core, the plant and the sockets; everything it decides is delegated to the core."""

    def __init__(self, config: MiraConfig, robot: RobotDescription, registry: CollectorRegistry) -> None:
        self.config = config
        self.robot = robot
        self.rate = config.motion.control_rate_hz
        self.dt = 1.0 / self.rate
        # The bridge's key, not the producers': only the bridge's projected commands move the robot.
        self.codec = UdpCodec(config.udp.controller_key_bytes, robot.nq)
        self.plant = Plant(robot, config.sim.physics, self.dt)
        self.checker = SelfCollisionChecker(self.plant.model, robot)
        guard = SelfCollisionChecker(robot.load_model(), robot)
        self.core = ControllerCore(
            robot,
            config.sim,
            self.rate,
            config.motion.source_rate_hz,
            time.monotonic(),
            guard=lambda q: not guard.check(q),
        )
        self.telemetry = TickTelemetry(config.sim.telemetry_window)
        self.metrics = SimMetrics(registry)
        self.tracer = TraceWriter(config.tracing.runs_dir, "sim", config.tracing.enabled)
        self.measured = robot.home.copy()
        self.viewers: set[asyncio.Queue[str]] = set()
        self._transport: asyncio.DatagramTransport | None = None
        self.supervisor = Supervisor(TaskMetrics(registry), config.supervision, log)

    # --- UDP ---------------------------------------------------------------------------------

    def datagram_received(self, data: bytes) -> None:
        result = self.codec.decode(data)
        if isinstance(result, Rejection):
            self.metrics.rejected.labels(reason=result.reason).inc()
            log.debug("rejected datagram: %s", result)
            return
        self.core.on_packet(result, time.monotonic())
        self.metrics.datagrams.labels(kind=result.kind.name.lower()).inc()

    def _send_state(self, tick: int) -> None:
        if self._transport is None:
            return
        session, response = self.core.active or (bytes(16), 0)
        # The state's seq is the tick, which outgrows a u32 after 199 days at 250 Hz: it wraps, as the bridge
        # does not order states by seq (it uses emit_ns).
        seq = tick % 2**32
        packet = Packet(PacketKind.STATE, session, response, seq, time.monotonic_ns(), NO_PLAY_TIME, self.measured)
        data = self.codec.try_encode(packet)
        if isinstance(data, Rejection):  # a non-finite measured pose: counted, never sent
            self.metrics.rejected.labels(reason=f"unsendable_{data.reason}").inc()
            return
        target = self.config.services.bridge_state_udp
        self._transport.sendto(data, (target.host, target.port))

    # --- the loop ----------------------------------------------------------------------------

    async def run_loop(self) -> None:
        udp_every = max(1, round(self.rate / self.config.sim.state_udp_rate_hz))
        ws_every = max(1, round(self.rate / self.config.sim.state_ws_rate_hz))
        spin_s = self.config.sim.spin_before_tick_ms / 1e3
        t0 = time.monotonic()
        tick = 0
        while True:
            due = t0 + tick * self.dt
            # The selector wakes up to ~1 ms late (millisecond timeouts, rounded up): sleep until shortly
            # before the deadline, then spin the rest.
            delay = due - time.monotonic() - spin_s
            if delay > 0:
                await asyncio.sleep(delay)
            while (now := time.monotonic()) < due:
                pass
            late_by = now - due
            if late_by > self.dt:  # skip the ticks that are already past; never run them back to back
                skipped = math.floor(late_by / self.dt)
                self.telemetry.record_missed(skipped)
                self.metrics.missed.inc(skipped)
                tick += skipped
                due = t0 + tick * self.dt
            result = self.core.tick(now)
            if result.trace is not None:
                self.tracer.record(result.trace)
            self.measured = self.plant.apply(result.q)
            contacts = len(self.checker.check(self.measured))
            tracking = float(np.max(np.abs(result.q - self.measured)))
            self.telemetry.record(now - due, result.max_step_ratio, result.step_limited, tracking, contacts)
            self.metrics.ticks.inc()
            self.metrics.contacts.inc(contacts)
            if tick % udp_every == 0:
                self._send_state(tick)
            if tick % ws_every == 0:
                self._publish_viewers(tick, now)
            if tick % round(self.rate) == 0:
                self._refresh_gauges()
            tick += 1

    def _refresh_gauges(self) -> None:
        snap = self.telemetry.snapshot()
        self.metrics.period_p99.set(snap.period_error_p99_ms)
        self.metrics.step_ratio.set(snap.max_step_ratio)
        self.metrics.tracking.set(snap.tracking_error_max_rad)

    def _publish_viewers(self, tick: int, now: float) -> None:
        if not self.viewers:
            return
        message = encode(
            SimState(
                t_ns=int(now * 1e9),
                tick=tick,
                q=tuple(float(x) for x in self.measured),
                mode=self.core.mode.value,
            )
        )
        for queue in self.viewers:
            if queue.full():
                queue.get_nowait()
                self.metrics.viewer_drops.inc()
            queue.put_nowait(message)

    def hello(self) -> SimHello:
        return SimHello(
            robot=self.robot.name,
            joint_names=self.robot.joint_names,
            control_rate_hz=self.rate,
            state_rate_hz=self.config.sim.state_ws_rate_hz,
        )

    def stats(self) -> dict[str, object]:
        return {
            "telemetry": asdict(self.telemetry.snapshot()),
            "mode": self.core.mode.value,
            "counters": dict(self.core.counters),
        }

    # --- lifecycle ---------------------------------------------------------------------------

    async def start(self) -> None:
        endpoint = self.config.services.sim_command_udp
        self._transport = await bind_udp(endpoint, self.supervisor.guard("sim-command-udp", self.datagram_received))
        # Fatal, not restarted: the control loop of a robot that crashed mid-tick left the plant and the spline
        # in a state nothing has checked, and a restart would command the robot from it. Stopped, the plant
        # holds its last command (a servo holds position) and /healthz turns 503 with the reason, for the
        # operator or the launcher to restart the process — the fail-safe a real controller takes.
        self.supervisor.spawn("sim-loop", self.run_loop, TaskPolicy.FATAL)
        log.info("controller at %.0f Hz, commands on udp %s:%d", self.rate, endpoint.host, endpoint.port)

    async def stop(self) -> None:
        await self.supervisor.stop()
        if self._transport is not None:
            self._transport.close()
        self.tracer.close()


def build_app(config: MiraConfig) -> FastAPI:
    registry = CollectorRegistry()
    sim = SimulatedController(config, load_robot(), registry)
    app = create_app(
        "sim",
        registry,
        health=lambda: {"mode": sim.core.mode.value, "ticks": sim.telemetry.ticks},
        on_start=sim.start,
        on_stop=sim.stop,
        stats=sim.stats,
        supervisor=sim.supervisor,
    )

    refused = Counter("mira_sim_http_refused", "HTTP requests refused, by reason", ["reason"], registry=registry)

    @app.post("/stats/reset", response_model=None)
    def reset_stats(request: Request) -> dict[str, object] | JSONResponse:
        """Start a fresh telemetry window (benchmarks measure one phase at a time).

        It changes what `/stats` reports, so, unlike reading it, it takes the sim's credential."""
        if not check_authorization(config.udp.key_bytes, "sim", request.headers.get(HEADER)):
            refused.labels(reason="unauthorized").inc()
            log.warning("refused POST /stats/reset without a valid credential")
            return JSONResponse({"error": "unauthorized", "message": "missing or bad credential"}, status_code=401)
        sim.telemetry = TickTelemetry(config.sim.telemetry_window)
        return sim.stats()

    @app.websocket("/v1/state")
    async def state_stream(websocket: WebSocket) -> None:
        await websocket.accept()
        queue: asyncio.Queue[str] = asyncio.Queue(maxsize=config.sim.viewer_queue_messages)
        sim.viewers.add(queue)
        try:
            await websocket.send_text(encode(sim.hello()))
            while True:
                await websocket.send_text(await queue.get())
        except WebSocketDisconnect:
            pass
        finally:
            sim.viewers.discard(queue)

    return app


def main(config: MiraConfig) -> None:
    configure_logging()
    serve(build_app(config), config.services.sim, config.services.request_deadline_s)
