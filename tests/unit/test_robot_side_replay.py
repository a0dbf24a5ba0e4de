"""60 s of adversarial frames through the bridge core into the controller core, on a virtual clock.

The simulated trajectory — every 250 Hz command the controller sends to the robot — must have zero
self-contacts, no joint beyond its limits, keep the clearance floor and the speed budget the bridge is
configured with at every tick (not only at its 30 Hz frames), and no frame of an aborted response may
reach the controller.
"""

from __future__ import annotations

import numpy as np

from mira.bench.robot_side import RobotSide, replay_adversarial, tick_metrics
from mira_common.collision import SelfCollisionChecker
from mira_common.config import BridgeConfig
from mira_common.robot import RobotDescription

RATE = 250.0
# The bridge models the controller's replan when a frame arrives at the send time; the controller makes it at
# its next tick (measured: 18.01 mm against the 18 mm floor).
MODEL_TOLERANCE_MM = 0.1


def test_adversarial_replay_yields_a_safe_simulated_trajectory(robot: RobotDescription) -> None:
    side = RobotSide(robot)
    replay = replay_adversarial(side, seed=3, frames=1800)
    for response_id, sent_at_abort in replay.aborted.items():
        assert side.frames_to_sim.get(response_id, 0) == sent_at_abort, "a frame of an aborted response reached the sim"

    trajectory = np.array(side.trajectory)
    assert len(trajectory) == round(61 * RATE)
    assert np.all(np.isfinite(trajectory))
    assert np.all(trajectory >= robot.lower - 1e-12) and np.all(trajectory <= robot.upper + 1e-12)
    checker = SelfCollisionChecker(robot.load_model(), robot)
    colliding = [i for i, q in enumerate(trajectory) if checker.check(q)]
    assert colliding == [], f"{len(colliding)} ticks in self-contact, first at {colliding[:5]}"
    # The bridge checks the path the controller executes between its frames: the clearance floor and the speed
    # budget hold at every tick (before: 1.1 mm and 0.87× the limits, between frames that kept them).
    metrics = tick_metrics(side, BridgeConfig())
    assert metrics["min_clearance_250hz_mm"] >= metrics["clearance_floor_mm"] - MODEL_TOLERANCE_MM
    assert metrics["max_speed_fraction_250hz"] <= metrics["speed_budget_fraction"] + 1e-9
    # So the controller's own last lines (stop dead before a self-contact, the per-tick step limit) never act.
    assert side.sim.counters["guard_stops"] == 0
    assert side.sim.counters["step_limited_ticks"] == 0
    # The replay really was adversarial: the bridge had to intervene, and the robot moved a lot.
    counters = side.bridge.counters
    assert counters["frames_projected"] > 600 and counters["rejected_non_finite"] > 50
    assert counters["stale_rejected"] > 200  # the rest of the 450 post-abort frames were NaN: rejected at decode
    assert np.ptp(trajectory, axis=0).max() > 1.0
