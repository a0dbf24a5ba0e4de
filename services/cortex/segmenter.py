"""Speech probabilities per VAD chunk → utterance start, continuation and end (paper section 3.2).

Hysteresis with VAD stabilization: an utterance opens after `min_speech_ms` of chunks at or above
`start_threshold` (then the gate starts measuring), stays open while probability is above
`end_threshold` or silence is shorter than `min_silence_ms`, and closes at the first silent chunk of a
silence that long. Only voiced chunks count as the speech continuing, and the utterance's voiced time
(`voiced_s`: the sum of its voiced chunks, not onset to latest) is what the gate counts: the trailing
silence that ends an utterance, or the gaps between a few stray chunks, must not push it over the gate's
threshold. A chunk the echo guard attributes to the robot's playback reaches the segmenter as silence
(probability 0), so echo neither opens, extends nor bridges an utterance. An utterance longer than
`max_utterance_s` is closed so ASR can finalise it.

With an end-of-turn model (`pause_s` given) the segmenter does not decide alone: a silence of `pause_s`
is reported once (`Paused`) so the model can be asked, `close()` ends the utterance on its verdict, and
only a silence of `close_silence_s` (the longest a person may pause mid-sentence) closes it unasked.
Times are seconds of input audio.
"""

from __future__ import annotations

from dataclasses import dataclass

from mira_common.config import VadConfig


@dataclass(frozen=True)
class Opened:
    speech_from_s: float  # where the speech itself began (before stabilization)
    voiced_s: float  # the speech that opened it (the stabilization run)


@dataclass(frozen=True)
class Continues:
    voiced: bool  # False inside a pause that may yet end the utterance: the gate does not count it
    voiced_s: float  # the utterance's voiced time so far


@dataclass(frozen=True)
class Paused:
    voiced_until_s: float  # end of the last speech chunk: the pause's identity (speech since makes it stale)


@dataclass(frozen=True)
class Closed:
    speech_until_s: float  # end of the last speech chunk


SegmentEvent = Opened | Continues | Paused | Closed


class VadSegmenter:
    def __init__(
        self, config: VadConfig, chunk_s: float, pause_s: float | None = None, close_silence_s: float | None = None
    ) -> None:
        self.config = config
        self.chunk_s = chunk_s
        self.pause_s = pause_s
        self.close_silence_s = close_silence_s if close_silence_s is not None else config.min_silence_ms / 1000
        self.open = False
        self._speech_run_s = 0.0  # consecutive speech before opening
        self._speech_from_s = 0.0
        self._last_speech_end_s = 0.0
        self._silence_s = 0.0
        self._pause_reported = False
        self._voiced_s = 0.0  # the open utterance's voiced chunks, summed

    def push(self, probability: float, chunk_start_s: float) -> list[SegmentEvent]:
        chunk_end_s = chunk_start_s + self.chunk_s
        if not self.open:
            if probability < self.config.start_threshold:
                self._speech_run_s = 0.0
                return []
            if self._speech_run_s == 0.0:
                self._speech_from_s = chunk_start_s
            self._speech_run_s += self.chunk_s
            if self._speech_run_s + 1e-9 < self.config.min_speech_ms / 1000:
                return []
            self.open, self._silence_s, self._last_speech_end_s = True, 0.0, chunk_end_s
            self._pause_reported, self._voiced_s = False, self._speech_run_s
            return [Opened(self._speech_from_s, self._voiced_s)]
        voiced = probability >= self.config.end_threshold
        if voiced:
            self._silence_s, self._pause_reported = 0.0, False
            self._last_speech_end_s = chunk_end_s
            self._voiced_s += self.chunk_s
        else:
            self._silence_s += self.chunk_s
        too_long = chunk_end_s - self._speech_from_s >= self.config.max_utterance_s
        if self._silence_s + 1e-9 >= self.close_silence_s or too_long:
            return [self.close()]
        events: list[SegmentEvent] = [Continues(voiced, self._voiced_s)]
        if self.pause_s is not None and not self._pause_reported and self._silence_s + 1e-9 >= self.pause_s:
            self._pause_reported = True
            events.append(Paused(self._last_speech_end_s))
        return events

    def close(self) -> Closed:
        """End the open utterance now (the end-of-turn model's verdict, or the silence that closes it)."""
        if not self.open:
            raise ValueError("no utterance is open")
        self.open, self._speech_run_s = False, 0.0
        return Closed(self._last_speech_end_s)
