"""CORTEX ↔ execution bridge control channel: which (session_id, response_id) may move the robot, and how it stops."""

from __future__ import annotations

from enum import StrEnum
from typing import Annotated, Literal

from pydantic import Field, TypeAdapter

from mira_common.protocol.base import ErrorMessage, MonotonicNs, ResponseScoped

# --- CORTEX → bridge --------------------------------------------------------------------------


class MotionKind(StrEnum):
    SPEAK = "speak"  # ROSCO co-speech stream
    BEHAVIOR = "behavior"  # a validated clip from the behavior library


class BridgeOpen(ResponseScoped):
    """Admit motion datagrams of (session_id, response_id); the previously active response is ended, unless it is
    this session's and another connection opened it: then this open is refused (`not_owner`) and it plays on."""

    type: Literal["bridge_open"] = "bridge_open"
    kind: MotionKind


class BridgeEnd(ResponseScoped):
    """The response finished normally: play out what is committed, then hold."""

    type: Literal["bridge_end"] = "bridge_end"


class BridgeAbort(ResponseScoped):
    """The response is aborted: invalidate it now, reject all its later datagrams, decelerate to a hold."""

    type: Literal["bridge_abort"] = "bridge_abort"


class BridgePause(ResponseScoped):
    type: Literal["bridge_pause"] = "bridge_pause"


class BridgeResume(ResponseScoped):
    type: Literal["bridge_resume"] = "bridge_resume"


ToBridge = Annotated[
    BridgeOpen | BridgeEnd | BridgeAbort | BridgePause | BridgeResume | ErrorMessage,
    Field(discriminator="type"),
]

# --- bridge → CORTEX --------------------------------------------------------------------------


class BridgeAck(ResponseScoped):
    """The bridge's answer to each control command."""

    type: Literal["bridge_ack"] = "bridge_ack"
    command: Literal["bridge_open", "bridge_end", "bridge_abort", "bridge_pause", "bridge_resume"]
    ok: bool
    reason: str = ""


BridgeEventName = Literal["motion_started", "motion_halted", "motion_finished", "fallback_hold"]


class BridgeEvent(ResponseScoped):
    """Execution milestones of a response: first frame dispatched, halted after abort, finished, fallback hold."""

    type: Literal["bridge_event"] = "bridge_event"
    event: BridgeEventName
    at_ns: MonotonicNs = Field(description="Host-monotonic time of the event")


FromBridge = Annotated[BridgeAck | BridgeEvent | ErrorMessage, Field(discriminator="type")]

TO_BRIDGE = TypeAdapter(ToBridge)
FROM_BRIDGE = TypeAdapter(FromBridge)
