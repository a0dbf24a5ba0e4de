"""The controller obeys the bridge only: a command under the producers' motion key is refused."""

from __future__ import annotations

import time

from prometheus_client import CollectorRegistry

from mira_common.config import load_config
from mira_common.robot import load_robot
from mira_common.udp import Packet, PacketKind, UdpCodec, controller_key
from services.bridge.core import BridgeCore
from services.sim.server import SimulatedController


def move_to() -> Packet:
    robot = load_robot()
    now = time.monotonic_ns()
    return Packet(PacketKind.MOVE_TO, bytes(range(16)), 1, 1, now, now + 300_000_000, robot.home)


def counted(registry: CollectorRegistry, name: str, **labels: str) -> float:
    return registry.get_sample_value(name, labels) or 0.0


def test_a_move_to_under_the_motion_key_is_rejected_and_the_bridges_is_accepted() -> None:
    config = load_config(udp={"key": "a-deployment-secret"})
    registry = CollectorRegistry()
    sim = SimulatedController(config, load_robot(), registry)
    producer = UdpCodec(config.udp.key_bytes, load_robot().nq)  # what ROSCO and behavior hold

    sim.datagram_received(producer.encode(move_to()))
    assert counted(registry, "mira_sim_rejected_total", reason="bad_tag") == 1
    assert counted(registry, "mira_sim_datagrams_total", kind="move_to") == 0

    robot = load_robot()  # the bridge's codecs, as services/bridge/server.py builds them
    bridge = BridgeCore(
        robot,
        config.bridge,
        producer,
        config.motion.source_rate_hz,
        controller_codec=UdpCodec(config.udp.controller_key_bytes, robot.nq),
    )
    data = bridge.encode_for_sim(move_to())
    assert data is not None
    sim.datagram_received(data)
    assert counted(registry, "mira_sim_datagrams_total", kind="move_to") == 1


def test_the_controller_key_is_derived_per_deployment_or_configured() -> None:
    derived = load_config(udp={"key": "a-deployment-secret"}).udp
    assert derived.controller_key_bytes == controller_key(b"a-deployment-secret")
    assert derived.controller_key_bytes != derived.key_bytes
    other = load_config(udp={"key": "another-secret"}).udp
    assert other.controller_key_bytes != derived.controller_key_bytes
    explicit = load_config(udp={"key": "a-deployment-secret", "controller_key": "bridge-and-sim-only"}).udp
    assert explicit.controller_key_bytes == b"bridge-and-sim-only"
