"""The simulated controller's core on a virtual clock: smooth streaming, no extrapolation, safety clamps."""

from __future__ import annotations

import numpy as np
import pytest

from mira_common.config import SimConfig
from mira_common.robot import RobotDescription
from mira_common.udp import Packet, PacketKind
from services.sim.core import ControllerCore, Mode

RATE, SOURCE = 250.0, 30.0
DT = 1 / RATE
SESSION = bytes(range(16))
ELBOW = 9  # astribot_arm_left_joint_4


class Harness:
    """Drives a core like the real loop does: commands between ticks, one tick per 4 ms."""

    def __init__(self, robot: RobotDescription, config: SimConfig | None = None) -> None:
        self.robot = robot
        self.t = 100.0
        self.core = ControllerCore(robot, config or SimConfig(), RATE, SOURCE, now=self.t)
        self.seq = 0
        self.trace: list[np.ndarray] = [self.core.state.q.copy()]

    def send(self, kind: PacketKind, q: np.ndarray | None = None, play: float | None = None, response: int = 1):
        self.seq += 1
        joints = np.zeros(0) if q is None else q
        play_ns = -1 if play is None else int(play * 1e9)
        self.core.on_packet(Packet(kind, SESSION, response, self.seq, int(self.t * 1e9), play_ns, joints), self.t)

    def run(self, seconds: float) -> np.ndarray:
        for _ in range(round(seconds * RATE)):
            self.t += DT
            self.trace.append(self.core.tick(self.t).q.copy())
        return np.array(self.trace)


def pose(robot: RobotDescription, elbow: float) -> np.ndarray:
    q = robot.home.copy()
    q[ELBOW] = elbow
    return q


def test_stream_tracks_frames_with_continuous_velocity(robot: RobotDescription) -> None:
    h = Harness(robot)
    base = robot.home[ELBOW]
    frames = [(h.t + 0.1 + k / SOURCE, base + 0.3 * np.sin(2 * np.pi * 0.8 * k / SOURCE)) for k in range(60)]
    sent = 0
    for _ in range(int(2.5 * RATE)):
        while sent < len(frames) and frames[sent][0] <= h.t + 0.1:  # a 3-frame jitter buffer, like the bridge
            h.send(PacketKind.FRAME, pose(robot, frames[sent][1]), frames[sent][0])
            sent += 1
        h.run(DT)
    q = np.array(h.trace)[:, ELBOW]
    v = np.diff(q) / DT
    accel = np.diff(v) / DT
    assert h.core.counters["step_limited_ticks"] == 0
    # Smooth: the 0.8 Hz, 0.3 rad sine itself peaks at 7.6 rad/s²; once streaming, the spline stays close.
    # (A velocity jump of only 0.05 rad/s at a frame boundary would show up here as 12.5 rad/s².)
    steady = accel[round(0.25 * RATE) : round(1.9 * RATE)]
    assert np.max(np.abs(steady)) < 0.3 * (2 * np.pi * 0.8) ** 2 * 1.2
    # Tracks: at each frame's play time the command is within 1 mrad of the frame.
    ticks = np.array([h.t - (len(q) - 1 - i) * DT for i in range(len(q))])
    for t_play, target in frames[5:50]:
        i = int(np.argmin(np.abs(ticks - t_play)))
        assert abs(q[i] - target) < 0.02


def test_when_frames_stop_it_holds_the_last_frame_and_never_extrapolates(robot: RobotDescription) -> None:
    h = Harness(robot)
    base = robot.home[ELBOW]
    for k in range(10):  # a ramp: extrapolation would overshoot past the last value
        h.send(PacketKind.FRAME, pose(robot, base + 0.02 * k), h.t + 0.05 + k / SOURCE)
    q = h.run(1.5)[:, ELBOW]
    last = base + 0.02 * 9
    assert q.max() <= last + 1e-9
    assert q[-1] == pytest.approx(last, abs=1e-6)  # frames travel as float32
    assert h.core.mode is Mode.HOLD
    assert np.all(np.abs(np.diff(q[-50:])) < 1e-12)


def test_a_jump_is_limited_per_tick(robot: RobotDescription) -> None:
    h = Harness(robot)
    target = pose(robot, robot.upper[ELBOW])
    h.send(PacketKind.FRAME, target, h.t + 1 / SOURCE)
    trace = h.run(1.0)
    steps = np.abs(np.diff(trace, axis=0))
    limit = robot.velocity_limit * DT
    assert np.all(steps <= limit + 1e-12)
    assert h.core.counters["step_limited_ticks"] > 0
    assert trace[-1][ELBOW] == pytest.approx(target[ELBOW], abs=1e-6)


