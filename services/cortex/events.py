"""What the InteractionController hears: speech, language and audio events from the service shell.

Each is handed to `InteractionController.handle(event, now)` with the time it happened. Utterance ids
come from the shell (one counter for VAD segments and typed input); response ids are the controller's. Protocol
messages from the client, ROSCO, the behavior library and the bridge are events too, as they are.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from mira_common.protocol.behavior import BehaviorFinished, BehaviorStarted
from mira_common.protocol.bridge import BridgeAck, BridgeEvent
from mira_common.protocol.client import PlaybackDone, PlaybackProgress
from mira_common.protocol.rosco import CoSpeechClosed, CoSpeechOpened, MotionCommitted
from services.cortex.arbiter import ArbiterDecision

# --- voice activity and speech recognition ---------------------------------------------------


@dataclass(frozen=True)
class SpeechStarted:
    utterance_id: int
    audio_ms: float  # the speech onset's position in the session's input audio
    voiced_ms: float  # the voiced audio that opened the segment (VAD stabilization)


@dataclass(frozen=True)
class SpeechContinues:
    """Sent once per voiced VAD chunk while speech goes on."""

    utterance_id: int
    voiced_ms: float  # the segment's voiced audio so far: its voiced chunks summed, pauses and echo left out


@dataclass(frozen=True)
class SpeechEnded:
    utterance_id: int
    audio_ms: float


@dataclass(frozen=True)
class TranscriptPartial:
    utterance_id: int
    text: str


@dataclass(frozen=True)
class TranscriptFinal:
    utterance_id: int
    text: str
    affect: str | None = None  # a vocal-affect label, e.g. "calm", "excited", "upset"


@dataclass(frozen=True)
class UserText:
    """Typed input: a final transcript without speech."""

    utterance_id: int
    text: str


@dataclass(frozen=True)
class Arbitrated:
    utterance_id: int
    result: ArbiterDecision


# --- the dialogue model and its tools ----------------------------------------------------------


@dataclass(frozen=True)
class LlmDelta:
    response_id: int
    text: str


@dataclass(frozen=True)
class LlmToolCall:
    response_id: int
    call_id: str
    name: str
    arguments: dict[str, Any]


@dataclass(frozen=True)
class LlmDone:
    """The current round's stream ended (it may have asked for tools)."""

    response_id: int


@dataclass(frozen=True)
class LlmFailed:
    response_id: int
    reason: str


@dataclass(frozen=True)
class ToolDone:
    response_id: int
    call_id: str
    result: dict[str, Any]


# --- speech synthesis ----------------------------------------------------------------------


@dataclass(frozen=True)
class TtsAudio:
    response_id: int
    segment: int
    pcm: bytes  # s16le mono
    sample_rate_hz: int

    @property
    def duration_s(self) -> float:
        return len(self.pcm) / 2 / self.sample_rate_hz


@dataclass(frozen=True)
class TtsSegmentDone:
    response_id: int
    segment: int


@dataclass(frozen=True)
class TtsFailed:
    response_id: int
    segment: int
    reason: str


DownstreamMessage = (
    PlaybackProgress
    | PlaybackDone
    | CoSpeechOpened
    | MotionCommitted
    | CoSpeechClosed
    | BehaviorStarted
    | BehaviorFinished
    | BridgeAck
    | BridgeEvent
)

Event = (
    SpeechStarted
    | SpeechContinues
    | SpeechEnded
    | TranscriptPartial
    | TranscriptFinal
    | UserText
    | Arbitrated
    | LlmDelta
    | LlmToolCall
    | LlmDone
    | LlmFailed
    | ToolDone
    | TtsAudio
    | TtsSegmentDone
    | TtsFailed
    | DownstreamMessage
)
