"""The bridge and the simulated controller as real processes on loopback UDP."""

from __future__ import annotations

import json
import random
import socket
import time

import httpx
import numpy as np
import websockets.sync.client

from mira_common.config import DEV_UDP_KEY
from mira_common.protocol.base import new_session_id, session_id_bytes
from mira_common.robot import load_robot
from mira_common.udp import Packet, PacketKind, UdpCodec
from tests.integration.conftest import Deployment, service_auth

SOURCE_DT = 1 / 30


class Producer:
    """Plays the part of ROSCO / the behavior service: frames of one response over UDP."""

    def __init__(self, deployment: Deployment, session_id: str, response_id: int) -> None:
        self.robot = load_robot()
        self.codec = UdpCodec(DEV_UDP_KEY.encode(), self.robot.nq)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.target = ("127.0.0.1", deployment.ports["bridge_motion_udp"])
        self.session = session_id_bytes(session_id)
        self.response_id = response_id
        self.seq = 0

    def send(self, q: np.ndarray, play_ns: int) -> None:
        packet = Packet(PacketKind.FRAME, self.session, self.response_id, self.seq, time.monotonic_ns(), play_ns, q)
        self.seq += 1
        self.sock.sendto(self.codec.encode(packet), self.target)

    def wave(self, k: int) -> np.ndarray:
        q = self.robot.home.copy()
        q[19] += 0.4 * np.sin(2 * np.pi * 0.5 * k * SOURCE_DT)  # right shoulder
        q[22] += 0.3 * np.sin(2 * np.pi * 1.0 * k * SOURCE_DT)  # right elbow
        return q


def control(ws: websockets.sync.client.ClientConnection, message: dict) -> dict:
    ws.send(json.dumps(message))
    while True:
        reply = json.loads(ws.recv(timeout=5))
        if reply["type"] in ("bridge_ack", "error"):
            return reply


def test_stream_then_abort_no_frame_of_the_aborted_response_reaches_the_controller(
    deployment: Deployment, start_service
) -> None:
    sim = start_service("sim", MIRA_SIM__PHYSICS="kinematic")
    bridge = start_service("bridge")
    session = new_session_id()
    producer = Producer(deployment, session, response_id=1)
    with websockets.sync.client.connect(
        f"ws://127.0.0.1:{deployment.ports['bridge']}/v1/control", additional_headers=service_auth("bridge")
    ) as ws:
        ack = control(ws, {"type": "bridge_open", "session_id": session, "response_id": 1, "kind": "speak"})
        assert ack["ok"], ack
        start = time.monotonic_ns() + 50_000_000
        for k in range(45):  # 1.5 s of motion, sent in real time
            producer.send(producer.wave(k), start + int(k * SOURCE_DT * 1e9))
            time.sleep(SOURCE_DT)
        before = httpx.get(f"{sim.url}/stats").json()["counters"]
        ack = control(ws, {"type": "bridge_abort", "session_id": session, "response_id": 1})
        assert ack["ok"], ack
        events = []
        deadline = time.monotonic() + 3
        while time.monotonic() < deadline and "motion_halted" not in [e.get("event") for e in events]:
            events.append(json.loads(ws.recv(timeout=3)))
        assert "motion_halted" in [e.get("event") for e in events]
        for k in range(45, 90):  # the producer did not hear about the abort and keeps sending
            producer.send(producer.wave(k), start + int(k * SOURCE_DT * 1e9))
        time.sleep(0.3)
        # Bad control input gets an error reply and the channel goes on.
        assert control(ws, {"type": "bridge_open", "session_id": "nope"})["code"] == "invalid_message"
        ws.send("{not json")
        assert json.loads(ws.recv(timeout=5))["code"] == "malformed_json"
        ack = control(ws, {"type": "bridge_end", "session_id": session, "response_id": 1})
        assert ack["ok"] and ack["reason"] == "already closed"
    after = httpx.get(f"{sim.url}/stats").json()["counters"]
    bridge_stats = httpx.get(f"{bridge.url}/stats").json()["counters"]
    assert after.get("frame_accepted", 0) == before.get("frame_accepted", 0), (
        "a frame of the aborted response reached the controller"
    )
    assert bridge_stats["stale_rejected"] == 45
    assert bridge_stats["frames_forwarded"] >= 40
    assert after["abort_accepted"] == 1
    telemetry = httpx.get(f"{sim.url}/stats").json()["telemetry"]
    assert telemetry["self_contacts"] == 0
    assert telemetry["max_step_ratio"] <= 1.0 + 1e-9
    bridge.stop()  # flushes the trace file
    trace = (deployment.runs_dir / "traces" / session / "bridge.jsonl").read_text().splitlines()
    timing = {"motion_delay", "motion_sync"}  # lateness and play-time samples of the stream
    names = [json.loads(line)["name"] for line in trace if json.loads(line)["name"] not in timing]
    assert names == ["abort_cmd_received", "hold_started", "motion_halted"]
    assert "motion_sync" in {json.loads(line)["name"] for line in trace}


def test_ten_thousand_bad_datagrams_are_each_rejected_with_a_counted_reason(
    deployment: Deployment, start_service
) -> None:
    start_service("sim", MIRA_SIM__PHYSICS="kinematic")
    bridge = start_service("bridge")
    robot = load_robot()
    codec = UdpCodec(DEV_UDP_KEY.encode(), robot.nq)
    good = codec.encode(Packet(PacketKind.FRAME, bytes(16), 1, 0, 0, -1, robot.home))
    rng = random.Random(7)
    target = ("127.0.0.1", deployment.ports["bridge_motion_udp"])

    def rejected_so_far() -> tuple[int, dict]:
        counters = httpx.get(f"{bridge.url}/stats").json()["counters"]
        return sum(v for k, v in counters.items() if k.startswith("rejected_")), counters

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as tx:
        # Batches small enough for the receiver's socket buffer (the kernel charges ~1 KiB per small
        # datagram): this test is about the decoder, not about UDP loss under overload.
        for batch in range(100):
            for i in range(100):
                if i % 2:
                    data = bytearray(good)
                    data[rng.randrange(len(data))] ^= rng.randrange(1, 256)
                    payload = bytes(data)
                else:
                    payload = rng.randbytes(rng.randrange(0, 300))
                tx.sendto(payload, target)
            deadline = time.monotonic() + 5
            while rejected_so_far()[0] < 100 * (batch + 1) and time.monotonic() < deadline:
                time.sleep(0.01)
    rejected, counters = rejected_so_far()
    assert rejected == 10_000, counters
    assert counters.get("frames_forwarded", 0) == 0
    assert httpx.get(f"{bridge.url}/healthz").status_code == 200
