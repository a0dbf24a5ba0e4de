"""Fixtures shared by every test: the project's S1 description, its compiled model, a collision checker."""

from __future__ import annotations

from typing import TYPE_CHECKING

import pytest

# mira_common first: it picks MuJoCo's offscreen GL backend before mujoco is imported.
from mira_common.collision import SelfCollisionChecker
from mira_common.robot import RobotDescription, load_robot

if TYPE_CHECKING:
    import mujoco


@pytest.fixture(scope="session")
def robot() -> RobotDescription:
    return load_robot()


@pytest.fixture(scope="session")
def model(robot: RobotDescription) -> mujoco.MjModel:
    return robot.load_model()


@pytest.fixture(scope="session")
def checker(model: mujoco.MjModel, robot: RobotDescription) -> SelfCollisionChecker:
    """An independent checker (not the one inside any core under test)."""
    return SelfCollisionChecker(model, robot)
