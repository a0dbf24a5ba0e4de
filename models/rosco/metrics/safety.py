"""Safety and smoothness: collision rate (replayed contacts), FK acceleration, commit-seam acceleration and jerk.

Not in the paper: `mean_acceleration`, the jitter a sampler leaves (it also makes speed minima, i.e. beats,
everywhere), and `chunk_boundary_smoothness`, which checks RHPC's commit seams for streaming.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np

from models.rosco.metrics.replay import as_q, replay_robot


def finite_mean(values: Sequence[float] | np.ndarray) -> float:
    """Mean of the finite values; NaN when there are none (a metric undefined for every clip)."""
    array = np.asarray(values, dtype=np.float64)
    array = array[np.isfinite(array)]
    return float(array.mean()) if len(array) else math.nan


def collision_frames(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per frame: any self-contact, any environment contact (distance <= 0, after mj_forward)."""
    robot = replay_robot()
    model = robot.model
    data = mujoco.MjData(model)
    q = as_q(q)
    self_hit = np.zeros(len(q), dtype=bool)
    env_hit = np.zeros(len(q), dtype=bool)
    for t, frame in enumerate(q):
        data.qpos[:] = frame
        mujoco.mj_forward(model, data)
        for (g1, g2), dist in zip(data.contact.geom.tolist(), data.contact.dist.tolist(), strict=True):
            if dist > 0.0:
                continue
            on_robot = robot.robot_body[model.geom_bodyid[g1]], robot.robot_body[model.geom_bodyid[g2]]
            if all(on_robot):
                self_hit[t] |= (min(g1, g2), max(g1, g2)) in robot.self_pairs
            elif any(on_robot):
                env_hit[t] = True
    return self_hit, env_hit


def collision_rate(q: np.ndarray) -> dict[str, float]:
    """Fractions of frames with a self-contact and with an environment contact (paper 5.2: the former).

    Each frame is replayed with `mj_forward` (no stepping) and its contacts with signed distance <= 0
    are classified by MuJoCo body: both geoms on robot bodies (the chassis's kinematic tree) is a self
    contact, one of them on the world (the floor) an environment contact. Self contacts count only for
    the geom pairs of `robot.yaml` `self_collision.pairs`, as in `SelfCollisionChecker`; those are the
    pairs MuJoCo tests, so the filter drops exactly what the model excludes (parent-child, one body).
    """
    self_hit, env_hit = collision_frames(q)
    return {"self": float(self_hit.mean()), "environment": float(env_hit.mean()), "frames": len(self_hit)}


def frame_accelerations(positions: np.ndarray, fps: float) -> np.ndarray:
    """‖p[t+1] − 2 p[t] + p[t−1]‖ · fps² (m/s²) per frame and body, (T-2, J); sample t sits at frame t + 1."""
    return np.linalg.norm(np.diff(np.asarray(positions, dtype=np.float64), 2, axis=0), axis=2) * fps**2


def mean_acceleration(positions: np.ndarray, fps: float) -> float:
    """Mean over frames and bodies of `frame_accelerations` (m/s²); NaN below three frames."""
    if len(positions) < 3:
        return math.nan
    return float(frame_accelerations(positions, fps).mean())


def chunk_boundary_smoothness(q: np.ndarray, fps: float, commit_frames: int = 15, offset: int = 0) -> dict[str, float]:
    """Joint acceleration and jerk across commit seams versus inside chunks (streaming; not in the paper).

    Chunks of `commit_frames` start at frames ≡ `offset` (mod `commit_frames`); a seam lies between the
    last frame of one chunk and the first of the next. Acceleration (rad/s², second difference) and
    jerk (rad/s³, third difference) are the L2 norm over all joints of a finite-difference stencil; a
    stencil is "boundary" when it spans a seam, "inside" otherwise, and each group is averaged.
    `ratio` = jerk_boundary / jerk_inside: ≈ 1 for seamless streaming, ≫ 1 for a jump at the seams
    (NaN when either is undefined).
    """
    q = np.asarray(q, dtype=np.float64)
    if q.ndim != 2 or commit_frames < 1:
        raise ValueError(f"q must be T × nq and commit_frames >= 1, got {q.shape} and {commit_frames}")
    seams = np.arange(offset % commit_frames, len(q), commit_frames)
    seams = seams[seams > 0]
    result: dict[str, float] = {}
    for name, order in (("acc", 2), ("jerk", 3)):
        magnitude = np.linalg.norm(np.diff(q, order, axis=0), axis=1) * fps**order
        # Stencil i covers frames i..i+order, so it spans the seam before frame b when b - order <= i < b.
        at_seam = np.zeros(len(magnitude), dtype=bool)
        for shift in range(1, order + 1):
            starts = seams - shift
            at_seam[starts[(starts >= 0) & (starts < len(magnitude))]] = True
        result[f"{name}_boundary"] = finite_mean(magnitude[at_seam])
        result[f"{name}_inside"] = finite_mean(magnitude[~at_seam])
    inside = result["jerk_inside"]
    result["ratio"] = result["jerk_boundary"] / inside if inside > 0.0 else math.nan
    return result
