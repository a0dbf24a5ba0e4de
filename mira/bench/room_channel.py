"""A simulated room as a client's sound card: what the loudspeaker plays comes back to the microphone through the
room, with the people's speech and the background noise (`mira bench room`).

`exchange(played)` is one frame: the played samples are convolved (overlap-add, so the reverberation of one
frame rings into the next) with the loudspeaker's impulse response, lines queued with `say` are mixed in
through their talker's impulse response, and noise is added. `clean` is the control channel: the people's dry speech
and nothing else. Sans-I/O: the caller's audio loop owns the clock; the noise comes from `seed`.
"""

from __future__ import annotations

import threading
from typing import Literal

import numpy as np
from scipy.signal import fftconvolve, lfilter

from mira.bench.rooms import RoomAcoustics

Talker = Literal["user", "bystander"]


class RoomChannel:
    blocks = False  # no hardware paces it: the audio loop sleeps to real time

    def __init__(self, room: RoomAcoustics | None, mic_gain: float, seed: int) -> None:
        self.room = room  # None: the clean channel
        self.mic_gain = mic_gain
        self.position = 0  # microphone samples captured so far
        self._rng = np.random.default_rng(seed)
        self._tail = np.zeros(0 if room is None else len(room.speaker) - 1, np.float32)
        self._pending = np.zeros(0, np.float32)  # people's speech at the microphone, from `position` on
        self._noise_state = np.zeros(1)
        self._lock = threading.Lock()

    @property
    def clean(self) -> bool:
        return self.room is None

    def say(self, speech: np.ndarray, talker: Talker) -> int:
        """Queue a line, spoken from the next frame on; returns the microphone sample it begins at."""
        heard = speech if self.room is None else fftconvolve(speech, getattr(self.room, talker))
        with self._lock:
            start = self.position + len(self._pending)
            self._pending = np.concatenate([self._pending, heard.astype(np.float32)])
            return start

    def speaking(self) -> bool:
        with self._lock:
            return len(self._pending) > 0

    def exchange(self, played: np.ndarray) -> np.ndarray:
        n = len(played)
        with self._lock:
            near = np.zeros(n, np.float32)
            take = min(n, len(self._pending))
            near[:take] = self._pending[:take]
            self._pending = self._pending[take:]
            self.position += n
        if self.room is None:
            return near * self.mic_gain
        echo = np.zeros(n + len(self._tail), np.float32)
        echo[: len(self._tail)] = self._tail
        if np.any(played):
            echo += fftconvolve(played, self.room.speaker).astype(np.float32)
        self._tail = echo[n:]
        return (near + echo[:n]) * self.mic_gain + self._noise(n)

    def _noise(self, n: int) -> np.ndarray:
        """Brown-ish background noise (a one-pole low-pass of white noise) at the room's RMS level."""
        assert self.room is not None
        white = self._rng.standard_normal(n)
        pole = 0.95  # most of a room's noise energy is low: ventilation, traffic
        shaped, self._noise_state = lfilter([np.sqrt(1 - pole**2)], [1, -pole], white, zi=self._noise_state)
        return (shaped * 10 ** (self.room.spec.noise_dbfs / 20)).astype(np.float32)
