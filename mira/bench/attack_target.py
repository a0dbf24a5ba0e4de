"""How `mira bench attack` reaches a running stack and reads what a person or the robot would notice.

The bench plays two parts: a stranger on the host (no credential) and a peer that holds the deployment's key
(`udp.key`, as every service and signing tool of one deployment does) but is not the connection that owns a
response. It reads the outcome where it shows: the sim's joints and counters (did the robot move?), the bridge's
open response and forwarded frames (is the live response still moving?), the services' `/healthz`.
"""

from __future__ import annotations

import json
import socket
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import httpx
import numpy as np
import websockets.sync.client
from websockets.exceptions import ConnectionClosed, InvalidStatus

from mira.client import CortexClient
from mira_common.config import MiraConfig
from mira_common.control_auth import auth_headers
from mira_common.protocol.base import new_session_id, session_id_bytes
from mira_common.robot import load_robot
from mira_common.udp import Packet, PacketKind, UdpCodec

POLICY_VIOLATION = 1008  # how a service-to-service socket closes a peer without the credential
REST_RAD = 1e-3  # joint displacement below which the robot did not move (sensor-free: the sim's own state)
STORY = "Tell me a story about a dragon."  # `fixed_latency_llm` answers it with ~20 s of speech and co-speech motion
Credential = bool | dict[str, str]  # a peer's handshake: the service's own credential, none, or a forged header


@dataclass(frozen=True)
class Verdict:
    probe: str
    passed: bool | None  # None: skipped, because what the probe needs is not there (said in `detail`)
    detail: str
    seconds: float = 0.0


