"""The person in their own body frame: pelvis origin, heading from the hips smoothed over a window."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from models.data.bvh import Motion, forward_kinematics, rest_pose, rotations_to_robot_axes, to_robot_axes
from models.data.retarget.skeleton import SkeletonMap


@dataclass(frozen=True)
class HumanPose:
    """The person per frame in their body frame (metres, x forward, y left, z up, origin at the pelvis)."""

    joints: np.ndarray  # (T, J, 3) every joint of the skeleton
    torso: np.ndarray  # (T, 3, 3) chest rotation relative to the bind pose
    head: np.ndarray  # (T, 3, 3)
    names: tuple[str, ...]
    parents: tuple[int, ...]

    def joint(self, name: str) -> np.ndarray:
        return self.joints[:, self.names.index(name)]


def human_pose(motion: Motion, mapping: SkeletonMap, heading_window_s: float) -> HumanPose:
    """Forward kinematics of ``motion`` expressed in the human's own, heading-aligned body frame."""
    names = motion.skeleton.names
    index = {name: names.index(name) for name in mapping.names()}
    positions, rotations = forward_kinematics(motion)
    positions = to_robot_axes(positions, mapping.unit_m)
    rotations = rotations_to_robot_axes(rotations)
    rest = to_robot_axes(forward_kinematics(rest_pose(motion.skeleton))[0], mapping.unit_m)
    left, right = (index[h] for h in mapping.hips)
    rest_heading = _heading(rest[:, left] - rest[:, right])[0]
    window = max(1, round(heading_window_s * motion.fps))
    heading = _heading(_moving_average(positions[:, left] - positions[:, right], window))
    to_body = np.swapaxes(heading, 1, 2)
    joints = np.einsum("tab,tjb->tja", to_body, positions - positions[:, [index[mapping.pelvis]]])
    torso = to_body @ rotations[:, index[mapping.chest]] @ rest_heading
    head = to_body @ rotations[:, index[mapping.head]] @ rest_heading
    return HumanPose(joints, torso, head, names, motion.skeleton.parents)


def _heading(left: np.ndarray) -> np.ndarray:
    """Yaw-only frames (T, 3, 3), columns x forward, y left, z up, from a right-to-left vector (T, 3)."""
    y = left * np.array([1.0, 1.0, 0.0])
    y /= np.maximum(np.linalg.norm(y, axis=-1, keepdims=True), 1e-9)
    z = np.broadcast_to([0.0, 0.0, 1.0], y.shape)
    return np.stack([np.cross(y, z), y, z], axis=-1)


def _moving_average(values: np.ndarray, window: int) -> np.ndarray:
    """Centred moving average over frames (edges use the frames there are)."""
    cumulative = np.concatenate([np.zeros((1, *values.shape[1:])), np.cumsum(values, axis=0)])
    t = np.arange(len(values))
    lo, hi = np.maximum(t - window // 2, 0), np.minimum(t + window // 2 + 1, len(values))
    return (cumulative[hi] - cumulative[lo]) / (hi - lo)[:, None]
