"""Offline validation of behavior clips: limits, speed, acceleration, self-clearance, neutral ends."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from mira_common.collision import SelfCollisionChecker
from mira_common.config.behavior import ClipValidationConfig
from mira_common.robot import RobotDescription
from services.behavior.clip import Clip


@dataclass(frozen=True)
class ClipReport:
    """Outcome of validating one clip; ``ok`` iff ``problems`` is empty."""

    clip: str
    ok: bool
    problems: tuple[str, ...]
    limit_margin_rad: float  # smallest distance of any frame to a joint limit (negative: outside)
    peak_velocity_ratio: float  # max |Δq|·fps / velocity limit
    peak_acceleration_rad_s2: float
    min_clearance_m: float
    clearance_pair: tuple[str, str]
    frames: int
    duration_s: float


def validate_clip(
    clip: Clip, robot: RobotDescription, config: ClipValidationConfig, checker: SelfCollisionChecker
) -> ClipReport:
    """Check one clip against ``config``; every failed check adds a problem (the first offending frame)."""
    frames = clip.frames
    problems: list[str] = []
    if frames.ndim != 2 or frames.shape[1] != robot.nq or len(frames) < 2:
        raise ValueError(f"clip {clip.name}: frames must be (n >= 2, {robot.nq}), got {frames.shape}")
    if not np.all(np.isfinite(frames)):
        frame = int(np.argwhere(~np.isfinite(frames))[0, 0])
        return ClipReport(
            clip.name, False, (f"non-finite value at frame {frame}",), np.nan, np.nan, np.nan, np.nan, ("", ""),
            len(frames), clip.duration_s,
        )  # fmt: skip

    def first(mask: np.ndarray) -> tuple[int, str]:
        frame, joint = np.argwhere(mask)[0]
        return int(frame), robot.joint_names[joint]

    margin = np.minimum(frames - robot.lower, robot.upper - frames)
    # Home itself may sit nearer a limit than the margin (torso_joint_1: 0.04 rad); such a joint need only
    # come no nearer than home, else no clip could start at home.
    home_margin = np.minimum(robot.home - robot.lower, robot.upper - robot.home)
    required = np.minimum(config.limit_margin_rad, home_margin) - 1e-9
    if np.any(margin < required):
        frame, joint = first(margin < required)
        problems.append(
            f"{joint} is {margin[frame, robot.joint_names.index(joint)]:.3f} rad from its limit at frame {frame} "
            f"(need ≥ {config.limit_margin_rad})"
        )

    velocity = np.diff(frames, axis=0) * clip.fps
    ratio = np.abs(velocity) / robot.velocity_limit
    if ratio.max() > config.velocity_fraction:
        frame, joint = first(ratio > config.velocity_fraction)
        problems.append(
            f"{joint} moves at {ratio.max():.2f}× its velocity limit at frame {frame} (max {config.velocity_fraction})"
        )

    acceleration = np.abs(np.diff(velocity, axis=0)) * clip.fps
    peak_acc = float(acceleration.max()) if len(acceleration) else 0.0
    if peak_acc > config.max_acceleration_rad_s2:
        frame, joint = first(acceleration > config.max_acceleration_rad_s2)
        problems.append(
            f"{joint} accelerates at {peak_acc:.1f} rad/s² at frame {frame} (max {config.max_acceleration_rad_s2})"
        )

    clearance, pair, worst_frame = np.inf, ("", ""), -1
    for k, q in enumerate(frames):
        distance, g1, g2 = checker.min_clearance(q)
        if distance < clearance:
            clearance, pair, worst_frame = distance, (g1, g2), k
    if clearance < config.min_clearance_m:
        problems.append(
            f"{pair[0]}–{pair[1]} clearance {clearance * 1000:.1f} mm at frame {worst_frame} "
            f"(need ≥ {config.min_clearance_m * 1000:.0f} mm)"
        )

    for label, q in (("first", frames[0]), ("last", frames[-1])):
        offset = np.abs(q - robot.home)
        if offset.max() > config.neutral_tolerance_rad:
            joint = robot.joint_names[int(offset.argmax())]
            problems.append(
                f"{label} frame is {offset.max():.3f} rad from home at {joint} (max {config.neutral_tolerance_rad})"
            )

    return ClipReport(
        clip=clip.name,
        ok=not problems,
        problems=tuple(problems),
        limit_margin_rad=float(margin.min()),
        peak_velocity_ratio=float(ratio.max()),
        peak_acceleration_rad_s2=peak_acc,
        min_clearance_m=float(clearance),
        clearance_pair=pair,
        frames=len(frames),
        duration_s=clip.duration_s,
    )


def validate_library(
    library: dict[str, tuple[Clip, ...]] | Iterable[Clip],
    robot: RobotDescription,
    config: ClipValidationConfig,
    checker: SelfCollisionChecker,
) -> list[ClipReport]:
    """Validate every clip (a ``load_library`` result or any iterable of clips), in order."""
    clips = [c for family in library.values() for c in family] if isinstance(library, dict) else list(library)
    return [validate_clip(clip, robot, config, checker) for clip in clips]


def format_reports(reports: Iterable[ClipReport]) -> str:
    """A plain-text table, one row per clip, problems listed under their clip."""
    header = f"{'clip':<28} {'ok':<4} {'frames':>6} {'dur s':>6} {'margin':>7} {'v/vmax':>7} {'acc':>6} "
    header += f"{'clear mm':>9}  pair"
    lines = [header, "-" * len(header)]
    for r in reports:
        lines.append(
            f"{r.clip:<28} {'yes' if r.ok else 'NO':<4} {r.frames:>6} {r.duration_s:>6.2f} {r.limit_margin_rad:>7.3f} "
            f"{r.peak_velocity_ratio:>7.3f} {r.peak_acceleration_rad_s2:>6.1f} {r.min_clearance_m * 1000:>9.1f}  "
            f"{'–'.join(r.clearance_pair)}"
        )
        lines.extend(f"    ! {problem}" for problem in r.problems)
    return "\n".join(lines)
