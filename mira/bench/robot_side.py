"""The robot side in process on a virtual clock: the bridge core and the controller core wired as in deployment,
minus the sockets, and the 60 s adversarial replay through both, measured at every control tick.

Used by `mira bench bridge` (its replay rows) and by the replay test (tests/unit/test_robot_side_replay.py).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from mira_common.collision import SelfCollisionChecker
from mira_common.config import BridgeConfig, MotionConfig, SimConfig
from mira_common.protocol.base import new_session_id, session_id_bytes
from mira_common.protocol.bridge import BridgeAbort, BridgeOpen, MotionKind
from mira_common.robot import RobotDescription
from mira_common.udp import NO_PLAY_TIME, Packet, PacketKind, UdpCodec
from services.bridge.core import BridgeCore, Command, ToSim
from services.bridge.scenarios import adversarial_replay
from services.sim.core import ControllerCore

KEY = b"replay-test-key"
REPLAY_SEED = 3
RESPONSE_FRAMES = 300  # a new response every 10 s of 30 Hz frames; every other one is aborted halfway


class RobotSide:
    """Bridge and controller wired as in deployment, minus the sockets; the controller reports state at 100 Hz."""

    def __init__(
        self,
        robot: RobotDescription,
        bridge: BridgeConfig | None = None,
        sim: SimConfig | None = None,
        motion: MotionConfig | None = None,
    ) -> None:
        self.robot = robot
        self.motion = motion or MotionConfig()
        sim = sim or SimConfig()
        self.codec = UdpCodec(KEY, robot.nq)
        self.t_ns = 1_000_000_000_000
        rate, source = self.motion.control_rate_hz, self.motion.source_rate_hz
        self.bridge = BridgeCore(
            robot, bridge or BridgeConfig(), self.codec, source, control_rate_hz=rate, hold_decel_s=sim.hold_decel_s
        )
        guard = SelfCollisionChecker(robot.load_model(), robot)  # as services/sim/server.py wires it
        self.sim = ControllerCore(robot, sim, rate, source, now=self.t_ns / 1e9, guard=lambda q: not guard.check(q))
        self.trajectory: list[np.ndarray] = []  # every control tick's command
        self.frames_sent: list[np.ndarray] = []  # every frame the bridge sent the controller
        self.frames_to_sim: dict[int, int] = {}
        self.frame_cpu_s: list[float] = []  # the bridge's CPU time per frame it forwarded
        self.seq = 0
        self._owed_ticks = 0.0

    def deliver(self, commands: list[Command]) -> None:
        for command in commands:
            if isinstance(command, ToSim):
                packet = self.codec.decode(self.codec.encode(command.packet))  # through the wire format
                assert isinstance(packet, Packet)
                if packet.kind in (PacketKind.FRAME, PacketKind.MOVE_TO):
                    self.frames_to_sim[packet.response_id] = self.frames_to_sim.get(packet.response_id, 0) + 1
                    self.frames_sent.append(packet.joints.astype(np.float64))
                self.sim.on_packet(packet, self.t_ns / 1e9)

    def control(self, message: object) -> None:
        self.deliver(self.bridge.on_control(message, self.t_ns))  # type: ignore[arg-type]

    def produce(self, session: str, response_id: int, q: np.ndarray) -> None:
        """A producer frame; NaNs travel as the raw bytes a buggy producer would send."""
        self.seq += 1
        joints = np.asarray(q, dtype="<f4")
        packet = Packet(
            PacketKind.FRAME, session_id_bytes(session), response_id, self.seq, self.t_ns, NO_PLAY_TIME, joints
        )
        data = self.codec.encode(packet)
        start = time.thread_time()
        commands = self.bridge.on_motion(data, self.t_ns)
        elapsed = time.thread_time() - start
        if any(isinstance(command, ToSim) and command.packet.kind is PacketKind.FRAME for command in commands):
            self.frame_cpu_s.append(elapsed)  # rejected frames cost next to nothing: not counted
        self.deliver(commands)

    def run(self, seconds: float) -> None:
        """Advance time at the control rate; the controller reports state to the bridge at 100 Hz."""
        rate = self.motion.control_rate_hz
        self._owed_ticks += seconds * rate
        ticks = round(self._owed_ticks)
        self._owed_ticks -= ticks
        for _ in range(ticks):
            self.t_ns += round(1e9 / rate)
            q = self.sim.tick(self.t_ns / 1e9).q
            self.trajectory.append(q)
            if len(self.trajectory) % 2 == 0:
                state = Packet(PacketKind.STATE, bytes(16), 0, len(self.trajectory), self.t_ns, NO_PLAY_TIME, q)
                self.deliver(self.bridge.on_state(self.codec.encode(state), self.t_ns))
            self.deliver(self.bridge.on_tick(self.t_ns))


@dataclass
class Replay:
    side: RobotSide
    aborted: dict[int, int] = field(default_factory=dict)  # response id: frames it had sent when aborted


def replay_adversarial(side: RobotSide, seed: int = REPLAY_SEED, frames: int = 1800) -> Replay:
    """The adversarial replay (60 s at 30 Hz) through ``side``, then 1 s to settle: a new response every 10 s,
    every other one aborted after 5 s (the frames after it are stale)."""
    session = new_session_id()
    replay = Replay(side)
    response_id = 0
    for k, frame in enumerate(adversarial_replay(side.robot, seed, frames)):
        if k % RESPONSE_FRAMES == 0:
            response_id += 1
            side.control(BridgeOpen(session_id=session, response_id=response_id, kind=MotionKind.SPEAK))
        if k % RESPONSE_FRAMES == RESPONSE_FRAMES // 2 and response_id % 2 == 0:
            side.control(BridgeAbort(session_id=session, response_id=response_id))
            replay.aborted[response_id] = side.frames_to_sim.get(response_id, 0)
        side.produce(session, response_id, frame)
        side.run(1 / side.motion.source_rate_hz)
    side.run(1.0)
    return replay


def tick_metrics(side: RobotSide, bridge: BridgeConfig) -> dict[str, float]:
    """What the controller commanded at every tick against what the bridge is configured to keep."""
    robot = side.robot
    trajectory = np.array(side.trajectory)
    checker = SelfCollisionChecker(robot.load_model(), robot)
    distmax = bridge.safety.min_clearance_m  # exact below the configured clearance (the rows report no more)
    ticks = [checker.min_clearance(q, distmax=distmax)[0] for q in trajectory]
    frames = [checker.min_clearance(q, distmax=distmax)[0] for q in side.frames_sent]
    speed = np.abs(np.diff(trajectory, axis=0)) * side.motion.control_rate_hz / robot.velocity_limit
    cpu_ms = np.array(side.frame_cpu_s) * 1e3
    return {
        "ticks": len(trajectory),
        "min_clearance_250hz_mm": 1e3 * float(min(ticks)),
        "max_speed_fraction_250hz": float(speed.max()),
        "min_clearance_frames_mm": 1e3 * float(min(frames)),
        "configured_clearance_mm": 1e3 * bridge.safety.min_clearance_m,
        "clearance_floor_mm": 1e3 * bridge.safety.min_clearance_m,
        "speed_budget_fraction": bridge.safety.velocity_scale,
        "bridge_cpu_p50_ms": float(np.percentile(cpu_ms, 50)),
        "bridge_cpu_p99_ms": float(np.percentile(cpu_ms, 99)),
        "bridge_cpu_max_ms": float(cpu_ms.max()),
        "guard_stops": side.sim.counters["guard_stops"],
        "step_limited_ticks": side.sim.counters["step_limited_ticks"],
    }
