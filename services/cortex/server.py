"""CORTEX's shell: the client WebSocket (`/v1/session`), the web client, health, metrics and `/stats`.

A connection must open with `hello` (and the configured token when one is set, as it must be beyond
loopback). Then binary frames are microphone audio and text frames are control messages. Anything
malformed, too large, of the wrong audio format, or out of order gets an `error` event and the
session goes on; the service never ends because of a client.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import secrets
from collections import Counter
from pathlib import Path
from typing import Any

import websockets
from fastapi import FastAPI, WebSocket, WebSocketDisconnect
from fastapi.staticfiles import StaticFiles
from prometheus_client import CollectorRegistry, Gauge
from prometheus_client import Counter as PromCounter

from mira_common.config import MiraConfig
from mira_common.fleet import resolve_robot
from mira_common.outbox import Closing, Outbox, send_until_closed
from mira_common.protocol import ProtocolError, encode, parse
from mira_common.protocol.audio_frame import decode_audio_frame
from mira_common.protocol.base import ErrorMessage, new_session_id
from mira_common.protocol.client import CLIENT_MESSAGE, Hello
from mira_common.rejection import Rejection
from mira_common.robot import load_robot
from mira_common.service import TaskMetrics, configure_logging, create_app, serve
from mira_common.tracing import TraceWriter
from services.cortex import heap
from services.cortex.components import Components
from services.cortex.robot_model import robot_model
from services.cortex.session import Session, SessionEnded

log = logging.getLogger("mira.cortex")
WEB_ROOT = Path(__file__).parent / "web"
THREE_BUILD = WEB_ROOT / "node_modules" / "three" / "build"  # npm install (make setup); never a CDN
TOO_MANY_BAD_TOKENS = Closing(1008, "too many bad hello tokens")  # 1008: policy violation
NO_HELLO = Closing(1008, "no hello in time")
BUSY = Closing(1013, "busy: too many sessions")  # 1013: try again later
UNKNOWN_ROBOT = Closing(1008, "unknown robot")


class CortexService:
    def __init__(self, config: MiraConfig, registry: CollectorRegistry) -> None:
        self.config = config
        self.components: Components | None = None
        self.sessions: dict[str, Session] = {}
        self.tracer = TraceWriter(Path(config.tracing.runs_dir), "cortex", config.tracing.enabled)
        self.counters: Counter[str] = Counter()
        self.refusals = PromCounter(
            "mira_cortex_refused", "client input refused, by reason", ["code"], registry=registry
        )
        self.active = Gauge("mira_cortex_sessions", "open client sessions", registry=registry)
        self.task_metrics = TaskMetrics(registry)  # shared by every session's supervisor
        self.load_error = ""

    async def start(self) -> None:
        try:
            self.components = await asyncio.to_thread(Components.build, self.config)
            heap.freeze()  # the models live as long as the service: the collector need not walk them again
            log.info("components ready: %s", self.components.describe())
        except Exception as exc:  # reported by /healthz; the service stays up to say why
            self.load_error = f"{type(exc).__name__}: {exc}"
            log.exception("CORTEX components failed to load")

    async def stop(self) -> None:
        for session in list(self.sessions.values()):
            await session.close()
        if self.components is not None:
            self.components.shutdown()
        self.tracer.close()

    def health(self) -> dict[str, Any]:
        if self.components is None:
            return {"healthy": False, "error": self.load_error or "loading models"}
        # Keyed by the session's place, not its id: /healthz is open to any local process (see `stats`).
        failed = {
            f"session {index}/{task}": reason
            for index, s in enumerate(self.sessions.values())
            for task, reason in s.supervisor.failed.items()
        }
        health = {"sessions": len(self.sessions), **self.components.describe()}
        return {**health, "healthy": False, "failed_tasks": failed} if failed else health

    def stats(self) -> dict[str, Any]:
        """Counters only: `/stats` is open to any local process, and a session id is what a client's messages
        (and a forged control message) name, so the sessions are listed without theirs."""
        return {
            "service": dict(self.counters),
            "workers": self.components.workers() if self.components is not None else {},
            "sessions": [
                {
                    "robot": s.robot,
                    "controller": dict(s.controller.counters),
                    "listener": dict(s.listener.counters),
                    "session": dict(s.counters),
                    "links": {name: {"up": link.up, **link.counters} for name, link in s.links.items()},
                }
                for s in self.sessions.values()
            ],
        }

    # --- one client connection ------------------------------------------------------------------

    async def serve_client(self, websocket: WebSocket) -> None:
        await websocket.accept()
        counters: Counter[str] = Counter()
        channel = Outbox(self.config.cortex.outbox_messages, lambda kind: counters.update([f"client_{kind}_dropped"]))
        sender = asyncio.create_task(send_until_closed(websocket, channel))
        session: Session | None = None
        try:
            limits = self.config.cortex
            try:
                hello = await asyncio.wait_for(self._await_hello(websocket, channel), limits.hello_timeout_s)
            except TimeoutError:
                self._refuse(channel, "hello_timeout", f"no valid `hello` within {limits.hello_timeout_s:g} s")
                channel.finish(NO_HELLO)
                return
            if hello is None:
                return
            robot = resolve_robot(tuple(self.config.services.fleet()), hello.robot)
            if isinstance(robot, Rejection):  # checked after the token: a guesser learns no robot names
                self._refuse(channel, robot.reason, robot.detail)
                log.warning("refused a session: %s", robot)
                channel.finish(UNKNOWN_ROBOT)
                return
            if self.components is None:
                channel.offer(encode(ErrorMessage(code="not_ready", message=self.health().get("error", ""))))
                return
            # Checked after the hello (and its token): an unauthenticated peer learns nothing about the load.
            # No await between this check and the insertion below, so concurrent hellos cannot overshoot it.
            if len(self.sessions) >= limits.max_sessions:
                self._refuse(channel, "busy", f"{len(self.sessions)} sessions open, cortex.max_sessions allows no more")
                log.warning("refused a session: %d open (cortex.max_sessions)", len(self.sessions))
                channel.finish(BUSY)
                return
            session_id = new_session_id()
            session = Session(
                session_id,
                self.config,
                self.components,
                channel,
                hello.capabilities,
                hello.input_audio,
                hello.playout_delay_ms,
                robot,
                self.tracer,
                counters,
                self.task_metrics,
            )
            self.sessions[session_id] = session
            self.active.set(len(self.sessions))
            session.start()
            log.info(
                "session %s: client %r, robot %s, capabilities %s", session_id, hello.client, robot, hello.capabilities
            )
            await self._receive(websocket, session)
        except (WebSocketDisconnect, SessionEnded):
            pass
        finally:
            if session is not None:
                await session.close()
                self.sessions.pop(session.session_id, None)
                self.active.set(len(self.sessions))
                await asyncio.to_thread(heap.release)  # what the session held goes back to the OS (heap.py)
            channel.finish()  # the last events (an error, a response's end), then close
            with contextlib.suppress(TimeoutError, asyncio.CancelledError):
                await asyncio.wait_for(sender, self.config.cortex.client_drain_ms / 1000)

    async def _await_hello(self, websocket: WebSocket, channel: Outbox) -> Hello | None:
        """The client's `hello`, or None when it left or guessed the token `cortex.max_bad_tokens` times."""
        bad_tokens = 0
        while True:
            received = await websocket.receive()
            if received["type"] == "websocket.disconnect":
                return None
            text = received.get("text")
            if text is None:
                self._refuse(channel, "hello_required", "send `hello` before any audio")
                continue
            try:
                message = parse(CLIENT_MESSAGE, text, self.config.cortex.max_message_bytes)
            except ProtocolError as exc:
                self._refuse(channel, exc.code, str(exc))
                continue
            if not isinstance(message, Hello):
                self._refuse(channel, "hello_required", f"`{message.type}` before `hello`")
                continue
            expected = self.config.cortex.auth_token.get_secret_value()
            if expected and not secrets.compare_digest((message.token or "").encode(), expected.encode()):
                self._refuse(channel, "bad_token", "the hello token is missing or wrong")
                bad_tokens += 1
                if bad_tokens >= self.config.cortex.max_bad_tokens:  # a guesser gets a few tries per connection
                    self.counters["closed_bad_tokens"] += 1
                    self.refusals.labels(code="too_many_bad_tokens").inc()
                    log.warning("closed a client after %d bad hello tokens", bad_tokens)
                    channel.finish(TOO_MANY_BAD_TOKENS)
                    return None
                continue
            return message

    async def _receive(self, websocket: WebSocket, session: Session) -> None:
        limit = self.config.cortex.max_message_bytes
        while True:
            received = await websocket.receive()
            if received["type"] == "websocket.disconnect":
                return
            data = received.get("bytes")
            if data is None:
                session.on_text(received.get("text") or "")
                continue
            if len(data) > limit:
                self._refuse(session.client, "too_large", f"binary frame of {len(data)} bytes exceeds {limit}")
                continue
            frame = decode_audio_frame(data)
            if isinstance(frame, Rejection):
                self._refuse(session.client, f"bad_audio_{frame.reason}", frame.detail)
                continue
            session.on_audio(frame)

    def _refuse(self, channel: Outbox, code: str, message: str) -> None:
        self.refusals.labels(code=code).inc()
        self.counters[f"refused_{code}"] += 1
        channel.offer(encode(ErrorMessage(code=code, message=message)))


