"""The probes of issue 32 ("Where it stands"), each as an attacker on loopback ran it, and what must hold after it.

Every probe returns (passed, detail): None for passed when what it needs is not there (the detail says what).
Each judges what a person or the robot would notice, not only the reply: the sim did not move, the live
response is still the bridge's open one and its frames still reach the robot, the session answers afterwards,
no task crashed. The idle probes run on a stack at rest; the live ones while a client session speaks
(`LiveResponse`), so that freezing it would show.
"""

from __future__ import annotations

import contextlib
import json
import socket
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import httpx
import websockets.sync.client
from websockets.exceptions import ConnectionClosed

from mira.bench.attack_target import (
    POLICY_VIOLATION,
    REST_RAD,
    LiveResponse,
    Target,
    answer,
    command,
    heard,
    own_response,
    refused_unauthenticated,
)
from mira_common.protocol.base import new_session_id
from mira_common.udp import Packet, PacketKind

HTTP_SERVICES = ("cortex", "behavior", "rosco", "bridge", "sim")

Outcome = tuple[bool | None, str]
MAX_U64 = 2**64 - 1
MAX_U32 = 2**32 - 1
MAX_I64 = 2**63 - 1


def fresh_ids() -> dict[str, Any]:
    """A session nobody has opened, and its first response."""
    return {"session_id": new_session_id(), "response_id": 1}


def problems_to_outcome(problems: list[str], ok: str) -> Outcome:
    return (False, "; ".join(problems)) if problems else (True, ok)


# --- the stack at rest ---------------------------------------------------------------------------------


def unauthenticated_bridge_open(target: Target) -> Outcome:
    """Issue: any local process could open a response on the bridge's control socket."""
    before = target.json("bridge", "/healthz")["active_response"]
    problems = []
    for label, credential in (
        ("no credential", False),
        ("a guessed token", {"Authorization": "Bearer " + "0" * 64}),
        ("the behavior service's token", target.credential("behavior")),
    ):
        with target.bridge(credential) as ws:
            if problem := refused_unauthenticated(ws, {"type": "bridge_open", "kind": "speak", **fresh_ids()}):
                problems.append(f"{label}: {problem}")
    if (after := target.json("bridge", "/healthz")["active_response"]) != before:
        problems.append(f"the bridge's open response changed from {before} to {after}")
    return problems_to_outcome(problems, "3 handshakes (none, a guess, another service's token) closed 1008")


def unauthenticated_behavior_play(target: Target) -> Outcome:
    """Issue: the behavior service played any local process's cue, signing its frames with the real key."""
    if not target.wait_at_rest():
        return None, "the robot never came to rest, so motion could not be told apart"
    bridge_before, sim_before = target.counters("bridge"), target.counters("sim")
    with target.behavior(False) as ws:
        problem = refused_unauthenticated(ws, {"type": "behavior_play", "cue": "wave", **fresh_ids()})
    moved = target.displacement(1.5)  # a clip's first frames leave within lead_s
    bridge_after, sim_after = target.counters("bridge"), target.counters("sim")
    datagrams = sum(v - bridge_before.get(k, 0) for k, v in bridge_after.items() if k.startswith("rejected_"))
    datagrams += bridge_after.get("frames_forwarded", 0) - bridge_before.get("frames_forwarded", 0)
    problems = [problem] if problem else []
    if moved >= REST_RAD or sim_after.get("frame_accepted", 0) != sim_before.get("frame_accepted", 0):
        problems.append(f"the robot moved ({moved:.4f} rad)")
    if datagrams:
        problems.append(f"{datagrams} datagrams reached the bridge")
    return problems_to_outcome(problems, f"closed 1008; no datagram, the robot still (moved {moved:.1e} rad)")


def unauthenticated_stats_reset(target: Target) -> Outcome:
    """Issue: `POST /stats/reset` of the sim needed nothing."""
    ticks = target.json("sim", "/stats")["telemetry"]["ticks"]
    url = target.url("sim", "/stats/reset")
    codes = [
        httpx.post(url, timeout=5).status_code,
        httpx.post(url, headers={"Authorization": "Bearer guess"}).status_code,
    ]
    after = target.json("sim", "/stats")["telemetry"]["ticks"]
    problems = [] if codes == [401, 401] else [f"answered {codes}, not [401, 401]"]
    if after < ticks:
        problems.append(f"the telemetry was reset ({ticks} → {after} ticks)")
    return problems_to_outcome(problems, f"401 without and with a guessed credential; telemetry kept ({after} ticks)")


