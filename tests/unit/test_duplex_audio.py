"""The audio loop of a client with a speaker and a microphone (mira/duplex_audio.py), on a fake client and card."""

from __future__ import annotations

import threading

import numpy as np

from mira.duplex_audio import DuplexAudio
from mira_common.audio_processing import EchoCanceller
from mira_common.config import AudioProcessingConfig
from mira_common.protocol.audio_frame import decode_audio_frame

RATE = 16_000


class FakeClient:
    """Plays a 440 Hz tone; keeps what it would send CORTEX."""

    speaker_rate_hz = RATE
    frame_s = 0.02

    def __init__(self) -> None:
        self.played = 0
        self.sent: list[bytes] = []
        self.advanced: list[tuple[float, float]] = []

    def advance(self, now: float, elapsed: float) -> np.ndarray:
        self.advanced.append((now, elapsed))
        n = round(elapsed * RATE)
        tone = 0.3 * np.sin(2 * np.pi * 440 * (self.played + np.arange(n)) / RATE)
        self.played += n
        return tone.astype(np.float32)

    def send_bytes(self, data: bytes) -> None:
        self.sent.append(data)


class EchoCard:
    """The microphone hears the speaker, half as loud, 5 ms later."""

    blocks = False

    def __init__(self) -> None:
        self.tail = np.zeros(80, np.float32)

    def exchange(self, played: np.ndarray) -> np.ndarray:
        joined = np.concatenate([self.tail, played])
        self.tail = joined[-80:]
        return 0.5 * joined[: len(played)]


class Clock:
    def __init__(self) -> None:
        self.now = 50.0
        self.slept: list[float] = []

    def __call__(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.slept.append(seconds)
        self.now += seconds


def test_each_frame_plays_captures_cancels_and_goes_out_whole_and_numbered() -> None:
    client, clock = FakeClient(), Clock()
    canceller = EchoCanceller(AudioProcessingConfig(noise_suppression=False), RATE)
    audio = DuplexAudio(client, EchoCard(), canceller, RATE, clock=clock, sleep=clock.sleep)
    for _ in range(300):  # 6 s
        audio.step()
        clock.now += 0.02
    frames = [decode_audio_frame(data) for data in client.sent]
    assert [frame.seq for frame in frames] == list(range(300))
    assert all(len(frame.pcm) == 640 for frame in frames)
    assert all(elapsed == 0.02 for _, elapsed in client.advanced)  # the card's clock, not the wall's
    late = np.concatenate([frame.samples() for frame in frames[200:]])
    assert np.sqrt(np.mean(late**2)) < 0.1 * 0.5 * 0.3 / np.sqrt(2)  # the echo down by more than 20 dB


def test_a_card_that_keeps_no_time_is_paced_on_the_injected_clock() -> None:
    client, clock = FakeClient(), Clock()
    audio = DuplexAudio(client, EchoCard(), None, RATE, clock=clock, sleep=clock.sleep)
    stop = threading.Event()
    original = audio.step

    def step_then_stop() -> None:
        original()
        if len(client.sent) == 10:
            stop.set()

    audio.step = step_then_stop
    audio.run(stop)
    assert len(client.sent) == 10 and abs(clock.now - 50.2) < 1e-9  # ten frames, 200 ms of card time
    assert all(abs(s - 0.02) < 1e-9 for s in clock.slept)
