"""`mira bench room` (mira/bench/room.py): the simulated rooms' microphone and the scripted user's pacing."""

from __future__ import annotations

from pydantic import Field, field_validator

from mira_common.config.sections import Section


class RoomBenchConfig(Section):
    mic_gain: float = Field(
        0.3, gt=0, le=1, description="the microphone's gain: the loudspeaker 0.15 m away must not clip it"
    )
    filler_at_s: tuple[float, float] = Field(
        (1.2, 2.5), description="a reply has played this long (drawn in the range) when the user says a filler"
    )
    event_at_s: tuple[float, float] = Field(
        (4.0, 6.5), description="... and this long when the user barges in or a bystander speaks"
    )
    min_left_s: float = Field(1.5, ge=0, description="a line during a reply needs this much of it still to play")
    idle_pause_s: float = Field(
        2.0, ge=0, description="quiet this long (no one speaking, nothing playing) before the next question"
    )
    reply_timeout_s: float = Field(40.0, gt=0, description="longest wait for a reply to start or to finish")
    margin_s: float = Field(
        0.4, ge=0, description="speech this close to a line is the line's: VAD onsets and offsets are late"
    )
    detect_within_s: float = Field(
        2.0, gt=0, description="a barge-in counts as detected if its reply stopped within this of its end"
    )
    wall_factor: float = Field(
        4.0, ge=1, description="a room gives up after this many times its robot speech target of wall time"
    )
    fake_llm_ms: float = Field(300.0, ge=0, description="the loopback LLM's time to first token")

    @field_validator("filler_at_s", "event_at_s")
    @classmethod
    def _ordered(cls, value: tuple[float, float]) -> tuple[float, float]:
        if not 0 <= value[0] <= value[1]:
            raise ValueError("a range is (low, high) with 0 <= low <= high")
        return value
