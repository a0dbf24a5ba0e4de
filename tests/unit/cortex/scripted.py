"""A virtual-time harness around the InteractionController: scripted dialogue model, TTS and client.

The fakes implement the backend interfaces of `services/cortex/backends/base.py`. The harness plays the
service shell: it executes the controller's commands, turns backend output into timed events, and
simulates a client that plays each response's audio in real time and reports its playhead. Cancellation is
realistic rather than perfect: whatever a backend had in flight within `straggle_s` of a cancel still
arrives, so the controller's stale-response filtering is exercised.
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Iterator
from dataclasses import dataclass, field
from datetime import UTC, datetime
from typing import Any

from mira_common.config import MiraConfig, load_config
from mira_common.protocol.client import (
    PlaybackDone,
    PlaybackProgress,
    TtsEnd,
    TtsPause,
    TtsResume,
    TtsStop,
)
from services.cortex.arbiter import TurnArbiter
from services.cortex.backends import build_arbiter
from services.cortex.backends.base import LlmPiece, TextPiece, ToolCallPiece
from services.cortex.commands import (
    Arbitrate,
    CancelGeneration,
    CancelTool,
    ClearTts,
    ClientAudio,
    Command,
    Generate,
    RunTool,
    Synthesize,
    ToClient,
    Trace,
    TranscribeNow,
)
from services.cortex.core import InteractionController
from services.cortex.dialogue import GenerationRequest
from services.cortex.events import (
    Arbitrated,
    Event,
    LlmDelta,
    LlmDone,
    LlmToolCall,
    SpeechContinues,
    SpeechEnded,
    SpeechStarted,
    ToolDone,
    TranscriptFinal,
    TranscriptPartial,
    TtsAudio,
    TtsSegmentDone,
    UserText,
)
from services.cortex.tool_router import ToolRouter
from services.cortex.tools import ToolRegistry

SESSION = "0123456789abcdef0123456789abcdef"
VAD_CHUNK_S = 0.032
TICK_S = 0.01

Reply = list[LlmPiece | str]


@dataclass
class ScriptedModel:
    """A DialogueModel that replays one scripted reply per generation round, in order."""

    replies: list[Reply]
    name: str = "scripted"
    requests: list[GenerationRequest] = field(default_factory=list)

    def stream(self, request: GenerationRequest) -> Iterator[LlmPiece]:
        self.requests.append(request)
        reply = self.replies.pop(0) if self.replies else ["<motion:speak> I have nothing more to say."]
        for piece in reply:
            yield TextPiece(piece) if isinstance(piece, str) else piece

    def complete(self, request: GenerationRequest, max_tokens: int) -> str:
        return "REPLY"

    def prefill(self, request: GenerationRequest) -> None:
        pass  # nothing cached: replies are scripted


@dataclass
class ScriptedTts:
    """A SpeechSynthesizer speaking `seconds_per_word` of silence per word, in `chunk_s` chunks."""

    sample_rate_hz: int = 22_050
    seconds_per_word: float = 0.3
    chunk_s: float = 0.1
    name: str = "scripted"

    def synthesize(self, text: str) -> Iterator[bytes]:
        total = max(1, round(len(text.split()) * self.seconds_per_word / self.chunk_s))
        for _ in range(total):
            yield bytes(2 * round(self.sample_rate_hz * self.chunk_s))


@dataclass
class ClientPlayer:
    """Plays each response's audio in real time from its first frame (plus a playout delay) and reports the playhead."""

    response_id: int
    started: float
    received_s: float = 0.0
    played_s: float = 0.0
    ended: bool = False  # tts_end seen
    paused: bool = False
    done: bool = False
    last_report: float = 0.0


