"""`mira bench bridge`: safety-projection latency, controller tick timing while streaming, abort → halted, and
what the controller executes at 250 Hz under the adversarial replay.

Each timing runs twice: on an idle machine, and with every core kept busy by a spinning process
(deployment shares the CPU with ASR, the LLM and ROSCO). The replay runs once, in process on a virtual
clock (deterministic but for its CPU times): the bridge core and the controller core wired as deployed.
"""

from __future__ import annotations

import asyncio
import json
import socket
import time

import httpx
import numpy as np
import websockets

from mira.bench.load import cpu_load
from mira.bench.robot_side import REPLAY_SEED, RobotSide, replay_adversarial, tick_metrics
from mira.launcher import running_stack
from mira_common.config import MiraConfig
from mira_common.control_auth import auth_headers
from mira_common.protocol.base import new_session_id, session_id_bytes
from mira_common.robot import load_robot
from mira_common.safety.projector import Outcome, SafetyProjector
from mira_common.udp import Packet, PacketKind, UdpCodec
from services.bridge.scenarios import adversarial_replay, gesture_stream


def percentiles_ms(values: list[float]) -> dict[str, float]:
    if not values:
        return {"n": 0}
    p50, p99 = np.percentile(np.array(values) * 1e3, [50, 99])
    return {"n": len(values), "p50_ms": float(p50), "p99_ms": float(p99), "max_ms": float(max(values) * 1e3)}


def projection_latency(config: MiraConfig) -> dict[str, dict[str, float]]:
    """validate + project per frame, in process: a smooth gesture stream and a 60 s adversarial replay."""
    robot = load_robot()
    dt = 1.0 / config.motion.source_rate_hz
    results = {}
    for name, frames in (
        ("gesture", list(gesture_stream(robot, 1800, config.motion.source_rate_hz))),
        ("adversarial", adversarial_replay(robot, seed=0, frames=1800)),
    ):
        projector = SafetyProjector(robot, config.bridge.safety, dt)
        by_outcome: dict[str, list[float]] = {"all": []}
        for frame in frames:
            result = projector.project(frame)
            by_outcome["all"].append(result.elapsed_s)
            if result.outcome is Outcome.PROJECTED:
                by_outcome.setdefault("projected", []).append(result.elapsed_s)
        results.update({f"{name}/{key}": percentiles_ms(values) for key, values in by_outcome.items()})
    return results


def executed_replay(config: MiraConfig) -> dict[str, float]:
    """The 60 s adversarial replay through both cores: clearance and speed at every control tick."""
    side = RobotSide(load_robot(), config.bridge, config.sim, config.motion)
    replay_adversarial(side, REPLAY_SEED)
    return tick_metrics(side, config.bridge)


