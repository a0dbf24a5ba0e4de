"""Probes (issue 32): the service-to-service sockets take only peers with the deployment's credential, a response
answers only to the connection that opened it, and a binary frame on a text-only socket is an error, not a crash."""

from __future__ import annotations

import json
import socket
import time

import httpx
import websockets.sync.client

from mira.bench.attack_target import answer, heard, refused_unauthenticated
from mira.client import CortexClient
from mira.fake_llm import FakeOpenAI
from mira_common.protocol.base import new_session_id
from tests.integration.conftest import Deployment, service_auth
from tests.integration.test_bridge_service import SOURCE_DT, Producer


def open_socket(deployment: Deployment, service: str, path: str, headers: dict[str, str] | None = None):
    url = f"ws://127.0.0.1:{deployment.ports[service]}{path}"
    return websockets.sync.client.connect(url, additional_headers=headers)


def assert_refused(ws: websockets.sync.client.ClientConnection, attempt: dict) -> None:
    """The peer is closed with 1008 before anything it sends is acted on."""
    assert refused_unauthenticated(ws, attempt) == ""


def reply(ws: websockets.sync.client.ClientConnection, types: tuple[str, ...] = ("bridge_ack", "error")) -> dict:
    return answer(ws, types)


def test_bridge_control_refuses_a_peer_without_the_credential(deployment: Deployment, start_service) -> None:
    bridge = start_service("bridge")
    ids = {"session_id": new_session_id(), "response_id": 1}
    for headers in (None, {"Authorization": "Bearer guess"}, service_auth("behavior")):  # none, wrong, another's
        with open_socket(deployment, "bridge", "/v1/control", headers) as ws:
            assert_refused(ws, {"type": "bridge_open", "kind": "speak", **ids})
    assert httpx.get(f"{bridge.url}/healthz").json()["active_response"] is None  # nothing was opened
    assert "mira_bridge_control_errors_total 3.0" in httpx.get(f"{bridge.url}/metrics").text


def test_a_bridge_response_answers_only_to_the_connection_that_opened_it(deployment: Deployment, start_service) -> None:
    bridge = start_service("bridge")
    ids = {"session_id": new_session_id(), "response_id": 1}
    with (
        open_socket(deployment, "bridge", "/v1/control", service_auth("bridge")) as owner,
        open_socket(deployment, "bridge", "/v1/control", service_auth("bridge")) as other,
    ):
        owner.send(json.dumps({"type": "bridge_open", "kind": "speak", **ids}))
        assert reply(owner)["ok"]
        for command in ("bridge_pause", "bridge_resume", "bridge_abort", "bridge_end"):
            other.send(json.dumps({"type": command, **ids}))
            ack = reply(other)
            assert not ack["ok"] and "another connection" in ack["reason"], ack
        assert httpx.get(f"{bridge.url}/healthz").json()["active_response"] == 1  # still open, still its owner's
        owner.send(json.dumps({"type": "bridge_abort", **ids}))
        assert reply(owner)["ok"]
    assert httpx.get(f"{bridge.url}/stats").json()["counters"]["control_not_owner"] == 4


def test_another_connection_cannot_replace_a_bridge_response_nor_hear_its_events(
    deployment: Deployment, start_service
) -> None:
    """Probe (issue 32): a `bridge_open` from any connection replaced another's live response, and every connection
    heard every response's events. A closed owner's response ends, so its reconnected CORTEX can open the next."""
    start_service("sim", MIRA_SIM__PHYSICS="kinematic")
    bridge = start_service("bridge")
    session = new_session_id()
    producer = Producer(deployment, session, response_id=1)
    with (
        open_socket(deployment, "bridge", "/v1/control", service_auth("bridge")) as owner,
        open_socket(deployment, "bridge", "/v1/control", service_auth("bridge")) as other,
    ):
        owner.send(json.dumps({"type": "bridge_open", "kind": "speak", "session_id": session, "response_id": 1}))
        assert reply(owner)["ok"]
        start = time.monotonic_ns() + 50_000_000
        for k in range(5):
            producer.send(producer.wave(k), start + int(k * SOURCE_DT * 1e9))
        assert reply(owner, ("bridge_event",))["event"] == "motion_started"
        assert heard(other, 0.3) == []  # nothing of a response it did not open
        for response_id in (1, 2):  # the same response, or the session's next one
            other.send(json.dumps({"type": "bridge_open", "kind": "speak", "session_id": session,
                                   "response_id": response_id}))  # fmt: skip
            ack = reply(other)
            assert not ack["ok"] and "another connection" in ack["reason"], ack
        assert httpx.get(f"{bridge.url}/healthz").json()["active_response"] == 1
        for k in range(5, 10):  # the owner's frames still play
            producer.send(producer.wave(k), start + int(k * SOURCE_DT * 1e9))
        time.sleep(0.2)
    time.sleep(0.3)  # both connections closed: the owner's response ended with its connection
    counters = httpx.get(f"{bridge.url}/stats").json()["counters"]
    assert counters["frames_forwarded"] == 10 and counters["aborted_owner_gone"] == 1
    assert httpx.get(f"{bridge.url}/healthz").json()["active_response"] is None
    with open_socket(deployment, "bridge", "/v1/control", service_auth("bridge")) as reconnected:
        reconnected.send(json.dumps({"type": "bridge_open", "kind": "speak", "session_id": session, "response_id": 2}))
        assert reply(reconnected)["ok"]


