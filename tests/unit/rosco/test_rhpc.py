"""RHPC: streaming equals offline, commits are gap-free, committed frames need no audio lookahead."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from mira_common.config import load_config
from models.rosco.configuration import DiffusionConfig, RoscoConfig
from models.rosco.diffusion import NoiseSchedule, sample_window
from models.rosco.rhpc import RecedingHorizon, run_offline
from tests.unit.rosco.test_modeling import randomized

RHPC = load_config().rhpc
CONFIG = RoscoConfig.small(dropout=0.0, diffusion=DiffusionConfig(sample_steps=3))
MODEL, SCHEDULE = randomized(CONFIG), NoiseSchedule(CONFIG.diffusion)
NQ = 32


def sampler(prefix: torch.Tensor, audio: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
    return sample_window(MODEL, SCHEDULE, prefix[None], audio[None], RHPC.window_frames, generator)[0]


def decode(window: torch.Tensor, previous: np.ndarray | None) -> np.ndarray:
    return window[:, :NQ].double().numpy()


def horizon(seed: int = 3) -> RecedingHorizon:
    return RecedingHorizon(sampler, decode, RHPC, CONFIG.motion_dim, CONFIG.audio_dim, np.zeros(NQ), seed)


def features(frames: int) -> np.ndarray:
    return np.random.default_rng(0).normal(size=(frames, CONFIG.audio_dim)).astype(np.float32)


def test_streaming_commits_equal_offline_commits_and_cover_every_frame() -> None:
    audio = features(100)
    offline = run_offline(horizon(), audio)
    streaming, rhpc = [], horizon()
    for start in range(0, len(audio), 7):  # features arrive a few frames at a time, as TTS produces audio
        rhpc.push_features(audio[start : start + 7])
        while rhpc.ready():
            streaming.append(rhpc.step())
    rhpc.end_audio()
    while rhpc.ready():
        streaming.append(rhpc.step())
    assert [c.first_frame for c in streaming] == [c.first_frame for c in offline]
    for a, b in zip(streaming, offline, strict=True):
        np.testing.assert_array_equal(a.q, b.q)
    commits = len(audio) // RHPC.commit_frames + (len(audio) % RHPC.commit_frames > 0)  # 100 frames: 7 commits
    starts = [c.first_frame for c in offline]
    assert starts == [RHPC.commit_frames * i for i in range(commits + 1)]  # gap-free, then the settle
    assert sum(len(c.q) for c in offline) == commits * RHPC.commit_frames + 30
    assert offline[-1].settling and np.allclose(offline[-1].q[-1], 0.0)


def test_a_step_waits_only_for_the_audio_of_its_committed_frames() -> None:
    rhpc = horizon()
    rhpc.push_features(features(RHPC.commit_frames - 1))
    assert not rhpc.ready()
    rhpc.push_features(features(1))
    assert rhpc.ready()


def test_a_new_session_starts_from_a_zero_prefix() -> None:
    first, second = horizon(seed=5), horizon(seed=5)
    run_offline(first, features(60))
    assert torch.equal(second.prefix, torch.zeros_like(second.prefix))
    assert not torch.equal(first.prefix, second.prefix)


def test_pushing_after_the_end_is_refused() -> None:
    rhpc = horizon()
    rhpc.end_audio()
    with pytest.raises(RuntimeError):
        rhpc.push_features(features(1))
