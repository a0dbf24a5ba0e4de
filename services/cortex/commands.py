"""What the InteractionController asks the service shell to do.

Every command about a response carries its response_id.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from mira_common.protocol.behavior import BehaviorPlay, BehaviorStop
from mira_common.protocol.bridge import BridgeAbort, BridgeEnd, BridgeOpen, BridgePause, BridgeResume
from mira_common.protocol.client import SessionEvent
from mira_common.protocol.rosco import CoSpeechAbort, CoSpeechAudioEnd, CoSpeechClock, CoSpeechOpen
from mira_common.tracing import Trace
from services.cortex.arbiter import TurnContext
from services.cortex.dialogue import GenerationRequest


@dataclass(frozen=True)
class ToClient:
    message: SessionEvent


@dataclass(frozen=True)
class ClientError:
    """Refuse a client's message: an error event to the client, counted by the shell as `error_<code>`."""

    code: str
    message: str


@dataclass(frozen=True)
class ClientAudio:
    """A response's TTS audio to the client, at the voice's native rate; `seq` counts its frames."""

    response_id: int
    seq: int
    pcm: bytes
    sample_rate_hz: int
    plays_at: float  # host time its first sample is expected to play (the response's audio clock)


@dataclass(frozen=True)
class ToRosco:
    message: CoSpeechOpen | CoSpeechClock | CoSpeechAudioEnd | CoSpeechAbort


@dataclass(frozen=True)
class RoscoAudio:
    """The same audio for the response's co-speech session; the shell resamples it to ROSCO's 16 kHz."""

    response_id: int
    seq: int
    pcm: bytes
    sample_rate_hz: int


@dataclass(frozen=True)
class ToBehavior:
    message: BehaviorPlay | BehaviorStop


@dataclass(frozen=True)
class ToBridge:
    message: BridgeOpen | BridgeEnd | BridgeAbort | BridgePause | BridgeResume


@dataclass(frozen=True)
class TranscribeNow:
    """Decode the utterance's speech so far at once: the gate waits for its words."""

    utterance_id: int


@dataclass(frozen=True)
class Arbitrate:
    utterance_id: int
    context: TurnContext


@dataclass(frozen=True)
class Generate:
    response_id: int
    request: GenerationRequest


@dataclass(frozen=True)
class Prefill:
    """Warm the dialogue model's prompt cache with `request` (nothing is generated, heard or moved)."""

    request: GenerationRequest


@dataclass(frozen=True)
class CancelGeneration:
    response_id: int


@dataclass(frozen=True)
class Synthesize:
    response_id: int
    segment: int
    text: str


@dataclass(frozen=True)
class ClearTts:
    """Drop the response's pending and in-flight synthesis."""

    response_id: int


@dataclass(frozen=True)
class RunTool:
    response_id: int
    call_id: str
    name: str
    arguments: dict[str, Any]


@dataclass(frozen=True)
class CancelTool:
    response_id: int
    call_id: str


Command = (
    ToClient
    | Prefill
    | ClientError
    | ClientAudio
    | ToRosco
    | RoscoAudio
    | ToBehavior
    | ToBridge
    | TranscribeNow
    | Arbitrate
    | Generate
    | CancelGeneration
    | Synthesize
    | ClearTts
    | RunTool
    | CancelTool
    | Trace
)
