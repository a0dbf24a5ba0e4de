"""PCM helpers: conversions round-trip, resampling keeps duration and pitch, framing and WAV reading."""

from __future__ import annotations

import wave
from pathlib import Path

import numpy as np
import pytest

from mira_common.audio import (
    float_to_pcm16,
    frame_bytes,
    frames,
    pcm16_to_float,
    read_wav,
    resample,
    resample_pcm16,
)


def _sine(hz: float, rate: int, seconds: float, amplitude: float = 0.5) -> np.ndarray:
    t = np.arange(int(rate * seconds)) / rate
    return (amplitude * np.sin(2 * np.pi * hz * t)).astype(np.float32)


def _peak_hz(audio: np.ndarray, rate: int) -> float:
    spectrum = np.abs(np.fft.rfft(audio * np.hanning(len(audio))))
    return float(np.fft.rfftfreq(len(audio), 1 / rate)[np.argmax(spectrum)])


def test_pcm16_round_trip_is_exact() -> None:
    pcm = np.array([-32768, -1, 0, 1, 12345, 32767], dtype="<i2").tobytes()
    audio = pcm16_to_float(pcm)
    assert audio.dtype == np.float32
    assert audio.min() >= -1.0 and audio.max() < 1.0
    assert float_to_pcm16(audio) == pcm


def test_float_round_trip_within_one_step() -> None:
    audio = _sine(440, 16_000, 0.1)
    assert np.max(np.abs(pcm16_to_float(float_to_pcm16(audio)) - audio)) <= 0.5 / 32768 + 1e-7


def test_float_to_pcm16_clips_instead_of_wrapping() -> None:
    pcm = float_to_pcm16(np.array([2.0, -2.0, 1.0], dtype=np.float32))
    assert np.frombuffer(pcm, dtype="<i2").tolist() == [32767, -32768, 32767]


def test_resample_identity_when_rates_equal() -> None:
    audio = _sine(440, 16_000, 0.1)
    assert np.array_equal(resample(audio, 16_000, 16_000), audio)


@pytest.mark.parametrize(("from_hz", "to_hz"), [(22_050, 16_000), (16_000, 48_000), (48_000, 16_000)])
def test_resample_keeps_duration_and_frequency(from_hz: int, to_hz: int) -> None:
    audio = _sine(440, from_hz, 1.0)
    out = resample(audio, from_hz, to_hz)
    assert out.dtype == np.float32
    assert abs(len(out) - to_hz) <= 1
    assert _peak_hz(out, to_hz) == pytest.approx(440, abs=2)
    assert np.sqrt(np.mean(out[100:-100] ** 2)) == pytest.approx(0.5 / np.sqrt(2), rel=0.02)


def test_resample_pcm16_halves_byte_count_from_32k_to_16k() -> None:
    pcm = float_to_pcm16(_sine(300, 32_000, 0.5))
    out = resample_pcm16(pcm, 32_000, 16_000)
    assert abs(len(out) - len(pcm) // 2) <= 2
    assert _peak_hz(pcm16_to_float(out), 16_000) == pytest.approx(300, abs=3)


def test_frames_split_with_a_shorter_last_frame() -> None:
    pcm = bytes(range(256)) * 10  # 2560 bytes = 1280 samples
    pieces = list(frames(pcm, 16_000, 20.0))  # 320 samples = 640 bytes per frame
    assert frame_bytes(16_000, 20.0) == 640
    assert [len(p) for p in pieces] == [640, 640, 640, 640]
    pieces = list(frames(pcm[:2000], 16_000, 20.0))
    assert [len(p) for p in pieces] == [640, 640, 640, 80]
    assert b"".join(pieces) == pcm[:2000]
    assert list(frames(b"", 16_000, 20.0)) == []


def test_frame_bytes_rounds_to_whole_samples() -> None:
    assert frame_bytes(22_050, 40.0) == 2 * 882
    assert frame_bytes(22_050, 10.0) == 2 * 220  # 220.5 samples round to even
    assert frame_bytes(8_000, 0.01) == 2


@pytest.mark.parametrize("channels", [1, 2])
def test_read_wav_mono_float(tmp_path: Path, channels: int) -> None:
    left = _sine(440, 22_050, 0.25, amplitude=0.5)
    right = np.zeros_like(left) if channels == 2 else left
    samples = np.stack([left, right], axis=1)[:, :channels]
    path = tmp_path / "tone.wav"
    with wave.open(str(path), "wb") as wav:
        wav.setnchannels(channels)
        wav.setsampwidth(2)
        wav.setframerate(22_050)
        wav.writeframes(float_to_pcm16(samples.reshape(-1)))
    audio, rate = read_wav(path)
    assert rate == 22_050
    assert audio.dtype == np.float32 and audio.shape == left.shape
    expected = left if channels == 1 else left / 2
    assert np.max(np.abs(audio - expected)) < 1e-4


def test_read_wav_rejects_8_bit(tmp_path: Path) -> None:
    path = tmp_path / "u8.wav"
    with wave.open(str(path), "wb") as wav:
        wav.setnchannels(1)
        wav.setsampwidth(1)
        wav.setframerate(8_000)
        wav.writeframes(bytes(100))
    with pytest.raises(ValueError, match="16-bit"):
        read_wav(path)
