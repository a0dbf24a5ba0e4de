"""Motion statistics of a clip set beside a reference's: is a corpus as fast, as lively and as wide as real motion?

`mira eval corpus` compares the synthetic corpus with the retargeted BEAT take through these numbers:

* per joint: speed (rad/s) and acceleration (rad/s²) distributions, every frame of every clip pooled;
* wrists (the S1's wrist centres, both pooled): FK speed and acceleration in the chassis frame (m/s, m/s²), the
  same replay and finite differences as Table 2's (`frame_speeds`, `frame_accelerations`);
* gesture space, in the torso frame (x forward, y left, z up, origin on the hip-pitch axis; the shoulders are
  0.40 m up, the hands at home 0.11 m down): each wrist's P5-P95 spread per axis, its median height, and the
  share of frames with the wrist in front of the chest (`GESTURE_SPACE`);
* per clip, averaged over clips as in Table 2: `hold_share` and the tracked bodies' `mean_acceleration`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mira_common.robot import load_robot
from models.data.motion_file import MotionClip
from models.rosco.metrics.beats import frame_speeds, hold_share
from models.rosco.metrics.replay import replay_robot, robot_positions
from models.rosco.metrics.safety import finite_mean, frame_accelerations, mean_acceleration
from models.rosco.metrics.table import json_ready

WRIST_BODIES = ("astribot_arm_left_link_6", "astribot_arm_right_link_6")  # where joints 6 and 7 meet
TORSO_BODY = "astribot_torso_link_4"  # the chest: the arms hang from it
JOINT_GROUPS = ("torso", "head", "left_arm", "right_arm")  # the grippers do not gesture
# In front of the chest (torso frame): at least this far forward, and from the waist to a little above the
# shoulders (McNeill's centre of gesture space); the hands at home (0.24 m forward, 0.11 m down) are outside.
GESTURE_SPACE_FORWARD_M = 0.15
GESTURE_SPACE_HEIGHT_M = (0.1, 0.55)
AXES = ("x", "y", "z")


@dataclass(frozen=True)
class Distribution:
    """Mean, median and 90th percentile of pooled samples (NaN without samples)."""

    mean: float
    p50: float
    p90: float

    @classmethod
    def of(cls, samples: np.ndarray) -> Distribution:
        samples = np.asarray(samples, dtype=np.float64).ravel()
        if len(samples) == 0:
            return cls(math.nan, math.nan, math.nan)
        p50, p90 = np.percentile(samples, [50, 90])
        return cls(float(samples.mean()), float(p50), float(p90))


@dataclass(frozen=True)
class MotionStatistics:
    """One clip set's statistics (see the module docstring)."""

    clips: int
    seconds: float
    joint_speed: dict[str, Distribution]  # rad/s, by joint name
    joint_acceleration: dict[str, Distribution]  # rad/s²
    wrist_speed: Distribution  # m/s
    wrist_acceleration: Distribution  # m/s²
    wrist_spread_m: dict[str, float]  # P5-P95 range per torso axis, mean over the two wrists
    wrist_height_m: float  # median height in the torso frame, mean over the two wrists
    gesture_space_share: float  # share of wrist-frames in front of the chest
    hold_share: float  # Table 2's, mean over clips
    body_acceleration: float  # Table 2's mean FK acceleration of the tracked bodies (m/s²), mean over clips

    def as_dict(self) -> dict[str, Any]:
        return json_ready(self)


def in_gesture_space(torso_positions: np.ndarray) -> np.ndarray:
    """Per row of (..., 3) torso-frame positions: in front of the chest (`GESTURE_SPACE_*`)."""
    low, high = GESTURE_SPACE_HEIGHT_M
    x, z = torso_positions[..., 0], torso_positions[..., 2]
    return (x >= GESTURE_SPACE_FORWARD_M) & (z >= low) & (z <= high)


