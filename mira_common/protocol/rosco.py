"""CORTEX ↔ ROSCO: one co-speech session per response; its TTS audio arrives as binary AudioFrames.

Audio clock: motion frame k of a response is meant to play at `audio_start_ns + k / source_rate_hz`,
where `audio_start_ns` is the host-monotonic time at which sample 0 of the response's audio plays.
CORTEX sends it in `cospeech_clock` (from the client's first playback report, or from a fixed playout
delay).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, TypeAdapter

from mira_common.protocol.base import (
    MAX_AUDIO_MS,
    Count,
    ErrorMessage,
    MonotonicNs,
    ResponseScoped,
    RobotName,
    SampleRateHz,
)

# --- CORTEX → ROSCO ---------------------------------------------------------------------------


class CoSpeechOpen(ResponseScoped):
    type: Literal["cospeech_open"] = "cospeech_open"
    sample_rate_hz: SampleRateHz = Field(description="Rate of the audio frames to follow (resampled to 16 kHz)")
    robot: RobotName | None = Field(None, description="The robot the motion goes to (its bridge); default the first")


class CoSpeechClock(ResponseScoped):
    """Anchors the response's audio clock on the host monotonic clock."""

    type: Literal["cospeech_clock"] = "cospeech_clock"
    audio_start_ns: MonotonicNs = Field(
        description="When sample 0 plays; ROSCO refuses one beyond `rosco.max_clock_ahead_s` / `max_clock_behind_s`"
    )


class CoSpeechAudioEnd(ResponseScoped):
    """No more audio for the response: generate to the end, then settle to rest."""

    type: Literal["cospeech_audio_end"] = "cospeech_audio_end"


class CoSpeechAbort(ResponseScoped):
    """Stop at once: no datagram of the response may leave ROSCO after this."""

    type: Literal["cospeech_abort"] = "cospeech_abort"


ToRosco = Annotated[
    CoSpeechOpen | CoSpeechClock | CoSpeechAudioEnd | CoSpeechAbort | ErrorMessage,
    Field(discriminator="type"),
]

# --- ROSCO → CORTEX ---------------------------------------------------------------------------


class CoSpeechOpened(ResponseScoped):
    type: Literal["cospeech_opened"] = "cospeech_opened"


class MotionCommitted(ResponseScoped):
    """One RHPC step: `num_frames` frames starting at audio-clock frame `first_frame` were sent."""

    type: Literal["motion_committed"] = "motion_committed"
    step: Count
    first_frame: Count
    num_frames: Count
    generation_ms: float = Field(ge=0, le=MAX_AUDIO_MS)
    deadline_missed: bool = False


class CoSpeechClosed(ResponseScoped):
    type: Literal["cospeech_closed"] = "cospeech_closed"
    status: Literal["completed", "aborted", "failed"]
    steps: Count = 0
    deadline_misses: Count = 0
    reason: str = ""


FromRosco = Annotated[CoSpeechOpened | MotionCommitted | CoSpeechClosed | ErrorMessage, Field(discriminator="type")]

TO_ROSCO = TypeAdapter(ToRosco)
FROM_ROSCO = TypeAdapter(FromRosco)
