"""Human motion capture (BVH) to S1 joint trajectories, in the manner of GMR: scaled landmarks, then mink IK.

Per take:

1. The BVH is resampled to 30 fps and put in the robot convention (metres, x forward, y left, z up).
2. The human's *body frame* per frame: origin at the pelvis joint, yaw = the heading of the hip joints
   smoothed over ``heading_window_s`` (weight shifts do not swing the robot, a subject turning around
   still faces forward). Chest and head rotations are taken relative to the skeleton's bind pose, which
   stands upright facing forward in BEAT and CMU files.
3. Targets on the S1, whose chassis is fixed: the torso base (``astribot_torso_link_4``, at the hip
   pitch axis) stays at home and turns like the human chest; the head turns like the human head. Each
   arm hangs from the S1's own shoulder, moved by that torso rotation: elbow, wrist and hand targets add
   the human's shoulder→elbow, elbow→wrist and wrist→hand vectors, each scaled by the ratio of the S1's
   link length (measured by FK at home) to the human's bone length (first frame). Directions are the
   person's, lengths the robot's.
4. mink per frame, warm-started from the previous frame: FrameTasks (torso pose, head orientation,
   elbow / wrist / hand positions), a small PostureTask towards home, ConfigurationLimit, VelocityLimit
   and the bridge's collision limit, over ``ik_iterations`` solves of dt / n each, so a frame moves at
   most ``velocity_scale × limit × dt``. The first frame is iterated longer: the clip starts at the
   person's first pose, reached from home under the same limits.
5. Every frame is verified with the exact self-collision distance; frames below the clearance are counted.
"""

from __future__ import annotations

import copy
import struct
import time
import wave
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import mink
import mujoco
import numpy as np

from mira_common.audio import read_wav, resample
from mira_common.collision import SelfCollisionChecker
from mira_common.config import get_config
from mira_common.render import draw_segments, grid, project, render_frames, three_quarter_view, write_png
from mira_common.robot import RobotDescription
from mira_common.safety import _SeparatingCollisionLimit
from models.data.bvh import (
    Motion,
    forward_kinematics,
    read_bvh,
    rest_pose,
    rotations_to_robot_axes,
    thinned_rate,
    to_robot_axes,
)
from models.data.bvh import resample as resample_motion
from models.data.motion_file import AUDIO_RATE_HZ, MotionClip

SIDES = ("left", "right")
TORSO_BODY = "astribot_torso_link_4"
HEAD_BODY = "astribot_head_link_2"
# Per side: shoulder (joints 1-2 meet here), elbow, wrist centre (joints 6-7), and the tool site in the hand.
_S1_ARM = {
    side: (f"astribot_arm_{side}_link_1", f"astribot_arm_{side}_link_4", f"astribot_arm_{side}_link_6")
    for side in SIDES
}
_S1_HAND_SITE = {side: f"arm_{side}_tool" for side in SIDES}
_MAX_STEP_HALVINGS = 3  # a step still too close at 1/8 of its length ends the frame's iterations
_CONVERGED_STEP_RAD = 1e-9
_CMU_UNIT_M = 0.0254 / 0.45  # the cgspeed CMU conversion's unit (its README: inches / 0.45)


@dataclass(frozen=True)
class SkeletonMap:
    """Which BVH joints play the human landmarks in one skeleton family; ``arms``: shoulder, elbow, wrist, hand."""

    family: str
    unit_m: float
    pelvis: str
    hips: tuple[str, str]  # left, right: their line gives the body's heading
    chest: str
    head: str
    arms: dict[str, tuple[str, str, str, str]]

    def names(self) -> set[str]:
        return {self.pelvis, *self.hips, self.chest, self.head, *(n for arm in self.arms.values() for n in arm)}


SKELETON_MAPS = (
    SkeletonMap(
        "beat",
        0.01,
        "Hips",
        ("LeftUpLeg", "RightUpLeg"),
        "Spine3",
        "Head",
        {s: (f"{s.title()}Arm", f"{s.title()}ForeArm", f"{s.title()}Hand", f"{s.title()}HandMiddle1") for s in SIDES},
    ),
    SkeletonMap(
        "cmu",
        _CMU_UNIT_M,
        "Hips",
        ("LeftUpLeg", "RightUpLeg"),
        "Spine1",
        "Head",
        {s: (f"{s.title()}Arm", f"{s.title()}ForeArm", f"{s.title()}Hand", f"{s[0].upper()}Fingers") for s in SIDES},
    ),
    # Biovision-style names (Ab / Chest / Collar), e.g. assimp's Boxing_Toes.bvh; centimetres.
    SkeletonMap(
        "biovision",
        0.01,
        "Hips",
        ("LeftHip", "RightHip"),
        "Chest",
        "Head",
        {s: (f"{s.title()}Shoulder", f"{s.title()}Elbow", f"{s.title()}Wrist", f"{s.title()}Wrist.end") for s in SIDES},
    ),
)


