"""BVH motion capture files: parse, forward kinematics, resampling, and the robot's axis convention.

A BVH file is a joint tree (``HIERARCHY``: ``ROOT``/``JOINT`` with an ``OFFSET`` from the parent and
``CHANNELS``, ``End Site`` leaves) followed by one line of channel values per frame (``MOTION``). Here:

* every ``End Site`` becomes a joint named ``<parent>.end`` with no channels, so limb tips have positions;
* rotation channels compose in the order they are listed, as rotations about the joint's local axes:
  ``Zrotation Xrotation Yrotation`` is ``R = Rz @ Rx @ Ry`` (degrees in the file);
* a joint with position channels is placed at their values (its ``OFFSET`` is then only the rest
  position); every other joint sits at its ``OFFSET``. BEAT and CMU root offsets are zero, so both common
  readings of the standard agree for them;
* a child's global pose is ``p = p_parent + R_parent @ t_local`` and ``R = R_parent @ R_local``.

Files keep their own units and axes; :func:`to_robot_axes` converts the Y-up ones (BEAT, CMU) to the
robot convention (metres, x forward, y left, z up).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

_ROTATION_AXES = {"Xrotation": 0, "Yrotation": 1, "Zrotation": 2}
_POSITION_AXES = {"Xposition": 0, "Yposition": 1, "Zposition": 2}

# BEAT and CMU skeletons stand Y-up, facing +Z, with their left side along +X: file (X, Y, Z) is robot
# (y left, z up, x forward). A cyclic permutation, so a proper rotation (det +1): nothing is mirrored.
Y_UP_TO_ROBOT = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])

# Frame Time is printed with ~6 digits (BEAT: 0.008333): a rate this close to an integer is that integer,
# so that 120 -> 30 fps stays an exact 4:1 subsample instead of drifting by 40 us per frame.
_RATE_SNAP_TOLERANCE = 1e-3


@dataclass(frozen=True)
class Skeleton:
    """The joint tree: joints in file order (depth first), so ``parents[j] < j``; root parent is -1."""

    names: tuple[str, ...]
    parents: tuple[int, ...]
    offsets: np.ndarray  # (J, 3) float64, file units, in the parent's frame
    channels: tuple[tuple[str, ...], ...]  # per joint, as listed in the file; () for end sites

    def index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(f"no joint {name!r} in the skeleton") from None

    @property
    def n_channels(self) -> int:
        return sum(len(c) for c in self.channels)


@dataclass(frozen=True)
class Motion:
    """Per-frame local joint poses: ``quaternions`` (T, J, 4) w-x-y-z and ``translations`` (T, J, 3)."""

    skeleton: Skeleton
    fps: float
    quaternions: np.ndarray
    translations: np.ndarray
    # A file cut short keeps its complete frames; this is then the frame count its header declared.
    truncated_from: int | None = None

    @property
    def n_frames(self) -> int:
        return len(self.quaternions)

    def segment(self, start: int, stop: int) -> Motion:
        """Frames ``start:stop``."""
        return replace(self, quaternions=self.quaternions[start:stop], translations=self.translations[start:stop])


def read_bvh(path: str | Path) -> Motion:
    return parse_bvh(Path(path).read_text())


def parse_bvh(text: str) -> Motion:
    """Parse BVH text; raises ``ValueError`` on a malformed hierarchy or frame.

    A motion section cut short (the shared BEAT sample's last line stops mid-way, 958 lines for a header of
    7669 frames) keeps its complete frames and says so in ``truncated_from``.
    """
    head, sep, motion_text = text.partition("MOTION")
    if not sep:
        raise ValueError("no MOTION section")
    skeleton = _parse_hierarchy(head.split())
    header = re.match(r"\s*Frames:\s*(\d+)\s+Frame\s+Time:\s*(\S+)[^\n]*\n?", motion_text)
    if header is None:
        raise ValueError("MOTION must start with 'Frames: N' and 'Frame Time: dt'")
    declared, frame_time = int(header.group(1)), float(header.group(2))
    if frame_time <= 0:
        raise ValueError(f"Frame Time must be > 0, got {frame_time}")
    rows = [line.split() for line in motion_text[header.end() :].splitlines() if line.strip()][:declared]
    width = skeleton.n_channels
    if rows and len(rows) < declared and len(rows[-1]) < width:
        rows.pop()  # the file was cut inside its last line
    bad = next((k for k, row in enumerate(rows) if len(row) != width), None)
    if bad is not None:
        raise ValueError(f"MOTION frame {bad} has {len(rows[bad])} values, the hierarchy has {width} channels")
    fps = 1.0 / frame_time
    if abs(fps - round(fps)) < _RATE_SNAP_TOLERANCE * fps:
        fps = float(round(fps))
    values = np.array(rows, dtype=np.float64).reshape(len(rows), width)
    quaternions, translations = _local_poses(skeleton, values)
    return Motion(skeleton, fps, quaternions, translations, declared if len(rows) < declared else None)


def _parse_hierarchy(tokens: list[str]) -> Skeleton:
    names: list[str] = []
    parents: list[int] = []
    offsets: list[list[float]] = []
    channels: list[tuple[str, ...]] = []
    stack: list[int] = []
    i = 1 if tokens and tokens[0] == "HIERARCHY" else 0
    while i < len(tokens):
        token = tokens[i]
        if token in ("ROOT", "JOINT") or (token == "End" and tokens[i + 1 : i + 2] == ["Site"]):
            if token == "ROOT" and stack:
                raise ValueError("ROOT inside another joint")
            if token != "ROOT" and not stack:
                raise ValueError(f"{token} outside any joint")
            name = f"{names[stack[-1]]}.end" if token == "End" else tokens[i + 1]
            if tokens[i + 2 : i + 3] != ["{"]:
                raise ValueError(f"expected '{{' after {token} {name}")
            names.append(name)
            parents.append(stack[-1] if stack else -1)
            offsets.append([0.0, 0.0, 0.0])
            channels.append(())
            stack.append(len(names) - 1)
            i += 3
        elif token == "OFFSET":
            offsets[stack[-1]] = [float(v) for v in tokens[i + 1 : i + 4]]
            i += 4
        elif token == "CHANNELS":
            count = int(tokens[i + 1])
            listed = tuple(tokens[i + 2 : i + 2 + count])
            unknown = [c for c in listed if c not in _ROTATION_AXES and c not in _POSITION_AXES]
            if unknown or len(listed) != count:
                raise ValueError(f"joint {names[stack[-1]]}: bad CHANNELS {listed}")
            channels[stack[-1]] = listed
            i += 2 + count
        elif token == "}":
            if not stack:
                raise ValueError("unbalanced '}'")
            stack.pop()
            i += 1
        else:
            raise ValueError(f"unexpected token {token!r} in HIERARCHY")
    if stack or not names:
        raise ValueError("HIERARCHY is empty or not closed")
    if len(set(names)) != len(names):
        raise ValueError("joint names are not unique")
    return Skeleton(tuple(names), tuple(parents), np.array(offsets, dtype=np.float64), tuple(channels))


def _local_poses(skeleton: Skeleton, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    n_frames, n_joints = len(values), len(skeleton.names)
    quaternions = np.zeros((n_frames, n_joints, 4))
    quaternions[..., 0] = 1.0
    translations = np.broadcast_to(skeleton.offsets, (n_frames, n_joints, 3)).copy()
    column = 0
    for j, listed in enumerate(skeleton.channels):
        for name in listed:
            if name in _POSITION_AXES:
                translations[:, j, _POSITION_AXES[name]] = values[:, column]
            else:
                quaternions[:, j] = quat_multiply(
                    quaternions[:, j], axis_quaternion(_ROTATION_AXES[name], np.radians(values[:, column]))
                )
            column += 1
    return quaternions, translations


def axis_quaternion(axis: int, angles: np.ndarray) -> np.ndarray:
    """Rotations by ``angles`` (radians) about coordinate axis 0/1/2, as (..., 4) w-x-y-z."""
    q = np.zeros((*np.shape(angles), 4))
    q[..., 0] = np.cos(np.asarray(angles) / 2)
    q[..., 1 + axis] = np.sin(np.asarray(angles) / 2)
    return q


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product ``a ⊗ b`` (rotate by b, then by a), broadcast over leading axes."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """(..., 4) w-x-y-z (normalised here) to (..., 3, 3) rotation matrices."""
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=-1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=-1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1),
        ],
        axis=-2,
    )


def slerp(q0: np.ndarray, q1: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """Spherical interpolation of unit quaternions (..., 4); ``weight`` broadcasts over ``q0[..., 0]``."""
    dot = np.sum(q0 * q1, axis=-1)
    q1 = np.where((dot < 0)[..., None], -q1, q1)  # the shorter arc: q and -q are the same rotation
    dot = np.clip(np.abs(dot), 0.0, 1.0)
    angle = np.arccos(dot)
    sin = np.sin(angle)
    near = sin < 1e-6  # nearly equal: sin(angle) underflows, and linear interpolation is exact enough
    safe = np.where(near, 1.0, sin)
    w0 = np.where(near, 1.0 - weight, np.sin((1.0 - weight) * angle) / safe)
    w1 = np.where(near, weight, np.sin(weight * angle) / safe)
    out = w0[..., None] * q0 + w1[..., None] * q1
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def forward_kinematics(motion: Motion) -> tuple[np.ndarray, np.ndarray]:
    """Global joint positions (T, J, 3) and rotations (T, J, 3, 3), in the file's units and axes."""
    local = quat_to_matrix(motion.quaternions)
    positions = np.empty_like(motion.translations)
    rotations = np.empty_like(local)
    for j, parent in enumerate(motion.skeleton.parents):
        if parent < 0:
            positions[:, j] = motion.translations[:, j]
            rotations[:, j] = local[:, j]
        else:
            positions[:, j] = positions[:, parent] + np.einsum(
                "tab,tb->ta", rotations[:, parent], motion.translations[:, j]
            )
            rotations[:, j] = rotations[:, parent] @ local[:, j]
    return positions, rotations