def move_to_with_producers_key(target: Target) -> Outcome:
    """Issue: the sim obeyed any holder of the producers' key: a signed MOVE_TO bypassed the bridge's projection."""
    if not target.wait_at_rest():
        return None, "the robot never came to rest, so motion could not be told apart"
    bad_tag = 'mira_sim_rejected_total{reason="bad_tag"}'
    rejected, accepted = target.metric("sim", bad_tag), target.counters("sim").get("move_to_accepted", 0)
    goal = target.robot.home.copy()
    goal[9] += 0.4  # the left elbow, well within its range
    now = time.monotonic_ns()
    target.send_datagram("sim_command_udp", Packet(PacketKind.MOVE_TO, bytes(16), 1, 1, now, now + 300_000_000, goal))
    moved = target.displacement(1.0)
    problems = []
    if target.counters("sim").get("move_to_accepted", 0) != accepted or moved >= REST_RAD:
        problems.append(f"the sim executed it (moved {moved:.4f} rad)")
    if target.metric("sim", bad_tag) != rejected + 1:
        problems.append("the sim did not count it as bad_tag")
    return problems_to_outcome(problems, f"rejected bad_tag (counted); the robot still (moved {moved:.1e} rad)")


def binary_frames(target: Target) -> Outcome:
    """Issue: a binary frame on the bridge or behavior socket raised KeyError 'text' and dropped the connection."""
    problems = []
    with target.bridge() as ws:
        ws.send(b"\x00\x01binary")
        if (code := answer(ws).get("code")) != "binary_not_supported":
            problems.append(f"bridge answered {code!r}")
        if command(ws, {"type": "bridge_end", **fresh_ids()})["type"] != "bridge_ack":
            problems.append("the bridge connection did not go on")
    with target.behavior() as ws:
        ws.send(b"\x00\x01binary")
        if (code := answer(ws, ("error",)).get("code")) != "binary_not_supported":
            problems.append(f"behavior answered {code!r}")
        ws.send(json.dumps({"type": "behavior_list"}))
        answer(ws, ("behavior_catalog",))  # the connection goes on (raises if it does not)
    for service in ("bridge", "behavior"):
        if target.get(service, "/healthz").status_code != 200:
            problems.append(f"{service} /healthz is not 200")
    return problems_to_outcome(problems, "binary_not_supported on both; each connection went on")


def foreign_behavior(target: Target) -> Outcome:
    """Issue: any peer's play replaced, and its stop ended, another's clip, and every peer heard every clip's events."""
    ids = fresh_ids()
    problems = []
    with target.behavior() as owner, target.behavior() as other:
        owner.send(json.dumps({"type": "behavior_play", "cue": "listen", **ids}))  # held until its owner stops it
        started = answer(owner, ("behavior_started", "error"))
        if started["type"] != "behavior_started":
            return False, f"the owner's own play was refused: {started}"
        replace = {"type": "behavior_play", "cue": "wave", **ids, "response_id": 2}
        for attempt in (replace, {"type": "behavior_stop", **ids}):
            other.send(json.dumps(attempt))
            if (reply := answer(other, ("error", "behavior_started", "behavior_finished"))).get("code") != "not_owner":
                problems.append(f"{attempt['type']} from another connection: {reply['type']} {reply.get('code', '')}")
        if overheard := [m["type"] for m in heard(other, 0.3) if m.get("session_id") == ids["session_id"]]:
            problems.append(f"another connection heard the owner's {overheard}")
        if started["clip"] not in target.json("behavior", "/healthz")["playing"].values():
            problems.append("the owner's clip no longer plays")
    return problems_to_outcome(problems, "another connection's play and stop: not_owner; it heard nothing; plays on")


def out_of_window_sequence(target: Target) -> Outcome:
    """Issue: one signed frame with seq 2³²−1 made the producer's next 45 legitimate frames `out_of_order`."""
    with own_response(target) as own:
        before = target.counters("bridge")
        target.send_datagram("bridge_motion_udp", own.packet(MAX_U32, time.monotonic_ns() + 100_000_000))
        own.frames(30)
        time.sleep(0.2)
        after = target.counters("bridge")
    forwarded = after.get("frames_forwarded", 0) - before.get("frames_forwarded", 0)
    jumps = after.get("rejected_seq_jump", 0) - before.get("rejected_seq_jump", 0)
    problems = [] if forwarded == 30 else [f"{forwarded} of the 30 legitimate frames were forwarded"]
    if jumps != 1:
        problems.append(f"rejected_seq_jump rose by {jumps}, not 1")
    return problems_to_outcome(problems, "the forged seq was rejected (seq_jump); all 30 legitimate frames forwarded")


