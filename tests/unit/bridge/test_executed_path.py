"""The bridge checks the path the controller executes at 250 Hz, not only its 30 Hz frames.

Each scenario's 30 Hz frames are all within the projector's budget and clearance (before this check the
projector passed every one of them unchanged), yet the controller's quintic through them leaves the speed
budget or the clearance between frames. Bridge and controller cores run wired on a virtual clock.
"""

from __future__ import annotations

import numpy as np
import pytest

from mira.bench.robot_side import RobotSide
from mira_common.collision import SelfCollisionChecker
from mira_common.config import BridgeConfig, SimConfig
from mira_common.protocol.base import new_session_id
from mira_common.protocol.bridge import BridgeOpen, MotionKind
from mira_common.robot import RobotDescription
from services.bridge.scenarios import pose, unsafe_poses

SAFETY = BridgeConfig().safety
SOURCE = 30.0
FLOOR = SAFETY.min_clearance_m  # what every frame the projector sends keeps


def play(robot: RobotDescription, frames: list[np.ndarray], response_id: int = 1) -> RobotSide:
    side = RobotSide(robot)
    session = new_session_id()
    side.control(BridgeOpen(session_id=session, response_id=response_id, kind=MotionKind.SPEAK))
    for frame in frames:
        side.produce(session, response_id, frame)
        side.run(1 / SOURCE)
    side.run(0.5)
    return side


def speed_fraction(side: RobotSide) -> float:
    """The largest joint speed over any control tick, as a fraction of that joint's limit."""
    steps = np.abs(np.diff(np.array(side.trajectory), axis=0))
    return float((steps * side.motion.control_rate_hz / side.robot.velocity_limit).max())


def min_clearance(side: RobotSide, checker: SelfCollisionChecker) -> float:
    return min(checker.min_clearance(q, distmax=SAFETY.min_clearance_m)[0] for q in side.trajectory)


def test_frames_within_the_speed_budget_whose_spline_is_not_are_shortened(robot: RobotDescription) -> None:
    """An elbow zig-zag at exactly the budget per frame: the spline through it peaked at 0.9× the limit."""
    elbow = robot.joint_names.index("astribot_arm_left_joint_4")
    step = SAFETY.velocity_scale * robot.velocity_limit[elbow] / SOURCE
    frames = [robot.home] * 3 + [pose(robot, arm_left_joint_4=robot.home[elbow] + step * (k % 2)) for k in range(30)]
    side = play(robot, frames)
    assert speed_fraction(side) <= SAFETY.velocity_scale + 1e-9
    assert side.bridge.counters["projected_executed_path"] > 0  # the bridge shortened frames it used to pass
    assert np.ptp(np.array(side.trajectory)[:, elbow]) > step / 2  # and the elbow still moved


def test_frames_outside_the_clearance_whose_spline_is_not_are_shortened(
    robot: RobotDescription, checker: SelfCollisionChecker
) -> None:
    """A hand driven towards the chest, stopping 21 mm short and easing back: every frame keeps the clearance
    and the budget, but the spline carried the hand on past the last approach frame, to 16.7 mm."""
    target = unsafe_poses(robot)["hand_into_chest"]
    low, high = 0.0, 1.0  # the fraction of the way to the chest where the clearance is 21 mm
    for _ in range(40):
        mid = (low + high) / 2
        low, high = (
            (mid, high) if checker.min_clearance(robot.home + (target - robot.home) * mid)[0] > 0.021 else (low, mid)
        )
    budget = SAFETY.velocity_scale * robot.velocity_limit / SOURCE
    n = int(np.ceil(1.4 * np.max(np.abs((target - robot.home) * low) / budget)))  # at 1/1.4 of the budget
    approach = [robot.home + (target - robot.home) * low * k / n for k in range(n + 1)]
    back = [robot.home + (target - robot.home) * low * (1 - s / n) for s in (0.1, 0.2)]
    frames = [robot.home] * 10 + approach + [back[0]] + [back[1]] * 20
    assert min(checker.min_clearance(frame)[0] for frame in frames) >= 0.021 - 1e-4
    side = play(robot, frames)
    assert min_clearance(side, checker) >= FLOOR
    assert speed_fraction(side) <= SAFETY.velocity_scale + 1e-9


def test_a_superseded_stream_stops_along_its_path_where_the_next_one_starts(robot: RobotDescription) -> None:
    """A new response takes over a moving robot: the controller stops along its plan (checked) and the bridge
    starts the new stream from where that stop ends, the pose it predicts with the controller's own law."""
    elbow = robot.joint_names.index("astribot_arm_left_joint_4")
    side = RobotSide(robot)
    session = new_session_id()
    side.control(BridgeOpen(session_id=session, response_id=1, kind=MotionKind.SPEAK))
    for k in range(15):  # 0.25 (1 - cos) rad: superseded on the way back, at 0.6 of the elbow's budget
        q = pose(robot, arm_left_joint_4=robot.home[elbow] + 0.25 * (1 - np.cos(np.pi * k / 10)))
        side.produce(session, 1, q)
        side.run(1 / SOURCE)
    side.control(BridgeOpen(session_id=session, response_id=2, kind=MotionKind.SPEAK))  # aborts response 1
    superseded_at = len(side.trajectory)
    sent_before = len(side.frames_sent)
    for _ in range(15):
        side.produce(session, 2, robot.home)
        side.run(1 / SOURCE)
    side.run(0.5)
    stop_ticks = round(SimConfig().hold_decel_s * side.motion.control_rate_hz)
    stopped = side.trajectory[superseded_at + stop_ticks - 1]
    assert np.max(np.abs(stopped - side.frames_sent[sent_before])) < 1e-6  # the new stream's first frame
    stop = np.array(side.trajectory[superseded_at - 1 : superseded_at + stop_ticks])[:, elbow]
    assert stop[0] - stop[-1] > 1e-2 and np.all(np.diff(stop) <= 1e-12)  # on along its path, never turning back
    assert speed_fraction(side) <= SAFETY.velocity_scale + 1e-9
    assert side.trajectory[-1][elbow] == pytest.approx(robot.home[elbow], abs=1e-6)
