"""Simulated controller → viewers (`ws://…/v1/state`): robot-level state, not scoped to a session."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, TypeAdapter

from mira_common.protocol.base import MAX_JOINTS, Message, MonotonicNs, RateHz


class SimHello(Message):
    """First message on the state stream: what the joint vectors of later `sim_state` messages mean."""

    type: Literal["sim_hello"] = "sim_hello"
    robot: str
    joint_names: tuple[str, ...] = Field(max_length=MAX_JOINTS)
    control_rate_hz: RateHz
    state_rate_hz: RateHz


class SimState(Message):
    type: Literal["sim_state"] = "sim_state"
    t_ns: MonotonicNs = Field(description="Host-monotonic time of the sample")
    tick: int = Field(ge=0, lt=2**63, description="Control ticks since the controller started")
    q: tuple[Annotated[float, Field(ge=-1e3, le=1e3)], ...] = Field(
        max_length=MAX_JOINTS, description="Joint positions, rad (a joint turns a few radians at most)"
    )
    mode: Literal["hold", "stream", "move_to"]


FromSim = Annotated[SimHello | SimState, Field(discriminator="type")]

FROM_SIM = TypeAdapter(FromSim)
