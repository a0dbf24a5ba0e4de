"""The simulated robot under the controller: both plants follow joint commands."""

from __future__ import annotations

import numpy as np

from mira_common.robot import RobotDescription
from services.sim.plant import Plant


def target_pose(robot: RobotDescription) -> np.ndarray:
    q = robot.home.copy()
    q[[6, 9, 19, 22]] += [0.2, 0.3, -0.2, 0.3]  # both shoulders and elbows
    q[4] += 0.3  # head yaw
    return q


def test_kinematic_plant_is_exactly_where_commanded(robot: RobotDescription) -> None:
    plant = Plant(robot, "kinematic", 0.004)
    q = target_pose(robot)
    assert np.array_equal(plant.apply(q), q)


def test_dynamic_plant_tracks_a_held_command(robot: RobotDescription) -> None:
    plant = Plant(robot, "dynamic", 0.004)
    assert plant._ctrl_map.shape == (plant.model.nu, robot.nq)
    q = target_pose(robot)
    for _ in range(250):  # 1 s
        measured = plant.apply(q)
    arm_and_head = [4, 6, 9, 19, 22]
    assert np.max(np.abs(measured[arm_and_head] - q[arm_and_head])) < 0.02
    assert np.all(np.isfinite(measured))
