"""The simulated controller as a real process: UDP commands in, UDP state and WebSocket state out."""

from __future__ import annotations

import json
import socket
import time

import httpx
import numpy as np
import websockets.sync.client

from mira_common.config import DEV_UDP_KEY
from mira_common.robot import load_robot
from mira_common.udp import Packet, PacketKind, UdpCodec, controller_key
from tests.integration.conftest import Deployment

SESSION = bytes(range(16))


def test_move_to_over_udp_reaches_the_target_and_state_streams(deployment: Deployment, start_service) -> None:
    robot = load_robot()
    codec = UdpCodec(controller_key(DEV_UDP_KEY.encode()), robot.nq)  # the test plays the bridge
    state_sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    state_sock.bind(("127.0.0.1", deployment.ports["bridge_state_udp"]))  # where the sim sends state
    state_sock.settimeout(2.0)
    sim = start_service("sim", MIRA_SIM__PHYSICS="kinematic")

    target = robot.home.copy()
    target[9] += 0.4  # left elbow
    now = time.monotonic_ns()
    command = Packet(PacketKind.MOVE_TO, SESSION, 1, 0, now, now + 300_000_000, target)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as tx:
        tx.sendto(codec.encode(command), ("127.0.0.1", deployment.ports["sim_command_udp"]))
        tx.sendto(b"garbage", ("127.0.0.1", deployment.ports["sim_command_udp"]))

    states = []
    deadline = time.monotonic() + 1.5
    while time.monotonic() < deadline:
        packet = codec.decode(state_sock.recv(2048))
        assert isinstance(packet, Packet) and packet.kind is PacketKind.STATE
        states.append(packet)
    state_sock.close()
    rate = len(states) / 1.5
    assert rate >= 50, f"state at {rate:.0f} Hz"
    assert np.allclose(states[-1].joints, target, atol=1e-5)
    assert states[-1].response_id == 1

    with websockets.sync.client.connect(f"ws://127.0.0.1:{deployment.ports['sim']}/v1/state") as ws:
        hello = json.loads(ws.recv(timeout=2))
        assert hello["type"] == "sim_hello" and hello["joint_names"] == list(robot.joint_names)
        ticks = [json.loads(ws.recv(timeout=2))["tick"] for _ in range(10)]
        assert ticks == sorted(ticks) and len(set(ticks)) == 10

    stats = httpx.get(f"{sim.url}/stats").json()
    assert stats["telemetry"]["ticks"] > 250
    assert stats["telemetry"]["self_contacts"] == 0
    assert stats["counters"]["move_to_accepted"] == 1
    metrics = httpx.get(f"{sim.url}/metrics").text
    assert 'mira_sim_rejected_total{reason="too_short"} 1.0' in metrics