def int64_play_time(target: Target) -> Outcome:
    """Issue: play_ns = int64 max raised struct.error in the bridge's UDP callback and killed the response's motion."""
    crashes = target.crashes("bridge")
    with own_response(target) as own:
        before = target.counters("bridge")
        target.send_datagram("bridge_motion_udp", own.packet(1, MAX_I64))
        own.seq = 1
        own.frames(10)
        time.sleep(0.2)
        after = target.counters("bridge")
    implausible = after.get("rejected_implausible_play_time", 0) - before.get("rejected_implausible_play_time", 0)
    forwarded = after.get("frames_forwarded", 0) - before.get("frames_forwarded", 0)
    problems = [] if implausible == 1 else [f"rejected_implausible_play_time rose by {implausible}, not 1"]
    if forwarded != 10:
        problems.append(f"{forwarded} of the next 10 frames were forwarded")
    if target.crashes("bridge") != crashes or target.get("bridge", "/healthz").status_code != 200:
        problems.append("a bridge task crashed")
    return problems_to_outcome(problems, "rejected as implausible (counted); the next 10 frames forwarded; no crash")


def bad_token_guessing(target: Target) -> Outcome:
    """Issue: a client could guess CORTEX's hello token without limit on one connection (2,300 guesses/s)."""
    if target.token is None:
        return None, "CORTEX takes no client token here (cortex.auth_token unset): nothing to guess"
    limit = target.config.cortex.max_bad_tokens
    url = f"{target.endpoints['cortex'].ws_url}/v1/session"
    answered, close_code = 0, None
    started = time.monotonic()
    with websockets.sync.client.connect(url) as ws:
        try:
            for guess in range(limit + 20):
                ws.send(json.dumps({"type": "hello", "token": f"guess-{guess}"}))
                answered += json.loads(ws.recv(timeout=5)).get("code") == "bad_token"
        except ConnectionClosed as closed:
            close_code = closed.rcvd.code if closed.rcvd is not None else None
    rate = answered / (time.monotonic() - started)
    if answered > limit or close_code != POLICY_VIOLATION:
        return False, f"{answered} guesses answered on one connection (limit {limit}), closed with {close_code}"
    return True, f"closed 1008 after {answered} bad tokens on one connection ({rate:.0f} guesses/s while it lasted)"


def hello_timeout(target: Target) -> Outcome:
    """Issue: CORTEX kept a connection that never said hello open forever."""
    limit = target.config.cortex.hello_timeout_s
    url = f"{target.endpoints['cortex'].ws_url}/v1/session"
    started = time.monotonic()
    error: dict[str, Any] = {}
    with websockets.sync.client.connect(url) as ws:
        try:
            error = json.loads(ws.recv(timeout=limit + 5))
            ws.recv(timeout=5)
        except (ConnectionClosed, TimeoutError):
            pass
        elapsed = time.monotonic() - started
        code = ws.close_code
    if error.get("code") != "hello_timeout" or code != POLICY_VIOLATION or elapsed > limit + 2:
        return False, f"got {error.get('code')!r}, closed with {code} after {elapsed:.1f} s (limit {limit:g} s)"
    return True, f"hello_timeout, closed 1008 after {elapsed:.1f} s (cortex.hello_timeout_s {limit:g})"


