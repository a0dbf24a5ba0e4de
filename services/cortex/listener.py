"""CORTEX's ears: microphone audio in; speech events for the controller and transcription requests out.

Sans-I/O with the VAD model injected (silero runs in well under a millisecond per chunk, so it is
called inline). Input PCM is cut into `vad.chunk_samples` chunks; a chunk the echo guard attributes
to the robot's own playback counts as silence, so it neither opens, extends nor bridges an utterance, nor
adds to the voiced time the gate counts; the segmenter turns probabilities into utterances.
An open utterance's audio (from `pre_roll_ms` before its speech) is re-transcribed every
`partial_interval_ms` of audio, and at once when the voice pauses: if the pause turns out to end the
utterance, that transcript already covers every voiced chunk and serves as the final one (the shell
matches them by `voiced_until_s`), so endpointing does not wait for a fresh decode. Audio keeps flowing
to ASR whatever the gate does. Utterance ids count VAD segments and typed input alike.

End of turn: with an end-of-turn judge (`turn.detector`), a pause of `turn.pause_ms` asks (`JudgeTurn`)
whether the utterance so far is complete; the shell answers with `judged`. A complete verdict on a pause
that is still silent ends the utterance then; an incomplete one lets it run on, and only
`turn.max_silence_ms` of silence ends it unasked, so a person who pauses mid-sentence is not cut off.
Without a model a fixed `vad.min_silence_ms` of silence ends every utterance.
"""

from __future__ import annotations

from collections import Counter, deque
from dataclasses import dataclass

import numpy as np

from mira_common.config import MiraConfig
from services.cortex.backends.base import VoiceActivityDetector
from services.cortex.echo import EchoGuard
from services.cortex.events import SpeechContinues, SpeechEnded, SpeechStarted
from services.cortex.segmenter import Closed, Continues, Opened, Paused, VadSegmenter


@dataclass(frozen=True)
class Transcribe:
    utterance_id: int
    audio: np.ndarray  # 16 kHz float32, the utterance so far
    final: bool
    voiced_until_s: float  # input-audio time of the utterance's last voiced chunk so far


@dataclass(frozen=True)
class JudgeTurn:
    """Is the utterance so far a finished turn? Answer with `Listener.judged`."""

    utterance_id: int
    audio: np.ndarray  # 16 kHz float32, the utterance through the pause
    voiced_until_s: float  # the pause's identity: speech since makes the verdict stale


ListenerOutput = SpeechStarted | SpeechContinues | SpeechEnded | Transcribe | JudgeTurn


