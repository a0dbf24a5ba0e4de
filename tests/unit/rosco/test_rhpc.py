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


def recording_horizon(lookahead: int, silence: np.ndarray | None = None) -> tuple[RecedingHorizon, list[torch.Tensor]]:
    """A horizon whose sampler keeps the audio window of every step."""
    seen: list[torch.Tensor] = []

    def record(prefix: torch.Tensor, audio: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
        seen.append(audio.clone())
        return sampler(prefix, audio, generator)

    rhpc = RecedingHorizon(
        record,
        decode,
        RHPC,
        CONFIG.motion_dim,
        CONFIG.audio_dim,
        np.zeros(NQ),
        3,
        normalize_audio=lambda f: 2.0 * f,
        audio_lookahead=lookahead,
        silence=silence,
    )
    return rhpc, seen


def test_with_audio_lookahead_each_frame_hears_the_audio_that_many_frames_ahead() -> None:
    lookahead, audio = 6, features(100)
    rhpc, seen = recording_horizon(lookahead)
    needed = RHPC.commit_frames + lookahead
    rhpc.push_features(audio[: needed - 1])
    assert not rhpc.ready()  # the commit's last frame hears frame commit + lookahead − 1
    rhpc.push_features(audio[needed - 1 : needed])
    assert rhpc.ready()
    rhpc.step()
    rhpc.push_features(audio[needed:])
    rhpc.step()
    for step, window in enumerate(seen):
        first = step * RHPC.commit_frames - RHPC.prefix_frames + lookahead  # heard by the prefix's first frame
        available = needed if step == 0 else len(audio)
        expected = torch.zeros_like(window)
        for row in range(len(window)):
            if lookahead <= first + row < available:  # frames before frame 0 hear nothing, as in training
                expected[row] = torch.from_numpy(2.0 * audio[first + row])
        torch.testing.assert_close(window, expected, rtol=0, atol=0)


@pytest.mark.parametrize("lookahead", [0, 6])
def test_after_the_audio_ends_frames_hear_silence_as_in_training(lookahead: int) -> None:
    silence, audio = np.full(CONFIG.audio_dim, 0.5, np.float32), features(20)
    rhpc, seen = recording_horizon(lookahead, silence)
    run_offline(rhpc, audio)
    for step, window in enumerate(seen):
        first = step * RHPC.commit_frames - RHPC.prefix_frames + lookahead
        for row, heard in enumerate(window):
            index = first + row
            if index < lookahead:  # before frame 0
                expected = np.zeros(CONFIG.audio_dim)
            elif index < len(audio):
                expected = 2.0 * audio[index]
            else:
                expected = 2.0 * silence  # normalized like every other frame
            np.testing.assert_array_equal(heard.numpy(), expected)


def test_with_audio_lookahead_a_commit_needs_no_audio_past_its_lookahead() -> None:
    lookahead, audio = 6, features(100)
    exact, _ = recording_horizon(lookahead)
    exact.push_features(audio[: RHPC.commit_frames + lookahead])
    more, _ = recording_horizon(lookahead)
    more.push_features(audio)
    np.testing.assert_array_equal(exact.step().q, more.step().q)


def test_a_negative_audio_lookahead_is_refused() -> None:
    with pytest.raises(ValueError):
        recording_horizon(-1)
    with pytest.raises(ValueError):
        RoscoConfig.small(audio_lookahead_frames=-1)


def test_the_first_step_can_start_on_the_first_audio_and_hears_no_audio_past_it() -> None:
    rhpc = RecedingHorizon(
        sampler, decode, RHPC, CONFIG.motion_dim, CONFIG.audio_dim, np.zeros(NQ), 3, audio_lookahead=4,
        first_audio_frames=6,
    )  # fmt: skip
    rhpc.push_features(features(5))
    assert not rhpc.ready()
    rhpc.push_features(features(1))
    assert rhpc.ready()  # 6 frames, not a commit (15) + lookahead (4)
    request = rhpc.request()
    assert request is not None
    heard = request.audio[RHPC.prefix_frames :]
    assert torch.count_nonzero(heard[: 6 - 4]).item() > 0  # frames 0–1 hear frames 4–5
    assert torch.count_nonzero(heard[6 - 4 :]).item() == 0  # later frames: no audio yet
    rhpc.push_features(features(20))  # more audio arrives before the step runs: the first window ignores it
    assert torch.equal(rhpc.request().audio, request.audio)
    rhpc.step()
    assert not rhpc.ready()  # from the second step on, a whole commit and its lookahead again (26 < 34)
    with pytest.raises(ValueError, match="first_audio_frames"):
        RecedingHorizon(sampler, decode, RHPC, CONFIG.motion_dim, CONFIG.audio_dim, np.zeros(NQ), first_audio_frames=0)