def test_a_binary_frame_on_the_bridge_control_socket_is_an_error_and_the_connection_stays(
    deployment: Deployment, start_service
) -> None:
    bridge = start_service("bridge")
    with open_socket(deployment, "bridge", "/v1/control", service_auth("bridge")) as ws:
        ws.send(b"\x00\x01binary")
        error = reply(ws)
        assert error["type"] == "error" and error["code"] == "binary_not_supported", error
        ws.send(json.dumps({"type": "bridge_open", "kind": "speak", "session_id": new_session_id(), "response_id": 1}))
        assert reply(ws)["ok"]  # the same connection goes on
    assert httpx.get(f"{bridge.url}/healthz").status_code == 200


def test_behavior_refuses_a_peer_without_the_credential_and_no_frame_reaches_the_bridge(
    deployment: Deployment, start_service
) -> None:
    start_service("behavior")
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as bridge_udp:  # where the bridge would listen
        bridge_udp.bind(("127.0.0.1", deployment.ports["bridge_motion_udp"]))
        bridge_udp.settimeout(0.05)
        ids = {"session_id": new_session_id(), "response_id": 1}
        with open_socket(deployment, "behavior", "/v1/behavior", service_auth("bridge")) as ws:  # another's token
            assert_refused(ws, {"type": "behavior_play", "cue": "wave", **ids})
        with open_socket(deployment, "behavior", "/v1/behavior") as ws:
            assert_refused(ws, {"type": "behavior_play", "cue": "wave", **ids})
        datagrams = []
        deadline = time.monotonic() + 1.5  # a clip starts within lead_s: its first frames would be here by now
        while time.monotonic() < deadline:
            try:
                datagrams.append(bridge_udp.recv(2048))
            except TimeoutError:
                continue
        assert datagrams == []


def test_behavior_stop_answers_only_to_the_owner_and_a_binary_frame_is_an_error(
    deployment: Deployment, start_service
) -> None:
    start_service("behavior")
    ids = {"session_id": new_session_id(), "response_id": 1}
    with (
        open_socket(deployment, "behavior", "/v1/behavior", service_auth("behavior")) as owner,
        open_socket(deployment, "behavior", "/v1/behavior", service_auth("behavior")) as other,
    ):
        owner.send(json.dumps({"type": "behavior_play", "cue": "listen", **ids}))  # held until stopped
        started = reply(owner, ("behavior_started", "error"))
        assert started["type"] == "behavior_started", started
        other.send(json.dumps({"type": "behavior_play", "cue": "wave", **ids, "response_id": 2}))
        refused = reply(other, ("error", "behavior_started"))  # a clip of the session it did not ask for
        assert refused["type"] == "error" and refused["code"] == "not_owner" and refused["response_id"] == 2
        other.send(json.dumps({"type": "behavior_stop", **ids}))
        refused = reply(other, ("error", "behavior_finished"))
        assert refused["code"] == "not_owner" and refused["response_id"] == 1
        assert heard(other, 0.3) == []  # it never heard of the owner's clip
        other.send(b"\x00binary")
        assert reply(other, ("error",))["code"] == "binary_not_supported"
        owner.send(json.dumps({"type": "behavior_stop", **ids}))
        assert reply(owner, ("behavior_finished", "error"))["type"] == "behavior_finished"


def test_sim_stats_reset_takes_the_credential(deployment: Deployment, start_service) -> None:
    sim = start_service("sim", MIRA_SIM__PHYSICS="kinematic")
    assert httpx.post(f"{sim.url}/stats/reset").status_code == 401
    assert httpx.post(f"{sim.url}/stats/reset", headers={"Authorization": "Bearer guess"}).status_code == 401
    assert httpx.post(f"{sim.url}/stats/reset", headers=service_auth("sim")).status_code == 200
    assert httpx.get(f"{sim.url}/stats").status_code == 200  # reading stays open (`mira sim stats`)
    assert 'mira_sim_http_refused_total{reason="unauthorized"} 2.0' in httpx.get(f"{sim.url}/metrics").text


def test_cortex_links_present_the_credential_and_come_up(deployment: Deployment, start_service) -> None:
    start_service("bridge")
    start_service("behavior")
    with FakeOpenAI(rules=[]) as fake:
        cortex = start_service("cortex", MIRA_LLM__BACKEND="openai", MIRA_LLM__URL=fake.base_url)
        client = CortexClient(f"ws://127.0.0.1:{deployment.ports['cortex']}/v1/session")
        client.hello()

        def links_up() -> bool:
            sessions = httpx.get(f"{cortex.url}/stats").json()["sessions"]
            return bool(sessions) and all(s["links"][name]["up"] for s in sessions for name in ("bridge", "behavior"))

        deadline = time.monotonic() + 10
        while not links_up() and time.monotonic() < deadline:
            time.sleep(0.1)
        assert links_up()
        client.close()