def test_frames_outside_limits_are_clipped(robot: RobotDescription) -> None:
    h = Harness(robot)
    wild = robot.home.copy()
    wild[ELBOW] = robot.upper[ELBOW] + 2.0
    h.send(PacketKind.FRAME, wild, h.t + 0.5)
    trace = h.run(1.5)
    assert np.all(trace <= robot.upper + 1e-12) and np.all(trace >= robot.lower - 1e-12)


def test_move_to_is_minimum_jerk_and_arrives_at_rest(robot: RobotDescription) -> None:
    h = Harness(robot)
    target = pose(robot, robot.home[ELBOW] + 0.5)
    h.send(PacketKind.MOVE_TO, target, h.t + 0.4)
    assert h.core.mode is Mode.MOVE_TO
    q = h.run(0.6)[:, ELBOW]
    arrive = round(0.4 * RATE)
    assert q[arrive] == pytest.approx(target[ELBOW], abs=1e-6)  # frames travel as float32
    v = np.diff(q) / DT
    assert abs(v[0]) < 0.05 and abs(v[arrive]) < 1e-6  # starts and ends at rest
    assert np.argmax(v) == pytest.approx(arrive / 2, abs=2)  # symmetric bell-shaped speed
    assert h.core.mode is Mode.HOLD


def test_hold_decelerates_to_rest_in_bounded_time_and_drops_queued_frames(robot: RobotDescription) -> None:
    config = SimConfig(hold_decel_s=0.1)
    h = Harness(robot, config)
    base = robot.home[ELBOW]
    for k in range(30):
        h.send(PacketKind.FRAME, pose(robot, base + 0.05 * k), h.t + 0.05 + k / SOURCE)
    h.run(0.4)
    assert np.max(np.abs(h.core.state.v)) > 0.5  # moving fast when the abort comes
    h.send(PacketKind.ABORT)
    q = h.run(0.3)[:, ELBOW]
    stop = round(0.1 * RATE)
    tail = q[-round(0.3 * RATE) :]
    assert np.all(np.abs(np.diff(tail[stop:])) < 1e-12), "still moving after hold_decel_s"
    assert not h.core.queue.knots


def test_frames_of_an_aborted_response_are_dropped(robot: RobotDescription) -> None:
    h = Harness(robot)
    h.send(PacketKind.ABORT, response=4)
    for k in range(5):
        h.send(PacketKind.FRAME, pose(robot, robot.home[ELBOW] + 0.3), h.t + 0.1 + k / SOURCE, response=4)
    trace = h.run(0.5)
    assert h.core.counters["stale_dropped"] == 5
    assert np.allclose(trace, robot.home)


def test_non_increasing_sequence_numbers_are_dropped(robot: RobotDescription) -> None:
    h = Harness(robot)
    h.send(PacketKind.FRAME, pose(robot, robot.home[ELBOW] + 0.1), h.t + 0.1)
    h.seq -= 1  # a duplicate
    h.send(PacketKind.FRAME, pose(robot, robot.home[ELBOW] + 0.2), h.t + 0.2)
    assert h.core.counters["out_of_order_dropped"] == 1
    assert len(h.core.queue.knots) == 1


def test_a_sequence_jump_or_an_implausible_play_time_is_dropped_not_adopted(robot: RobotDescription) -> None:
    """The bridge → controller stream has the same lock-out as the producers' (issue 32): windows apply."""
    h = Harness(robot, SimConfig(max_seq_jump=100))
    h.send(PacketKind.FRAME, pose(robot, robot.home[ELBOW] + 0.1), h.t + 0.1)
    h.seq = 2**32 - 2
    h.send(PacketKind.FRAME, pose(robot, robot.home[ELBOW] + 0.1), h.t + 0.2)
    assert h.core.counters["seq_jump_dropped"] == 1
    h.seq = 1
    h.send(PacketKind.FRAME, pose(robot, robot.home[ELBOW] + 0.1), h.t + 0.2)  # the next legitimate frame
    h.send(PacketKind.FRAME, pose(robot, robot.home[ELBOW] + 0.1), h.t + 3600.0)
    h.send(PacketKind.FRAME, pose(robot, robot.home[ELBOW] + 0.1), 2**63 / 1e9)
    assert h.core.counters["implausible_play_time_dropped"] == 2
    assert len(h.core.queue.knots) == 2


def played_first(h: Harness, seconds: float) -> list[tuple[float, object]]:
    """(tick time, trace) for each tick in `seconds` that reports a response's first frame played."""
    played = []
    for _ in range(round(seconds * RATE)):
        h.t += DT
        trace = h.core.tick(h.t).trace
        if trace is not None:
            played.append((h.t, trace))
    return played


