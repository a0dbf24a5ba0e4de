"""60 s of adversarial frames through the bridge core into the controller core, on a virtual clock.

The simulated trajectory — every 250 Hz command the controller sends to the robot — must have zero
self-contacts, no joint beyond its limits and no per-tick step above the limit, and no frame of an
aborted response may reach the controller.
"""

from __future__ import annotations

import numpy as np

from mira_common.collision import SelfCollisionChecker
from mira_common.config import BridgeConfig, SimConfig
from mira_common.protocol.base import new_session_id, session_id_bytes
from mira_common.protocol.bridge import BridgeAbort, BridgeOpen, MotionKind
from mira_common.robot import RobotDescription
from mira_common.udp import NO_PLAY_TIME, Packet, PacketKind, UdpCodec
from services.bridge.core import BridgeCore, ToSim
from services.bridge.scenarios import adversarial_replay
from services.sim.core import ControllerCore

RATE, SOURCE = 250.0, 30.0
KEY = b"replay-test-key"


class RobotSide:
    """Bridge and controller wired as in deployment, minus the sockets."""

    def __init__(self, robot: RobotDescription) -> None:
        self.robot = robot
        self.codec = UdpCodec(KEY, robot.nq)
        self.t_ns = 1_000_000_000_000
        self.bridge = BridgeCore(robot, BridgeConfig(), self.codec, SOURCE)
        guard = SelfCollisionChecker(robot.load_model(), robot)  # as services/sim/server.py wires it
        self.sim = ControllerCore(
            robot, SimConfig(), RATE, SOURCE, now=self.t_ns / 1e9, guard=lambda q: not guard.check(q)
        )
        self.trajectory: list[np.ndarray] = []
        self.frames_to_sim: dict[int, int] = {}
        self.seq = 0
        self._owed_ticks = 0.0

    def deliver(self, commands: list) -> None:
        for command in commands:
            if isinstance(command, ToSim):
                packet = self.codec.decode(self.codec.encode(command.packet))  # through the wire format
                assert isinstance(packet, Packet)
                if packet.kind in (PacketKind.FRAME, PacketKind.MOVE_TO):
                    self.frames_to_sim[packet.response_id] = self.frames_to_sim.get(packet.response_id, 0) + 1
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
        self.deliver(self.bridge.on_motion(self.codec.encode(packet), self.t_ns))

    def run(self, seconds: float) -> None:
        """Advance time at the control rate; the controller reports state to the bridge at 100 Hz."""
        self._owed_ticks += seconds * RATE
        ticks = round(self._owed_ticks)
        self._owed_ticks -= ticks
        for _ in range(ticks):
            self.t_ns += round(1e9 / RATE)
            q = self.sim.tick(self.t_ns / 1e9).q
            self.trajectory.append(q)
            if len(self.trajectory) % 2 == 0:
                state = Packet(PacketKind.STATE, bytes(16), 0, len(self.trajectory), self.t_ns, NO_PLAY_TIME, q)
                self.deliver(self.bridge.on_state(self.codec.encode(state), self.t_ns))
            self.deliver(self.bridge.on_tick(self.t_ns))


def test_adversarial_replay_yields_a_safe_simulated_trajectory(robot: RobotDescription) -> None:
    side = RobotSide(robot)
    session = new_session_id()
    frames = adversarial_replay(robot, seed=3, frames=1800)  # 60 s at 30 Hz
    aborted: set[int] = set()
    response_id = 0
    for k, frame in enumerate(frames):
        if k % 300 == 0:  # a new response every 10 s; every other one is aborted after 5 s
            response_id += 1
            side.control(BridgeOpen(session_id=session, response_id=response_id, kind=MotionKind.SPEAK))
        if k % 300 == 150 and response_id % 2 == 0:
            side.control(BridgeAbort(session_id=session, response_id=response_id))
            aborted.add(response_id)
            count_at_abort = side.frames_to_sim.get(response_id, 0)
        side.produce(session, response_id, frame)
        if response_id in aborted:
            assert side.frames_to_sim.get(response_id, 0) == count_at_abort, (
                "a frame of an aborted response reached the sim"
            )
        side.run(1 / SOURCE)
    side.run(1.0)

    trajectory = np.array(side.trajectory)
    assert len(trajectory) == round(61 * RATE)
    assert np.all(np.isfinite(trajectory))
    assert np.all(trajectory >= robot.lower - 1e-12) and np.all(trajectory <= robot.upper + 1e-12)
    steps = np.abs(np.diff(trajectory, axis=0))
    assert np.all(steps <= robot.velocity_limit / RATE + 1e-12)
    checker = SelfCollisionChecker(robot.load_model(), robot)
    colliding = [i for i, q in enumerate(trajectory) if checker.check(q)]
    assert colliding == [], f"{len(colliding)} ticks in self-contact, first at {colliding[:5]}"
    # The bridge did the work: the controller's own last-resort guard (stop dead before a self-contact)
    # and its step limiter almost never had to act. Measured over seeds 3-5: at most 1 guard stop, 8 ticks.
    assert side.sim.counters["guard_stops"] <= 3
    assert side.sim.counters["step_limited_ticks"] <= 50
    # The replay really was adversarial: the bridge had to intervene, and the robot moved a lot.
    counters = side.bridge.counters
    assert counters["frames_projected"] > 600 and counters["rejected_non_finite"] > 50
    assert counters["stale_rejected"] > 200  # the rest of the 450 post-abort frames were NaN: rejected at decode
    assert np.ptp(trajectory, axis=0).max() > 1.0