def rest_pose(skeleton: Skeleton) -> Motion:
    """One frame with every joint at its ``OFFSET`` and no rotation (the skeleton's bind pose)."""
    n_joints = len(skeleton.names)
    quaternions = np.zeros((1, n_joints, 4))
    quaternions[..., 0] = 1.0
    return Motion(skeleton, 1.0, quaternions, skeleton.offsets[None].copy())


def resample(motion: Motion, fps: float) -> Motion:
    """The motion at ``fps``: frame k at k / fps s; local rotations slerped, translations linear.

    No low-pass filter first: gesture motion lies far below the 15 Hz Nyquist rate of 30 fps, and an
    integer ratio (BEAT's 120 -> 30) is then an exact subsample.
    """
    if fps <= 0:
        raise ValueError(f"fps must be > 0, got {fps}")
    if motion.n_frames == 0:
        raise ValueError("cannot resample an empty motion")
    count = math.floor((motion.n_frames - 1) * fps / motion.fps + 1e-9) + 1
    source = np.arange(count) * (motion.fps / fps)
    lower = np.minimum(np.floor(source + 1e-9).astype(int), motion.n_frames - 1)
    upper = np.minimum(lower + 1, motion.n_frames - 1)
    weight = np.clip(source - lower, 0.0, 1.0)[:, None]
    quaternions = slerp(motion.quaternions[lower], motion.quaternions[upper], weight)
    translations = (1 - weight[..., None]) * motion.translations[lower] + weight[..., None] * motion.translations[upper]
    return replace(motion, fps=float(fps), quaternions=quaternions, translations=translations)