def test_the_tick_that_plays_a_responses_first_frame_reports_it_once(robot: RobotDescription) -> None:
    h = Harness(robot)
    first = h.t + 0.1
    h.send(PacketKind.FRAME, pose(robot, 0.2), first + 1 / SOURCE)
    h.send(PacketKind.FRAME, pose(robot, 0.1), first)  # out of order: the earlier frame is still the first
    [(t, trace)] = played_first(h, 0.5)
    assert first <= t < first + DT
    assert trace.name == "first_motion_played" and trace.response_id == 1 and trace.session_id == SESSION.hex()
    assert trace.t_ns == round(t * 1e9) and trace.attrs["frame_ns"] == round(first * 1e9)
    h.send(PacketKind.FRAME, pose(robot, 0.3), h.t + 0.1)  # later frames of the same response: not reported
    assert played_first(h, 0.3) == []
    h.send(PacketKind.FRAME, pose(robot, 0.3), h.t + 0.1, response=2)  # a new response: reported
    assert [trace.response_id for _, trace in played_first(h, 0.3)] == [2]


def test_a_first_frame_dropped_by_a_hold_before_it_plays_is_not_reported(robot: RobotDescription) -> None:
    h = Harness(robot)
    h.send(PacketKind.FRAME, pose(robot, 0.2), h.t + 0.2)
    h.send(PacketKind.HOLD)
    assert played_first(h, 0.4) == []
    resumed = h.t + 0.1
    h.send(PacketKind.FRAME, pose(robot, 0.2), resumed)  # after a resume: its first frame to play
    [(t, _)] = played_first(h, 0.3)
    assert resumed <= t < resumed + DT


def distance_to_polyline(q: np.ndarray, line: np.ndarray) -> float:
    a, b = line[:-1], line[1:]
    along = np.clip(np.sum((q - a) * (b - a), axis=1) / np.maximum(np.sum((b - a) ** 2, axis=1), 1e-300), 0.0, 1.0)
    return float(np.min(np.linalg.norm(a + along[:, None] * (b - a) - q, axis=1)))


def test_a_repeated_frame_is_stopped_on_not_carried_through(robot: RobotDescription) -> None:
    """A held frame (the bridge resends the last safe one) is reached at rest: the spline through the ramp
    into it used to carry the elbow past it (by the finite-difference velocity at the knot), then back."""
    h = Harness(robot)
    base = robot.home[ELBOW]
    ramp = [base + 0.05 * k for k in range(8)]
    for k, value in enumerate([*ramp, ramp[-1], ramp[-1]]):
        h.send(PacketKind.FRAME, pose(robot, value), h.t + 0.1 + k / SOURCE)
    q = h.run(1.0)[:, ELBOW]
    assert q.max() <= ramp[-1] + 1e-6  # frames travel as float32
    assert q[-1] == pytest.approx(ramp[-1], abs=1e-6)


def test_hold_decelerates_along_the_planned_path(robot: RobotDescription) -> None:
    """An abort mid-curve slows down along the spline already planned (the path the bridge checked) instead of
    coasting off it in a straight line, and never faster than the plan."""
    shoulder = robot.joint_names.index("astribot_arm_left_joint_2")

    def circle(k: int) -> np.ndarray:
        q = robot.home.copy()
        q[ELBOW] += 0.3 * np.sin(2 * np.pi * k / SOURCE)
        q[shoulder] -= 0.3 * (1 - np.cos(2 * np.pi * k / SOURCE))
        return q

    planned, held = Harness(robot), Harness(robot)
    for k in range(40):
        for h in (planned, held):
            h.send(PacketKind.FRAME, circle(k), h.t + 0.1 + k / SOURCE)
    planned.run(1.2)
    held.run(0.6)
    held.send(PacketKind.ABORT)
    stop = held.run(0.3)[-round(0.3 * RATE) - 1 :][:, [ELBOW, shoulder]]
    path = np.array(planned.trace)[:, [ELBOW, shoulder]]
    # Every command of the stop lies on the planned path (its 4 ms polyline: within 0.1 mrad of the curve).
    assert max(distance_to_polyline(q, path) for q in stop) < 2e-4  # coasting straight on: 14 mrad off
    speed = lambda trace: np.max(np.linalg.norm(np.diff(trace, axis=0), axis=1))  # noqa: E731
    assert speed(stop) <= speed(path) + 1e-9
    assert np.all(np.abs(np.diff(stop[round(0.1 * RATE) + 1 :], axis=0)) < 1e-12)  # at rest after hold_decel_s
