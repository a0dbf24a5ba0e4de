"""The simulated user of the benchmarks and the scripted conversations (mira/bench, mira/conversation.py)."""

from __future__ import annotations

from pydantic import Field

from mira_common.config.sections import Section


class BenchConfig(Section):
    user_voice: str = Field(
        "en-gb+m3",
        min_length=1,
        description="espeak-ng voice of the user's turns: unlike the robot's (tts.voice), so traces and "
        "recordings tell the two apart",
    )
    user_rate_wpm: int = Field(160, ge=80, le=450, description="speaking rate of the user's turns")
    mid_sentence_pause_ms: float = Field(
        500.0, ge=0, description="how long a scripted user pauses mid-sentence (a turn with `pause_after`)"
    )
    # Pacing of the scripted conversation (mira/conversation.py): when each turn is spoken.
    mid_answer_s: float = Field(
        1.0, ge=0, description="a mid-answer turn begins once this much of the reply has played"
    )
    min_left_s: float = Field(1.0, ge=0, description="... and while at least this much of it is still to play")
    idle_pause_s: float = Field(0.8, ge=0, description="after the robot has finished, before the next idle turn")
    decision_timeout_s: float = Field(20.0, gt=0, description="longest wait for a turn's decision after its speech")
    unheard_s: float = Field(
        2.0, gt=0, description="a turn the VAD never opened is given up this long after its speech"
    )
    turn_timeout_s: float = Field(
        90.0,
        gt=0,
        description="longest wait for the robot to finish or reach mid-answer: a story at llm.max_tokens is about a "
        "minute of speech",
    )
    # `mira eval dialogue` (mira/evaluation/dialogue/): typed turns, each waited for to the end of its response.
    eval_turn_timeout_s: float = Field(
        120.0,
        gt=0,
        description="longest wait for a typed turn's response to end: a story from the embedded model on a "
        "busy 2-core machine takes tens of seconds",
    )
