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
