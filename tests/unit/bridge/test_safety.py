"""The bridge's safety projection: every frame it returns is within limits, budget and clearance."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from mira_common.collision import SelfCollisionChecker
from mira_common.config.bridge import SafetyConfig
from mira_common.robot import RobotDescription
from mira_common.safety.projector import Outcome, ProjectionResult, SafetyProjector
from services.bridge.scenarios import adversarial_replay, pose, unsafe_poses

DT = 1 / 30
# The projector is tested at its tightest setting; deployment defaults (configs/default.yaml) are more
# conservative, chosen by the robot-side replay through the controller (tests/unit/test_robot_side_replay.py).
CONFIG = SafetyConfig(min_clearance_m=0.01, velocity_scale=1.0)
CLEARANCE_TOLERANCE = 0.003  # m below min_clearance_m an output may end, once projection engaged
BUDGET_TOLERANCE = 1e-12  # rad: float rounding of (q_safe ± budget) - q_safe


@pytest.fixture
def projector(robot: RobotDescription) -> SafetyProjector:
    return SafetyProjector(robot, CONFIG, DT)


def assert_safe(
    robot: RobotDescription, checker: SelfCollisionChecker, result: ProjectionResult, previous: np.ndarray
) -> float:
    """The invariants of every output at ``DT``; returns its clearance."""
    q = result.q
    assert q.dtype == np.float64 and q.shape == (robot.nq,)
    assert np.all(q >= robot.lower + CONFIG.joint_limit_margin_rad - 1e-12)
    assert np.all(q <= robot.upper - CONFIG.joint_limit_margin_rad + 1e-12)
    assert np.all(np.abs(q - previous) <= CONFIG.velocity_scale * robot.velocity_limit * DT + BUDGET_TOLERANCE)
    assert checker.check(q) == []
    assert path_is_free(checker, previous, q)
    return checker.min_clearance(q)[0]


def path_is_free(checker: SelfCollisionChecker, q0: np.ndarray, q1: np.ndarray, samples: int = 16) -> bool:
    """No contact on the straight path from ``q0`` to ``q1``, sampled independently of the projector."""
    return not any(checker.check(q0 + (q1 - q0) * s) for s in np.linspace(0.0, 1.0, samples + 1)[1:-1])


def test_home_passes_unchanged(robot: RobotDescription, projector: SafetyProjector) -> None:
    result = projector.project(robot.home)
    assert (result.outcome, result.reason) == (Outcome.PASSED, "")
    np.testing.assert_array_equal(result.q, robot.home)
    assert result.elapsed_s > 0.0


def test_out_of_limit_frame_is_clamped(robot: RobotDescription, projector: SafetyProjector) -> None:
    # Joints whose home is near a limit, so that the clamp stays within one frame's velocity budget.
    target = pose(robot, torso_joint_1=-3.0, torso_joint_2=5.0)
    result = projector.project(target)
    assert (result.outcome, result.reason) == (Outcome.CLAMPED, "joint_limits")
    expected = pose(
        robot,
        torso_joint_1=robot.lower[0] + CONFIG.joint_limit_margin_rad,
        torso_joint_2=robot.upper[1] - CONFIG.joint_limit_margin_rad,
    )
    np.testing.assert_allclose(result.q, expected, atol=1e-15)
    np.testing.assert_array_equal(projector.last_safe, result.q)


def test_big_jump_is_limited_to_the_velocity_budget(
    robot: RobotDescription, checker: SelfCollisionChecker, projector: SafetyProjector
) -> None:
    target = robot.clip(pose(robot, head_joint_1=1.5, arm_left_joint_1=-1.0, arm_right_joint_7=1.2))
    previous = robot.home
    for _ in range(30):
        result = projector.project(target)
        assert_safe(robot, checker, result, previous)
        previous = result.q
    np.testing.assert_allclose(previous, target, atol=1e-6)  # it gets there, at the budgeted speed
    first = SafetyProjector(robot, CONFIG, DT).project(target)
    assert (first.outcome, first.reason) == (Outcome.PROJECTED, "velocity")
    head = robot.joint_names.index("astribot_head_joint_1")  # the slowest of the three: 4 rad/s
    assert first.q[head] == pytest.approx(CONFIG.velocity_scale * robot.velocity_limit[head] * DT)


@pytest.mark.parametrize("name", ["crossed_forearms", "hand_into_chest", "hand_into_hand", "hand_into_head"])
def test_driving_into_self_collision_keeps_the_clearance(
    robot: RobotDescription, checker: SelfCollisionChecker, projector: SafetyProjector, name: str
) -> None:
    unsafe = unsafe_poses(robot)[name]
    assert checker.check(unsafe)
    previous, outcomes, clearances = robot.home, Counter(), []
    for k in range(120):  # 2 s towards the pose, then 2 s commanding it
        result = projector.project(robot.home + (unsafe - robot.home) * min(1.0, (k + 1) / 60))
        clearances.append(assert_safe(robot, checker, result, previous))
        outcomes[result.outcome] += 1
        previous = result.q
    assert outcomes[Outcome.PROJECTED] >= 60 and outcomes[Outcome.HELD] == 0
    # Passed frames keep the clearance by the pass test, projected ones by the projection.
    assert min(clearances) >= CONFIG.min_clearance_m - CLEARANCE_TOLERANCE
    assert np.linalg.norm(previous - robot.home) > 0.3  # it did move towards the pose, not freeze


def towards(robot: RobotDescription, checker: SelfCollisionChecker, target: np.ndarray, clearance: float) -> np.ndarray:
    """The pose on the way from home to ``target`` where the clearance first drops to ``clearance``."""
    low, high = 0.0, 1.0
    for _ in range(40):
        mid = (low + high) / 2
        if checker.min_clearance(robot.home + (target - robot.home) * mid)[0] > clearance:
            low = mid
        else:
            high = mid
    return robot.home + (target - robot.home) * low


def test_a_pose_inside_the_clearance_is_pushed_back_out(
    robot: RobotDescription, checker: SelfCollisionChecker, projector: SafetyProjector
) -> None:
    inside = towards(robot, checker, unsafe_poses(robot)["crossed_forearms"], 0.004)
    projector.reset(inside)
    previous = inside
    for _ in range(3):
        result = projector.project(inside)  # commanding the pose itself
        assert (result.outcome, result.reason) == (Outcome.PROJECTED, "self_collision")
        clearance = assert_safe(robot, checker, result, previous)
        previous = result.q
    assert clearance >= CONFIG.min_clearance_m - CLEARANCE_TOLERANCE


def swing_through_head(robot: RobotDescription) -> tuple[np.ndarray, np.ndarray]:
    """The left hand beside the head, then past it (2 rad at the shoulder): both clear, the path is not."""
    through_head = unsafe_poses(robot)["hand_into_head"]
    shoulder = robot.joint_names.index("astribot_arm_left_joint_1")
    before, after = through_head.copy(), through_head.copy()
    before[shoulder] -= 1.0
    after[shoulder] += 1.0
    return before, after


def test_a_frame_whose_path_cuts_through_the_head_is_not_passed(
    robot: RobotDescription, checker: SelfCollisionChecker
) -> None:
    before, after = swing_through_head(robot)
    assert checker.min_clearance(before)[0] > 0.02 and checker.min_clearance(after)[0] > 0.02
    assert not path_is_free(checker, before, after)
    projector = SafetyProjector(robot, CONFIG, dt=0.25)  # a 4 Hz stream: the 2 rad swing is within budget
    projector.reset(before)
    result = projector.project(after)
    assert (result.outcome, result.reason) == (Outcome.PROJECTED, "swept_collision")
    assert checker.check(result.q) == [] and path_is_free(checker, before, result.q, samples=64)
    for _ in range(3):  # and it still gets there, around the head
        previous, result = result.q, projector.project(after)
        assert path_is_free(checker, previous, result.q, samples=64)
    np.testing.assert_array_equal(result.q, after)


def test_transition_targets_and_paths(robot: RobotDescription, checker: SelfCollisionChecker) -> None:
    projector = SafetyProjector(robot, CONFIG, DT)
    assert projector.dt == DT
    far = pose(robot, head_joint_1=1.5, torso_joint_2=9.0)  # beyond one frame's budget, and beyond a limit
    expected = pose(robot, head_joint_1=1.5, torso_joint_2=robot.upper[1] - CONFIG.joint_limit_margin_rad)
    np.testing.assert_array_equal(projector.validate_pose(far), expected)
    crossed = unsafe_poses(robot)["crossed_forearms"]
    assert projector.validate_pose(crossed) is None
    assert projector.validate_pose(towards(robot, checker, crossed, 0.005)) is None  # clear, but too close
    assert projector.validate_pose(np.full(robot.nq, np.nan)) is None
    assert projector.transition_is_safe(robot.home, expected)
    assert not projector.transition_is_safe(*swing_through_head(robot))
    assert not projector.transition_is_safe(robot.home, crossed)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_frame_is_held(robot: RobotDescription, projector: SafetyProjector, bad: float) -> None:
    moved = projector.project(pose(robot, head_joint_1=0.1)).q
    target = robot.home.copy()
    target[7] = bad
    result = projector.project(target)
    assert (result.outcome, result.reason) == (Outcome.HELD, "non_finite")
    np.testing.assert_array_equal(result.q, moved)
    np.testing.assert_array_equal(projector.last_safe, moved)


def test_solver_failure_is_held(robot: RobotDescription) -> None:
    projector = SafetyProjector(robot, SafetyConfig(solver="no_such_solver"), DT)
    assert projector.project(robot.home).outcome is Outcome.PASSED  # passing needs no solver
    result = projector.project(unsafe_poses(robot)["crossed_forearms"])
    assert (result.outcome, result.reason) == (Outcome.HELD, "solver_failed")
    np.testing.assert_array_equal(result.q, robot.home)


def test_projection_that_still_collides_is_held(
    robot: RobotDescription, checker: SelfCollisionChecker, projector: SafetyProjector, monkeypatch: pytest.MonkeyPatch
) -> None:
    crossed = unsafe_poses(robot)["crossed_forearms"]
    start = towards(robot, checker, crossed, 0.002)
    colliding = towards(robot, checker, crossed, -0.01)  # within one frame's budget of start
    assert checker.check(colliding)
    projector.reset(start)
    # Stands in for a projection gone wrong: the final check must catch whatever the solve lets through.
    monkeypatch.setattr(projector, "_solve", lambda goal, limits: [colliding.copy()])
    result = projector.project(crossed)
    assert (result.outcome, result.reason) == (Outcome.HELD, "still_colliding")
    np.testing.assert_array_equal(result.q, start)


def test_reset_refuses_unsafe_poses(robot: RobotDescription, projector: SafetyProjector) -> None:
    with pytest.raises(ValueError, match="self-collision"):
        projector.reset(unsafe_poses(robot)["hand_into_chest"])
    with pytest.raises(ValueError, match="limits"):
        projector.reset(pose(robot, head_joint_2=2.0))
    with pytest.raises(ValueError, match="finite"):
        projector.reset(np.full(robot.nq, np.nan))
    with pytest.raises(ValueError, match="shape"):
        projector.reset(np.zeros(3))
    np.testing.assert_array_equal(projector.last_safe, robot.home)  # refusals leave it alone
    raised = pose(robot, head_joint_2=0.5)
    projector.reset(raised)
    np.testing.assert_array_equal(projector.last_safe, raised)
    projector.last_safe[:] = 0.0  # a copy: callers cannot corrupt it
    np.testing.assert_array_equal(projector.last_safe, raised)


def test_adversarial_replay_never_leaves_the_safe_set(robot: RobotDescription, checker: SelfCollisionChecker) -> None:
    projector = SafetyProjector(robot, CONFIG, DT)
    previous, outcomes, clearances = robot.home, Counter(), []
    for frame in adversarial_replay(robot, seed=0, frames=1800):  # 60 s at 30 Hz
        result = projector.project(frame)
        clearances.append(assert_safe(robot, checker, result, previous))
        outcomes[result.outcome, result.reason] += 1
        previous = result.q
    assert min(clearances) >= CONFIG.min_clearance_m - CLEARANCE_TOLERANCE
    # The projection (nearly) always finds somewhere to move: measured, only non-finite frames were held.
    other_holds = sum(
        n for (outcome, reason), n in outcomes.items() if outcome is Outcome.HELD and reason != "non_finite"
    )
    assert other_holds <= 18 and outcomes[Outcome.HELD, "solver_failed"] == 0, outcomes
    for key in [
        (Outcome.PASSED, ""),
        (Outcome.CLAMPED, "joint_limits"),
        (Outcome.PROJECTED, "velocity"),
        (Outcome.PROJECTED, "self_collision"),
        (Outcome.HELD, "non_finite"),
    ]:
        assert outcomes[key] >= 50, outcomes  # the replay exercises every path it is meant to
