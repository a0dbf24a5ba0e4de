"""The echo canceller clients run (`mira_common/audio_processing.py`): WebRTC AEC3 on exact 10 ms frames."""

from __future__ import annotations

import numpy as np
import pytest

from mira.bench.cortex import user_speech
from mira_common.audio_processing import EchoCanceller
from mira_common.config import AudioProcessingConfig
from mira_common.config.bench import BenchConfig

RATE = 16_000
ROBOT_LINE = (
    "The moon is about three hundred eighty thousand kilometres away. It turns once on its axis for every trip "
    "around the Earth, so we always see the same side."
)


def speech_like(seconds: float, seed: int) -> np.ndarray:
    """Noise under a syllable-rate envelope, with pauses: a far end with energy in every band."""
    rng = np.random.default_rng(seed)
    t = np.arange(round(seconds * RATE)) / RATE
    envelope = np.clip(np.sin(2 * np.pi * 3.0 * t + rng.uniform(0, 6)), 0, None) * (np.sin(2 * np.pi * 0.4 * t) > -0.6)
    voiced = np.convolve(rng.standard_normal(len(t)), np.hanning(9) / 4.5, "same")  # a little low-passed
    return (0.3 * envelope * voiced).astype(np.float32)


def room_response(delay_ms: float, seed: int) -> np.ndarray:
    """A direct path after `delay_ms` and an exponentially decaying tail (RT60 ≈ 0.3 s)."""
    rng = np.random.default_rng(seed)
    response = np.zeros(round(0.3 * RATE), np.float32)
    direct = round(delay_ms / 1000 * RATE)
    response[direct] = 0.6
    tail = np.arange(len(response) - direct - 40)
    response[direct + 40 :] += 0.05 * rng.standard_normal(len(tail)) * np.exp(-6.9 * tail / (0.3 * RATE))
    return response


def run(canceller: EchoCanceller, far: np.ndarray, mic: np.ndarray, chunk: int) -> np.ndarray:
    out = []
    for start in range(0, len(far), chunk):
        canceller.played(far[start : start + chunk])
        out.append(canceller.captured(mic[start : start + chunk]))
    return np.concatenate(out)


def db(x: np.ndarray) -> float:
    return float(10 * np.log10(np.mean(np.square(x, dtype=np.float64)) + 1e-12))


@pytest.mark.parametrize("delay_ms", [5.0, 60.0])
def test_echo_of_played_audio_through_a_room_is_reduced_by_20_db(delay_ms: float) -> None:
    far = speech_like(8.0, seed=1)
    echo = np.convolve(far, room_response(delay_ms, seed=2))[: len(far)].astype(np.float32)
    out = run(EchoCanceller(AudioProcessingConfig(), RATE), far, echo, 320)
    settled = slice(3 * RATE, len(out))  # AEC3 converges within a second or two of echo
    assert db(echo[settled]) - db(out[settled]) >= 20.0


def best_correlation(out: np.ndarray, reference: np.ndarray, max_lag: int) -> float:
    """The normalised correlation at the best lag up to `max_lag` samples: AEC3 delays its output ~8 ms."""
    n = len(reference) - max_lag
    return max(float(np.corrcoef(out[lag : lag + n], reference[:n])[0, 1]) for lag in range(0, max_lag, 4))


def test_near_end_speech_survives_over_the_echo() -> None:
    """Double talk: the user's voice over the robot's louder echo comes through, at nearly its level."""
    robot = user_speech(ROBOT_LINE, RATE, BenchConfig(user_voice="en-us", user_rate_wpm=170))[: 8 * RATE]
    user = np.zeros(8 * RATE, np.float32)
    said = user_speech("No, wait, that is not what I asked about.", RATE)[: 4 * RATE]
    user[4 * RATE : 4 * RATE + len(said)] = 0.5 * said  # once the canceller has converged
    echo = np.convolve(robot, room_response(30.0, seed=2))[: len(robot)].astype(np.float32)
    out = run(EchoCanceller(AudioProcessingConfig(), RATE), robot, echo + user, 320)
    talk = slice(4 * RATE, 4 * RATE + len(said))
    assert db(echo[talk]) - db(user[talk]) > 0.0  # the echo is the louder of the two
    assert db(out[talk]) - db(user[talk]) > -6.0  # at most half the user's level lost
    assert best_correlation(out[talk], user[talk], 320) > 0.6  # and what is left is the user, not the echo


def test_any_frame_length_comes_out_in_order_in_whole_10_ms_frames() -> None:
    off = AudioProcessingConfig(echo_cancellation=False, noise_suppression=False, high_pass_filter=False)
    canceller = EchoCanceller(off, RATE)
    tone = (0.3 * np.sin(2 * np.pi * 440 * np.arange(RATE) / RATE) * np.linspace(0, 1, RATE)).astype(np.float32)
    out = [canceller.captured(tone[start : start + 512]) for start in range(0, RATE, 512)]  # 32 ms chunks
    assert all(len(chunk) % 160 == 0 for chunk in out)
    joined = np.concatenate(out)
    assert len(joined) == RATE // 160 * 160
    assert np.abs(joined - tone[: len(joined)]).max() < 1e-4  # every stage off: the samples, in order
