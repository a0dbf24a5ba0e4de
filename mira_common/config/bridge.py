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
        0.002,
        ge=0,
        description="the IK's collision limit keeps min_clearance_m plus this: its linearised distances lose up to "
        "this much in one step (measured), and a step ending closer than min_clearance_m is halved",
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
        "faster until it is back on time (0.2: 1.25x speed; frames are shortened where that would leave the speed "
        "budget at the controller)",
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
    # Plausibility windows (issue 32): a value beyond one is rejected and counted, never adopted, so one
    # forged or corrupt number cannot move a floor, a sequence or a clock for good.
    max_play_ahead_s: float = Field(
        10.0,
        gt=0,
        le=600,
        description="a frame may play at most this long after it arrives (ROSCO leads by rosco.max_lead_s, "
        "behaviors by behavior.lead_s); one further ahead is rejected",
    )
    max_play_late_s: float = Field(
        30.0,
        gt=0,
        le=600,
        description="a frame whose play time passed longer ago than this is rejected, not stretched into the "
        "response (a late frame within it is moved later, smoothly)",
    )
    max_seq_jump: int = Field(
        65_536,
        ge=1,
        le=2**31,
        description="a datagram's seq may be at most this far past the last accepted of its response (about this "
        "for its first): producers number each response from 1, and loss or frames refused while paused leave far "
        "smaller gaps; a forged 2^32-1 is rejected, not adopted",
    )
    max_response_id_jump: int = Field(
        65_536,
        ge=1,
        le=2**32,
        description="bridge_open / bridge_abort may name a response at most this far beyond the session's newest "
        "(its floor or its open response; 0 for a new session): CORTEX numbers responses 1, 2, …, so a floor "
        "raised to 2^64-1 would refuse the session for good",
    )
    safety: SafetyConfig = SafetyConfig()
