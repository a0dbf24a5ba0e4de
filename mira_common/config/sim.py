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
