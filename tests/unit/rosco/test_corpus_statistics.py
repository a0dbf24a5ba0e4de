"""`mira eval corpus`'s statistics on cases with known answers, and the generator style's validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mira_common.robot import RobotDescription
from models.data.gestures.style import GestureStyle
from models.data.motion_file import MotionClip
from models.rosco.metrics.corpus import Distribution, comparison, in_gesture_space, motion_statistics


def test_distribution_is_mean_median_and_90th_percentile() -> None:
    d = Distribution.of(np.arange(11.0))
    assert (d.mean, d.p50, d.p90) == (5.0, 5.0, 9.0)
    assert all(math.isnan(v) for v in (Distribution.of(np.zeros(0)).mean, Distribution.of(np.zeros(0)).p90))


def test_gesture_space_is_in_front_of_the_chest() -> None:
    points = np.array([[0.4, 0.2, 0.2], [0.24, 0.25, -0.11], [0.05, 0.2, 0.2], [0.4, 0.0, 0.7]])
    np.testing.assert_array_equal(in_gesture_space(points), [True, False, False, False])


def test_a_still_clip_has_no_speed_and_a_steady_one_known_speed(robot: RobotDescription) -> None:
    still = MotionClip(np.tile(robot.home, (30, 1)), 30.0, robot.joint_names, "still")
    stats = motion_statistics([still])
    assert stats.wrist_speed.mean == 0.0 and stats.wrist_acceleration.p90 == 0.0
    assert stats.gesture_space_share == 0.0  # hands at home hang at the hips
    assert math.isnan(stats.hold_share)  # a still clip has no holds to speak of
    # One joint at a steady 0.3 rad/s: its speed is exactly that and its acceleration zero.
    q = np.tile(robot.home, (31, 1))
    joint = robot.groups["left_arm"][3]
    q[:, joint] += 0.01 * np.arange(31)
    name = robot.joint_names[joint]
    moving = motion_statistics([MotionClip(q, 30.0, robot.joint_names, "steady")])
    assert moving.joint_speed[name].mean == pytest.approx(0.3, rel=1e-4)
    assert moving.joint_speed[name].p90 == pytest.approx(0.3, rel=1e-4)  # q is stored as float32
    assert moving.joint_acceleration[name].mean == pytest.approx(0.0, abs=0.01)
    assert moving.wrist_speed.mean > 0.0 and moving.seconds == pytest.approx(1.0)
    assert comparison(moving, moving)["wrist speed mean (m/s)"]["ratio"] == pytest.approx(1.0)


@pytest.mark.parametrize(
    "fields",
    [{"beat_gap_s": (0.2, 0.5)}, {"hold_s": (0.3, 0.1)}, {"ready": 1.5}, {"amplitude_gain": 3.0}, {"drift_rad": -0.1}],
)
def test_gesture_style_rejects_values_out_of_range(fields: dict) -> None:
    with pytest.raises(ValueError):
        GestureStyle(**fields)
