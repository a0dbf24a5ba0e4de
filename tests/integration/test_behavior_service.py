"""Every cue's behavior, played by the real behavior service through the real bridge into the controller."""

from __future__ import annotations

import json
import time

import httpx
import websockets.sync.client

from mira_common.config import load_config
from mira_common.protocol.base import new_session_id
from tests.integration.conftest import Deployment, service_auth


def recv_until(ws: websockets.sync.client.ClientConnection, kind: str, timeout: float = 15.0) -> dict:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        message = json.loads(ws.recv(timeout=timeout))
        if message["type"] in (kind, "error"):
            return message
    raise AssertionError(f"no {kind} within {timeout} s")


def test_every_cue_plays_through_the_bridge_unprojected(deployment: Deployment, start_service) -> None:
    sim = start_service("sim")
    bridge = start_service("bridge")
    behavior = start_service("behavior")
    session = new_session_id()
    ports = deployment.ports
    with (
        websockets.sync.client.connect(
            f"ws://127.0.0.1:{ports['bridge']}/v1/control", additional_headers=service_auth("bridge")
        ) as control,
        websockets.sync.client.connect(
            f"ws://127.0.0.1:{ports['behavior']}/v1/behavior", additional_headers=service_auth("behavior")
        ) as library,
    ):
        library.send(json.dumps({"type": "behavior_list"}))
        families = recv_until(library, "behavior_catalog")["cues"]
        assert len(families) >= 10 and all(len(clips) >= 3 for clips in families.values())
        played = []
        for response_id, cue in enumerate(sorted(families), start=1):
            ids = {"session_id": session, "response_id": response_id}
            control.send(json.dumps({"type": "bridge_open", "kind": "behavior", **ids}))
            assert recv_until(control, "bridge_ack")["ok"]
            library.send(json.dumps({"type": "behavior_play", "cue": cue, **ids}))
            started = recv_until(library, "behavior_started")
            assert started["cue"] == cue, started
            if cue in load_config().behavior.hold_families:  # held while the user speaks, until stopped
                time.sleep(started["duration_s"] + 0.5)
                library.send(json.dumps({"type": "behavior_stop", **ids}))
            finished = recv_until(library, "behavior_finished", timeout=started["duration_s"] + 10)
            assert finished["status"] == "completed"
            control.send(json.dumps({"type": "bridge_end", **ids}))
            recv_until(control, "bridge_ack")
            played.append(started["clip"])
    time.sleep(0.5)
    counters = httpx.get(f"{bridge.url}/stats").json()["counters"]
    rejected = {k: v for k, v in counters.items() if k.startswith("rejected_")}
    assert rejected == {}, rejected
    assert counters.get("frames_projected", 0) == 0 and counters.get("frames_held", 0) == 0
    assert counters.get("frames_clamped", 0) == 0 and counters.get("transition_refused", 0) == 0
    assert counters["frames_passed"] > 30 * len(played)
    telemetry = httpx.get(f"{sim.url}/stats").json()
    assert telemetry["telemetry"]["self_contacts"] == 0
    assert telemetry["counters"].get("guard_stops", 0) == 0
    assert httpx.get(f"{behavior.url}/healthz").status_code == 200
