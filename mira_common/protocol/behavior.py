"""CORTEX ↔ behavior library: play a validated clip of a cue family for a response, or stop it."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, TypeAdapter

from mira_common.protocol.base import MAX_AUDIO_MS, ErrorMessage, Message, ResponseScoped, RobotName

# --- CORTEX → behavior ------------------------------------------------------------------------


class BehaviorPlay(ResponseScoped):
    type: Literal["behavior_play"] = "behavior_play"
    cue: str
    robot: RobotName | None = Field(None, description="The robot the clip plays on (its bridge); default the first")


class BehaviorStop(ResponseScoped):
    type: Literal["behavior_stop"] = "behavior_stop"


class BehaviorList(Message):
    type: Literal["behavior_list"] = "behavior_list"


ToBehavior = Annotated[BehaviorPlay | BehaviorStop | BehaviorList | ErrorMessage, Field(discriminator="type")]

# --- behavior → CORTEX ------------------------------------------------------------------------


class BehaviorStarted(ResponseScoped):
    type: Literal["behavior_started"] = "behavior_started"
    cue: str
    clip: str
    duration_s: float = Field(ge=0, le=MAX_AUDIO_MS / 1000, description="The clip's length (a clip is seconds long)")


class BehaviorFinished(ResponseScoped):
    type: Literal["behavior_finished"] = "behavior_finished"
    cue: str
    clip: str
    status: Literal["completed", "stopped", "failed"]


class BehaviorCatalog(Message):
    type: Literal["behavior_catalog"] = "behavior_catalog"
    cues: dict[str, tuple[str, ...]] = Field(description="Cue family → clip names")


FromBehavior = Annotated[
    BehaviorStarted | BehaviorFinished | BehaviorCatalog | ErrorMessage, Field(discriminator="type")
]

TO_BEHAVIOR = TypeAdapter(ToBehavior)
FROM_BEHAVIOR = TypeAdapter(FromBehavior)
