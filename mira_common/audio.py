"""PCM helpers shared by the services: s16le mono bytes on the wire, float32 in [-1, 1] for processing."""

from __future__ import annotations

import struct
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
    """A 16-bit PCM or 32-bit float WAV file as mono float32 (channels averaged) and its sample rate."""
    try:
        with wave.open(str(path), "rb") as wav:
            if wav.getsampwidth() != 2:
                raise ValueError(f"{path}: only 16-bit PCM WAV is supported, got {8 * wav.getsampwidth()}-bit")
            channels = wav.getnchannels()
            rate = wav.getframerate()
            data = wav.readframes(wav.getnframes())
    except wave.Error:  # ``wave`` opens PCM only; BEAT's WAVs, for one, are 32-bit float
        return _read_float_wav(Path(path))
    audio = pcm16_to_float(data).reshape(-1, channels).mean(axis=1, dtype=np.float32)
    return audio, rate


def _read_float_wav(path: Path) -> tuple[np.ndarray, int]:
    """A 32-bit IEEE-float WAV (plain or WAVE_FORMAT_EXTENSIBLE) as mono float32 and its rate."""
    data = path.read_bytes()
    if data[:4] != b"RIFF" or data[8:12] != b"WAVE":
        raise ValueError(f"{path}: not a RIFF/WAVE file")
    fmt, samples, pos = None, None, 12
    while pos + 8 <= len(data):
        kind, size = data[pos : pos + 4], struct.unpack("<I", data[pos + 4 : pos + 8])[0]
        body = data[pos + 8 : pos + 8 + size]
        if kind == b"fmt ":
            tag, channels, rate, _, _, bits = struct.unpack("<HHIIHH", body[:16])
            if tag == 0xFFFE:  # extensible: the real format tag opens the sub-format GUID
                tag = struct.unpack("<H", body[24:26])[0]
            fmt = (tag, channels, rate, bits)
        elif kind == b"data":
            samples = body
        pos += 8 + size + (size & 1)  # chunks are word-aligned
    if fmt is None or samples is None:
        raise ValueError(f"{path}: no fmt or data chunk")
    tag, channels, rate, bits = fmt
    if tag != 3 or bits != 32:
        raise ValueError(f"{path}: only 16-bit PCM and 32-bit float WAV are supported (format {tag}, {bits}-bit)")
    usable = len(samples) // (4 * channels) * 4 * channels
    audio = np.frombuffer(samples[:usable], dtype="<f4").reshape(-1, channels).mean(axis=1, dtype=np.float32)
    return audio, rate


def frame_bytes(sample_rate_hz: int, frame_ms: float) -> int:
    """Bytes in one s16le mono frame of `frame_ms` (at least one sample)."""
    return 2 * max(1, round(sample_rate_hz * frame_ms / 1000.0))


def frames(pcm: bytes, sample_rate_hz: int, frame_ms: float) -> Iterator[bytes]:
    """Split s16le mono audio into `frame_ms` frames; the last one may be shorter."""
    size = frame_bytes(sample_rate_hz, frame_ms)
    for start in range(0, len(pcm), size):
        yield pcm[start : start + size]
