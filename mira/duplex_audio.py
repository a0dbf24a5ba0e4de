"""The audio loop of a client that owns a loudspeaker and a microphone: the robot's own (its S1 speaker and
microphone), `mira talk --mic`'s, and `mira bench room`'s simulated room.

One iteration is one client frame on the sound card's clock: the client's playheads advance by exactly one
frame and give the samples the speaker plays (`CortexClient.advance`), the card plays them and returns what
the microphone caught meanwhile, the echo canceller takes the played samples as its reference and cleans the
microphone's, and the cleaned frame goes to CORTEX. The reference is thus the very samples played, at the
playhead, not a copy placed on a clock rebuilt from network reports (issue 33). A card that blocks (ALSA)
paces the loop; a simulated one is paced here, on the injected clock.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Protocol

import numpy as np
import websockets

from mira.client import CortexClient
from mira_common.audio_processing import EchoCanceller
from mira_common.protocol.audio_frame import AudioFrame


class SoundCard(Protocol):
    blocks: bool  # exchange() waits for the hardware, which then keeps time

    def exchange(self, played: np.ndarray) -> np.ndarray:
        """Play `played`; the microphone's samples over the same span."""
        ...


class DuplexAudio:
    def __init__(
        self,
        client: CortexClient,
        card: SoundCard,
        canceller: EchoCanceller | None,
        rate_hz: int,
        clock: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        if client.speaker_rate_hz != rate_hz:
            raise ValueError(f"the client plays at {client.speaker_rate_hz} Hz, the card runs at {rate_hz} Hz")
        self.client = client
        self.card = card
        self.canceller = canceller
        self.rate_hz = rate_hz
        self.frame_samples = round(client.frame_s * rate_hz)
        self.clock = clock
        self.sleep = sleep
        self.sent_s: list[float] = []  # per microphone frame, when it went to CORTEX (frame k: samples k·n …)
        self._cleaned = np.zeros(0, np.float32)

    def step(self) -> None:
        """One frame of playback and capture."""
        played = self.client.advance(self.clock(), self.frame_samples / self.rate_hz)
        captured = self.card.exchange(played)
        if self.canceller is not None:
            self.canceller.played(played)
            captured = self.canceller.captured(captured)
        self._cleaned = np.concatenate([self._cleaned, captured])
        while len(self._cleaned) >= self.frame_samples:  # a canceller cuts 10 ms frames: the client's may differ
            frame, self._cleaned = self._cleaned[: self.frame_samples], self._cleaned[self.frame_samples :]
            self.client.send_bytes(AudioFrame.from_samples(frame, self.rate_hz, 0, len(self.sent_s)).encode())
            self.sent_s.append(self.clock())

    def run(self, stop: threading.Event) -> None:
        """Frames until `stop` is set or CORTEX closes the session."""
        start, frames = self.clock(), 0
        while not stop.is_set():
            try:
                self.step()
            except websockets.exceptions.ConnectionClosed:
                return
            frames += 1
            if not self.card.blocks:
                self.sleep(max(0.0, start + frames * self.frame_samples / self.rate_hz - self.clock()))
