"""Binary audio frames on WebSockets (TTS audio to the client and to ROSCO; client microphone audio).

Layout, little-endian::

    offset size field
    0      2    magic        b"MA"
    2      1    version      1
    3      1    format       AudioFormat (1 = PCM s16le mono)
    4      4    sample_rate  Hz, u32
    8      8    response_id  u64 (0 for client microphone audio)
    16     4    seq          frame sequence number within the response, u32
    20     ...  payload      PCM s16le mono samples

The session is the WebSocket connection's own; the response_id lets a receiver drop audio of a response it has
already abandoned.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from mira_common.rejection import Rejection

MAGIC = b"MA"
VERSION = 1
HEADER = struct.Struct("<2sBBIQI")
MAX_SAMPLE_RATE = 192_000


class AudioFormat(IntEnum):
    PCM_S16LE = 1


@dataclass(frozen=True, slots=True)
class AudioFrame:
    response_id: int
    seq: int
    sample_rate: int
    pcm: bytes  # s16le mono
    format: AudioFormat = AudioFormat.PCM_S16LE

    @property
    def num_samples(self) -> int:
        return len(self.pcm) // 2

    @property
    def duration_s(self) -> float:
        return self.num_samples / self.sample_rate

    def samples(self) -> np.ndarray:
        """The payload as float32 in [-1, 1)."""
        return np.frombuffer(self.pcm, dtype="<i2").astype(np.float32) / 32768.0

    def encode(self) -> bytes:
        """The frame's bytes; a field its header cannot hold is a ValueError that names it, never `struct.error`."""
        for name, value, low, high in (
            ("sample_rate", self.sample_rate, 1, MAX_SAMPLE_RATE),
            ("response_id", self.response_id, 0, 2**64 - 1),
            ("seq", self.seq, 0, 2**32 - 1),
        ):
            if not low <= value <= high:
                raise ValueError(f"audio frame {name} {value} is out of range {low}..{high}")
        return HEADER.pack(MAGIC, VERSION, self.format, self.sample_rate, self.response_id, self.seq) + self.pcm

    @classmethod
    def from_samples(cls, samples: np.ndarray, sample_rate: int, response_id: int, seq: int) -> AudioFrame:
        pcm = (np.clip(samples, -1.0, 32767 / 32768) * 32768.0).astype("<i2").tobytes()
        return cls(response_id, seq, sample_rate, pcm)


def decode_audio_frame(data: bytes) -> AudioFrame | Rejection:
    if len(data) < HEADER.size:
        return Rejection("too_short", f"{len(data)} bytes")
    magic, version, fmt, rate, response_id, seq = HEADER.unpack_from(data)
    if magic != MAGIC:
        return Rejection("bad_magic", repr(magic))
    if version != VERSION:
        return Rejection("bad_version", f"version {version}, expected {VERSION}")
    if fmt not in AudioFormat._value2member_map_:
        return Rejection("bad_format", f"format {fmt}")
    if not 0 < rate <= MAX_SAMPLE_RATE:
        return Rejection("bad_sample_rate", f"{rate} Hz")
    payload = data[HEADER.size :]
    if len(payload) % 2:
        return Rejection("bad_length", f"odd payload of {len(payload)} bytes for 16-bit samples")
    return AudioFrame(response_id, seq, rate, bytes(payload), AudioFormat(fmt))