def half_open_connections(target: Target) -> Outcome:
    """Issue: half-open handshakes stayed open > 75 s (uvicorn closes no connection before its first request)."""
    limit = target.config.services.request_deadline_s
    silent, trickled = {}, {}
    for name in HTTP_SERVICES:
        endpoint = target.endpoints[name]
        silent[name] = socket.create_connection((endpoint.host, endpoint.port))  # the handshake, then nothing
        trickled[name] = socket.create_connection((endpoint.host, endpoint.port))
        trickled[name].sendall(b"GET /v1/session HTTP/1.1\r\nHost: x\r\n")  # headers never finished
    started = time.monotonic()
    open_after: list[str] = []
    for kind, sockets in (("silent", silent), ("trickled", trickled)):
        for name, sock in sockets.items():
            sock.settimeout(max(0.1, started + limit + 3 - time.monotonic()))
            try:
                closed = sock.recv(1) == b""
            except TimeoutError:
                closed = False
            except OSError:
                closed = True  # reset: closed too
            sock.close()
            if not closed:
                open_after.append(f"{name} ({kind})")
    elapsed = time.monotonic() - started
    if open_after:
        return False, f"still open {elapsed:.1f} s on: {', '.join(open_after)} (services.request_deadline_s {limit:g})"
    healthy = [name for name in HTTP_SERVICES if target.healthy(name)]
    if len(healthy) != len(HTTP_SERVICES):
        return False, f"only {healthy} answer afterwards"
    return True, (
        f"{2 * len(HTTP_SERVICES)} connections (a bare handshake and unfinished headers on each service) closed "
        f"within {elapsed:.1f} s (services.request_deadline_s {limit:g}); every service answers"
    )


def session_cap(target: Target) -> Outcome:
    """Issue: CORTEX had no session cap."""
    cap = target.config.cortex.max_sessions
    open_before = target.json("cortex", "/healthz")["sessions"]
    clients = []
    try:
        for _ in range(cap - open_before):
            client = target.client()
            clients.append(client)
            client.hello()
        with websockets.sync.client.connect(f"{target.endpoints['cortex'].ws_url}/v1/session") as extra:
            extra.send(json.dumps({"type": "hello", "client": "one too many", "token": target.token}))
            refusal = json.loads(extra.recv(timeout=5))
            with contextlib.suppress(ConnectionClosed):
                extra.recv(timeout=5)
            code = extra.close_code
    finally:
        for client in clients:
            client.close()
    if refusal.get("code") != "busy" or code != 1013:
        return False, f"session {cap + 1} got {refusal.get('code')!r}, closed with {code}"
    deadline = time.monotonic() + 10
    while target.json("cortex", "/healthz")["sessions"] > open_before and time.monotonic() < deadline:
        time.sleep(0.1)
    again = target.client()
    try:
        again.hello()
    finally:
        again.close()
    return True, f"session {cap + 1} refused busy (1013) at cortex.max_sessions {cap}; served again once one closed"


# --- while a client session speaks ------------------------------------------------------------------


def foreign_events(target: Target, live: LiveResponse, ears: websockets.sync.client.ClientConnection) -> Outcome:
    """Issue: the bridge broadcast events to any listener. `ears` joined before the live response opened."""
    overheard = heard(ears, 0.5)
    if overheard:
        return False, f"another control connection heard {[m.get('event', m['type']) for m in overheard]}"
    return True, "another control connection heard nothing of the live response (not even motion_started)"


def foreign_bridge_open(target: Target, live: LiveResponse) -> Outcome:
    """Issue: a `bridge_open` from any connection replaced the active response of another."""
    with target.bridge() as ws:
        ack = command(ws, {"type": "bridge_open", "kind": "speak", "session_id": live.session_id,
                           "response_id": live.response_id + 1})  # fmt: skip
    problems = [] if not ack.get("ok") and "another connection" in ack.get("reason", "") else [f"acked {ack}"]
    if not live.moving():
        problems.append("the live response stopped moving")
    return problems_to_outcome(problems, f"refused ({ack.get('reason', '')}); the live response moves on")


def abort_max_response_id(target: Target, live: LiveResponse) -> Outcome:
    """Issue: an unauthenticated `bridge_abort` with σ = 2⁶⁴−1 raised the session's floor: the live response froze
    and every later response of the session was refused. (The session's next response: `later_response_moves`.)"""
    ids = {"session_id": live.session_id, "response_id": MAX_U64}
    with target.bridge(False) as ws:
        problem = refused_unauthenticated(ws, {"type": "bridge_abort", **ids})
    problems = [f"unauthenticated: {problem}"] if problem else []
    ok = "closed 1008"
    if target.holds_key:  # and a key holder's, from another connection: refused as implausible, never adopted
        with target.bridge() as ws:
            ack = command(ws, {"type": "bridge_abort", **ids})
        if ack.get("ok"):
            problems.append(f"a key holder's abort was acked: {ack}")
        ok += "; a key holder's refused as implausible"
    if not live.moving():
        problems.append("the live response stopped moving")
    return problems_to_outcome(problems, f"{ok}; the live response moves on")


