"""One response: its cue and route, the text it speaks segment by segment, its audio and playhead.

The saved context of an interrupted response is derived from here: what was already spoken is the text
of the audio up to the playhead — whole segments, then the share of the current segment's words that
its played share of audio covers (speech rate is roughly even within a sentence).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

from mira_common.config import CueRoute
from services.cortex.cues import CueDecision, CueParser
from services.cortex.dialogue import GenerationRequest, ToolCallRequest
from services.cortex.events import TtsAudio
from services.cortex.sentences import SentenceSplitter


class Status(StrEnum):
    GENERATING = "generating"  # the LLM is still producing text (or tools are running)
    SPEAKING = "speaking"  # all text is known; audio is being synthesized or played
    COMPLETED = "completed"
    ABORTED = "aborted"
    FAILED = "failed"


@dataclass
class Segment:
    index: int
    text: str
    audio_s: float = 0.0
    done: bool = False


@dataclass
class Response:
    id: int
    parser: CueParser
    splitter: SentenceSplitter
    request: GenerationRequest  # the first round's prompt
    utterance_id: int | None = None
    continuation_of: int | None = None
    status: Status = Status.GENERATING
    failure: str = ""
    cue: CueDecision | None = None
    route: CueRoute | None = None
    listening: bool = False
    first_token: bool = False
    rounds: int = 1
    pending_tools: dict[str, ToolCallRequest] = field(default_factory=dict)  # running, by call id
    round_tool_calls: list[ToolCallRequest] = field(default_factory=list)  # asked for in this LLM round
    segments: list[Segment] = field(default_factory=list)
    recorded_segments: int = 0  # segments already in the dialogue history (with a tool-call message)
    audio_seq: int = 0
    audio_sent_s: float = 0.0
    audio_start: float | None = None  # host time at which sample 0 plays (the response's audio clock)
    played_s: float | None = None  # the client's last reported playhead
    playback_done: bool = False
    paused_at: float | None = None
    held_audio: list[TtsAudio] = field(default_factory=list)  # arrived while paused
    audio_ended: bool = False  # ROSCO was told the response's audio is complete
    motion_open: bool = False
    motion_ended: bool = False
    saved_context: tuple[str, str] = ("", "")  # at abort: (spoken up to the playhead, still planned)
    text_complete: bool = False  # at abort: the LLM had finished

    @property
    def active(self) -> bool:
        return self.status in (Status.GENERATING, Status.SPEAKING)

    @property
    def text(self) -> str:
        """Everything this response has sent to TTS so far."""
        return " ".join(segment.text for segment in self.segments)

    @property
    def tts_done(self) -> bool:
        return self.status is not Status.GENERATING and all(segment.done for segment in self.segments)

    @property
    def has_audio(self) -> bool:
        return self.audio_seq > 0

    def playhead_s(self, now: float) -> float:
        """How much of the response's audio has played: the client's report, else the audio clock's estimate."""
        if self.played_s is not None:
            return self.played_s
        if self.audio_start is None:
            return 0.0
        until = self.paused_at if self.paused_at is not None else now
        return min(self.audio_sent_s, max(0.0, until - self.audio_start))

    def split_at_playhead(self, played_s: float) -> tuple[str, str]:
        """(spoken, unspoken): the text of the audio up to `played_s`, and the rest of the text so far."""
        spoken: list[str] = []
        unspoken: list[str] = []
        offset, reached = 0.0, False
        for segment in self.segments:
            words = segment.text.split()
            end = offset + segment.audio_s
            if not reached and segment.done and played_s >= end:
                spoken += words
            else:
                share = (played_s - offset) / segment.audio_s if segment.audio_s > 0 and not reached else 0.0
                cut = int(len(words) * min(1.0, max(0.0, share)))
                spoken += words[:cut]
                unspoken += words[cut:]
                reached = True
            offset = end
        return " ".join(spoken), " ".join(unspoken)
