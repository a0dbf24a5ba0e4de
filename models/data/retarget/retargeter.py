"""The S1 side of retargeting (steps 3-5 of the package docstring): targets, mink IK, the clearance per frame.

The IK solves under the bridge's limit stack (``mira_common.safety.limits``) and vets each step on the real
geometry as the bridge does (``mira_common.safety.vetted_step``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, fields
from typing import Any

import mink
import mujoco
import numpy as np

from mira_common.collision import SelfCollisionChecker
from mira_common.config import get_config
from mira_common.config.bridge import SafetyConfig
from mira_common.robot import RobotDescription
from mira_common.safety.limits import LimitStack
from mira_common.safety.vetted_step import has_converged, vetted_step
from models.data.bvh import Motion
from models.data.bvh import resample as resample_motion
from models.data.retarget.human import HumanPose, human_pose
from models.data.retarget.skeleton import SIDES, SkeletonMap, detect_skeleton_map

TORSO_BODY = "astribot_torso_link_4"
HEAD_BODY = "astribot_head_link_2"
# Per side: shoulder (joints 1-2 meet here), elbow, wrist centre (joints 6-7), and the tool site in the hand.
_S1_ARM = {
    side: (f"astribot_arm_{side}_link_1", f"astribot_arm_{side}_link_4", f"astribot_arm_{side}_link_6")
    for side in SIDES
}
_S1_HAND_SITE = {side: f"arm_{side}_tool" for side in SIDES}


@dataclass(frozen=True)
class RetargetSettings:
    """The bridge's safety section (clearance, velocity scale, collision limit, solver) and the IK's own settings.

    The IK keeps ``safety.min_clearance_m + safety.ik_step_clearance_loss_m`` in its collision limit: its
    linearised steps lose up to ~1 mm. Its iterations are its own (``ik_iterations``), not the bridge's.
    """

    safety: SafetyConfig
    fps: float = 30.0
    ik_iterations: int = 4
    settle_iterations: int = 200  # first frame: from home to the person's first pose
    heading_window_s: float = 2.0
    damping: float = 1e-3
    torso_position_cost: float = 1.0
    torso_orientation_cost: float = 0.5
    head_orientation_cost: float = 0.3
    elbow_cost: float = 0.5
    wrist_cost: float = 1.0
    hand_cost: float = 0.2
    posture_cost: float = 0.02

    @classmethod
    def from_config(cls) -> RetargetSettings:
        """The bridge's safety values and the motion rate, so retargeted clips reach the controller unprojected."""
        config = get_config()
        return cls(safety=config.bridge.safety, fps=config.motion.source_rate_hz)

    def as_meta(self) -> dict[str, Any]:
        """JSON-ready: the IK settings, with the safety section under ``safety``."""
        ik = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "safety"}
        return {"safety": self.safety.model_dump(), **ik}


@dataclass(frozen=True)
class Retargeted:
    """A retargeted motion with what it was made from and how well it keeps the rules."""

    q: np.ndarray  # (T, nq) float64, robot.yaml joint order
    clearance_m: np.ndarray  # (T,) exact smallest self-collision distance (saturated at 0.2 m)
    human: HumanPose
    mapping: SkeletonMap
    settings: RetargetSettings
    wrist_targets: np.ndarray  # (T, 2, 3) world, left then right
    wrists: np.ndarray  # (T, 2, 3) the S1's wrist centres reached, world
    seconds_per_frame: float

    @property
    def frames_below_clearance(self) -> int:
        # 1 µm: what clipping onto the joint limits and the velocity budget may take from a vetted frame.
        return int(np.sum(self.clearance_m < self.settings.safety.min_clearance_m - 1e-6))

    @property
    def colliding_frames(self) -> int:
        return int(np.sum(self.clearance_m <= 0.0))

    def wrist_height_correlation(self) -> dict[str, float]:
        """Per side, how the S1's wrist height follows the person's (Pearson r over the take)."""
        out = {}
        for k, side in enumerate(SIDES):
            human = self.human.joint(self.mapping.arms[side][2])[:, 2]
            out[side] = _correlation(human, self.wrists[:, k, 2])
        return out


def _correlation(a: np.ndarray, b: np.ndarray) -> float:
    if a.std() < 1e-9 or b.std() < 1e-9:
        return float("nan")
    return float(np.corrcoef(a, b)[0, 1])


