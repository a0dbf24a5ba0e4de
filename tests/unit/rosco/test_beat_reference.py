"""BC, BeatAlign and their audio onsets pinned to the reference definitions, on cases whose beats are known.

The expected numbers are worked out here from the definitions (BEAT / EMAGE / GestureLSM ``alignment`` for
BC, AIST++ / Bailando ``calc_ba_score`` for BeatAlign), not from the code under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from models.data.motion_file import AUDIO_RATE_HZ
from models.rosco.metrics.beats import bc_beats, beat_align, beat_align_beats, beat_consistency
from models.rosco.metrics.onsets import audio_onsets

FPS = 30.0
HOP_S = 512 / AUDIO_RATE_HZ  # the reference onset hop


def sinusoid_path(frames: int, period: float, dip: float, step_m: float = 0.01) -> np.ndarray:
    """One body moving along x at a speed that swings by ±`dip` of its mean once a `period` (frames).

    x_t = step · (t + a sin ωt): a central difference gives speed ∝ 1 + a sin ω · cos ωt, a forward one
    ∝ 1 + 2a sin(ω/2) · cos ω(t + ½); `a` is set so the central difference swings by ±dip.
    """
    omega = 2 * np.pi / period
    t = np.arange(frames, dtype=np.float64)
    x = step_m * (t + dip / np.sin(omega) * np.sin(omega * t))
    return np.stack([x, np.zeros(frames), np.zeros(frames)], axis=1)[:, None, :]


def test_onsets_are_librosas_onset_detect_at_the_reference_hop() -> None:
    rng = np.random.default_rng(0)
    clicks_s = 0.51 + 0.6 * np.arange(10)
    audio = 1e-3 * rng.standard_normal(int(6.5 * AUDIO_RATE_HZ))
    t = np.arange(int(0.02 * AUDIO_RATE_HZ)) / AUDIO_RATE_HZ
    for time_s in clicks_s:
        start = round(time_s * AUDIO_RATE_HZ)
        audio[start : start + len(t)] += 0.5 * np.sin(2 * np.pi * 1000.0 * t) * np.exp(-t / 0.005)

    onsets = audio_onsets(audio.astype(np.float32), AUDIO_RATE_HZ)

    np.testing.assert_allclose(onsets / HOP_S, np.round(onsets / HOP_S), atol=1e-9)  # on the 512-sample grid
    # Every click is found, one or two hops after it (librosa times an onset by the frame whose flux rises).
    lag = onsets[None, :] - clicks_s[:, None]
    assert np.all(((lag >= 0.0) & (lag <= 2 * HOP_S)).any(axis=1))
    assert len(audio_onsets(np.zeros(2 * AUDIO_RATE_HZ, dtype=np.float32))) == 0


def test_bc_is_the_joint_mean_of_gaussian_onset_coverage() -> None:
    # Central-difference speed minima at frames 15 + 30k (0.5 s + k), at 0.5 of the mean speed: kept (> 0.3).
    moving = sinusoid_path(151, period=30.0, dip=0.5)
    still = np.zeros_like(moving)
    positions = np.concatenate([moving, still], axis=1)
    beats = bc_beats(positions, FPS)
    np.testing.assert_allclose(beats[0], [0.5, 1.5, 2.5, 3.5, 4.5], atol=1e-12)
    assert len(beats[1]) == 0

    onsets = np.array([0.5, 1.6, 2.8, 4.5, 6.0])  # 0, 0.1, 0.3 and 0 s from a beat; 6.0 s is after the motion
    gaussian = [math.exp(-(d**2) / (2 * 0.3**2)) for d in (0.0, 0.1, 0.3, 0.0)]
    expected = (sum(gaussian) / 4 + 0.0) / 2  # the still joint scores 0 and still counts
    assert beat_consistency(positions, FPS, onsets) == pytest.approx(expected, abs=1e-12)


def test_bc_beats_need_a_normalized_speed_above_the_threshold() -> None:
    shallow = sinusoid_path(151, period=30.0, dip=0.5)
    deep = sinusoid_path(151, period=30.0, dip=0.8)  # minima at 0.2 of the mean speed: below 0.3, no beats
    assert len(bc_beats(shallow, FPS)[0]) == 5
    assert len(bc_beats(deep, FPS)[0]) == 0
    assert beat_consistency(deep, FPS, np.array([0.5, 1.5])) == 0.0


def test_beat_align_is_gaussian_coverage_by_minima_of_the_smoothed_speed() -> None:
    # 155 forward-difference samples, 5 periods of 31 from a speed maximum: the reflected edges continue the
    # wave exactly, so the 5-frame Gaussian keeps the minima at samples 15 + 31k.
    positions = sinusoid_path(156, period=31.0, dip=0.3)
    beat_frames = np.array([15, 46, 77, 108, 139])
    np.testing.assert_allclose(beat_align_beats(positions, FPS), beat_frames / FPS, atol=1e-12)

    onsets = np.array([15, 46 + 1, 77 - 3]) / FPS  # 0, 1 and 3 frames from a beat
    expected = np.mean([math.exp(-(d**2) / (2 * 3.0**2)) for d in (0, 1, 3)])
    assert beat_align(positions, FPS, onsets) == pytest.approx(expected, abs=1e-12)


def test_beat_align_smooths_away_frame_to_frame_jitter() -> None:
    positions = sinusoid_path(156, period=31.0, dip=0.3)
    jitter = positions.copy()
    jitter[1::2, :, 0] += 5e-4  # every other frame nudged: the raw speed has a minimum every second sample
    raw = np.linalg.norm(np.diff(jitter, axis=0), axis=2)[:, 0]
    assert ((raw[1:-1] < raw[:-2]) & (raw[1:-1] < raw[2:])).sum() > 50
    np.testing.assert_allclose(beat_align_beats(jitter, FPS), beat_align_beats(positions, FPS))
