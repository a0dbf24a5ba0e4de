"""The machine's sound card through ALSA's `aplay` and `arecord` (16-bit mono): a `SoundCard` for the audio loop
(`mira/duplex_audio.py`) of `mira talk --mic`, and of the robot's own speaker and microphone.

`exchange` writes the frame to play and blocks until the microphone has delivered as many samples, so the
capture clock paces the loop. The playback buffer is kept short (`aplay --buffer-time`): each of its
milliseconds is delay between the reference and the echo, which AEC3 must then find.
"""

from __future__ import annotations

import subprocess

import numpy as np

from mira_common.audio import float_to_pcm16, pcm16_to_float

PLAYBACK_BUFFER_US = 60_000


class AlsaSoundCard:
    blocks = True

    def __init__(self, rate_hz: int, device: str | None = None) -> None:
        where = ["-D", device] if device else []
        raw = ["-q", "-t", "raw", "-f", "S16_LE", "-c", "1", "-r", str(rate_hz), *where]
        self._speaker = subprocess.Popen(["aplay", *raw, f"--buffer-time={PLAYBACK_BUFFER_US}"], stdin=subprocess.PIPE)
        self._microphone = subprocess.Popen(["arecord", *raw], stdout=subprocess.PIPE)

    def exchange(self, played: np.ndarray) -> np.ndarray:
        assert self._speaker.stdin is not None and self._microphone.stdout is not None
        self._speaker.stdin.write(float_to_pcm16(played))
        self._speaker.stdin.flush()
        pcm = self._microphone.stdout.read(2 * len(played))
        if len(pcm) < 2 * len(played):
            raise EOFError("the microphone stopped (arecord exited)")
        return pcm16_to_float(pcm)

    def close(self) -> None:
        for process in (self._microphone, self._speaker):
            process.terminate()
            process.wait(timeout=5)