def motion_statistics(clips: Sequence[MotionClip]) -> MotionStatistics:
    """Every statistic over `clips` (each replayed twice: in the chassis frame and in the torso frame)."""
    if not clips:
        raise ValueError("no clips")
    robot = load_robot()
    joints = [i for group in JOINT_GROUPS for i in robot.groups[group]]
    wrists = [robot.tracked_bodies.index(name) for name in WRIST_BODIES]
    joint_speeds, joint_accelerations, wrist_speeds, wrist_accelerations, torso_wrists = [], [], [], [], []
    holds, accelerations, seconds = [], [], 0.0
    replay_robot()  # compiles the model once, before the loop
    for clip in clips:
        if tuple(clip.joint_names) != robot.joint_names:
            raise ValueError(f"clip {clip.source!r}: joints differ from robot.yaml's order")
        q, fps = np.asarray(clip.q, dtype=np.float64), clip.fps
        seconds += (len(q) - 1) / fps
        joint_speeds.append(np.abs(np.diff(q[:, joints], axis=0)) * fps)
        joint_accelerations.append(np.abs(np.diff(q[:, joints], 2, axis=0)) * fps**2)
        positions = robot_positions(q)
        wrist_speeds.append(frame_speeds(positions[:, wrists], fps))
        wrist_accelerations.append(frame_accelerations(positions[:, wrists], fps))
        torso_wrists.append(robot_positions(q, TORSO_BODY)[:, wrists])
        holds.append(hold_share(positions, fps))
        accelerations.append(mean_acceleration(positions, fps))
    speed, acceleration = np.concatenate(joint_speeds), np.concatenate(joint_accelerations)
    names = [robot.joint_names[i] for i in joints]
    torso = np.concatenate(torso_wrists)  # (frames, 2 wrists, 3)
    spread = np.percentile(torso, 95, axis=0) - np.percentile(torso, 5, axis=0)  # (2, 3)
    return MotionStatistics(
        clips=len(clips),
        seconds=seconds,
        joint_speed={name: Distribution.of(speed[:, k]) for k, name in enumerate(names)},
        joint_acceleration={name: Distribution.of(acceleration[:, k]) for k, name in enumerate(names)},
        wrist_speed=Distribution.of(np.concatenate(wrist_speeds)),
        wrist_acceleration=Distribution.of(np.concatenate(wrist_accelerations)),
        wrist_spread_m={axis: float(spread[:, k].mean()) for k, axis in enumerate(AXES)},
        wrist_height_m=float(np.median(torso[:, :, 2], axis=0).mean()),
        gesture_space_share=float(in_gesture_space(torso).mean()),
        hold_share=finite_mean(holds),
        body_acceleration=finite_mean(accelerations),
    )


def _ratio(value: float, reference: float) -> float:
    return value / reference if reference != 0.0 and math.isfinite(reference) else math.nan


def headline(stats: MotionStatistics) -> dict[str, float]:
    """The single numbers the comparison is judged by, by name."""
    return {
        "wrist speed mean (m/s)": stats.wrist_speed.mean,
        "wrist speed P50": stats.wrist_speed.p50,
        "wrist speed P90": stats.wrist_speed.p90,
        "wrist accel mean (m/s²)": stats.wrist_acceleration.mean,
        "wrist accel P50": stats.wrist_acceleration.p50,
        "wrist accel P90": stats.wrist_acceleration.p90,
        **{f"wrist spread {axis} (m)": value for axis, value in stats.wrist_spread_m.items()},
        "wrist height P50 (m)": stats.wrist_height_m,
        "wrists in front of chest": stats.gesture_space_share,
        "hold share": stats.hold_share,
        "body accel, Table 2 (m/s²)": stats.body_acceleration,
    }


def comparison(stats: MotionStatistics, reference: MotionStatistics) -> dict[str, dict[str, float]]:
    """`headline` of both sets and their ratio (stats / reference), by quantity."""
    ours, theirs = headline(stats), headline(reference)
    return {name: {"corpus": ours[name], "reference": theirs[name], "ratio": _ratio(ours[name], theirs[name])}
            for name in ours}  # fmt: skip


def _number(value: float, spec: str = ".3f") -> str:
    return format(value, spec) if math.isfinite(value) else "--"


def _columns(lines: list[tuple[str, ...]]) -> str:
    widths = [max(len(line[i]) for line in lines) for i in range(len(lines[0]))]
    text = ["  ".join(cell.rjust(width) if i else cell.ljust(width) for i, (cell, width) in
                      enumerate(zip(line, widths, strict=True))) for line in lines]  # fmt: skip
    text.insert(1, "-" * len(text[0]))
    return "\n".join(line.rstrip() for line in text)


def format_comparison(stats: MotionStatistics, reference: MotionStatistics) -> str:
    """The headline table, then per joint: mean / P50 / P90 of both sets and the ratio of the means."""
    rows = comparison(stats, reference)
    head = [("quantity", "corpus", "reference", "ratio")]
    head += [(name, _number(row["corpus"]), _number(row["reference"]), _number(row["ratio"], ".2f"))
             for name, row in rows.items()]  # fmt: skip
    joints = [("joint", "speed rad/s (mean P50 P90)", "reference", "ratio", "accel rad/s² (mean P50 P90)",
               "reference", "ratio")]  # fmt: skip

    def cells(d: Distribution) -> str:
        return " ".join(_number(v, ".2f") for v in (d.mean, d.p50, d.p90))

    for name, speed in stats.joint_speed.items():
        ref_speed, acc = reference.joint_speed[name], stats.joint_acceleration[name]
        ref_acc = reference.joint_acceleration[name]
        joints.append((name.removeprefix("astribot_"), cells(speed), cells(ref_speed),
                       _number(_ratio(speed.mean, ref_speed.mean), ".2f"), cells(acc), cells(ref_acc),
                       _number(_ratio(acc.mean, ref_acc.mean), ".2f")))  # fmt: skip
    sizes = (f"corpus: {stats.clips} clips, {stats.seconds / 60:.1f} min; "
             f"reference: {reference.clips} clips, {reference.seconds / 60:.1f} min")  # fmt: skip
    return f"{sizes}\n\n{_columns(head)}\n\n{_columns(joints)}"