class Retargeter:
    """The S1 side: its home geometry, the IK problem, and the checker; reusable across takes."""

    def __init__(self, robot: RobotDescription, settings: RetargetSettings) -> None:
        self.robot = robot
        self.settings = settings
        self.model = robot.load_model()  # every joint is a hinge: nq == nv, integrating is adding
        data = mujoco.MjData(self.model)
        data.qpos[:] = robot.home
        mujoco.mj_kinematics(self.model, data)
        self.base = data.body(TORSO_BODY).xpos.copy()
        self.base_rotation = data.body(TORSO_BODY).xmat.reshape(3, 3).copy()  # x forward, y left, z up
        self._head_home = data.body(HEAD_BODY).xmat.reshape(3, 3).copy()
        to_base = self.base_rotation.T
        self._shoulder: dict[str, np.ndarray] = {}
        self._lengths: dict[str, np.ndarray] = {}
        shoulders = []
        for side in SIDES:
            shoulder, elbow, wrist = (data.body(name).xpos.copy() for name in _S1_ARM[side])
            hand = data.site(_S1_HAND_SITE[side]).xpos.copy()
            self._shoulder[side] = to_base @ (shoulder - self.base)
            shoulders.append(self._shoulder[side])
            self._lengths[side] = np.linalg.norm(np.diff(np.stack([shoulder, elbow, wrist, hand]), axis=0), axis=1)
        self.shoulder_midpoint = np.mean(shoulders, axis=0)  # in the base frame
        self._checker = SelfCollisionChecker(self.model, robot)
        self._build_ik()

    def _build_ik(self) -> None:
        s = self.settings
        model = self.model
        self._dt_iter = 1.0 / (s.fps * s.ik_iterations)
        self._configuration = mink.Configuration(model)
        self._torso = mink.FrameTask(TORSO_BODY, "body", s.torso_position_cost, s.torso_orientation_cost)
        self._head = mink.FrameTask(HEAD_BODY, "body", 0.0, s.head_orientation_cost)
        self._points: dict[str, list[mink.FrameTask]] = {
            side: [
                mink.FrameTask(_S1_ARM[side][1], "body", s.elbow_cost, 0.0, lm_damping=1.0),
                mink.FrameTask(_S1_ARM[side][2], "body", s.wrist_cost, 0.0, lm_damping=1.0),
                mink.FrameTask(_S1_HAND_SITE[side], "site", s.hand_cost, 0.0, lm_damping=1.0),
            ]
            for side in SIDES
        }
        posture = mink.PostureTask(model, cost=s.posture_cost)
        posture.set_target(self.robot.home)
        self._tasks: list[mink.Task] = [
            self._torso,
            self._head,
            posture,
            *(t for ts in self._points.values() for t in ts),
        ]
        # The grippers take no part: held at home exactly (the MJCF couples their fingers by equalities).
        grippers = [i for g in ("left_gripper", "right_gripper") for i in self.robot.groups[g]]
        self._constraints = [mink.DofFreezingTask(model, dof_indices=grippers)]
        # The bridge's limits, its collision limit keeping the clearance plus the step loss (see RetargetSettings).
        clearance = s.safety.min_clearance_m + s.safety.ik_step_clearance_loss_m
        self._stack = LimitStack.build(model, self.robot, s.safety, self._dt_iter, clearance)

    def targets(self, human: HumanPose, mapping: SkeletonMap) -> dict[str, np.ndarray]:
        """World targets per frame: torso / head rotations (T, 3, 3), arm points (T, 2 sides, 3 points, 3)."""
        first = human.joints[0]
        base = self.base_rotation
        arm_points = []
        for side in SIDES:
            chain = np.stack([human.joint(name) for name in mapping.arms[side]], axis=1)  # (T, 4, 3)
            bones = np.diff(chain, axis=1)
            human_lengths = np.linalg.norm(
                np.diff(first[[human.names.index(n) for n in mapping.arms[side]]], axis=0), axis=1
            )
            scaled = bones * (self._lengths[side] / np.maximum(human_lengths, 1e-6))[:, None]
            shoulder = human.torso @ self._shoulder[side]  # (T, 3) the S1 shoulder moved by the chest rotation
            body = shoulder[:, None] + np.cumsum(scaled, axis=1)  # elbow, wrist, hand in the base frame
            arm_points.append(self.base + body @ base.T)
        return {
            "torso": base @ human.torso,  # link_4's home frame is the base frame itself
            "head": base @ human.head @ base.T @ self._head_home,
            "arms": np.stack(arm_points, axis=1),
        }

    def solve(self, targets: dict[str, np.ndarray]) -> np.ndarray:
        """Joint trajectory (T, nq) tracking ``targets``, exact on joint limits and per-frame velocity budget."""
        s = self.settings
        configuration = self._configuration
        configuration.update(self.robot.home.copy())
        identity = mink.SO3.identity()
        budget = s.safety.velocity_scale * self.robot.velocity_limit / s.fps
        frames = len(targets["torso"])
        q = np.empty((frames, self.model.nq))
        for t in range(frames):
            self._torso.set_target(
                mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(targets["torso"][t]), self.base)
            )
            self._head.set_target(
                mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(targets["head"][t]), self.base)
            )
            for k, side in enumerate(SIDES):
                for task, point in zip(self._points[side], targets["arms"][t, k], strict=True):
                    task.set_target(mink.SE3.from_rotation_and_translation(identity, point))
            for _ in range(s.settle_iterations if t == 0 else s.ik_iterations):
                if not self._iterate():
                    break
            current = np.clip(configuration.q, self.robot.lower, self.robot.upper)
            if t > 0:  # the QP meets its bounds to ~1e-9: make them exact
                current = np.clip(current, q[t - 1] - budget, q[t - 1] + budget)
            q[t] = current
            configuration.update(current)
        return q

    def _iterate(self) -> bool:
        """One IK solve, its step vetted on the real geometry; False when no step is taken.

        The QP sees pairs linearised: a fast step (hands crossing) can end a few mm inside the clearance
        although mink kept the linear bound (measured: 18.2 mm of 20). As in the bridge, such a step is
        halved until it ends no closer than the clearance (or than it started, if already inside).
        """
        configuration = self._configuration
        try:
            velocity = self._solve(self._stack.limits)
        except mink.NoSolutionFound:
            velocity = self._solve(self._stack.fallback)
        step = velocity * self._dt_iter
        if has_converged(step):
            return False
        q = configuration.q.copy()
        min_clearance = self.settings.safety.min_clearance_m
        floor = min(self._checker.min_clearance(q, distmax=min_clearance)[0], min_clearance)
        # The floor is the clearance itself, as the bridge's; distances are
        # measured up to the floor.
        vetted = vetted_step(q, step, floor, lambda candidate: self._checker.min_clearance(candidate, distmax=floor)[0])
        if vetted is None:
            return False
        configuration.update(vetted[0])
        return True

    def _solve(self, limits: list[mink.Limit]) -> np.ndarray:
        return mink.solve_ik(
            self._configuration,
            self._tasks,
            self._dt_iter,
            self.settings.safety.solver,
            damping=self.settings.damping,
            limits=limits,
            constraints=self._constraints,
        )

    def clearance(self, q: np.ndarray) -> np.ndarray:
        """Exact smallest self-collision distance of every frame."""
        return np.array([self._checker.min_clearance(frame)[0] for frame in q])

    def wrist_positions(self, q: np.ndarray) -> np.ndarray:
        """World positions (T, 2, 3) of the S1's wrist centres, left then right."""
        data = mujoco.MjData(self.model)
        out = np.empty((len(q), 2, 3))
        for t, frame in enumerate(q):
            data.qpos[:] = frame
            mujoco.mj_kinematics(self.model, data)
            out[t] = [data.body(_S1_ARM[side][2]).xpos for side in SIDES]
        return out

    def retarget(self, motion: Motion) -> Retargeted:
        """Retarget a BVH motion (any rate: resampled to ``settings.fps`` here)."""
        mapping = detect_skeleton_map(motion.skeleton.names)
        if motion.fps != self.settings.fps:
            motion = resample_motion(motion, self.settings.fps)
        human = human_pose(motion, mapping, self.settings.heading_window_s)
        targets = self.targets(human, mapping)
        start = time.perf_counter()
        q = self.solve(targets)
        elapsed = time.perf_counter() - start
        return Retargeted(
            q=q,
            clearance_m=self.clearance(q),
            human=human,
            mapping=mapping,
            settings=self.settings,
            wrist_targets=targets["arms"][:, :, 1],
            wrists=self.wrist_positions(q),
            seconds_per_frame=elapsed / len(q),
        )