async def live_stack(config: MiraConfig, stream_s: float, aborts: int) -> dict[str, object]:
    """Against the running sim + bridge: tick period error while streaming, then abort → motion_halted."""
    robot = load_robot()
    codec = UdpCodec(config.udp.key_bytes, robot.nq)
    services = config.services
    rate = config.motion.source_rate_hz
    motion = (services.bridge_motion_udp.host, services.bridge_motion_udp.port)
    frames = gesture_stream(robot, int(stream_s * rate) + 1, rate)
    session = new_session_id()
    halted_ms: list[float] = []
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        async with (
            websockets.connect(
                f"{services.bridge.ws_url}/v1/control", additional_headers=auth_headers(config.udp.key_bytes, "bridge")
            ) as ws,
            httpx.AsyncClient(timeout=5.0) as http,
        ):

            async def stream(response_id: int, seconds: float) -> None:
                start = time.monotonic_ns() + 100_000_000
                for k in range(int(seconds * rate)):
                    packet = Packet(
                        PacketKind.FRAME,
                        session_id_bytes(session),
                        response_id,
                        k,
                        time.monotonic_ns(),
                        start + int(k / rate * 1e9),
                        frames[k % len(frames)],
                    )
                    sock.sendto(codec.encode(packet), motion)
                    await asyncio.sleep(1 / rate)

            async def control(command: str, response_id: int, **extra: str) -> None:
                await ws.send(json.dumps({"type": command, "session_id": session, "response_id": response_id, **extra}))

            await control("bridge_open", 1, kind="speak")
            await stream(1, 0.5)
            reset = await http.post(
                f"{services.sim.http_url}/stats/reset", headers=auth_headers(config.udp.key_bytes, "sim")
            )
            reset.raise_for_status()  # a refused reset would measure the warm-up too
            await stream(1, stream_s)
            ticks = (await http.get(f"{services.sim.http_url}/stats")).json()["telemetry"]
            for response_id in range(2, aborts + 2):
                await control("bridge_open", response_id, kind="speak")
                await stream(response_id, 1.0)
                sent_ns = time.monotonic_ns()
                await control("bridge_abort", response_id)
                deadline = time.monotonic() + 2.0
                while time.monotonic() < deadline:
                    message = json.loads(await asyncio.wait_for(ws.recv(), timeout=2.0))
                    if message.get("event") == "motion_halted" and message["response_id"] == response_id:
                        halted_ms.append((message["at_ns"] - sent_ns) / 1e6)
                        break
    return {
        "tick_period_error_ms": {
            "p50_ms": ticks["period_error_p50_ms"],
            "p99_ms": ticks["period_error_p99_ms"],
            "max_ms": ticks["period_error_max_ms"],
            "missed_ticks": ticks["missed_ticks"],
        },
        "abort_to_motion_halted": percentiles_ms([ms / 1e3 for ms in halted_ms]) | {"observed": len(halted_ms)},
    }


async def run_bench(config: MiraConfig, stream_s: float, aborts: int, replay_only: bool = False) -> dict[str, object]:
    report: dict[str, object] = {"replay": executed_replay(config)}
    if replay_only:
        return report
    for label, busy in (("idle", False), ("busy", True)):
        with cpu_load(busy):
            report[f"projection/{label}"] = projection_latency(config)
            async with running_stack(config, ["sim", "bridge"]):
                report[f"live/{label}"] = await live_stack(config, stream_s, aborts)
    return report


REPLAY_ROWS = (
    ("min clearance at 250 Hz (mm)", "min_clearance_250hz_mm", "clearance_floor_mm", "floor"),
    ("max joint speed / limit at 250 Hz", "max_speed_fraction_250hz", "speed_budget_fraction", "budget"),
    ("min clearance of the 30 Hz frames (mm)", "min_clearance_frames_mm", "configured_clearance_mm", "configured"),
)


def format_replay(replay: dict[str, float]) -> list[str]:
    lines = [f"replay: {replay['ticks']} ticks of the 60 s adversarial replay through bridge and controller"]
    for label, key, reference, name in REPLAY_ROWS:
        lines.append(f"  {label:46} {replay[key]:9.3f}   ({name} {replay[reference]:g})")
    cpu = " / ".join(f"{replay[f'bridge_cpu_{k}_ms']:.2f}" for k in ("p50", "p99", "max"))
    lines.append(f"  {'bridge CPU per frame p50 / p99 / max (ms)':46} {cpu}")
    lines.append(f"  {'guard stops, step-limited ticks':46} {replay['guard_stops']}, {replay['step_limited_ticks']}")
    return lines


def format_report(report: dict[str, object]) -> str:
    lines = []
    for section, rows in report.items():
        if section == "replay":
            continue
        for name, stats in rows.items():  # type: ignore[union-attr]
            cells = [f"{stats[k]:8.2f}ms" if k in stats else f"{'':>9}" for k in ("p50_ms", "p99_ms", "max_ms")]
            lines.append(f"{section + ' ' + name:48} {stats.get('n', stats.get('observed', '')):>6} {' '.join(cells)}")
    header = [f"{'measurement':48} {'n':>6} {'p50':>9} {'p99':>9} {'max':>9}"] if lines else []
    return "\n".join([*header, *lines, *format_replay(report["replay"])])  # type: ignore[arg-type]