def detect_skeleton_map(names: tuple[str, ...]) -> SkeletonMap:
    """The first family whose landmark joints all exist in the skeleton."""
    present = set(names)
    for mapping in SKELETON_MAPS:
        if mapping.names() <= present:
            return mapping
    raise ValueError(f"unknown skeleton family (joints: {', '.join(names[:12])}, ...)")


@dataclass(frozen=True)
class RetargetSettings:
    """IK weights and limits; clearance, velocity scale, collision gain and solver are the bridge's."""

    min_clearance_m: float
    clearance_margin_m: float  # the IK keeps this much more: its linearised steps lose up to ~1 mm
    collision_detection_m: float
    collision_gain_per_dt: float
    velocity_scale: float
    solver: str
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
        safety = config.bridge.safety
        return cls(
            min_clearance_m=safety.min_clearance_m,
            clearance_margin_m=safety.ik_step_clearance_loss_m,
            collision_detection_m=safety.collision_detection_m,
            collision_gain_per_dt=safety.collision_gain_per_dt,
            velocity_scale=safety.velocity_scale,
            solver=safety.solver,
            fps=config.motion.source_rate_hz,
        )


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
        return int(np.sum(self.clearance_m < self.settings.min_clearance_m - 1e-6))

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
        by_first: dict[str, list[str]] = {}
        for a, b in self.robot.collision_pairs:
            by_first.setdefault(a, []).append(b)
        box_limits: list[mink.Limit] = [
            mink.ConfigurationLimit(model),
            mink.VelocityLimit(
                model,
                dict(zip(self.robot.joint_names, (s.velocity_scale * self.robot.velocity_limit).tolist(), strict=True)),
            ),
        ]
        collision_args = {
            "geom_pairs": [([a], bs) for a, bs in by_first.items()],  # exactly robot.yaml's pairs
            "gain": s.collision_gain_per_dt * self._dt_iter,  # as the bridge: closes this share of the gap per solve
            "minimum_distance_from_collisions": s.min_clearance_m + s.clearance_margin_m,
            "collision_detection_distance": s.collision_detection_m,
        }
        self._limits = [*box_limits, _SeparatingCollisionLimit(model, **collision_args)]
        # Pushing apart may be infeasible within the velocity limits: then only forbid approaching.
        self._fallback_limits = [*box_limits, mink.CollisionAvoidanceLimit(model, **collision_args)]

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
        budget = s.velocity_scale * self.robot.velocity_limit / s.fps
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
            velocity = self._solve(self._limits)
        except mink.NoSolutionFound:
            velocity = self._solve(self._fallback_limits)
        step = velocity * self._dt_iter
        if np.abs(step).max() < _CONVERGED_STEP_RAD:
            return False
        q = configuration.q.copy()
        floor = min(
            self._checker.min_clearance(q, distmax=self.settings.min_clearance_m)[0], self.settings.min_clearance_m
        )
        for _ in range(_MAX_STEP_HALVINGS + 1):
            if self._checker.min_clearance(q + step, distmax=floor)[0] >= floor:
                configuration.update(q + step)
                return True
            step *= 0.5
        return False

    def _solve(self, limits: list[mink.Limit]) -> np.ndarray:
        return mink.solve_ik(
            self._configuration,
            self._tasks,
            self._dt_iter,
            self.settings.solver,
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


def read_speech(path: Path) -> np.ndarray:
    """A take's speech as 16 kHz mono float32; BEAT's WAVs are 32-bit float, which ``wave`` cannot open."""
    try:
        samples, rate = read_wav(path)
    except wave.Error:
        samples, rate = _read_float_wav(path)
    return resample(samples, rate, AUDIO_RATE_HZ)


def _read_float_wav(path: Path) -> tuple[np.ndarray, int]:
    """A 32-bit IEEE-float WAV (plain or WAVE_FORMAT_EXTENSIBLE) as mono float32 and its rate."""
    data = path.read_bytes()
    if data[:4] != b"RIFF" or data[8:12] != b"WAVE":
        raise ValueError(f"{path}: not a RIFF/WAVE file")
    fmt, samples, pos = None, None, 12
    while pos + 8 <= len(data):
        kind, size = data[pos : pos + 4], struct.unpack("<I", data[pos + 4 : pos + 8])[0]
        body = data[pos + 8 : pos + 8 + size]
        if kind == b"fmt ":
            tag, channels, rate, _, _, bits = struct.unpack("<HHIIHH", body[:16])
            if tag == 0xFFFE:  # extensible: the real format tag opens the sub-format GUID
                tag = struct.unpack("<H", body[24:26])[0]
            fmt = (tag, channels, rate, bits)
        elif kind == b"data":
            samples = body
        pos += 8 + size + (size & 1)  # chunks are word-aligned
    if fmt is None or samples is None:
        raise ValueError(f"{path}: no fmt or data chunk")
    tag, channels, rate, bits = fmt
    if tag != 3 or bits != 32:
        raise ValueError(f"{path}: only 16-bit PCM and 32-bit float WAV are supported (format {tag}, {bits}-bit)")
    usable = len(samples) // (4 * channels) * 4 * channels
    audio = np.frombuffer(samples[:usable], dtype="<f4").reshape(-1, channels).mean(axis=1, dtype=np.float32)
    return audio, rate


@dataclass(frozen=True)
class Take:
    """One retargeted take: the clip to save and the result behind it (for reports and previews)."""

    clip: MotionClip
    result: Retargeted
    notes: tuple[str, ...]  # how the file was read, when not at face value


def retarget_take(retargeter: Retargeter, bvh_path: Path, wav_path: Path | None = None) -> Take:
    """Retarget one BVH (with its speech, when given) into a ``mira-motion/1`` clip.

    A clip's audio is trimmed to its motion, so frame k plays at k / fps s of it.
    """
    motion = read_bvh(bvh_path)
    notes = []
    declared_fps = motion.fps
    audio = read_speech(wav_path) if wav_path is not None else None
    if audio is not None and (rate := thinned_rate(motion, len(audio) / AUDIO_RATE_HZ)) is not None:
        notes.append(
            f"{bvh_path.name}: {motion.n_frames} of {motion.truncated_from} declared frames span the "
            f"{len(audio) / AUDIO_RATE_HZ:.1f} s take: read as {rate:g} fps, not {declared_fps:g}"
        )
        motion = replace(motion, fps=rate)
    elif motion.truncated_from is not None:
        notes.append(f"{bvh_path.name}: cut short, {motion.n_frames} of {motion.truncated_from} frames")
    result = retargeter.retarget(motion)
    if audio is not None:
        audio = audio[: round(len(result.q) / result.settings.fps * AUDIO_RATE_HZ)]
    family = result.mapping.family
    meta = {
        "skeleton": family,
        "bvh": bvh_path.name,
        "bvh_fps_declared": declared_fps,
        "bvh_fps": motion.fps,
        "bvh_frames": motion.n_frames,
        "notes": notes,
        "retarget": asdict(result.settings),
        "seconds_per_frame": round(result.seconds_per_frame, 5),
        "min_clearance_m": np.round(result.clearance_m, 4).tolist(),
        "frames_below_clearance": result.frames_below_clearance,
        "colliding_frames": result.colliding_frames,
        "wrist_height_correlation": result.wrist_height_correlation(),
    }
    clip = MotionClip(
        q=result.q,
        fps=result.settings.fps,
        joint_names=retargeter.robot.joint_names,
        source=f"beat:{bvh_path.stem}" if family == "beat" else f"bvh:{bvh_path.name}",
        audio=audio,
        meta=meta,
    )
    return Take(clip, result, tuple(notes))


_LEFT_RGB, _RIGHT_RGB, _MIDDLE_RGB = (50, 100, 230), (225, 60, 50), (70, 70, 70)
_BACKGROUND_RGB = (236, 236, 232)


def render_preview(
    take: Take, retargeter: Retargeter, out_path: Path, columns: int = 8, cell_px: int = 200
) -> np.ndarray:
    """A PNG comparing the S1 with the person at the same instants; returns the image.

    Rows: the S1 (left arm tinted blue, right red; yellow dots: its wrist targets), the person as a stick
    figure seen by the same camera (left blue, right red), and a strip of wrist heights over the whole take
    (top band left wrist, bottom band right; pale: target, dark: the S1; grey lines: the instants above).
    """
    result = take.result
    frames = len(result.q)
    picks = np.linspace(0, frames - 1, columns).round().astype(int)
    camera = three_quarter_view()
    model = _side_tinted(retargeter.model)
    fovy = float(model.vis.global_.fovy)
    robot_cells = render_frames(model, result.q[picks], camera=camera, width=cell_px, height=cell_px)
    for cell, t in zip(robot_cells, picks, strict=True):
        dots = project(result.wrist_targets[t], camera, fovy, cell_px, cell_px)
        draw_segments(cell, dots, dots, (240, 200, 0), radius=3.0)
    human_cells = [_stick_figure(take, retargeter, t, camera, fovy, cell_px) for t in picks]
    sheet = grid([*robot_cells, *human_cells], columns)
    chart = _wrist_chart(result, picks, sheet.shape[1], 2 * cell_px // 3)
    image = np.concatenate([sheet, chart], axis=0)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    write_png(out_path, image)
    return image


def _stick_figure(
    take: Take, retargeter: Retargeter, t: int, camera: mujoco.MjvCamera, fovy: float, cell_px: int
) -> np.ndarray:
    """The person at frame ``t``: bones, a head disc with a nose tick (its facing), in the S1's place.

    Placed in the S1's base frame with the person's shoulder midpoint (first frame) on the S1's, so
    arms start at the same height in both rows.
    """
    human, mapping = take.result.human, take.result.mapping
    shoulders = [human.names.index(mapping.arms[side][0]) for side in SIDES]
    offset = retargeter.shoulder_midpoint - human.joints[0, shoulders].mean(axis=0)
    points = human.joints[t] + offset
    head = points[human.names.index(mapping.head)] + human.head[t] @ np.array([0.0, 0.0, 0.1])
    nose = head + human.head[t] @ np.array([0.13, 0.0, 0.0])
    world = retargeter.base + np.vstack([points, head, nose]) @ retargeter.base_rotation.T
    pixels = project(world, camera, fovy, cell_px, cell_px)
    cell = np.empty((cell_px, cell_px, 3), np.uint8)
    cell[:] = _BACKGROUND_RGB
    side = [_side_rgb(name) for name in human.names]
    for color in (_MIDDLE_RGB, _LEFT_RGB, _RIGHT_RGB):
        bones = [j for j, p in enumerate(human.parents) if p >= 0 and side[j] == color]
        draw_segments(cell, pixels[[human.parents[j] for j in bones]], pixels[bones], color, radius=1.5)
    edge = project(world[-2] + 0.09 * retargeter.base_rotation[:, 1], camera, fovy, cell_px, cell_px)
    draw_segments(cell, pixels[-2], pixels[-2], _MIDDLE_RGB, radius=float(np.linalg.norm(edge - pixels[-2])))
    draw_segments(cell, pixels[-2], pixels[-1], _MIDDLE_RGB, radius=1.5)
    return cell


def _side_rgb(name: str) -> tuple[int, int, int]:
    """BEAT / CMU / Biovision names: ``Left…``, ``Right…``, or CMU's ``L…`` / ``R…`` (``LHipJoint``)."""
    if name.startswith("Left") or (name[:1] == "L" and name[1:2].isupper()):
        return _LEFT_RGB
    if name.startswith("Right") or (name[:1] == "R" and name[1:2].isupper()):
        return _RIGHT_RGB
    return _MIDDLE_RGB


def _side_tinted(model: mujoco.MjModel) -> mujoco.MjModel:
    """A copy of the model whose left arm and hand are drawn blue-ish and right ones red-ish."""
    model = copy.copy(model)
    for g in range(model.ngeom):
        body = model.body(model.geom_bodyid[g]).name
        tint = _LEFT_RGB if "_left_" in body else _RIGHT_RGB if "_right_" in body else None
        if tint is not None and model.geom_group[g] == 2:
            model.geom_rgba[g, :3] = 0.5 * model.geom_rgba[g, :3] + 0.5 * np.array(tint) / 255
    return model


def _wrist_chart(result: Retargeted, picks: np.ndarray, width: int, height: int) -> np.ndarray:
    chart = np.empty((height, width, 3), np.uint8)
    chart[:] = _BACKGROUND_RGB
    frames = len(result.q)
    x = np.linspace(4, width - 5, frames)
    for t in picks:
        draw_segments(chart, np.array([x[t], 0]), np.array([x[t], height - 1]), (180, 180, 180), radius=0.5)
    band = height // 2
    draw_segments(chart, np.array([0, band]), np.array([width - 1, band]), (150, 150, 150), radius=0.5)
    for k, color in enumerate((_LEFT_RGB, _RIGHT_RGB)):
        target, reached = result.wrist_targets[:, k, 2], result.wrists[:, k, 2]
        lo, hi = min(target.min(), reached.min()), max(target.max(), reached.max())
        scale = (band - 8) / max(hi - lo, 1e-3)
        for series, rgb, radius in ((target, tuple((np.array(color) + 2 * 255) // 3), 1.5), (reached, color, 1.0)):
            y = k * band + band - 4 - (series - lo) * scale
            points = np.stack([x, y], axis=1)
            draw_segments(chart, points[:-1], points[1:], rgb, radius=radius)
    return chart
