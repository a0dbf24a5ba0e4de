"""Training windows: the audio a motion frame is conditioned on, with and without audio lookahead."""

from __future__ import annotations

import numpy as np
import torch

from mira_common.robot import load_robot
from models.data.motion_file import MotionClip
from models.rosco.dataset import TrainingWindows, clip_features, fit_audio_stats
from models.rosco.features import AudioFeatureConfig
from models.rosco.train import representation_for

FPS, FRAMES, RATE = 30.0, 60, 16_000


def clip() -> MotionClip:
    robot = load_robot()
    rng = np.random.default_rng(0)
    q = robot.home + 0.05 * np.sin(np.arange(FRAMES)[:, None] / 5.0 + rng.uniform(0, 6, robot.nq))
    audio = (0.1 * rng.normal(size=int(FRAMES / FPS * RATE))).astype(np.float32)
    return MotionClip(q=q, fps=FPS, joint_names=robot.joint_names, source="noise", audio=audio)


def windows(lookahead: int) -> TrainingWindows:
    source, features = clip(), AudioFeatureConfig()
    representation = representation_for(representation_for().fit_stats([source.q]))
    audio_stats = fit_audio_stats([clip_features(source, features)])
    return TrainingWindows([source], representation, audio_stats, features, 10, 20, 15, audio_lookahead=lookahead)


def test_with_lookahead_frame_t_hears_frame_t_plus_lookahead_and_silence_after_the_audio_ends() -> None:
    lookahead, prefix = 4, 10
    plain, ahead = windows(0).clips[0], windows(lookahead).clips[0]
    features = clip_features(clip(), AudioFeatureConfig())
    heard = min(len(features) - lookahead, plain.frames)  # motion frames whose audio lies inside the clip
    normalize = fit_audio_stats([features]).normalize
    expected = normalize(torch.from_numpy(features[lookahead : lookahead + heard]).double()).float().numpy()
    np.testing.assert_array_equal(ahead.motion, plain.motion)
    np.testing.assert_array_equal(ahead.audio[:prefix], 0.0)  # before the response: no audio, as RHPC pads
    np.testing.assert_allclose(ahead.audio[prefix : prefix + heard], expected, atol=1e-6)
    np.testing.assert_allclose(
        ahead.audio[prefix : prefix + heard - lookahead], plain.audio[prefix + lookahead : prefix + heard]
    )
    silence = plain.audio[-1]  # the plain windows pad with silence after the clip, too
    tail = ahead.audio[prefix + heard :]
    np.testing.assert_array_equal(tail, np.broadcast_to(silence, tail.shape))
    assert len(ahead.audio) == len(plain.audio)
