"""Echo cancellation where audio is played and captured (issue 33): WebRTC AEC3 and its companions."""

from __future__ import annotations

from pydantic import Field

from mira_common.config.sections import Section


class AudioProcessingConfig(Section):
    """`aec`: the canceller every client with a speaker and a microphone runs (`mira_common/audio_processing.py`).

    The robot's own client turns every stage on; `mira talk --mic` and CORTEX's fallback for raw-mic
    clients read the same values."""

    echo_cancellation: bool = Field(True, description="WebRTC AEC3 against the frames played")
    noise_suppression: bool = Field(True, description="WebRTC noise suppression after the canceller")
    high_pass_filter: bool = Field(True, description="WebRTC high-pass filter: hum and handling noise out")
    auto_gain_control: bool = Field(
        False, description="WebRTC AGC: off, so the VAD's thresholds see the level the microphone gave"
    )
    stream_delay_ms: int = Field(
        0,
        ge=0,
        le=500,
        description="known delay from a frame played to its echo in the microphone, beyond the acoustic path; "
        "0 leaves it to AEC3's own delay estimator",
    )
    fallback_capability: str = Field(
        "raw_microphone",
        min_length=1,
        description="a `hello` capability saying the client cancels no echo: CORTEX then cancels it, against "
        "the frames it sent, placed by the client's playhead reports",
    )
    fallback_lead_ms: float = Field(
        30.0,
        ge=0,
        le=200,
        description="CORTEX's fallback feeds the reference this early: AEC3 finds an echo after its reference, "
        "never before it, and the playhead estimate can be late by a report's network delay",
    )
    fallback_reports: int = Field(
        5, ge=1, le=50, description="the latest playhead reports whose least `arrival − played` places a response"
    )
    fallback_mic_frames: int = Field(
        100,
        ge=1,
        le=1000,
        description="CORTEX's fallback places the microphone's clock by the earliest of this many latest frames: "
        "enough to see through network jitter, few enough to follow a client clock that drifts",
    )