def thinned_rate(motion: Motion, take_duration_s: float) -> float | None:
    """The true rate of a cut-short file whose lines are every k-th frame of the take, else None.

    The shared BEAT sample is one: its header declares 7669 frames at 120 fps (63.9 s, its WAV's length)
    and it holds 958 lines, one per 8 frames: wrist speeds read at 120 fps would be 3.6 m/s median, hands
    still until frame 22 fit the speech starting at 1.6 s only at 15 fps. The rule: the file is cut short
    by an integer factor k >= 2 (to within 2 lines), and the take (its audio) lasts the declared duration.
    """
    declared = motion.truncated_from
    if declared is None or motion.n_frames < 2:
        return None
    k = round(declared / motion.n_frames)
    declared_s = declared / motion.fps
    if (
        k < 2
        or abs(declared / k - motion.n_frames) > 2
        or abs(take_duration_s - declared_s) > max(1.0, 0.02 * declared_s)
    ):
        return None
    return motion.fps / k


def to_robot_axes(vectors: np.ndarray, unit_m: float) -> np.ndarray:
    """Y-up file vectors (..., 3) in file units to metres in the robot convention (x forward, y left, z up)."""
    return unit_m * (np.asarray(vectors) @ Y_UP_TO_ROBOT.T)


def rotations_to_robot_axes(rotations: np.ndarray) -> np.ndarray:
    """Y-up file rotation matrices (..., 3, 3) expressed in the robot convention (``C R C^T``)."""
    return Y_UP_TO_ROBOT @ rotations @ Y_UP_TO_ROBOT.T
