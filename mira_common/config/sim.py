"""The simulated controller's tunables (services/sim)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from mira_common.config.sections import Section


class SimConfig(Section):
    physics: Literal["dynamic", "kinematic"] = Field(
        "kinematic",
        description="kinematic: the robot is where it is commanded, like a stiff servo; "
        "dynamic: MuJoCo steps the MJCF's (softer) position actuators",
    )
    spin_before_tick_ms: float = Field(
        0.5, ge=0, le=4, description="busy-wait this long before each tick for timing (costs ~12% of a core)"
    )
    hold_decel_s: float = Field(0.1, gt=0, le=1.0, description="hold/abort: time to decelerate to rest")
    min_move_s: float = Field(0.05, gt=0, description="shortest move_to the controller accepts")
    step_limit_scale: float = Field(1.0, gt=0, le=1.0, description="per-tick step limit = scale·v_max·dt")
    max_queued_frames: int = Field(256, gt=0, description="stream knots buffered ahead of play time")
    state_udp_rate_hz: float = Field(100.0, ge=50, description="state datagrams to the bridge")
    state_ws_rate_hz: float = Field(50.0, ge=1, description="state messages to viewers")
    telemetry_window: int = Field(15_000, gt=0, description="ticks kept for period-error percentiles (60 s)")
    viewer_queue_messages: int = Field(
        8, ge=1, description="state messages buffered per viewer; a slow viewer loses the oldest"
    )
    max_seq_jump: int = Field(
        65_536,
        ge=1,
        le=2**31,
        description="a command's seq may be at most this far past the last of its response (the bridge numbers "
        "each response from 1); beyond is dropped and counted, not adopted",
    )
    max_play_ahead_s: float = Field(
        60.0,
        gt=0,
        le=600,
        description="a frame playing further ahead than this is dropped: the bridge sends frames at most "
        "bridge.max_play_ahead_s plus the lateness it stretches a response by (< bridge.max_play_late_s) ahead",
    )
    max_play_late_s: float = Field(
        30.0, gt=0, le=600, description="a frame whose play time passed longer ago than this is dropped"
    )
