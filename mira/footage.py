"""What a video of the robot shows: joint trajectories and their speech, read from any of MIRA's motion files.

* a `mira-motion/1` clip (`.npz`: ROSCO output, a retargeted take, the synthetic corpus), with its audio;
* a behavior clip (`mira-clip/1`, `.yaml` keyframes), silent;
* a demo run's `sim_state.npz` (the simulator's state stream, irregularly timed), with the session's reply
  audio when the demo recorded it (`audio`, `audio_rate`; sample 0 at the first state).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mira_common.audio import resample
from mira_common.robot import RobotDescription
from models.data.motion_file import AUDIO_RATE_HZ, FORMAT, MotionClip
from services.behavior.clip import load_clip


@dataclass(frozen=True)
class Footage:
    """Poses `q` (T × nq, robot.yaml order) at `times_s` (from 0, increasing), lasting `duration_s`.

    `audio` is mono float32 at `AUDIO_RATE_HZ`, its sample 0 at time 0; None when the motion has no speech.
    """

    times_s: np.ndarray
    q: np.ndarray
    duration_s: float
    audio: np.ndarray | None
    source: str

    def frame_count(self, fps: float) -> int:
        return max(1, round(self.duration_s * fps))

    def poses(self, fps: float) -> np.ndarray:
        """The pose at each video frame k (time k / fps), linearly interpolated between samples."""
        at = np.arange(self.frame_count(fps)) / fps
        return np.stack([np.interp(at, self.times_s, joint) for joint in self.q.T], axis=1)


def _in_robot_order(q: np.ndarray, names: Sequence[str], robot: RobotDescription, path: Path) -> np.ndarray:
    """Columns named `names` placed in robot.yaml order; joints the file does not name hold home."""
    index = {name: i for i, name in enumerate(robot.joint_names)}
    unknown = [name for name in names if name not in index]
    if unknown:
        raise ValueError(f"{path}: joints not in robot.yaml: {', '.join(unknown)}")
    ordered = np.tile(robot.home, (len(q), 1))
    ordered[:, [index[name] for name in names]] = q
    return ordered


def _from_frames(q: np.ndarray, fps: float, audio: np.ndarray | None, source: str) -> Footage:
    # Frame k of a clip plays at k / fps and lasts 1 / fps: the clip is len(q) / fps long.
    return Footage(np.arange(len(q)) / fps, q, len(q) / fps, audio, source)


def load_footage(path: Path, robot: RobotDescription) -> Footage:
    """Read a motion clip, a behavior clip or a demo's `sim_state.npz`; ValueError names what is wrong."""
    if path.suffix in (".yaml", ".yml"):
        clip = load_clip(path, robot)
        return _from_frames(clip.frames, clip.fps, None, f"behavior clip {clip.name}")
    with np.load(path, allow_pickle=False) as data:
        keys = set(data.files)
        if "format" in keys:
            if str(data["format"]) != FORMAT:
                raise ValueError(f"{path}: format {data['format']}, expected {FORMAT}")
        elif {"t", "q", "joint_names"} <= keys:
            t = np.asarray(data["t"], dtype=np.float64)
            if len(t) < 2 or np.any(np.diff(t) <= 0):
                raise ValueError(f"{path}: a state stream needs two or more increasing times")
            q = _in_robot_order(data["q"], [str(n) for n in data["joint_names"]], robot, path)
            audio = None
            if "audio" in keys:
                audio = resample(np.asarray(data["audio"], np.float32), int(data["audio_rate"]), AUDIO_RATE_HZ)
            return Footage(t - t[0], q, float(t[-1] - t[0]), audio, "demo session")
        else:
            raise ValueError(f"{path}: neither a {FORMAT} clip nor a demo's sim_state.npz")
    clip = MotionClip.load(path)
    audio = clip.load_audio() if clip.audio is not None or clip.audio_path is not None else None
    q = _in_robot_order(clip.q, clip.joint_names, robot, path)
    return _from_frames(q, clip.fps, audio, clip.source or path.stem)
