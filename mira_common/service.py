"""What every service shell shares: process set-up, `/healthz`, Prometheus `/metrics`, serving, supervised tasks."""

from __future__ import annotations

import asyncio
import contextlib
import logging
import socket
import time
from collections.abc import AsyncIterator, Awaitable, Callable, Coroutine
from contextlib import asynccontextmanager
from enum import StrEnum
from typing import Any, TypeVar

import uvicorn
from fastapi import FastAPI, Response
from fastapi.responses import JSONResponse
from prometheus_client import CONTENT_TYPE_LATEST, CollectorRegistry, Counter, generate_latest

from mira_common.config import Endpoint, RestartConfig, ServicesConfig
from mira_common.rejection import Rejection
from mira_common.request_deadline import with_request_deadline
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
    supervisor: Supervisor | None = None,
) -> FastAPI:
    """A FastAPI app with `/healthz` (JSON, 200 when healthy, 503 otherwise), `/metrics` and, given `stats`, `/stats`.

    `on_start`/`on_stop` run inside the server's event loop, before it serves and after it stops. Given the
    service's `supervisor`, a background task it gave up on makes `/healthz` 503 and names it, with the reason.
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
        if supervisor is not None:
            tasks = supervisor.health()
            healthy = healthy and bool(tasks.pop("healthy"))
            details.update(tasks)
        body = {"service": service, "healthy": healthy, "uptime_s": round(time.monotonic() - started, 3)}
        body.update(details)
        return JSONResponse(body, status_code=200 if healthy else 503)

    @app.get("/metrics")
    def metrics() -> Response:
        return Response(generate_latest(registry), media_type=CONTENT_TYPE_LATEST)

    if stats is not None:
        app.get("/stats")(stats)  # the service's counters as JSON, for people and `mira <service> stats`
    return app


def serve(app: FastAPI, endpoint: Endpoint, request_deadline_s: float, log_level: str = "warning") -> None:
    """Run the app until SIGINT/SIGTERM (uvicorn handles both and shuts down gracefully); a connection that has
    not sent its first request within `request_deadline_s` is closed."""
    http = with_request_deadline(request_deadline_s)
    uvicorn.run(app, host=endpoint.host, port=endpoint.port, log_level=log_level, lifespan="on", http=http)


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

    Packets sent before `open()` or after `close()` are dropped (the service is starting or stopping). A packet
    the codec refuses (a value its header cannot hold) is dropped, logged and reported to `on_reject(reason)`:
    never a `struct.error` in the loop that sends it."""

    def __init__(self, codec: UdpCodec, bridge: Endpoint, on_reject: Callable[[str], None] = lambda reason: None):
        self.codec = codec
        self.address = (bridge.host, bridge.port)
        self.on_reject = on_reject
        self._tx: asyncio.DatagramTransport | None = None

    async def open(self) -> None:
        self._tx = await udp_sender()

    def send(self, packet: Packet) -> None:
        data = self.codec.try_encode(packet)
        if isinstance(data, Rejection):
            logging.getLogger("mira.motion").error("motion datagram not sent (%s): %s", data, packet)
            self.on_reject(data.reason)
        elif self._tx is not None:
            self._tx.sendto(data, self.address)

    def close(self) -> None:
        if self._tx is not None:
            self._tx.close()
            self._tx = None


class FleetSender:
    """A `MotionSender` to each configured robot's bridge, by name: where a response's frames go is the
    receiver's configuration only (a message names a robot, never an address)."""

    def __init__(self, services: ServicesConfig, codec: UdpCodec, on_reject: Callable[[str], None]) -> None:
        self.senders = {
            name: MotionSender(codec, robot.bridge_motion_udp, on_reject) for name, robot in services.fleet().items()
        }

    @property
    def robots(self) -> tuple[str, ...]:
        return tuple(self.senders)

    async def open(self) -> None:
        for sender in self.senders.values():
            await sender.open()

    def send(self, robot: str, packet: Packet) -> None:
        self.senders[robot].send(packet)

    def close(self) -> None:
        for sender in self.senders.values():
            sender.close()


# --- supervised background tasks ---------------------------------------------------------------------


class TaskPolicy(StrEnum):
    """What a crash of a long-lived task leads to (besides the log line with the exception and the counter)."""

    RESTART = "restart"  # restart after a back-off; given up, and /healthz 503, after repeated crashes in a row
    FATAL = "fatal"  # not restarted: /healthz turns 503 at once, with the reason


