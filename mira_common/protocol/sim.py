"""Simulated controller → viewers (`ws://…/v1/state`): robot-level state, not scoped to a session."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, TypeAdapter

from mira_common.protocol.base import Message


class SimHello(Message):
    """First message on the state stream: what the joint vectors of later `sim_state` messages mean."""

    type: Literal["sim_hello"] = "sim_hello"
    robot: str
    joint_names: tuple[str, ...]
    control_rate_hz: float
    state_rate_hz: float


class SimState(Message):
    type: Literal["sim_state"] = "sim_state"
    t_ns: int = Field(description="Host-monotonic time of the sample")
    tick: int = Field(ge=0)
    q: tuple[float, ...]
    mode: Literal["hold", "stream", "move_to"]


FromSim = Annotated[SimHello | SimState, Field(discriminator="type")]

FROM_SIM = TypeAdapter(FromSim)
