"""Echo guard: the robot must not barge in on its own voice (paper section 3.2's gate, made safe).

Two layers. The client is asked to cancel echo (the browser client requests `echoCancellation`), and
CORTEX knows what it is playing: it keeps a reference of the response's audio, resampled to 16 kHz and placed on
the host clock by the response's audio clock. A microphone chunk whose best alignment with that reference (any
delay up to `max_delay_ms`) correlates at `correlation` or better is the robot's own voice and is not
speech to the VAD. A person talking over the robot decorrelates the chunk, so barge-in still works.
A transcript that merely repeats the robot's words is caught later by the arbiter's `self_echo` rule.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from mira_common.config import EchoConfig


class EchoGuard:
    def __init__(self, config: EchoConfig, sample_rate_hz: int) -> None:
        self.config = config
        self.sample_rate_hz = sample_rate_hz
        self._max_delay = round(config.max_delay_ms / 1000 * sample_rate_hz)
        self._segments: deque[tuple[float, np.ndarray]] = deque()  # (host time of sample 0, 16 kHz audio)
        self._min_reference_rms = 10 ** (config.min_reference_db / 20)

    def played(self, audio: np.ndarray, starts_at: float) -> None:
        """`audio` (16 kHz float32) will play from host time `starts_at`."""
        self._segments.append((starts_at, audio.astype(np.float32, copy=False)))

    def stop(self, at: float) -> None:
        """Playback stopped at `at`: nothing after it will be heard."""
        kept: deque[tuple[float, np.ndarray]] = deque()
        for start, audio in self._segments:
            if start < at:
                kept.append((start, audio[: max(0, round((at - start) * self.sample_rate_hz))]))
        self._segments = kept

    def is_echo(self, chunk: np.ndarray, captured_until: float) -> bool:
        """Is this microphone chunk, whose last sample was captured at `captured_until`, our own voice?"""
        if not self.config.enabled:
            return False
        self._forget(captured_until - self.config.max_delay_ms / 1000 - 1.0)
        reference = self._reference(
            captured_until - (len(chunk) + self._max_delay) / self.sample_rate_hz, len(chunk) + self._max_delay
        )
        if reference is None or float(np.sqrt(np.mean(reference**2))) < self._min_reference_rms:
            return False
        return best_correlation(chunk, reference) >= self.config.correlation

    def _reference(self, start: float, length: int) -> np.ndarray | None:
        window = np.zeros(length, dtype=np.float32)
        covered = False
        for seg_start, audio in self._segments:
            offset = round((seg_start - start) * self.sample_rate_hz)
            lo, hi = max(0, offset), min(length, offset + len(audio))
            if lo < hi:
                window[lo:hi] += audio[lo - offset : hi - offset]
                covered = True
        return window if covered else None

    def _forget(self, before: float) -> None:
        while self._segments and self._segments[0][0] + len(self._segments[0][1]) / self.sample_rate_hz < before:
            self._segments.popleft()


def best_correlation(chunk: np.ndarray, reference: np.ndarray) -> float:
    """Max over alignments of the normalized correlation between `chunk` and a same-length slice of `reference`."""
    n = len(chunk)
    if n == 0 or len(reference) < n:
        return 0.0
    chunk = chunk - chunk.mean()
    chunk_norm = float(np.linalg.norm(chunk))
    if chunk_norm == 0.0:
        return 0.0
    size = 1 << (len(reference) + n - 1).bit_length()
    dots = np.fft.irfft(np.fft.rfft(reference, size) * np.conj(np.fft.rfft(chunk, size)), size)[
        : len(reference) - n + 1
    ]
    energy = np.concatenate(([0.0], np.cumsum(reference.astype(np.float64) ** 2)))
    norms = np.sqrt(np.maximum(energy[n:] - energy[:-n], 1e-12))
    return float(np.max(np.abs(dots) / (norms * chunk_norm)))
