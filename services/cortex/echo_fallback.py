"""CORTEX's echo canceller for a raw-microphone client: one whose `hello` says it cancels no echo itself
(the capability `aec.fallback_capability`).

The reference is rebuilt from what CORTEX knows: the exact frames it sent each response, and the client's
playhead reports. A response's audio began at `start = arrival − played` of a report; the least of that over
the latest `aec.fallback_reports` is kept, since a report can arrive late but never early (a stall, the
client's playhead waiting for audio that arrived late, moves the true start later: the estimate follows once
the earlier reports have left the window). The microphone's clock is placed the same way: its sample m was
captured at `min(arrival − m/rate) + m/rate`, the least over the latest `aec.fallback_mic_frames` frames,
so that a client clock running slow or fast against CORTEX's (a sound card's crystal) is followed. Each
microphone frame then gets the reference samples played over the same span, `aec.fallback_lead_ms` early
(AEC3 can find an echo that comes after its reference, never one before). Nothing is placed ahead of time,
so a corrected estimate re-times all the audio still to be fed. `alignment_ms` is each report's prediction
error: where the estimate put the playhead when the report arrived, minus where the client said it was.
Sans-I/O: times are the caller's (CORTEX's monotonic clock).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np
import soxr

from mira_common.audio_processing import EchoCanceller
from mira_common.config.audio_processing import AudioProcessingConfig


@dataclass
class SentAudio:
    resampler: soxr.ResampleStream | None = None  # one per response, as the client's: frame edges must not click
    samples: list[np.ndarray] = field(default_factory=list)
    length: int = 0
    starts: deque[float] = field(default_factory=deque)  # arrival − played of the latest reports
    first_sent: float | None = None
    done_at: float | None = None  # the client's playback_done: nothing of it plays after

    def start(self, playout_delay_s: float) -> float | None:
        if self.starts:
            return min(self.starts)
        return None if self.first_sent is None else self.first_sent + playout_delay_s


class FallbackEchoCanceller:
    def __init__(self, config: AudioProcessingConfig, rate_hz: int, playout_delay_s: float) -> None:
        self.rate_hz = rate_hz
        self.playout_delay_s = playout_delay_s
        self.lead_s = config.fallback_lead_ms / 1000
        self.window = config.fallback_reports
        self.canceller = EchoCanceller(config, rate_hz)
        self.responses: dict[int, SentAudio] = {}
        self.alignment_ms: list[float] = []
        self._mic_samples = 0
        self._mic_origins: deque[float] = deque(maxlen=config.fallback_mic_frames)  # per frame: when sample 0 was

    def sent(self, response_id: int, samples: np.ndarray, rate_hz: int, now: float) -> None:
        """A frame of the response's audio went to the client."""
        audio = self.responses.setdefault(response_id, SentAudio())
        if audio.first_sent is None:
            audio.first_sent = now
            audio.resampler = soxr.ResampleStream(rate_hz, self.rate_hz, 1, dtype="float32")
        assert audio.resampler is not None
        resampled = audio.resampler.resample_chunk(np.asarray(samples, np.float32))
        audio.samples.append(resampled)
        audio.length += len(resampled)

    def report(self, response_id: int, played_s: float, done: bool, now: float) -> None:
        """A `playback_progress` or `playback_done` arrived."""
        audio = self.responses.get(response_id)
        if audio is None:
            return
        predicted = audio.start(self.playout_delay_s)
        if predicted is not None and not done and 0 < played_s * self.rate_hz < audio.length:
            self.alignment_ms.append(((now - predicted) - played_s) * 1000)
        audio.starts.append(now - played_s)
        while len(audio.starts) > self.window:
            audio.starts.popleft()
        if done:
            audio.done_at = now

    def clean(self, mic: np.ndarray, now: float) -> np.ndarray:
        """A microphone frame, received `now`; its cleaned samples (AEC3's whole 10 ms frames) back."""
        self._mic_origins.append(now - (self._mic_samples + len(mic)) / self.rate_hz)
        begins = min(self._mic_origins) + self._mic_samples / self.rate_hz + self.lead_s
        self._mic_samples += len(mic)
        self.canceller.played(self._played(begins, len(mic)))
        return self.canceller.captured(mic)

    def alignment(self) -> str | None:
        """The playhead estimate's error over the reports so far, for the session's log."""
        if not self.alignment_ms:
            return None
        p50, p90 = np.percentile(np.abs(self.alignment_ms), [50, 90])
        return f"playhead |error| P50 {p50:.1f} ms, P90 {p90:.1f} ms over {len(self.alignment_ms)} reports"

    def _played(self, begins: float, n: int) -> np.ndarray:
        out = np.zeros(n, np.float32)
        for response_id, audio in list(self.responses.items()):
            start = audio.start(self.playout_delay_s)
            if start is None:
                continue
            if audio.done_at is not None and begins > audio.done_at:
                del self.responses[response_id]  # it has stopped playing: its frames are not needed any more
                continue
            first = round((begins - start) * self.rate_hz)
            if first + n <= 0 or first >= audio.length:
                continue
            joined = np.concatenate(audio.samples) if len(audio.samples) > 1 else audio.samples[0]
            audio.samples = [joined]
            lo, hi = max(first, 0), min(first + n, audio.length)
            out[lo - first : hi - first] += joined[lo:hi]
        return out