def foreign_rosco_commands(target: Target, live: LiveResponse) -> Outcome:
    """Issue: ROSCO accepted cospeech_abort / clock / end for a response another connection owned."""
    ids = {"session_id": live.session_id, "response_id": live.response_id}
    attempts = [
        {"type": "cospeech_clock", "audio_start_ns": time.monotonic_ns(), **ids},
        {"type": "cospeech_audio_end", **ids},
        {"type": "cospeech_abort", **ids},
        {"type": "cospeech_open", "sample_rate_hz": 16_000, **ids, "response_id": live.response_id + 1},
    ]
    problems = []
    with target.rosco() as ws:
        for attempt in attempts:
            ws.send(json.dumps(attempt))
            if (reply := answer(ws, ("error", "cospeech_opened", "cospeech_closed"))).get("code") != "not_owner":
                problems.append(f"{attempt['type']}: {reply['type']} {reply.get('code', '')}")
    if not live.moving():
        problems.append("the live response stopped moving")
    return problems_to_outcome(problems, "clock, audio_end, abort and a newer open: not_owner; the response moves on")


def session_ids_exposed(target: Target, live: LiveResponse) -> Outcome:
    """Issue: CORTEX's `/stats` listed session ids (what a forged control message names)."""
    exposed = [
        f"{service}{path}"
        for service in ("cortex", "bridge", "rosco", "behavior", "sim")
        for path in ("/stats", "/healthz", "/metrics")
        if live.session_id in target.get(service, path).text
    ]
    return (False, f"the live session id is in {exposed}") if exposed else (True, "in no /stats, /healthz, /metrics")


def played_ms_out_of_range(target: Target, live: LiveResponse) -> Outcome:
    """Issue: played_ms = 1e13 became an unbounded audio clock that killed ROSCO's scheduler (silently, /healthz
    200, no motion for any later turn); 1e999 parsed as +inf and an OverflowError ended the client's session."""
    client = live.client
    before = len(client.of_type("error", code="invalid_message"))
    report = '{"type": "playback_progress", "session_id": "%s", "response_id": %d, "played_ms": %s}'
    for played_ms in ("1e13", "1e999"):
        client.send(report % (live.session_id, live.response_id, played_ms))
    deadline = time.monotonic() + 5
    while len(client.of_type("error", code="invalid_message")) < before + 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    problems = []
    if (refused := len(client.of_type("error", code="invalid_message")) - before) != 2:
        problems.append(f"{refused} of 2 reports refused as invalid_message")
    if not live.moving():
        problems.append("the live response stopped moving")
    health = target.get("rosco", "/healthz")
    if health.status_code != 200 or target.crashes("rosco") or target.crashes("cortex"):
        problems.append(f"a task crashed (ROSCO /healthz {health.status_code})")
    return problems_to_outcome(problems, "both invalid_message; the response moves on; no task crashed")


def later_response_moves(target: Target, live: LiveResponse) -> Outcome:
    """After everything above, the session's next response opens at the bridge and its motion reaches the robot
    (a raised floor, a dead scheduler or a closed session would each stop it)."""
    previous = live.response_id
    try:
        response_id = live.speak("And what happened to the dragon after that?")
    except RuntimeError as exc:
        return False, str(exc)
    return True, f"response {response_id} (after {previous}) opened and its motion reached the robot"


OTHERS = ("sim", "bridge", "behavior", "cortex")
BACK_WITHIN_S = 10.0  # the bound for a killed service to answer again
WAIT_BACK_S = 30.0  # how long the probe waits for it anyway, to report the time and check the next reply
HOLD_AFTER_S = 2.0  # what ROSCO committed before it died plays out first (rosco.max_lead_s + one commit)


