"""Silero VAD: speech in real recordings is speech; silence and faint noise are not; state resets cleanly."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
import soxr
from scipy.io import wavfile

from services.cortex.backends.vad import CHUNK_SAMPLES, SAMPLE_RATE_HZ, SileroVad

BEAT_SAMPLE = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "beat_sample"
MIN_SPEECH_SHARE = 0.5  # a monologue recording: most 32 ms chunks are inside speech
MAX_QUIET_SHARE = 0.03  # silence and faint noise: (almost) no chunk above the threshold
NOISE_DBFS = -50.0


@pytest.fixture(scope="module")
def vad() -> SileroVad:
    return SileroVad()


def read_wav(path: Path) -> np.ndarray:
    """Any PCM or float WAV as 16 kHz mono float32 in [-1, 1]."""
    rate, data = wavfile.read(path)
    audio = data.astype(np.float32)
    if np.issubdtype(data.dtype, np.integer):
        audio /= float(np.iinfo(data.dtype).max) + 1
    if audio.ndim == 2:
        audio = audio.mean(axis=1)
    return audio if rate == SAMPLE_RATE_HZ else soxr.resample(audio, rate, SAMPLE_RATE_HZ).astype(np.float32)


def probabilities(vad: SileroVad, audio: np.ndarray) -> np.ndarray:
    """One fresh session over the whole chunks of `audio`."""
    vad.reset()
    count = audio.size // CHUNK_SAMPLES
    return np.array([vad.probability(chunk) for chunk in audio[: count * CHUNK_SAMPLES].reshape(count, -1)])


def white_noise(seconds: float, dbfs: float, seed: int = 0) -> np.ndarray:
    rms = 10 ** (dbfs / 20)
    return np.random.default_rng(seed).normal(0.0, rms, int(seconds * SAMPLE_RATE_HZ)).astype(np.float32)


@pytest.mark.shared
@pytest.mark.skipif(not BEAT_SAMPLE.is_dir(), reason=f"{BEAT_SAMPLE} is absent")
def test_speech_recordings_are_mostly_speech(vad: SileroVad) -> None:
    recordings = sorted(BEAT_SAMPLE.glob("*.wav"))
    assert recordings, f"no .wav in {BEAT_SAMPLE}"
    for path in recordings:
        probs = probabilities(vad, read_wav(path))
        share = float(np.mean(probs > 0.5))
        print(f"{path.name}: {probs.size} chunks, {share:.1%} above 0.5")
        assert share >= MIN_SPEECH_SHARE, path.name


@pytest.mark.parametrize(
    "audio",
    [np.zeros(2 * SAMPLE_RATE_HZ, dtype=np.float32), white_noise(2.0, NOISE_DBFS)],
    ids=["digital-silence", "white-noise-50dBFS"],
)
def test_silence_and_faint_noise_are_not_speech(vad: SileroVad, audio: np.ndarray) -> None:
    probs = probabilities(vad, audio)
    assert np.mean(probs > 0.5) <= MAX_QUIET_SHARE, probs.max()


def test_reset_makes_sessions_reproducible(vad: SileroVad) -> None:
    t = np.arange(SAMPLE_RATE_HZ) / SAMPLE_RATE_HZ
    audio = white_noise(1.0, -30.0) + (0.3 * np.sin(2 * np.pi * 220 * t) * (t > 0.5)).astype(np.float32)
    first = probabilities(vad, audio)
    np.testing.assert_array_equal(probabilities(vad, audio), first)
    continued = [vad.probability(chunk) for chunk in audio[: first.size * CHUNK_SAMPLES].reshape(first.size, -1)]
    assert not np.array_equal(continued, first)  # without reset() the previous audio still shapes the state


@pytest.mark.parametrize("shape", [(CHUNK_SAMPLES - 1,), (CHUNK_SAMPLES + 1,), (1, CHUNK_SAMPLES), (0,)])
def test_wrong_chunk_shape_is_rejected(vad: SileroVad, shape: tuple[int, ...]) -> None:
    with pytest.raises(ValueError, match="chunk"):
        vad.probability(np.zeros(shape, dtype=np.float32))


def test_only_the_models_chunk_size_is_accepted() -> None:
    with pytest.raises(ValueError, match="512"):
        SileroVad(chunk_samples=256)


def test_time_per_chunk(vad: SileroVad) -> None:
    audio = white_noise(10.0, -30.0)
    start = time.perf_counter()
    probs = probabilities(vad, audio)
    per_chunk_ms = (time.perf_counter() - start) / probs.size * 1000
    print(f"silero: {per_chunk_ms:.3f} ms per {CHUNK_SAMPLES}-sample chunk ({probs.size} chunks)")
    assert per_chunk_ms < 20.0  # sanity only: real time is 32 ms per chunk
