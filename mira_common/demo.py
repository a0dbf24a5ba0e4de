"""`mira demo`: start the built stack and run a scripted scenario against it, then print what happened.

What runs depends on what is built. With the robot side (sim, bridge, behavior) it is a rehearsal of
a greeting and one barge-in: play the greeting behavior as CORTEX would, then open a speak response
at the bridge and stream 30 Hz co-speech-like frames (every 20th one unsafe: a self-colliding pose or
an out-of-limit joint), abort mid-stream, keep sending frames of the aborted response as a late
producer would, and report what reached the controller. The end-to-end conversation replaces this
once CORTEX and ROSCO exist.
"""

from __future__ import annotations

import asyncio
import json
import socket
import time
from dataclasses import dataclass
from pathlib import Path

import httpx
import websockets

from mira_common.config import MiraConfig
from mira_common.launcher import available_services, running_stack
from mira_common.protocol.base import new_session_id, session_id_bytes
from mira_common.robot import load_robot
from mira_common.udp import Packet, PacketKind, UdpCodec
from services.bridge.scenarios import gesture_with_faults

STREAMED, LATE = 120, 30  # frames before the abort (4 s at 30 Hz), frames a late producer sends after it


@dataclass
class DemoReport:
    greeting: str  # the behavior clip played first, and how it ended
    frames_sent: int
    frames_after_abort: int
    frames_reaching_controller_after_abort: int
    abort_to_halted_ms: float | None
    bridge: dict[str, int]
    sim: dict[str, object]


async def play_behavior(config: MiraConfig, ws: websockets.ClientConnection, session: str, cue: str) -> str:
    """What CORTEX does for a behavior cue: open a behavior response at the bridge, ask the library to play."""
    ids = {"session_id": session, "response_id": 1}
    await ws.send(json.dumps({"type": "bridge_open", "kind": "behavior", **ids}))
    async with websockets.connect(f"{config.services.behavior.ws_url}/v1/behavior") as library:
        await library.send(json.dumps({"type": "behavior_play", "cue": cue, **ids}))
        while (message := json.loads(await asyncio.wait_for(library.recv(), timeout=15)))[
            "type"
        ] != "behavior_finished":
            if message["type"] == "error":
                return f"refused: {message['message']}"
    await ws.send(json.dumps({"type": "bridge_end", **ids}))
    return f"{message['clip']} ({message['status']})"


async def robot_side_rehearsal(config: MiraConfig, with_behavior: bool) -> DemoReport:
    robot = load_robot()
    codec = UdpCodec(config.udp.key_bytes, robot.nq)
    services = config.services
    dt = 1.0 / config.motion.source_rate_hz
    session = new_session_id()
    packet_session = session_id_bytes(session)
    motion = (services.bridge_motion_udp.host, services.bridge_motion_udp.port)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)

    frames = gesture_with_faults(robot, STREAMED + LATE, config.motion.source_rate_hz)

    def send(k: int, start_ns: int) -> None:
        q = frames[k]
        play_ns = start_ns + int(k * dt * 1e9)
        sock.sendto(
            codec.encode(Packet(PacketKind.FRAME, packet_session, 2, k, time.monotonic_ns(), play_ns, q)), motion
        )

    async with (
        websockets.connect(f"{services.bridge.ws_url}/v1/control") as ws,
        httpx.AsyncClient(timeout=2.0) as http,
    ):
        greeting = await play_behavior(config, ws, session, "greeting") if with_behavior else "not built"
        before_speak = (await http.get(f"{services.bridge.http_url}/stats")).json()["counters"]
        await ws.send(json.dumps({"type": "bridge_open", "session_id": session, "response_id": 2, "kind": "speak"}))
        start_ns = time.monotonic_ns() + 100_000_000
        for k in range(STREAMED):
            send(k, start_ns)
            await asyncio.sleep(dt)
        before = (await http.get(f"{services.sim.http_url}/stats")).json()["counters"].get("frame_accepted", 0)
        abort_ns = time.monotonic_ns()
        await ws.send(json.dumps({"type": "bridge_abort", "session_id": session, "response_id": 2}))
        halted_ms = None
        deadline = time.monotonic() + 2.0
        while time.monotonic() < deadline:
            message = json.loads(await asyncio.wait_for(ws.recv(), timeout=2.0))
            if message.get("event") == "motion_halted":
                halted_ms = (message["at_ns"] - abort_ns) / 1e6
                break
        for k in range(STREAMED, STREAMED + LATE):  # a late producer keeps streaming the aborted response
            send(k, start_ns)
            await asyncio.sleep(dt / 4)
        await asyncio.sleep(0.3)
        sim_stats = (await http.get(f"{services.sim.http_url}/stats")).json()
        after = (await http.get(f"{services.bridge.http_url}/stats")).json()["counters"]
    sock.close()
    return DemoReport(
        greeting=greeting,
        frames_sent=STREAMED + LATE,
        frames_after_abort=LATE,
        frames_reaching_controller_after_abort=sim_stats["counters"].get("frame_accepted", 0) - before,
        abort_to_halted_ms=halted_ms,
        bridge={name: value - before_speak.get(name, 0) for name, value in after.items()},
        sim=sim_stats["telemetry"],
    )


def print_report(report: DemoReport) -> None:
    halted = "not observed" if report.abort_to_halted_ms is None else f"{report.abort_to_halted_ms:.0f} ms"
    rows = [
        ("greeting behavior", report.greeting),
        ("frames streamed (4 s at 30 Hz, every 20th unsafe)", report.frames_sent - report.frames_after_abort),
        ("frames forwarded to the controller", report.bridge.get("frames_forwarded", 0)),
        (
            "  passed / clamped / projected / held",
            "/".join(str(report.bridge.get(f"frames_{o}", 0)) for o in ("passed", "clamped", "projected", "held")),
        ),
        ("abort → motion_halted", halted),
        ("frames of the aborted response sent afterwards", report.frames_after_abort),
        ("  rejected as stale at the bridge", report.bridge.get("stale_rejected", 0)),
        ("  reaching the controller", report.frames_reaching_controller_after_abort),
        ("controller self-contacts", report.sim["self_contacts"]),
        ("controller largest step / limit", f"{report.sim['max_step_ratio']:.2f}"),
        ("controller tick period error p99", f"{report.sim['period_error_p99_ms']:.2f} ms"),
    ]
    width = max(len(label) for label, _ in rows)
    print("\nrobot-side rehearsal")
    for label, value in rows:
        print(f"  {label.ljust(width)}  {value}")


async def run_demo(config: MiraConfig, out_dir: Path) -> int:
    built = available_services()
    async with running_stack(config, built):
        if not {"sim", "bridge"} <= set(built):
            print(f"built so far: {', '.join(built) or 'nothing'}; the rehearsal needs sim and bridge")
            return 0
        report = await robot_side_rehearsal(config, with_behavior="behavior" in built)
    print_report(report)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "robot_side.json").write_text(json.dumps(report.__dict__, indent=2))
    print(f"\nreport written to {out_dir / 'robot_side.json'}")
    return 0 if report.frames_reaching_controller_after_abort == 0 and report.sim["self_contacts"] == 0 else 1
