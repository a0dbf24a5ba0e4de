"""The ROSCO server's RHPC loop on recorded audio, without real-time pacing (`mira rosco stream`, `mira eval rosco`).

The audio goes through the same streaming feature extractor and the same horizon as in the server, in
20 ms pieces, so the committed frames are the server's for that audio and seed; `project` passes them
through the bridge's safety projection, i.e. what the controller would get.
"""

from __future__ import annotations

import numpy as np

from mira_common.config import MiraConfig
from mira_common.robot import load_robot
from mira_common.safety.projector import SafetyProjector
from models.rosco.features import StreamingFeatureExtractor
from models.rosco.inference import RoscoModel


def stream_wav(config: MiraConfig, model: RoscoModel, audio: np.ndarray, seed: int) -> np.ndarray:
    """Committed joint positions [T, nq] for 16 kHz `audio`, fed as the server receives it."""
    horizon = model.horizon(config.rhpc, seed, config.rosco.settle_frames, config.first_window_audio_frames)
    features = StreamingFeatureExtractor()
    piece = config.audio.sample_rate_hz // 50
    commits = []
    for start in range(0, len(audio), piece):
        horizon.push_features(features.push(audio[start : start + piece]))
        while horizon.ready():
            commits.append(horizon.step())
    horizon.end_audio()
    while horizon.ready():
        commits.append(horizon.step())
    return np.concatenate([commit.q for commit in commits])


def project(config: MiraConfig, q: np.ndarray) -> np.ndarray:
    robot = load_robot()
    projector = SafetyProjector(robot, config.bridge.safety, 1.0 / config.motion.source_rate_hz)
    projector.reset(robot.home)
    return np.stack([projector.project(frame).q for frame in q])