def build_app(config: MiraConfig) -> FastAPI:
    registry = CollectorRegistry()
    service = CortexService(config, registry)
    app = create_app(
        "cortex", registry, health=service.health, on_start=service.start, on_stop=service.stop, stats=service.stats
    )

    @app.websocket("/v1/session")
    async def session(websocket: WebSocket) -> None:
        await service.serve_client(websocket)

    mount_web_client(app, config)
    app.state.service = service
    return app


def mount_web_client(app: FastAPI, config: MiraConfig) -> None:
    """The browser client at `/`, three.js from npm at `/vendor/three/`, the robot and its live state."""
    model = robot_model(load_robot())

    @app.get("/v1/robot")
    def robot() -> dict[str, Any]:
        return model

    @app.websocket("/v1/robot/state")
    async def robot_state(websocket: WebSocket, robot: str | None = None) -> None:
        """A robot's simulator state stream (`?robot=NAME`, default the first), relayed: the page needs only
        CORTEX's address."""
        await websocket.accept()
        fleet = config.services.fleet()
        name = resolve_robot(tuple(fleet), robot)
        if isinstance(name, Rejection):
            log.info("robot state relay refused: %s", name)
            await websocket.close(code=1008, reason=name.reason)
            return
        url = f"{fleet[name].sim.ws_url}/v1/state"
        try:
            async with websockets.connect(url) as sim:
                async for message in sim:
                    await websocket.send_text(message)
        except (OSError, websockets.ConnectionClosed) as exc:
            log.info("robot state relay from %s ended: %s", url, exc)
            with contextlib.suppress(RuntimeError, WebSocketDisconnect):
                await websocket.close(code=1011, reason="simulator unavailable")
        except WebSocketDisconnect:
            pass

    if THREE_BUILD.is_dir():
        app.mount("/vendor/three", StaticFiles(directory=THREE_BUILD), name="three")
    else:
        log.warning("three.js is not installed (%s): the web client has no 3D view; run `make setup`", THREE_BUILD)
    app.mount("/", StaticFiles(directory=WEB_ROOT, html=True), name="web")


def main(config: MiraConfig) -> None:
    configure_logging()
    serve(build_app(config), config.services.cortex, config.services.request_deadline_s)
