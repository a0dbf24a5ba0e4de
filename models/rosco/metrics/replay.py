"""FK replay: joint trajectories `q` to the tracked bodies' positions, what every metric is computed from.

Positions are those of the `robot.yaml` tracked bodies (the paper's "selected joints"), expressed in the
chassis frame. The chassis is fixed, so speeds equal world-frame speeds. The S1's MuJoCo model is only
replayed kinematically; nothing is stepped.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import mujoco
import numpy as np

from mira_common.robot import load_robot

ROOT_BODY = "chassis_base"


@dataclass(frozen=True)
class ReplayRobot:
    """The S1 model and the ids the metrics need: root body, tracked bodies, robot bodies, self-collision pairs."""

    model: mujoco.MjModel
    root: int
    bodies: np.ndarray
    robot_body: np.ndarray
    self_pairs: frozenset[tuple[int, int]]


@functools.cache
def replay_robot() -> ReplayRobot:
    """The S1 model with the ids the metrics need, compiled once per process."""
    description = load_robot()
    model = description.load_model()

    def body_id(name: str) -> int:
        index = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        if index < 0:
            raise ValueError(f"body {name!r} is not in {description.mjcf_path}")
        return index

    def geom_id(name: str) -> int:
        return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)

    root = body_id(ROOT_BODY)
    pairs = frozenset(
        (min(geom_id(a), geom_id(b)), max(geom_id(a), geom_id(b))) for a, b in description.collision_pairs
    )
    return ReplayRobot(
        model=model,
        root=root,
        bodies=np.array([body_id(name) for name in description.tracked_bodies]),
        robot_body=model.body_rootid == model.body_rootid[root],
        self_pairs=pairs,
    )


def as_q(q: np.ndarray) -> np.ndarray:
    """`q` as a float64 T × nq array (T >= 1) of the S1's joints; ValueError otherwise."""
    q = np.asarray(q, dtype=np.float64)
    nq = replay_robot().model.nq
    if q.ndim != 2 or q.shape[1] != nq or len(q) == 0:
        raise ValueError(f"q must be T × {nq} with T >= 1, got {q.shape}")
    return q


def robot_positions(q: np.ndarray, frame_body: str = ROOT_BODY) -> np.ndarray:
    """FK positions (T, tracked bodies, 3) in the chassis frame: what every metric is computed from.

    `frame_body`: express them in that (moving) body's frame instead, e.g. the torso's for gesture space.
    """
    robot = replay_robot()
    frame_id = (
        robot.root if frame_body == ROOT_BODY else mujoco.mj_name2id(robot.model, mujoco.mjtObj.mjOBJ_BODY, frame_body)
    )
    if frame_id < 0:
        raise ValueError(f"body {frame_body!r} is not in the robot model")
    data = mujoco.MjData(robot.model)
    q = as_q(q)
    out = np.empty((len(q), len(robot.bodies), 3))
    for t, frame in enumerate(q):
        data.qpos[:] = frame
        # mj_kinematics gives the same body positions as mj_forward without the dynamics stages.
        mujoco.mj_kinematics(robot.model, data)
        rotation = data.xmat[frame_id].reshape(3, 3)
        out[t] = (data.xpos[robot.bodies] - data.xpos[frame_id]) @ rotation
    return out
