"""Two robots on one CORTEX, ROSCO and behavior library, as `mira up` starts them: each its own bridge and sim.

Two sessions at once, one per robot, each typed a question (a ROSCO reply) and a greeting (a behavior clip) in
opposite orders. Each robot's bridge forwards its own session's motion and never sees the other's (a datagram of
the other session would be refused there: that bridge never opened its response); each robot's controller plays.
"""

from __future__ import annotations

import json
import socket
import threading
from collections.abc import Iterator
from typing import Any

import httpx
import pytest
import websockets.sync.client
from websockets.exceptions import ConnectionClosed

from mira.bench.sessions import wait_reply
from mira.client import CortexClient
from mira.fake_llm import FakeOpenAI, ScriptedReply
from mira.launcher import running_stack
from mira.remote_backends import config_with
from tests.integration.conftest import Deployment, free_ports

QUESTION, GREETING = "Tell me about the moon.", "Hello!"
ROBOT_FIELDS = {
    "bridge": socket.SOCK_STREAM,
    "bridge_motion_udp": socket.SOCK_DGRAM,
    "bridge_state_udp": socket.SOCK_DGRAM,
    "sim": socket.SOCK_STREAM,
    "sim_command_udp": socket.SOCK_DGRAM,
}


@pytest.fixture
def fake() -> Iterator[FakeOpenAI]:
    rules = [
        ("moon", ScriptedReply(["<motion:speak> The moon ", "is far away. ", "It turns ", "slowly."])),
        ("Hello", ScriptedReply(["<motion:wave> Hello ", "there!"])),
    ]
    with FakeOpenAI(rules=rules) as server:
        yield server


def converse(client: CortexClient, robot: str, lines: tuple[str, ...]) -> None:
    client.hello(robot=robot)
    for asked, text in enumerate(lines, start=1):
        client.send({"type": "text_input", "text": text})
        wait_reply(client, asked, timeout_s=40.0)


def stats(endpoint_url: str) -> dict[str, Any]:
    return httpx.get(f"{endpoint_url}/stats", timeout=2.0).json()


async def test_each_robot_moves_only_with_its_own_session(deployment: Deployment, fake: FakeOpenAI) -> None:
    second = dict(zip(ROBOT_FIELDS, free_ports(list(ROBOT_FIELDS.values())), strict=True))
    env = {
        **deployment.env,
        "MIRA_SERVICES__ROBOTS": json.dumps({"r2": {name: {"port": port} for name, port in second.items()}}),
        "MIRA_ASR__BACKEND": "openai",
        "MIRA_ASR__URL": fake.base_url,
        "MIRA_LLM__BACKEND": "openai",
        "MIRA_LLM__URL": fake.base_url,
        "MIRA_LLM__MODEL": "fake-model",
    }
    config = config_with(env)  # what the services load (this process's own configuration stays as it was)
    fleet = config.services.fleet()
    assert list(fleet) == ["s1", "r2"]
    url = f"{config.services.cortex.ws_url}/v1/session"
    async with running_stack(config, ["sim", "bridge", "behavior", "rosco", "cortex"], env) as launcher:
        assert {"sim-s1", "sim-r2", "bridge-s1", "bridge-r2"} <= set(launcher.children)
        with websockets.sync.client.connect(url) as unknown:
            unknown.send(json.dumps({"type": "hello", "robot": "r3"}))
            refused = json.loads(unknown.recv(timeout=10))
            with pytest.raises(ConnectionClosed):
                unknown.recv(timeout=10)
        first, other = CortexClient(url), CortexClient(url)
        talks = [
            threading.Thread(target=converse, args=(first, "s1", (QUESTION, GREETING))),
            threading.Thread(target=converse, args=(other, "r2", (GREETING, QUESTION))),
        ]
        for talk in talks:
            talk.start()
        for talk in talks:
            talk.join(timeout=90.0)
        bridges = {robot: stats(ends.bridge.http_url) for robot, ends in fleet.items()}
        sims = {robot: stats(ends.sim.http_url) for robot, ends in fleet.items()}
        cortex = stats(config.services.cortex.http_url)
        for client in (first, other):
            client.close()
    assert first.of_type("session")[0]["robot"] == "s1" and other.of_type("session")[0]["robot"] == "r2"
    for client in (first, other):
        routes = [e["route"] for e in client.of_type("cue")]
        assert sorted(routes) == ["behavior", "rosco"], routes
        assert [e["status"] for e in client.of_type("response_end")] == ["completed", "completed"]
    for robot in fleet:
        counters, rejected = bridges[robot]["counters"], bridges[robot]["gate_rejected"]
        assert counters.get("frames_forwarded", 0) > 30, (robot, counters)
        # Another session's datagrams would be `not_active` here, dozens of them: this bridge never opened their
        # response. A frame of its own may beat its response's `bridge_open` (another link) by a hair; and its own
        # older response's last frames, after the next one opened, are `stale_response`.
        assert rejected.get("not_active", 0) <= 2, (robot, rejected)
        assert sims[robot]["counters"].get("frame_accepted", 0) > 30, (robot, sims[robot])
    assert refused["code"] == "unknown_robot" and "configured: s1, r2" in refused["message"]
    assert cortex["service"].get("refused_unknown_robot") == 1, cortex["service"]
    assert sorted(s["robot"] for s in cortex["sessions"]) == ["r2", "s1"]
