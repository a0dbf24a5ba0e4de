"""PCM helpers shared by the services: s16le mono bytes on the wire, float32 in [-1, 1] for processing."""

from __future__ import annotations

import wave
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import soxr

_INT16_SCALE = 32768.0


def pcm16_to_float(pcm: bytes) -> np.ndarray:
    """s16le bytes → float32 in [-1, 1)."""
    return np.frombuffer(pcm, dtype="<i2").astype(np.float32) / _INT16_SCALE


def float_to_pcm16(audio: np.ndarray) -> bytes:
    """float audio → s16le bytes; out-of-range samples clip instead of wrapping around."""
    scaled = np.clip(np.asarray(audio, dtype=np.float32) * _INT16_SCALE, -32768, 32767)
    return np.round(scaled).astype("<i2").tobytes()


def resample(audio: np.ndarray, from_hz: int, to_hz: int) -> np.ndarray:
    """Band-limited resampling (soxr); the input itself, as float32, when the rates are equal."""
    audio = np.asarray(audio, dtype=np.float32)
    if from_hz == to_hz:
        return audio
    return soxr.resample(audio, from_hz, to_hz).astype(np.float32, copy=False)


def resample_pcm16(pcm: bytes, from_hz: int, to_hz: int) -> bytes:
    return float_to_pcm16(resample(pcm16_to_float(pcm), from_hz, to_hz))


def read_wav(path: str | Path) -> tuple[np.ndarray, int]:
    """A 16-bit PCM WAV file as mono float32 (channels averaged) and its sample rate."""
    with wave.open(str(path), "rb") as wav:
        if wav.getsampwidth() != 2:
            raise ValueError(f"{path}: only 16-bit PCM WAV is supported, got {8 * wav.getsampwidth()}-bit")
        channels = wav.getnchannels()
        rate = wav.getframerate()
        data = wav.readframes(wav.getnframes())
    audio = pcm16_to_float(data).reshape(-1, channels).mean(axis=1, dtype=np.float32)
    return audio, rate


def frame_bytes(sample_rate_hz: int, frame_ms: float) -> int:
    """Bytes in one s16le mono frame of `frame_ms` (at least one sample)."""
    return 2 * max(1, round(sample_rate_hz * frame_ms / 1000.0))


def frames(pcm: bytes, sample_rate_hz: int, frame_ms: float) -> Iterator[bytes]:
    """Split s16le mono audio into `frame_ms` frames; the last one may be shorter."""
    size = frame_bytes(sample_rate_hz, frame_ms)
    for start in range(0, len(pcm), size):
        yield pcm[start : start + size]
