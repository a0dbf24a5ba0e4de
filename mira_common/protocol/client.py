"""Client ↔ CORTEX (`ws://…/v1/session`): microphone audio up, events and TTS audio down.

Binary frames in both directions are `audio_frame.AudioFrame`s: 16 kHz s16le mono from the client
(response_id 0), TTS audio at the voice's native rate from the server (tagged with its response_id).
"""

from __future__ import annotations

from enum import StrEnum
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter

from mira_common.protocol.base import (
    AudioMs,
    Count,
    ErrorMessage,
    Message,
    ResponseScoped,
    RobotName,
    SampleRateHz,
    SessionMs,
    SessionScoped,
)


class AudioSpec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    sample_rate_hz: SampleRateHz = 16_000
    format: Literal["s16le"] = "s16le"
    channels: Literal[1] = 1


# --- client → CORTEX -------------------------------------------------------------------------


class Hello(Message):
    """First message of a connection. `token` is required when CORTEX binds beyond loopback."""

    type: Literal["hello"] = "hello"
    token: str | None = None
    client: str = Field("unknown", max_length=100, description="Client name/version, for logs")
    capabilities: tuple[str, ...] = Field(
        (), max_length=32, description="e.g. 'playback_progress', 'echo_cancellation', 'text_input'"
    )
    input_audio: AudioSpec = AudioSpec()
    playout_delay_ms: float | None = Field(
        None,
        ge=0,
        le=2000,
        description="How long after it arrives the client plays a response's first audio: the audio clock (and with "
        "it the robot's co-speech motion) starts there. Default: CORTEX's `dialogue.playout_delay_ms`.",
    )
    robot: RobotName | None = Field(
        None, description="The robot this session moves, by its configured name. Default: the first robot."
    )


class PlaybackProgress(ResponseScoped):
    """The client's playhead in the response's audio; establishes the audio clock for co-speech motion."""

    type: Literal["playback_progress"] = "playback_progress"
    played_ms: AudioMs = Field(description="Audio of the response played so far, in ms of audio time")


class PlaybackDone(ResponseScoped):
    type: Literal["playback_done"] = "playback_done"
    played_ms: AudioMs
    interrupted: bool = False


class TextInput(Message):
    """A typed user turn (testing and accessibility); enters the pipeline as a final transcript."""

    type: Literal["text_input"] = "text_input"
    text: str = Field(max_length=4000)


class Bye(Message):
    type: Literal["bye"] = "bye"


ClientMessage = Annotated[
    Hello | PlaybackProgress | PlaybackDone | TextInput | Bye | ErrorMessage, Field(discriminator="type")
]

# --- CORTEX → client -------------------------------------------------------------------------


class SessionStarted(SessionScoped):
    type: Literal["session"] = "session"
    protocol: Literal[1] = 1
    output_audio: AudioSpec = AudioSpec()
    robot: RobotName = Field(description="The robot this session moves")


class VadState(StrEnum):
    SPEECH_STARTED = "speech_started"
    SPEECH_ENDED = "speech_ended"


class VadEvent(SessionScoped):
    type: Literal["vad"] = "vad"
    state: VadState
    at_ms: SessionMs = Field(description="Position in the session's input audio, ms")


class TranscriptEvent(SessionScoped):
    type: Literal["transcript"] = "transcript"
    utterance_id: Count
    text: str
    final: bool


class Decision(StrEnum):
    IGNORE = "IGNORE"
    REPLY = "REPLY"
    INTERRUPT_AND_REPLY = "INTERRUPT_AND_REPLY"


class DecisionEvent(SessionScoped):
    """The turn arbiter's verdict on a final transcript, with what it was based on."""

    type: Literal["decision"] = "decision"
    utterance_id: Count
    decision: Decision
    basis: Literal["rule", "model", "fallback"]
    rule: str | None = Field(None, description="The deterministic rule that fired, when basis is 'rule'")
    reason: str = ""


class ResponseStart(ResponseScoped):
    type: Literal["response_start"] = "response_start"
    continuation: bool = Field(False, description="Continues an early-aborted response")


class CueEvent(ResponseScoped):
    type: Literal["cue"] = "cue"
    cue: str
    route: Literal["rosco", "behavior"]
    fallback: bool = Field(False, description="The cue was missing or malformed; a fallback was applied")


class TextDelta(ResponseScoped):
    type: Literal["text_delta"] = "text_delta"
    text: str


class ToolCall(ResponseScoped):
    type: Literal["tool_call"] = "tool_call"
    name: str
    arguments: dict[str, Any] = Field(default_factory=dict)
    result: dict[str, Any] | None = None


class TtsStop(ResponseScoped):
    """Stop playing the response's audio now and drop what is buffered."""

    type: Literal["tts_stop"] = "tts_stop"


class TtsSegment(ResponseScoped):
    """The words of the audio that follows: one sentence of the response, sent with its first audio frame.

    With its playhead a client knows which words have been heard (captions; the demo checks continuations).
    """

    type: Literal["tts_segment"] = "tts_segment"
    segment: Count = Field(description="The sentence's index within the response")
    text: str
    audio_ms: AudioMs = Field(description="Where its audio begins in the response's audio, in ms of audio time")


class TtsEnd(ResponseScoped):
    """All of the response's audio has been sent: report `playback_done` once it has played."""

    type: Literal["tts_end"] = "tts_end"
    frames: Count = Field(description="Audio frames sent for the response")
    audio_ms: AudioMs


class TtsPause(ResponseScoped):
    """Pause the response's audio where it is and keep the buffer (`false_interruption: resume`)."""

    type: Literal["tts_pause"] = "tts_pause"


class TtsResume(ResponseScoped):
    """Resume the response's paused audio from where it stopped."""

    type: Literal["tts_resume"] = "tts_resume"


class ResponseEnd(ResponseScoped):
    type: Literal["response_end"] = "response_end"
    status: Literal["completed", "aborted", "failed"]
    reason: str = ""


# What CORTEX's controller says to the client during a session (the shell adds the rest).
SessionEvent = (
    VadEvent
    | TranscriptEvent
    | DecisionEvent
    | ResponseStart
    | CueEvent
    | TextDelta
    | ToolCall
    | TtsSegment
    | TtsStop
    | TtsEnd
    | TtsPause
    | TtsResume
    | ResponseEnd
)

ServerMessage = Annotated[SessionStarted | SessionEvent | ErrorMessage, Field(discriminator="type")]

CLIENT_MESSAGE = TypeAdapter(ClientMessage)
SERVER_MESSAGE = TypeAdapter(ServerMessage)