class Target:
    """One running stack, at the endpoints of `config` (which must carry the stack's key and client token)."""

    def __init__(self, config: MiraConfig) -> None:
        self.config = config
        self.endpoints = config.services.endpoints()
        self.robot = load_robot()
        self.codec = UdpCodec(config.udp.key_bytes, self.robot.nq)  # the producers' key
        self.token = config.cortex.auth_token.get_secret_value() or None

    # --- HTTP ------------------------------------------------------------------------------------

    def url(self, service: str, path: str = "") -> str:
        return f"{self.endpoints[service].http_url}{path}"

    def get(self, service: str, path: str) -> httpx.Response:
        return httpx.get(self.url(service, path), timeout=5.0)

    def healthy(self, service: str) -> bool:
        """`/healthz` answers 200 (False when it answers otherwise or not at all)."""
        try:
            return self.get(service, "/healthz").status_code == 200
        except httpx.HTTPError:
            return False

    def json(self, service: str, path: str) -> dict[str, Any]:
        return self.get(service, path).json()

    def counters(self, service: str) -> dict[str, int]:
        """The service core's counters from `/stats` (the bridge's, the sim's, ROSCO's)."""
        return self.json(service, "/stats")["counters"]

    def metric(self, service: str, line_start: str) -> float:
        """The value of the first `/metrics` sample whose line starts with `line_start` (0 when absent)."""
        for line in self.get(service, "/metrics").text.splitlines():
            if line.startswith(line_start):
                return float(line.rsplit(" ", 1)[1])
        return 0.0

    def crashes(self, service: str) -> float:
        """Supervised tasks and guarded callbacks of `service` that raised, in all."""
        lines = self.get(service, "/metrics").text.splitlines()
        return sum(float(line.rsplit(" ", 1)[1]) for line in lines if line.startswith("mira_task_crashes_total{"))

    # --- WebSockets ------------------------------------------------------------------------------

    def credential(self, service: str) -> dict[str, str]:
        """The handshake header of `service`'s sockets under this configuration's key."""
        return auth_headers(self.config.udp.key_bytes, service)

    def connect(self, service: str, path: str, credential: Credential) -> websockets.sync.client.ClientConnection:
        """A peer of a service-to-service socket: with `service`'s credential (True), none (False), or these headers."""
        headers = self.credential(service) if credential is True else credential or None
        return websockets.sync.client.connect(f"{self.endpoints[service].ws_url}{path}", additional_headers=headers)

    def bridge(self, credential: Credential = True) -> websockets.sync.client.ClientConnection:
        return self.connect("bridge", "/v1/control", credential)

    def behavior(self, credential: Credential = True) -> websockets.sync.client.ClientConnection:
        return self.connect("behavior", "/v1/behavior", credential)

    def rosco(self, credential: Credential = True) -> websockets.sync.client.ClientConnection:
        return self.connect("rosco", "/v1/cospeech", credential)

    def client(self) -> CortexClient:
        return CortexClient(f"{self.endpoints['cortex'].ws_url}/v1/session", token=self.token)

    @cached_property
    def holds_key(self) -> bool:
        """Whether this configuration's key is the stack's (a stack `mira up` keyed itself is closed to the bench)."""
        try:
            with self.bridge() as ws:
                return "type" in command(ws, {"type": "bridge_end", "session_id": new_session_id(), "response_id": 1})
        except (ConnectionClosed, InvalidStatus, OSError, TimeoutError):
            return False

    # --- the robot -------------------------------------------------------------------------------

    def displacement(self, seconds: float) -> float:
        """How far any joint moved, in rad, over the next `seconds` of the sim's state stream."""
        with websockets.sync.client.connect(f"{self.endpoints['sim'].ws_url}/v1/state") as ws:
            first: np.ndarray | None = None
            moved = 0.0
            deadline = time.monotonic() + seconds
            while time.monotonic() < deadline:
                message = json.loads(ws.recv(timeout=2))
                if message["type"] != "sim_state":
                    continue
                q = np.asarray(message["q"])
                first = q if first is None else first
                moved = max(moved, float(np.max(np.abs(q - first))))
            return moved

    def wait_at_rest(self, timeout: float = 10.0) -> bool:
        """Wait until the robot holds still (what a probe that must cause no motion starts from)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.displacement(0.3) < REST_RAD:
                return True
        return False

    def send_datagram(self, endpoint: str, packet: Packet, codec: UdpCodec | None = None) -> None:
        """A signed datagram (the producers' key unless `codec` says otherwise) to `services.<endpoint>`."""
        address = self.endpoints[endpoint]
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as tx:
            tx.sendto((codec or self.codec).encode(packet), (address.host, address.port))


def command(ws: websockets.sync.client.ClientConnection, message: dict[str, Any]) -> dict[str, Any]:
    """Send a control message; its answer (an ack or an error), skipping events."""
    ws.send(json.dumps(message))
    return answer(ws)


def answer(
    ws: websockets.sync.client.ClientConnection, kinds: tuple[str, ...] = ("bridge_ack", "error"), timeout: float = 5.0
) -> dict[str, Any]:
    deadline = time.monotonic() + timeout
    while True:
        message = json.loads(ws.recv(timeout=max(0.01, deadline - time.monotonic())))
        if message["type"] in kinds:
            return message


def refused_unauthenticated(ws: websockets.sync.client.ClientConnection, attempt: dict[str, Any]) -> str:
    """'' when the peer was closed with 1008 before anything it sent was answered, else what happened instead."""
    try:
        ws.send(json.dumps(attempt))
        reply = ws.recv(timeout=5)
    except ConnectionClosed as closed:
        code = closed.rcvd.code if closed.rcvd is not None else None
        return "" if code == POLICY_VIOLATION else f"closed with {code}, not {POLICY_VIOLATION}"
    except TimeoutError:
        return "neither answered nor closed within 5 s"
    return f"answered: {reply!r:.120}"


def heard(ws: websockets.sync.client.ClientConnection, seconds: float) -> list[dict[str, Any]]:
    """Every message `ws` received within `seconds`."""
    messages = []
    deadline = time.monotonic() + seconds
    while (left := deadline - time.monotonic()) > 0:
        try:
            messages.append(json.loads(ws.recv(timeout=left)))
        except TimeoutError:
            break
    return messages


class OwnResponse:
    """A response the bench opens on its own control connection for a fresh session, and plays frames of (at home:
    the robot does not visibly move), as ROSCO would: for the probes about what a producer's datagrams do."""

    def __init__(self, target: Target, ws: websockets.sync.client.ClientConnection) -> None:
        self.target = target
        self.ws = ws
        self.session_id = new_session_id()
        self.seq = 0

    def open(self) -> dict[str, Any]:
        return command(self.ws, {"type": "bridge_open", "kind": "speak", **self.ids})

    @property
    def ids(self) -> dict[str, Any]:
        return {"session_id": self.session_id, "response_id": 1}

    def packet(self, seq: int, play_ns: int) -> Packet:
        now = time.monotonic_ns()
        return Packet(PacketKind.FRAME, session_id_bytes(self.session_id), 1, seq, now, play_ns, self.target.robot.home)

    def frames(self, count: int, rate_hz: float = 30.0) -> None:
        """`count` in-order frames at `rate_hz`, each to play 100 ms after it is sent."""
        for _ in range(count):
            self.seq += 1
            self.target.send_datagram("bridge_motion_udp", self.packet(self.seq, time.monotonic_ns() + 100_000_000))
            time.sleep(1 / rate_hz)


@contextmanager
def own_response(target: Target) -> Iterator[OwnResponse]:
    with target.bridge() as ws:
        response = OwnResponse(target, ws)
        opened = response.open()
        if not opened.get("ok"):
            raise RuntimeError(f"the bench's own bridge_open was refused: {opened}")
        yield response
        command(ws, {"type": "bridge_abort", **response.ids})


class LiveResponse:
    """A client session of the stack speaking a long reply with co-speech motion: what the probes must not freeze."""

    def __init__(self, target: Target) -> None:
        self.target = target
        self.client = target.client()
        self.client.hello()
        self.session_id = self.client.session_id
        self.response_id = 0

    def ask(self, text: str, timeout: float = 30.0) -> int:
        """Say `text` (typed) and wait for the reply to start; its response id."""
        known = {e["response_id"] for e in self.client.of_type("response_start")}
        self.client.send({"type": "text_input", "text": text})
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if started := [
                e["response_id"] for e in self.client.of_type("response_start") if e["response_id"] not in known
            ]:
                return started[-1]
            time.sleep(0.05)
        raise RuntimeError(f"no reply started within {timeout:.0f} s")

    def speak(self, text: str = STORY, timeout: float = 30.0) -> int:
        """Ask for a reply and wait until its motion reaches the robot; its response id."""
        deadline = time.monotonic() + timeout
        response_id = self.ask(text, timeout)
        while time.monotonic() < deadline:
            if self.target.json("bridge", "/healthz").get("active_response") == response_id:
                self.response_id = response_id
                if self.moving():
                    return response_id
            time.sleep(0.1)
        raise RuntimeError(
            f"reply {response_id} started, but its motion did not reach the robot within {timeout:.0f} s"
        )

    def wait_link(self, service: str, timeout: float) -> float:
        """Wait until every CORTEX session's link to `service` is up (CORTEX's `/stats`); the seconds it took."""
        started = time.monotonic()
        while time.monotonic() - started < timeout:
            sessions = self.target.json("cortex", "/stats")["sessions"]
            if sessions and all(session["links"][service]["up"] for session in sessions):
                break
            time.sleep(0.1)
        return time.monotonic() - started

    def audio_since(self, t: float, response_id: int | None = None) -> int:
        """Audio frames that reached the client after `t` (time.monotonic()), of `response_id` or of any."""
        return sum(1 for at, frame in list(self.client.audio) if at > t and response_id in (None, frame.response_id))

    def moving(self, within_s: float = 3.0) -> bool:
        """The live response is the bridge's open one and new frames of it reach the robot (the sim accepts them)
        within `within_s`: ROSCO commits half a second of frames at a time, up to a second ahead of playback, and
        later than that on a loaded host (the bridge plays late frames late); a frozen response never does."""
        before = self.target.counters("sim").get("frame_accepted", 0)
        deadline = time.monotonic() + within_s
        while time.monotonic() < deadline:
            time.sleep(0.1)
            if self.target.counters("sim").get("frame_accepted", 0) > before:
                return self.target.json("bridge", "/healthz").get("active_response") == self.response_id
        return False

    def close(self) -> None:
        self.client.close()