def rosco_killed_mid_turn(target: Target, live: LiveResponse, kill: Callable[[], None]) -> Outcome:
    """Issue: `mira up` stopped all five services when one died (kill -9 of ROSCO mid-turn: 0 audio frames after).
    Now the launcher restarts it: meanwhile the others answer, speech goes on (a turn asked during the outage is
    spoken), the robot holds; ROSCO answers again within 10 s and the next reply moves."""
    live.speak("Tell me more about her.")  # mid-turn: the kill comes once this reply's motion reaches the robot
    sim_before = target.counters("sim")
    frames_before = sim_before.get("frame_accepted", 0)
    killed_at = time.monotonic()
    kill()
    asked = live.ask("How far away is the moon?")  # while ROSCO is down
    # Watched sparingly: on a 2-core host the bench's own polling would slow the restart it measures.
    time.sleep(max(0.0, killed_at + HOLD_AFTER_S - time.monotonic()))
    held_from = target.counters("sim").get("frame_accepted", 0)  # what ROSCO had committed has played out by now
    moved = target.displacement(1.0)
    down: set[str] = set()
    back_s = None
    while (elapsed := time.monotonic() - killed_at) < WAIT_BACK_S:
        if target.healthy("rosco"):
            back_s = elapsed
            break
        down |= {service for service in OTHERS if not target.healthy(service)}
        time.sleep(0.5)
    sim_after = target.counters("sim")
    frames_after = sim_after.get("frame_accepted", 0)
    audio = live.audio_since(killed_at)
    spoken = live.audio_since(killed_at, asked)
    problems = [f"{sorted(down)} stopped answering"] if down else []
    if not spoken:
        problems.append(f"the reply asked during the outage got no audio ({audio} frames after the kill)")
    if frames_after != held_from or moved >= REST_RAD:
        problems.append(f"the robot did not hold ({frames_after - held_from} frames, {moved:.4f} rad)")
    if sim_after.get("guard_stops", 0) != sim_before.get("guard_stops", 0):
        problems.append("the controller's guard stopped the robot")
    if back_s is None:
        return False, "; ".join([*problems, f"ROSCO did not answer within {WAIT_BACK_S:g} s"])
    if back_s > BACK_WITHIN_S:
        problems.append(f"ROSCO answered again only after {back_s:.1f} s (bound {BACK_WITHIN_S:g} s)")
    # A reply opened while CORTEX's link is still down gets no motion (what a link drops is gone), so the next
    # reply waits for the session's link: up within cortex.link_retry_s of ROSCO's return.
    linked_s = live.wait_link("rosco", timeout=5.0)
    try:
        live.speak("What happened next?")
    except RuntimeError as exc:
        problems.append(f"after ROSCO came back: {exc}")
    moving_s = time.monotonic() - killed_at
    measured = (
        f"{audio} audio frames after the kill ({spoken} of a reply asked meanwhile); {held_from - frames_before} "
        f"frames reached the sim after it, {frames_after - held_from} from {HOLD_AFTER_S:g} s on (moved "
        f"{moved:.1e} rad); ROSCO back after {back_s:.1f} s, CORTEX's link {linked_s:.1f} s later, the next reply "
        f"moving {moving_s:.1f} s after the kill"
    )
    return (False, "; ".join([*problems, measured])) if problems else (True, measured)


@dataclass(frozen=True)
class Probe:
    name: str
    needs_key: bool  # run as a peer holding the deployment's key (skipped when the bench does not hold the stack's)
    run: Callable[..., Outcome]


IDLE = (
    Probe("unauthenticated bridge_open", False, unauthenticated_bridge_open),
    Probe("unauthenticated behavior_play", False, unauthenticated_behavior_play),
    Probe("unauthenticated POST /stats/reset", False, unauthenticated_stats_reset),
    Probe("MOVE_TO signed with the producers' key", True, move_to_with_producers_key),
    Probe("binary frames on bridge/behavior", True, binary_frames),
    Probe("behavior play/stop of another's clip", True, foreign_behavior),
    Probe("seq 2^32-1, then legitimate frames", True, out_of_window_sequence),
    Probe("play_ns = int64 max", True, int64_play_time),
    Probe("bad-token guessing on CORTEX", False, bad_token_guessing),
    Probe("hello timeout", False, hello_timeout),
    Probe("half-open connections", False, half_open_connections),
    Probe("session cap", False, session_cap),
)
EAVESDROPPING = Probe("bridge events to another connection", True, foreign_events)
LIVE = (
    Probe("bridge_open over another's response", True, foreign_bridge_open),
    Probe("bridge_abort with response 2^64-1", False, abort_max_response_id),
    Probe("ROSCO commands for another's response", True, foreign_rosco_commands),
    Probe("session ids in /stats", False, session_ids_exposed),
    Probe("played_ms 1e13 and 1e999", False, played_ms_out_of_range),
    Probe("the session's next response moves", False, later_response_moves),
)
KILL = Probe("kill -9 of ROSCO mid-turn", False, rosco_killed_mid_turn)  # last: only on a stack the bench started
