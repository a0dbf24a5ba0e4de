"""One response: its cue and route, the text it speaks segment by segment, its audio and playhead.

The saved context of an interrupted response is derived from here: the segments whose audio played out
were heard, the one under the playhead is split at the word being heard (`continuation.py`), and the rest —
with the text generated past the last sentence — is its remainder.
"""

from __future__ import annotations

import re
from collections import deque
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

from mira_common.config import CueRoute
from services.cortex.continuation import ResumeAt, Resumption, resume_index, whole_words
from services.cortex.cues import CueDecision, CueParser
from services.cortex.dialogue import GenerationRequest, ToolCallRequest
from services.cortex.events import TtsAudio
from services.cortex.repetition import RepetitionGuard
from services.cortex.screening import Screen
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
    announced: bool = False  # the client was told its words (tts_segment) with its first audio


@dataclass
class Response:
    id: int
    parser: CueParser
    splitter: SentenceSplitter
    request: GenerationRequest  # the first round's prompt
    utterance_id: int | None = None
    continuation_of: int | None = None
    resumes: str = ""  # a continuation: the words of the reply it goes on with that come before its own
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
    reported_starts: deque[float] = field(default_factory=deque)  # the audio start each recent report implies
    playback_done: bool = False
    paused_at: float | None = None
    held_audio: list[TtsAudio] = field(default_factory=list)  # arrived while paused
    audio_ended: bool = False  # ROSCO was told the response's audio is complete
    motion_open: bool = False
    motion_ended: bool = False
    saved_context: Resumption | None = None  # at abort: what was heard, and the rest
    # The text path of the current LLM round (repetition.py, screening.py):
    guard: RepetitionGuard | None = None  # the loop guard (set by the controller; None: no guard)
    screen: Screen | None = None  # what the round's first sentence must pass before it is spoken
    held_text: str = ""  # model text not yet shown to the client, while the screen is pending
    held_piece: str = ""  # a first piece cut before its sentence ended that failed the screen: judged with the rest
    muted: bool = False  # the rest of the round's model text is dropped: replaced, or cut as a loop
    retry_note: str | None = None  # after a bare refusal: the note for the round that tries again
    round_results: list[tuple[ToolCallRequest, dict[str, Any]]] = field(default_factory=list)  # its tool results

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

    def played_text(self, since_s: float, until_s: float) -> str:
        """The words whose audio plays from `since_s` to `until_s` into the response, each placed in its segment's
        audio by its share of the segment's characters."""
        kept: list[str] = []
        offset = 0.0
        for segment in self.segments:
            duration = segment.audio_s if segment.done else max(segment.audio_s, self._estimated_s(segment.text))
            for word in re.finditer(r"\S+", segment.text):
                if since_s <= offset + duration * word.start() / len(segment.text) <= until_s:
                    kept.append(word.group())
            offset += segment.audio_s
        return " ".join(kept)

    def resumption(self, played_s: float, resume_at: ResumeAt, generation_done: bool) -> Resumption:
        """The response split where its listener stopped hearing it, `played_s` into its audio."""
        heard: list[str] = []
        rest: list[str] = []
        offset, reached = 0.0, False
        for segment in self.segments:
            if reached:
                rest.append(segment.text)
            elif segment.done and played_s >= offset + segment.audio_s:
                heard.append(segment.text)
            else:
                reached = True  # the segment under the playhead: split at the word being heard
                duration = segment.audio_s if segment.done else max(segment.audio_s, self._estimated_s(segment.text))
                # The playhead cannot be further into the segment than the audio it has so far.
                share = min(played_s - offset, segment.audio_s) / duration if duration > 0 else 0.0
                cut = resume_index(segment.text, share, resume_at)
                heard.append(segment.text[:cut].rstrip())
                rest.append(segment.text[cut:])
            offset += segment.audio_s
        pending = self.splitter.pending
        if not generation_done and self.guard is None:
            pending = whole_words(pending)  # the loop guard passes on whole words only; without it one may be growing
        rest.append(pending.strip())
        return Resumption(" ".join(t for t in heard if t), " ".join(t for t in rest if t), generation_done)

    def _estimated_s(self, text: str) -> float:
        """How long a segment still being synthesized will last, at the speech rate of the finished ones."""
        finished = [segment for segment in self.segments if segment.done and segment.audio_s > 0]
        chars = sum(len(segment.text) for segment in finished)
        return len(text) * sum(segment.audio_s for segment in finished) / chars if chars else 0.0