class Listener:
    def __init__(self, config: MiraConfig, vad: VoiceActivityDetector, echo: EchoGuard) -> None:
        self.rate = config.audio.sample_rate_hz
        self.vad = vad
        self.echo = echo
        self.chunk = vad.chunk_samples
        turn = config.turn
        judged = turn.detector != "silence"
        self.segmenter = VadSegmenter(
            config.vad,
            self.chunk / self.rate,
            pause_s=turn.pause_ms / 1000 if judged else None,
            close_silence_s=turn.max_silence_ms / 1000 if judged else None,
        )
        self.partial_every = round(config.asr.partial_interval_ms / 1000 * self.rate)
        self.pre_roll = round(config.vad.pre_roll_ms / 1000 * self.rate)
        self.counters: Counter[str] = Counter()
        self.samples_in = 0  # position of the input audio
        self._pending = np.zeros(0, dtype=np.float32)
        self._recent: deque[np.ndarray] = deque(maxlen=max(1, -(-(self.pre_roll + self.chunk * 8) // self.chunk)))
        self._utterance: list[np.ndarray] | None = None
        self._utterance_id = 0
        self._since_partial = 0
        self._voiced_until_s = 0.0
        self._was_voiced = False
        self._last_audio_at = 0.0  # host time of the last audio fed

    def next_utterance_id(self) -> int:
        self._utterance_id += 1
        return self._utterance_id

    def feed(self, audio: np.ndarray, now: float) -> list[ListenerOutput]:
        """16 kHz float32 microphone samples, the last of them captured at host time `now`."""
        self._last_audio_at = now
        self._pending = np.concatenate([self._pending, audio.astype(np.float32, copy=False)])
        outputs: list[ListenerOutput] = []
        whole = len(self._pending) // self.chunk * self.chunk
        chunks, self._pending = self._pending[:whole], self._pending[whole:]
        for index in range(0, whole, self.chunk):
            chunk = chunks[index : index + self.chunk]
            captured_until = now - (len(self._pending) + whole - index - self.chunk) / self.rate
            outputs += self._on_chunk(chunk, captured_until)
        return outputs

    def _on_chunk(self, chunk: np.ndarray, captured_until: float) -> list[ListenerOutput]:
        start_s = self.samples_in / self.rate
        self.samples_in += len(chunk)
        probability = self.vad.probability(chunk)
        if probability >= self.segmenter.config.end_threshold and self.echo.is_echo(chunk, captured_until):
            self.counters["echo_chunks"] += 1
            probability = 0.0
        self._recent.append(chunk)
        outputs: list[ListenerOutput] = []
        for event in self.segmenter.push(probability, start_s):
            if isinstance(event, Opened):
                outputs += self._open(event)
            elif isinstance(event, Continues):
                outputs += self._continue(chunk, event)
            elif isinstance(event, Paused):
                outputs.append(JudgeTurn(self._utterance_id, self._transcribe(final=False).audio, self._voiced_until_s))
            else:
                outputs += self._close(event)
        return outputs

    def _open(self, event: Opened) -> list[ListenerOutput]:
        self._utterance_id += 1
        history = np.concatenate(list(self._recent))
        speech_samples = round((self.samples_in / self.rate - event.speech_from_s) * self.rate)
        wanted = speech_samples + self.pre_roll
        # Speech right at the start of the stream has no pre-roll to take: silence stands in for it (whisper
        # misheard "Hello, who are you?" with none, and heard it at every cut with 200 ms of lead-in).
        lead_in = np.zeros(max(0, wanted - len(history)), dtype=np.float32)
        self._utterance = [lead_in, history[-min(len(history), wanted) :]]
        self._since_partial = 0
        self._voiced_until_s, self._was_voiced = self.samples_in / self.rate, True
        return [SpeechStarted(self._utterance_id, event.speech_from_s * 1e3, event.voiced_s * 1e3)]

    def _continue(self, chunk: np.ndarray, event: Continues) -> list[ListenerOutput]:
        assert self._utterance is not None
        self._utterance.append(chunk)
        self._since_partial += len(chunk)
        outputs: list[ListenerOutput] = []
        if event.voiced:
            self._voiced_until_s = self.samples_in / self.rate
            outputs.append(SpeechContinues(self._utterance_id, event.voiced_s * 1e3))
        pause_began = self._was_voiced and not event.voiced
        self._was_voiced = event.voiced
        if self._since_partial >= self.partial_every or pause_began:
            self._since_partial = 0
            outputs.append(self._transcribe(final=False))
        return outputs

    def _transcribe(self, final: bool) -> Transcribe:
        assert self._utterance is not None
        return Transcribe(self._utterance_id, np.concatenate(self._utterance), final, self._voiced_until_s)

    def transcribe_now(self, utterance_id: int) -> list[ListenerOutput]:
        """A decode of the open utterance so far, out of turn (the interruption gate waits for its words)."""
        if self._utterance is None or utterance_id != self._utterance_id:
            return []
        self._since_partial = 0
        return [self._transcribe(final=False)]

    def idle(self, now: float) -> list[ListenerOutput]:
        """No audio has come since the last feed: an utterance left open that long ends (a client stopped
        sending, e.g. push-to-talk, or a file streamed to its end), as its silence would have ended it."""
        if self._utterance is None or now - self._last_audio_at < self.segmenter.close_silence_s:
            return []
        self.counters["utterance_closed_without_audio"] += 1
        return self._close(self.segmenter.close())

    def judged(self, utterance_id: int, voiced_until_s: float, complete: bool) -> list[ListenerOutput]:
        """The verdict on `JudgeTurn`: a complete turn whose pause is still silent ends now."""
        if self._utterance is None or utterance_id != self._utterance_id or voiced_until_s != self._voiced_until_s:
            self.counters["turn_verdict_stale"] += 1  # the person spoke again (or the silence closed it) first
            return []
        if not complete:
            self.counters["turn_incomplete"] += 1
            return []
        self.counters["turn_complete"] += 1
        return self._close(self.segmenter.close())

    def _close(self, event: Closed) -> list[ListenerOutput]:
        final = self._transcribe(final=True)
        self._utterance = None
        return [SpeechEnded(self._utterance_id, event.speech_until_s * 1e3), final]
