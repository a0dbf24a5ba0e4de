"""Motion scenarios for tests, benchmarks and the demo: named unsafe poses and an adversarial replay.

Everything here is deterministic given its seed, and every unsafe pose really self-collides in the
project's S1 model (tests check it).
"""

from __future__ import annotations

import numpy as np

from mira_common.robot import RobotDescription


def pose(robot: RobotDescription, **values: float) -> np.ndarray:
    """Home with some joints overridden; keys drop the ``astribot_`` prefix."""
    q = robot.home.copy()
    for short, value in values.items():
        q[robot.joint_names.index(f"astribot_{short}")] = value
    return q


def both_arms(robot: RobotDescription, **left: float) -> np.ndarray:
    """Home with both arms set from left-arm values (``j1=...``), mirrored: joints 1, 3, 5, 7 flip sign."""
    values = {}
    for key, value in left.items():
        index = int(key[1:])
        values[f"arm_left_joint_{index}"] = value
        values[f"arm_right_joint_{index}"] = -value if index % 2 else value
    return pose(robot, **values)


def unsafe_poses(robot: RobotDescription) -> dict[str, np.ndarray]:
    """Self-colliding targets: forearms crossed, a hand in the chest, the hands in each other, a hand in the head."""
    return {
        "crossed_forearms": both_arms(robot, j1=-0.8, j2=0.4, j3=-0.7, j4=1.4),
        "hand_into_chest": pose(
            robot, arm_left_joint_1=-0.6, arm_left_joint_2=0.3, arm_left_joint_3=-0.5, arm_left_joint_4=2.2
        ),
        "hand_into_hand": both_arms(robot, j1=-0.5, j2=0.38, j3=-1.4, j4=1.77, j6=-0.34),
        "hand_into_head": pose(
            robot, arm_left_joint_1=-1.9, arm_left_joint_2=-0.3, arm_left_joint_3=-1.4, arm_left_joint_4=2.1
        ),
    }


def adversarial_replay(robot: RobotDescription, seed: int, frames: int) -> list[np.ndarray]:
    """Segments of random joint jumps, beyond-limit values, self-colliding targets (reached in one jump or
    interpolated, exact or jittered) and non-finite frames."""
    rng = np.random.default_rng(seed)
    unsafe = list(unsafe_poses(robot).values())
    span = robot.upper - robot.lower
    out: list[np.ndarray] = []
    current = robot.home.copy()
    while len(out) < frames:
        mode, length = int(rng.integers(6)), int(rng.integers(5, 60))
        goal = {
            0: lambda: rng.uniform(robot.lower, robot.upper),  # anywhere in the limits, torso included
            1: lambda: rng.uniform(robot.lower - span, robot.upper + span),  # far beyond the limits
            2: lambda: unsafe[rng.integers(len(unsafe))],
            3: lambda: unsafe[rng.integers(len(unsafe))] + rng.normal(0.0, 0.1, robot.nq),
            4: lambda: robot.home + rng.normal(0.0, 0.3, robot.nq),
            5: lambda: None,
        }[mode]()
        for k in range(length):
            if goal is None:
                frame = current.copy()
                frame[rng.integers(robot.nq)] = rng.choice([np.nan, np.inf, -np.inf])
            elif rng.random() < 0.5:
                frame = current + (goal - current) * (k + 1) / length
            else:
                frame = goal
            out.append(frame)
        if goal is not None:
            current = goal
    return out[:frames]


GESTURE_JOINTS = (
    "head_joint_1",
    "head_joint_2",
    "arm_left_joint_1",
    "arm_left_joint_4",
    "arm_left_joint_7",
    "arm_right_joint_1",
    "arm_right_joint_4",
    "arm_right_joint_7",
)


def gesture_stream(robot: RobotDescription, frames: int, rate_hz: float, seed: int = 0) -> np.ndarray:
    """A smooth, safe co-speech-like stream around home: both arms and the head sway at speech rhythms."""
    rng = np.random.default_rng(seed)
    t = np.arange(frames)[:, None] / rate_hz
    joints = [robot.joint_names.index(f"astribot_{name}") for name in GESTURE_JOINTS]
    amplitude = rng.uniform(0.08, 0.25, len(joints))
    frequency = rng.uniform(0.3, 1.5, len(joints))
    phase = rng.uniform(0, 2 * np.pi, len(joints))
    q = np.repeat(robot.home[None], frames, axis=0)
    q[:, joints] += amplitude * np.sin(2 * np.pi * frequency * t + phase)
    return q
