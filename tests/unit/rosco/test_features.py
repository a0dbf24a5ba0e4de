"""ROSCO audio features: 84-dim layout, exact frame alignment without drift, causality, streaming == offline."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from models.rosco.features import (
    DELTA_LOG_ENERGY,
    FEATURE_DIM,
    LOG_ENERGY,
    LOG_MEL,
    ONSET,
    ZCR,
    AudioFeatureConfig,
    StreamingFeatureExtractor,
    extract_features,
    mel_filterbank,
)

CFG = AudioFeatureConfig()
RATE = CFG.sample_rate_hz


def _tone(hz: float, seconds: float, amplitude: float = 0.5) -> np.ndarray:
    t = np.arange(int(RATE * seconds)) / RATE
    return (amplitude * np.sin(2 * np.pi * hz * t)).astype(np.float32)


def _speechlike(seconds: float, seed: int) -> np.ndarray:
    """Noise bursts, a chirp, clicks and silent gaps: every feature moves, including the floors."""
    rng = np.random.default_rng(seed)
    n = int(RATE * seconds)
    t = np.arange(n) / RATE
    audio = 0.3 * np.sin(2 * np.pi * (150 + 400 * t) * t) * (np.sin(2 * np.pi * 1.7 * t) > 0)
    audio += 0.05 * rng.standard_normal(n) * (np.sin(2 * np.pi * 0.9 * t + 1.0) > 0.3)
    if n:
        audio[rng.integers(0, n, size=max(1, n // 4000))] += 0.8
    return audio.astype(np.float32)


def _stream(audio: np.ndarray, chunk_sizes: list[int]) -> np.ndarray:
    extractor = StreamingFeatureExtractor(CFG)
    outputs, start, i = [], 0, 0
    while start < len(audio):
        size = chunk_sizes[i % len(chunk_sizes)]
        frames = extractor.push(audio[start : start + size])
        assert frames.shape[1] == FEATURE_DIM and frames.dtype == np.float32
        outputs.append(frames)
        start, i = start + size, i + 1
    outputs.append(extractor.push(np.zeros(0, dtype=np.float32)))  # a no-op push emits nothing new
    assert extractor.frames_emitted == CFG.frame_count(len(audio))
    return np.concatenate(outputs)


def test_layout_is_80_log_mel_then_energy_delta_onset_zcr() -> None:
    assert (LOG_MEL.start, LOG_MEL.stop) == (0, 80)
    assert (LOG_ENERGY, DELTA_LOG_ENERGY, ONSET, ZCR, FEATURE_DIM) == (80, 81, 82, 83, 84)
    assert CFG.feature_dim == FEATURE_DIM
    audio = _tone(1000.0, 1.0)
    features = extract_features(audio, CFG)
    assert features.shape == (31, 84) and features.dtype == np.float32
    frame = features[20]
    end = int(CFG.window_end_samples(20))
    window = audio[end - CFG.win_length : end].astype(np.float64)
    # The loudest mel band is the one whose filter peaks nearest 1 kHz.
    centers_hz = np.argmax(mel_filterbank(CFG), axis=1) * RATE / CFG.n_fft
    assert np.argmax(frame[LOG_MEL]) == np.argmin(np.abs(centers_hz - 1000.0))
    assert frame[LOG_ENERGY] == pytest.approx(np.log(np.mean(window**2)), abs=1e-5)
    assert frame[DELTA_LOG_ENERGY] == pytest.approx(frame[LOG_ENERGY] - features[19, LOG_ENERGY], abs=1e-5)
    assert frame[ONSET] == pytest.approx(np.maximum(0.0, frame[LOG_MEL] - features[19, LOG_MEL]).sum(), abs=1e-3)
    assert frame[ZCR] == pytest.approx(2 * 1000.0 / RATE, abs=2 / CFG.win_length)
    assert features[0, DELTA_LOG_ENERGY] == 0.0 and features[0, ONSET] == 0.0


def test_mel_filters_are_unit_area_ordered_and_never_empty() -> None:
    bank = mel_filterbank(CFG)
    assert bank.shape == (80, CFG.n_fft // 2 + 1)
    assert np.all(np.count_nonzero(bank, axis=1) >= 3)
    bin_hz = RATE / CFG.n_fft
    np.testing.assert_allclose(bank.sum(axis=1) * bin_hz, 1.0, atol=0.05)
    assert np.all(np.diff(np.argmax(bank, axis=1)) >= 0)


def test_frame_ends_are_exact_and_the_count_covers_every_arrived_window() -> None:
    assert CFG.frame_count(0) == 1  # frame 0 ends at t = 0: all padding, but ready
    assert CFG.frame_count(532) == 1 and CFG.frame_count(533) == 2 and CFG.frame_count(1066) == 2
    assert CFG.frame_count(1067) == 3
    assert list(CFG.window_end_samples(np.arange(4))) == [0, 533, 1067, 1600]
    assert extract_features(np.zeros(0, dtype=np.float32), CFG).shape == (1, 84)
    ntsc = AudioFeatureConfig(fps=29.97)
    k = np.arange(200_000)
    assert np.array_equal(ntsc.window_end_samples(k), np.round(k * 16000 * 100 / 2997).astype(np.int64))


def test_ten_minutes_have_no_drift() -> None:
    seconds = 600
    n = seconds * RATE
    k = np.arange(seconds * 30 + 1)
    assert CFG.frame_count(n) == len(k) == 18001
    assert np.array_equal(CFG.window_end_samples(k), np.round(k * 16000 / 30).astype(np.int64))
    # Clicks in silence near the end: the energy jump lands in the first frame whose window holds the click.
    audio = np.zeros(n, dtype=np.float32)
    clicks = np.array([n - 10 * RATE + 7, n - 5 * RATE + 301, n - 1000])
    audio[clicks] = 0.5
    features = extract_features(audio, CFG)
    assert features.shape == (18001, 84)
    ends = CFG.window_end_samples(k)
    first = np.searchsorted(ends, clicks, side="right")  # smallest k with e_k > click
    jumps = np.flatnonzero(features[:, DELTA_LOG_ENERGY] > 1.0)
    assert np.array_equal(jumps, first)
    assert np.abs(_stream(audio, [160_000, 4999, 1, 2500]) - features).max() <= 1e-5


@pytest.mark.parametrize("position_in_hop", [0.0, 0.25, 0.5, 0.75, 0.9])
def test_click_onset_peaks_in_the_first_frame_that_sees_it_and_never_earlier(position_in_hop: float) -> None:
    k = 17
    hop_start, hop_end = (int(e) for e in CFG.window_end_samples(np.array([k - 1, k])))
    click = hop_start + int(position_in_hop * (hop_end - hop_start))  # arrives between t_{k-1} and t_k
    audio = np.zeros(RATE, dtype=np.float32)
    audio[click] = 0.5
    features = extract_features(audio, CFG)
    assert np.all(features[:k, ONSET] == 0.0) and np.all(features[:k, DELTA_LOG_ENERGY] == 0.0)
    assert np.argmax(features[:, ONSET]) == k
    assert np.argmax(features[:, DELTA_LOG_ENERGY]) == k


def test_click_in_the_last_samples_before_a_frame_is_at_most_one_frame_late_in_the_onset() -> None:
    """The Hann taper hides the newest ~1.5 ms from the log-mel; the raw-window energy still sees them."""
    k = 17
    click = int(CFG.window_end_samples(k)) - 1
    audio = np.zeros(RATE, dtype=np.float32)
    audio[click] = 0.5
    features = extract_features(audio, CFG)
    assert np.all(features[:k, ONSET] == 0.0)
    assert np.argmax(features[:, ONSET]) in (k, k + 1)
    assert np.argmax(features[:, DELTA_LOG_ENERGY]) == k


def test_silence_gives_floor_log_mel_and_no_onset() -> None:
    features = extract_features(np.zeros(RATE, dtype=np.float32), CFG)
    floor = np.float32(np.log(CFG.log_floor))
    assert np.all(features[:, LOG_MEL] == floor) and np.all(features[:, LOG_ENERGY] == floor)
    assert np.all(features[:, [DELTA_LOG_ENERGY, ONSET, ZCR]] == 0.0)


@pytest.mark.parametrize("hz", [100.0, 440.0, 2000.0, 5000.0])
def test_zero_crossing_rate_of_a_tone_is_twice_its_frequency(hz: float) -> None:
    features = extract_features(_tone(hz, 1.0), CFG)
    np.testing.assert_allclose(features[2:, ZCR], 2 * hz / RATE, atol=2 / CFG.win_length)


def test_causal_frames_up_to_k_ignore_audio_after_t_k() -> None:
    rng = np.random.default_rng(3)
    audio = _speechlike(2.0, seed=1)
    reference = extract_features(audio, CFG)
    for k in (0, 1, 7, 30, 59):
        end = int(CFG.window_end_samples(k))
        changed = np.concatenate([audio[:end], rng.standard_normal(RATE).astype(np.float32)])
        assert np.array_equal(extract_features(changed, CFG)[: k + 1], reference[: k + 1])
        extractor = StreamingFeatureExtractor(CFG)
        assert np.array_equal(extractor.push(audio[:end]), reference[: k + 1])
        assert extractor.frames_emitted == k + 1


def test_streaming_equals_offline_for_random_chunkings() -> None:
    rng = np.random.default_rng(7)
    audio = _speechlike(8.0, seed=2)
    offline = extract_features(audio, CFG)
    for _ in range(6):
        sizes = np.exp(rng.uniform(0.0, np.log(5000.0), size=64)).astype(int).tolist()
        assert np.abs(_stream(audio, sizes) - offline).max() <= 1e-5


@settings(max_examples=50, deadline=None)
@given(
    n_samples=st.integers(0, 12_000),
    seed=st.integers(0, 2**16),
    chunk_sizes=st.lists(st.one_of(st.integers(1, 40), st.integers(1, 5000)), min_size=1, max_size=12),
)
def test_streaming_equals_offline_property(n_samples: int, seed: int, chunk_sizes: list[int]) -> None:
    audio = _speechlike(n_samples / RATE, seed=seed)
    np.testing.assert_allclose(_stream(audio, chunk_sizes), extract_features(audio, CFG), rtol=0, atol=1e-5)


def test_config_rejects_windows_that_leave_gaps_or_overflow_the_fft() -> None:
    with pytest.raises(ValueError, match="hop"):
        AudioFeatureConfig(win_length=400, n_fft=512)
    with pytest.raises(ValueError, match="win_length"):
        AudioFeatureConfig(win_length=2048)
    with pytest.raises(ValueError, match="fmax"):
        AudioFeatureConfig(fmax_hz=9000.0)
    with pytest.raises(ValueError, match="1-D"):
        extract_features(np.zeros((2, 100), dtype=np.float32), CFG)
