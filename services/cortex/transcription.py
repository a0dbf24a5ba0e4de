"""Which ASR decode runs next, and what its result becomes: the Listener's transcription requests in;
decodes to start, transcripts to emit and counters to bump out.

Sans-I/O: the shell runs each `StartDecode` on the ASR thread and reports back with `decoded` or
`failed`; nothing here waits or reads a clock. Order is the only time there is, and a decode's audio is
identified by the input-audio position of its last voiced chunk (`voiced_until_s`). Policy:

- **One decode at a time.** Requests queue in arrival order; the decoder takes the next one only when
  the shell gives it its turn (`turn`, after the requests that arrived together are all queued) or when
  its current decode ends, so requests that arrived together are judged together.
- **Stale partials are skipped.** A partial with a newer request of its utterance queued behind it is
  never decoded (counted in `asr_stale_partial`): the newer one covers all its audio.
- **The pause decode is the final one.** A final voiced exactly as far as the utterance's last decode
  (the one made when the voice paused; only silence came since) reuses that transcript (counted in
  `asr_final_from_pause`), so endpointing does not wait for a fresh decode. Otherwise the final is
  decoded.
- **Results.** A partial's transcript is emitted only when it has words; a final's always is (a failed
  final decode is an empty transcript, so the utterance still ends). A failure is reported either way.
- **The pause's transcript for the end-of-turn rule.** `judge` asks for the transcript of the decode voiced
  exactly as far as a pause (`PauseTranscript`): at once when it is done, else when it is. A pause the
  person spoke on from, a failed decode or the utterance's final request leaves it unanswered: the
  listener's longest silence ends the turn then.
"""

from __future__ import annotations

from collections import Counter, deque
from dataclasses import dataclass

from services.cortex.listener import Transcribe

STALE_PARTIAL = "asr_stale_partial"
FINAL_FROM_PAUSE = "asr_final_from_pause"


@dataclass(frozen=True)
class StartDecode:
    """Transcribe `request.audio` (with `request.final`); report the outcome with `decoded` or `failed`."""

    request: Transcribe


@dataclass(frozen=True)
class EmitPartial:
    utterance_id: int
    text: str


@dataclass(frozen=True)
class EmitFinal:
    request: Transcribe  # the utterance's whole audio, for the affect estimate
    text: str


@dataclass(frozen=True)
class ReportFailure:
    detail: str  # why the decode failed


@dataclass(frozen=True)
class Count:
    counter: str


@dataclass(frozen=True)
class PauseTranscript:
    utterance_id: int
    voiced_until_s: float
    text: str


TranscriptionCommand = StartDecode | EmitPartial | EmitFinal | PauseTranscript | ReportFailure | Count


@dataclass(frozen=True)
class _Decoded:
    voiced_until_s: float
    text: str


class TranscriptionScheduler:
    def __init__(self) -> None:
        self._queue: deque[Transcribe] = deque()
        self._waiting: Counter[int] = Counter()  # queued requests per utterance
        self._last: dict[int, _Decoded] = {}  # utterance → its most recent decode
        self._decoding: Transcribe | None = None
        self._asked: dict[int, float] = {}  # utterance → the pause (voiced_until_s) whose transcript is awaited

    def requested(self, request: Transcribe) -> None:
        """The Listener asked for a transcript; the decoder takes it on its next turn."""
        self._queue.append(request)
        self._waiting[request.utterance_id] += 1
        for older in [uid for uid in self._asked if uid < request.utterance_id]:
            del self._asked[older]  # a newer utterance has begun: an older one's pause is long past

    def turn(self) -> list[TranscriptionCommand]:
        """The decoder's turn: take queued requests until one needs a decode (nothing while one runs)."""
        commands: list[TranscriptionCommand] = []
        while self._decoding is None and self._queue:
            request = self._queue.popleft()
            uid = request.utterance_id
            self._waiting[uid] -= 1
            if not self._waiting[uid]:
                del self._waiting[uid]
            last = self._last.get(uid)
            if not request.final and uid in self._waiting:
                commands.append(Count(STALE_PARTIAL))
            elif request.final and last is not None and last.voiced_until_s == request.voiced_until_s:
                commands += [Count(FINAL_FROM_PAUSE), *self._result(request, last.text)]
            else:
                self._decoding = request
                commands.append(StartDecode(request))
        return commands

    def judge(self, utterance_id: int, voiced_until_s: float) -> list[TranscriptionCommand]:
        """The end-of-turn rule wants the transcript of the pause at `voiced_until_s`: now, or when it is decoded."""
        last = self._last.get(utterance_id)
        if last is not None and last.voiced_until_s == voiced_until_s:
            return [PauseTranscript(utterance_id, voiced_until_s, last.text)]
        self._asked[utterance_id] = voiced_until_s
        return []

    def decoded(self, request: Transcribe, text: str) -> list[TranscriptionCommand]:
        """`request`'s decode produced `text`; the decoder then takes its next turn."""
        self._finish(request)
        uid = request.utterance_id
        self._last[uid] = _Decoded(request.voiced_until_s, text)
        commands = self._result(request, text)
        if not request.final and self._asked.get(uid) == request.voiced_until_s:
            del self._asked[uid]
            commands.append(PauseTranscript(uid, request.voiced_until_s, text))
        return commands + self.turn()

    def failed(self, request: Transcribe, detail: str) -> list[TranscriptionCommand]:
        """`request`'s decode raised: reported; a final ends the utterance with no words."""
        self._finish(request)
        commands: list[TranscriptionCommand] = [ReportFailure(detail)]
        if request.final:
            commands += self._result(request, "")
        return commands + self.turn()

    def _finish(self, request: Transcribe) -> None:
        if request is not self._decoding:
            raise ValueError(f"no decode of utterance {request.utterance_id} is running")
        self._decoding = None

    def _result(self, request: Transcribe, text: str) -> list[TranscriptionCommand]:
        if request.final:
            self._last.pop(request.utterance_id, None)  # the final is an utterance's last request
            self._asked.pop(request.utterance_id, None)
            return [EmitFinal(request, text)]
        return [EmitPartial(request.utterance_id, text)] if text else []
