"""The mink limit stack of every S1 IK problem (the bridge's projection, retargeting): joint, velocity, collision.

Joint limits, the velocity limits scaled by ``velocity_scale`` and a collision limit over ``robot.yaml``'s pairs
that pushes pairs inside the clearance apart (``SeparatingCollisionLimit``); the fallback, for when pushing
apart is infeasible, keeps mink's own collision limit, which only forbids approaching.
"""

from __future__ import annotations

from dataclasses import dataclass

import mink
import mujoco
import numpy as np

from mira_common.config.bridge import SafetyConfig
from mira_common.robot import RobotDescription


class SeparatingCollisionLimit(mink.CollisionAvoidanceLimit):
    """mink's collision limit, except that pairs already inside the minimum distance must move apart.

    mink only stops such pairs from approaching further, so linearisation errors add up frame after frame
    (measured: an arm pushed against the pelvis slid from 6 mm to touching in 15 frames). Here the bound
    ``gain × (d - d_min) / dt`` holds on both sides of ``d_min``.
    """

    def __init__(self, model: mujoco.MjModel, *args: object, **kwargs: object) -> None:
        super().__init__(model, *args, **kwargs)
        self._distance_fromto = np.empty(6)

    def compute_qp_inequalities(self, configuration: mink.Configuration, dt: float) -> mink.Constraint:
        constraint = super().compute_qp_inequalities(configuration, dt)
        h = constraint.h
        # mink gives exactly bound_relaxation to pairs at or inside d_min, strictly more to pairs outside.
        for idx in np.flatnonzero(h == self.bound_relaxation).tolist():
            g1, g2 = self.geom_id_pairs[idx]
            dist = mujoco.mj_geomDistance(
                self.model, configuration.data, g1, g2, self.collision_detection_distance, self._distance_fromto
            )
            h[idx] += self.gain * (dist - self.minimum_distance_from_collisions) / dt
        return constraint


@dataclass(frozen=True)
class LimitStack:
    """The limits to solve under, and the fallback to retry with when mink finds them infeasible."""

    limits: list[mink.Limit]
    fallback: list[mink.Limit]

    @classmethod
    def build(
        cls,
        model: mujoco.MjModel,
        robot: RobotDescription,
        config: SafetyConfig,
        dt: float,
        clearance_m: float,
        joint_margin_rad: float = 0.0,
    ) -> LimitStack:
        """The stack for solves of ``dt`` each (one IK iteration, not the frame), from ``config``'s velocity
        scale, collision detection distance and gain; the collision limit keeps pairs ``clearance_m`` apart,
        the joint limit keeps ``joint_margin_rad`` inside the joint range."""
        by_first: dict[str, list[str]] = {}
        for a, b in robot.collision_pairs:
            by_first.setdefault(a, []).append(b)
        box_limits: list[mink.Limit] = [
            mink.ConfigurationLimit(model, min_distance_from_limits=joint_margin_rad),
            mink.VelocityLimit(
                model,
                dict(zip(robot.joint_names, (config.velocity_scale * robot.velocity_limit).tolist(), strict=True)),
            ),
        ]
        collision_args = {
            # One group per first geom reproduces robot.yaml's pair list exactly (mink takes group products).
            "geom_pairs": [([a], bs) for a, bs in by_first.items()],
            # mink bounds a per-solve displacement by gain × gap / dt: a gain scaled by the solve's dt lets
            # each solve close that fraction of the gap, whatever the frame rate.
            "gain": config.collision_gain_per_dt * dt,
            "minimum_distance_from_collisions": clearance_m,
            "collision_detection_distance": config.collision_detection_m,
        }
        # Pushing apart can be infeasible within the velocity limits (deep inside the clearance): then only
        # forbid approaching, which standing still always satisfies.
        return cls(
            limits=[*box_limits, SeparatingCollisionLimit(model, **collision_args)],
            fallback=[*box_limits, mink.CollisionAvoidanceLimit(model, **collision_args)],
        )
