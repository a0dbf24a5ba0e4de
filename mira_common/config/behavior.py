"""The behavior library's tunables (services/behavior)."""

from __future__ import annotations

from pathlib import Path

from pydantic import Field

from mira_common.config.sections import Section


class ClipValidationConfig(Section):
    """What every pre-authored clip must satisfy; stricter than the bridge, so clips pass it unprojected."""

    limit_margin_rad: float = Field(0.05, ge=0, description="every frame this far inside the joint limits")
    velocity_fraction: float = Field(
        0.4, gt=0, le=1, description="peak joint speed ≤ this × robot.yaml limit (the bridge admits 0.5×)"
    )
    max_acceleration_rad_s2: float = Field(40.0, gt=0, description="peak joint acceleration")
    min_clearance_m: float = Field(0.03, ge=0, description="self-collision clearance (the bridge needs 0.02)")
    neutral_tolerance_rad: float = Field(0.05, ge=0, description="first and last frame this close to home")


class BehaviorConfig(Section):
    library_dir: Path = Field(Path("robots/astribot_s1/behaviors"), description="clip files, relative to the repo")
    seed: int = Field(0, description="clip choice is seeded; no clip repeats immediately within a family")
    lead_s: float = Field(0.15, ge=0, le=1, description="play-time lead of the first frame of a clip")
    hold_families: tuple[str, ...] = Field(
        ("listen",),
        description="families that hold their most expressive pose until stopped (listen while the user speaks)",
    )
    tick_s: float = Field(
        0.005, gt=0, le=0.03, description="frame clock: 30 Hz frames leave within this long of their send time"
    )
    outbox_messages: int = Field(
        64, ge=8, description="messages buffered per CORTEX connection before it is dropped as too slow"
    )
    validation: ClipValidationConfig = ClipValidationConfig()
