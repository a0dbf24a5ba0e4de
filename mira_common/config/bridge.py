"""The execution bridge's tunables (services/bridge)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from mira_common.config.sections import Section


class SafetyConfig(Section):
    """Safety projection of every accepted frame (paper section 3.4)."""

    joint_limit_margin_rad: float = Field(0.01, ge=0, description="frames are clamped this far inside the limits")
    min_clearance_m: float = Field(0.02, ge=0, description="CollisionAvoidanceLimit minimum distance")
    collision_detection_m: float = Field(0.05, gt=0, description="pairs closer than this enter the IK constraint")
    collision_gain_per_dt: float = Field(
        0.85, gt=0, le=1, description="CollisionAvoidanceLimit gain = this × solve dt (mink's 0.85 let arms sink 3 cm)"
    )
    velocity_scale: float = Field(0.5, gt=0, le=1, description="VelocityLimit = scale × robot.yaml velocity limits")
    ik_iterations: int = Field(4, ge=1, le=50, description="mink solves per frame (posture converges geometrically)")
    ik_step_clearance_loss_m: float = Field(
        0.002, ge=0, description="an IK step ending closer than min_clearance_m minus this is halved (measured)"
    )
    solver: str = Field("daqp", description="QP solver for mink.solve_ik")
    fallback: Literal["hold"] = Field("hold", description="what to do when projection fails")


class BridgeConfig(Section):
    move_to_s: float = Field(0.3, gt=0, le=2, description="cross-fade into the first frames of a response")
    jitter_buffer_s: float = Field(0.1, ge=0, le=1, description="lead given to frames that carry no play time")
    sync_catch_up: float = Field(
        0.2,
        ge=0,
        lt=0.5,
        description="behind its audio clock (after the first transition or late frames), motion plays this much "
        "faster until it is back on time (0.2: 1.25x speed, so velocities stay within 1.25x the projected budget)",
    )
    min_lead_s: float = Field(0.02, ge=0, description="a frame due sooner than this is late and is moved later")
    halted_speed_rad_s: float = Field(0.05, gt=0, description="abort: motion_halted once every joint is slower")
    max_control_message_bytes: int = Field(16_384, gt=0)
    tick_s: float = Field(
        0.02, gt=0, le=0.1, description="starvation and motion_finished checks (50 Hz: within a 30 Hz frame period)"
    )
    outbox_messages: int = Field(
        64, ge=8, description="messages buffered per control connection before it is dropped as too slow"
    )
    safety: SafetyConfig = SafetyConfig()