@dataclass
class Harness:
    config: MiraConfig = field(default_factory=load_config)
    model: ScriptedModel = field(default_factory=lambda: ScriptedModel([]))
    tts: ScriptedTts = field(default_factory=ScriptedTts)
    reports_playback: bool = True
    first_token_s: float = 0.3
    token_interval_s: float = 0.02
    tts_first_chunk_s: float = 0.05
    tts_speedup: float = 20.0  # synthesis speed relative to real time
    asr_final_s: float = 0.15
    asr_partial_s: float = 0.1  # a decode of the speech so far, asked for by the gate
    tool_s: float = 0.02
    straggle_s: float = 0.05
    playout_delay_s: float = 0.1
    report_interval_s: float = 0.1
    keyword_tools: bool = False  # keyword tool routing, as for the embedded model
    declared_playout_ms: float | None = None  # the playout delay the client's hello declares (None: not declared)
    robot: str | None = None  # the robot the session moves (None: the first)
    now: float = 0.0
    log: list[tuple[float, Command]] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.arbiter: TurnArbiter = build_arbiter(self.config)
        self.registry = ToolRegistry(self.config.tools, lambda: datetime(2026, 12, 14, 12, 0, tzinfo=UTC))
        router = ToolRouter(self.config.tools, set(self.registry.tools)) if self.keyword_tools else None
        self.controller = InteractionController(
            SESSION,
            self.config,
            self.registry.schemas(),
            client_reports_playback=self.reports_playback,
            router=router,
            playout_delay_ms=self.declared_playout_ms,
            robot=self.robot,
        )
        self._queue: list[tuple[float, int, Event, tuple[str, int] | None]] = []
        self._order = itertools.count()
        self._utterances = itertools.count(1)
        self._cancelled: dict[tuple[str, int], float] = {}  # (stream kind, response_id) → when it was cancelled
        self._tts_free_at: dict[int, float] = {}
        self.players: dict[int, ClientPlayer] = {}
        self._spoken: dict[int, tuple[float, float, str]] = {}  # utterance → (start, duration, words)

    # --- the script ------------------------------------------------------------------------------

    def at(self, t: float, event: Event, stream: tuple[str, int] | None = None) -> None:
        heapq.heappush(self._queue, (t, next(self._order), event, stream))

    def say(
        self,
        start: float,
        duration: float,
        text: str,
        affect: str | None = None,
        partial: tuple[float, str] | None = None,
    ) -> int:
        """The user speaks for `duration` s; VAD reports every chunk, ASR finalises after it ends.

        `partial`: (seconds into the speech, text) of a partial transcript ASR delivers on the way."""
        utterance = next(self._utterances)
        self._spoken[utterance] = (start, duration, text)
        self.at(start, SpeechStarted(utterance, start * 1e3, 0.0))
        t = start + VAD_CHUNK_S
        while t < start + duration:
            self.at(t, SpeechContinues(utterance, (t - start) * 1e3))
            t += VAD_CHUNK_S
        if partial is not None:
            self.at(start + partial[0], TranscriptPartial(utterance, partial[1]))
        self.at(start + duration, SpeechEnded(utterance, (start + duration) * 1e3))
        self.at(start + duration + self.asr_final_s, TranscriptFinal(utterance, text, affect))
        return utterance

    def type(self, t: float, text: str) -> int:
        utterance = next(self._utterances)
        self.at(t, UserText(utterance, text))
        return utterance

    def run(self, until: float) -> None:
        while self.now < until:
            step_start, step_end = self.now, min(until, self.now + TICK_S)
            while self._queue and self._queue[0][0] <= step_end:
                t, _, event, stream = heapq.heappop(self._queue)
                if stream is not None and stream in self._cancelled and t > self._cancelled[stream] + self.straggle_s:
                    continue  # the backend stopped before producing this
                self.now = max(self.now, t)
                self._execute(self.controller.handle(event, self.now))
            self.now = step_end
            self._execute(self.controller.tick(self.now))
            self._play(step_end - step_start)

    # --- what the shell would do with each command ----------------------------------------------------

    def _execute(self, commands: list[Command]) -> None:
        for command in commands:
            self.log.append((self.now, command))
            match command:
                case TranscribeNow(utterance_id=utterance_id):
                    self._transcribe_now(utterance_id)
                case Arbitrate():
                    result = self.arbiter.decide(command.context)
                    self.at(self.now + result.latency_ms / 1e3, Arbitrated(command.utterance_id, result))
                case Generate():
                    self._generate(command)
                case CancelGeneration():
                    self._cancelled[("llm", command.response_id)] = self.now
                case Synthesize():
                    self._synthesize(command)
                case ClearTts():
                    self._cancelled[("tts", command.response_id)] = self.now
                case RunTool():
                    result = self.registry.call(command.name, command.arguments)
                    done = ToolDone(command.response_id, command.call_id, result)
                    self.at(self.now + self.tool_s, done, ("tool", command.response_id))
                case CancelTool():
                    self._cancelled[("tool", command.response_id)] = self.now
                case ClientAudio():
                    self._receive_audio(command)
                case ToClient(message=TtsStop() | TtsPause() | TtsResume() | TtsEnd() as message):
                    self._client_control(message)

    def _transcribe_now(self, utterance_id: int) -> None:
        """The words said so far, in proportion to the time spoken; no partial if none yet (ASR emits none), nor
        for sound fed in as VAD events (it says no words)."""
        if utterance_id not in self._spoken:
            return
        start, duration, text = self._spoken[utterance_id]
        said = text.split()
        heard = said[: round(len(said) * min(1.0, (self.now - start) / duration))]
        if heard:
            self.at(self.now + self.asr_partial_s, TranscriptPartial(utterance_id, " ".join(heard)))

    def _generate(self, command: Generate) -> None:
        t = self.now + self.first_token_s
        stream = ("llm", command.response_id)
        self._cancelled.pop(stream, None)  # a new round of the same response
        for piece in self.model.stream(command.request):
            if isinstance(piece, ToolCallPiece):
                event: Event = LlmToolCall(command.response_id, piece.call_id, piece.name, piece.arguments)
            else:
                event = LlmDelta(command.response_id, piece.text)
            self.at(t, event, stream)
            t += self.token_interval_s
        self.at(t, LlmDone(command.response_id), stream)

    def _synthesize(self, command: Synthesize) -> None:
        response_id = command.response_id
        t = max(self.now, self._tts_free_at.get(response_id, 0.0)) + self.tts_first_chunk_s
        for pcm in self.tts.synthesize(command.text):
            self.at(t, TtsAudio(response_id, command.segment, pcm, self.tts.sample_rate_hz), ("tts", response_id))
            t += self.tts.chunk_s / self.tts_speedup
        self.at(t, TtsSegmentDone(response_id, command.segment), ("tts", response_id))
        self._tts_free_at[response_id] = t

    # --- the client ---------------------------------------------------------------------------------

    def _receive_audio(self, audio: ClientAudio) -> None:
        player = self.players.setdefault(
            audio.response_id, ClientPlayer(audio.response_id, started=self.now + self.playout_delay_s)
        )
        player.received_s += len(audio.pcm) / 2 / audio.sample_rate_hz

    def _client_control(self, message: TtsStop | TtsPause | TtsResume | TtsEnd) -> None:
        player = self.players.get(message.response_id)
        if player is None:
            return
        match message:
            case TtsStop():
                player.done = True
            case TtsPause():
                player.paused = True
            case TtsResume():
                player.paused = False
            case TtsEnd():
                player.ended = True

    def _play(self, elapsed: float) -> None:
        for player in self.players.values():
            if player.done or player.paused or self.now < player.started:
                continue
            player.played_s = min(player.received_s, player.played_s + elapsed)  # a short last step plays less
            if not self.reports_playback:
                continue
            response_id = player.response_id
            if player.ended and player.played_s >= player.received_s - 1e-9:
                player.done = True
                message: Any = PlaybackDone(
                    session_id=SESSION, response_id=response_id, played_ms=player.played_s * 1e3
                )
                self._execute(self.controller.handle(message, self.now))
            elif self.now - player.last_report >= self.report_interval_s:
                player.last_report = self.now
                message = PlaybackProgress(session_id=SESSION, response_id=response_id, played_ms=player.played_s * 1e3)
                self._execute(self.controller.handle(message, self.now))

    # --- reading the log ------------------------------------------------------------------------------

    def commands(self, kind: type, response_id: int | None = None) -> list[tuple[float, Any]]:
        found = []
        for t, command in self.log:
            item = getattr(command, "message", command)
            if isinstance(item, kind) and (response_id is None or getattr(item, "response_id", None) == response_id):
                found.append((t, item))
        return found

    def traces(self, name: str) -> list[tuple[float, Trace]]:
        return [(t, c) for t, c in self.log if isinstance(c, Trace) and c.name == name]

    def first(self, kind: type, response_id: int | None = None) -> tuple[float, Any]:
        found = self.commands(kind, response_id)
        assert found, f"no {kind.__name__} for response_id={response_id}"
        return found[0]