class TaskMetrics:
    """The supervision counters in one service's registry (made once per registry, shared by its supervisors)."""

    def __init__(self, registry: CollectorRegistry) -> None:
        crashes = "background tasks and callbacks that raised (or returned), by task"
        self.crashes = Counter("mira_task_crashes", crashes, ["task"], registry=registry)
        restarts = "crashed background tasks restarted, by task"
        self.restarts = Counter("mira_task_restarts", restarts, ["task"], registry=registry)


T = TypeVar("T")
TaskBody = Callable[[], Coroutine[Any, Any, None]]


class Supervisor:
    """Runs a shell's long-lived asyncio tasks so that none ends silently.

    An unsupervised task that raises just stops: asyncio keeps the exception until the task is collected, so
    the service stays up, `/healthz` says 200, and whatever the loop did (ROSCO's scheduler: every co-speech
    turn's motion) no longer happens. Here each crash is logged with its exception and counted
    (`mira_task_crashes_total{task}`); then, by the task's `TaskPolicy`, it is restarted after a back-off
    (`RestartConfig.delay_s`, reset once it ran `stable_after_s`) or given up, which `health()` reports: at
    `max_crashes` crashes in a row, or at once for FATAL. `on_crash` lets the
    owner drop what the crashed run was working on before the restart, so one bad item cannot crash every run.
    """

    def __init__(
        self,
        metrics: TaskMetrics,
        config: RestartConfig,
        logger: logging.Logger | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.metrics = metrics
        self.config = config
        self.log = logger or logging.getLogger("mira.supervisor")
        self.clock = clock
        self.tasks: dict[str, asyncio.Task[None]] = {}
        self.failed: dict[str, str] = {}  # task → why it was given up

    def spawn(
        self,
        name: str,
        body: TaskBody,
        policy: TaskPolicy = TaskPolicy.RESTART,
        on_crash: Callable[[BaseException], None] | None = None,
    ) -> None:
        """Run `body()` as the long-lived task `name` (it should never return) under `policy`."""
        if name in self.tasks:
            raise ValueError(f"a task named {name!r} is already supervised")
        self.tasks[name] = asyncio.create_task(self._supervise(name, body, policy, on_crash), name=name)

    async def _supervise(
        self, name: str, body: TaskBody, policy: TaskPolicy, on_crash: Callable[[BaseException], None] | None
    ) -> None:
        in_a_row = 0
        while True:
            started = self.clock()
            try:
                await body()
                error: BaseException = RuntimeError("returned: a long-lived task must not end")
            except asyncio.CancelledError:
                raise
            except Exception as exc:
                error = exc
            reason = f"{type(error).__name__}: {error}"
            self.metrics.crashes.labels(task=name).inc()
            self.log.error("task %s crashed: %s", name, reason, exc_info=error)
            if on_crash is not None:
                try:
                    on_crash(error)
                except Exception:
                    self.log.exception("task %s: its crash handler failed too", name)
            if self.clock() - started >= self.config.stable_after_s:
                in_a_row = 0  # it ran long enough: this crash is a first one, not part of a loop
            in_a_row += 1
            if policy is TaskPolicy.FATAL or self.config.gives_up(in_a_row):
                why = "not restarted" if policy is TaskPolicy.FATAL else f"given up after {in_a_row} crashes in a row"
                self.failed[name] = f"{reason} ({why})"
                self.log.critical("task %s stopped for good (%s): /healthz reports it", name, why)
                return
            self.metrics.restarts.labels(task=name).inc()
            backoff = self.config.delay_s(in_a_row)
            self.log.warning("task %s restarts in %.3g s (crash %d in a row)", name, backoff, in_a_row)
            await asyncio.sleep(backoff)

    def guard(self, name: str, callback: Callable[[T], None]) -> Callable[[T], None]:
        """`callback` for an event source that must outlive any one event (a UDP receiver): what it raises is
        logged and counted like a task's crash, and the next event is handled as usual."""

        def guarded(item: T) -> None:
            try:
                callback(item)
            except Exception as exc:
                self.metrics.crashes.labels(task=name).inc()
                self.log.error("%s failed: %s: %s", name, type(exc).__name__, exc, exc_info=exc)

        return guarded

    def health(self) -> dict[str, Any]:
        """`healthy` is False once a task was given up; `failed_tasks` says which and why."""
        if not self.failed:
            return {"healthy": True}
        return {"healthy": False, "failed_tasks": dict(self.failed)}

    async def stop(self) -> None:
        """Cancel every task and wait until each has stopped."""
        await cancel_tasks(list(self.tasks.values()))
        self.tasks.clear()


async def cancel_tasks(tasks: list[asyncio.Task[None]]) -> None:
    """Cancel a shell's background loops and wait until each has stopped."""
    for task in tasks:
        task.cancel()
        with contextlib.suppress(asyncio.CancelledError):
            await task
