"""Echo cancellation against the audio a client plays: WebRTC's AEC3 (with its noise suppressor and high-pass
filter) through `livekit.rtc.AudioProcessingModule`.

Reverberation caps how well any waveform correlation can say "this is my own voice" (issue 33), so the
echo is subtracted where the audio is played and captured, before the VAD sees it. AEC3 takes exact
10 ms frames: both streams are cut into them here, whatever frame length the caller has. Feed
`played` with the samples the speaker played, as it plays them, and `captured` with the microphone's;
`captured` returns the cleaned microphone samples of every whole 10 ms frame, in order (a tail under
10 ms waits for the next call). No clock: the two streams are aligned by their order, AEC3's delay
estimator finds the acoustic delay, and `aec.stream_delay_ms` adds what a client knows of its own buffers.
"""

from __future__ import annotations

import numpy as np
from livekit.rtc import AudioFrame, AudioProcessingModule

from mira_common.config.audio_processing import AudioProcessingConfig

FRAME_S = 0.01  # AEC3's frame: other lengths are refused


class EchoCanceller:
    def __init__(self, config: AudioProcessingConfig, sample_rate_hz: int) -> None:
        self.sample_rate_hz = sample_rate_hz
        self.frame_samples = round(sample_rate_hz * FRAME_S)
        self.stream_delay_ms = config.stream_delay_ms
        self.cancels_echo = config.echo_cancellation
        self._apm = AudioProcessingModule(
            echo_cancellation=config.echo_cancellation,
            noise_suppression=config.noise_suppression,
            high_pass_filter=config.high_pass_filter,
            auto_gain_control=config.auto_gain_control,
        )
        self._played = np.zeros(0, np.float32)
        self._captured = np.zeros(0, np.float32)

    def played(self, samples: np.ndarray) -> None:
        """Samples the speaker has just played (the far end, AEC3's reverse stream)."""
        self._played = np.concatenate([self._played, np.asarray(samples, np.float32)])
        whole = len(self._played) // self.frame_samples * self.frame_samples
        for start in range(0, whole, self.frame_samples):
            self._apm.process_reverse_stream(self._frame(self._played[start : start + self.frame_samples]))
        self._played = self._played[whole:]

    def captured(self, samples: np.ndarray) -> np.ndarray:
        """The microphone's samples in; the cleaned samples of every whole 10 ms frame so far out."""
        self._captured = np.concatenate([self._captured, np.asarray(samples, np.float32)])
        whole = len(self._captured) // self.frame_samples * self.frame_samples
        out = []
        for start in range(0, whole, self.frame_samples):
            frame = self._frame(self._captured[start : start + self.frame_samples])
            if self.cancels_echo:
                self._apm.set_stream_delay_ms(self.stream_delay_ms)  # AEC3 wants it before every near frame
            self._apm.process_stream(frame)
            out.append(np.frombuffer(frame.data, np.int16).astype(np.float32) / 32768.0)
        self._captured = self._captured[whole:]
        return np.concatenate(out) if out else np.zeros(0, np.float32)

    def _frame(self, samples: np.ndarray) -> AudioFrame:
        pcm = (np.clip(samples, -1.0, 32767 / 32768) * 32768.0).astype(np.int16)
        return AudioFrame(pcm.tobytes(), self.sample_rate_hz, 1, self.frame_samples)
