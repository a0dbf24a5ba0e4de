"""A video of footage: the S1 rendered offscreen from a three-quarter view, a time bar, the speech muxed in."""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from mira.footage import Footage
from mira_common.render import draw_time_bar, iter_frames, three_quarter_view
from mira_common.video import encode_mp4
from models.data.motion_file import AUDIO_RATE_HZ


@dataclass(frozen=True)
class RenderedVideo:
    path: Path
    frames: int
    duration_s: float
    seconds: float  # wall time: rendering, drawing and encoding together

    @property
    def ms_per_frame(self) -> float:
        return 1000 * self.seconds / self.frames


def render_video(
    footage: Footage, model: mujoco.MjModel, out_path: Path, fps: float = 30.0, width: int = 640, height: int = 480
) -> RenderedVideo:
    """Render every frame kinematically (the robot model, no physics) and encode them with the audio as MP4."""
    started = time.perf_counter()
    poses = footage.poses(fps)

    def frames() -> Iterator[np.ndarray]:
        for k, image in enumerate(iter_frames(model, poses, three_quarter_view(), width, height, plain=True)):
            draw_time_bar(image, (k + 1) / len(poses))
            yield image

    encode_mp4(frames(), len(poses), fps, out_path, footage.audio, AUDIO_RATE_HZ)
    return RenderedVideo(out_path, len(poses), len(poses) / fps, time.perf_counter() - started)
