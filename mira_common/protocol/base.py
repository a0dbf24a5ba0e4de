"""Shared pieces of every WebSocket message: the envelope, identities, and strict parsing."""

from __future__ import annotations

import uuid
from typing import Annotated, Any, Literal, TypeVar

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError

PROTOCOL_VERSION = 1

SessionId = Annotated[
    str, Field(pattern=r"^[0-9a-f]{32}$", description="Session id: a UUID as 32 lowercase hex digits")
]
ResponseId = Annotated[
    int,
    Field(
        ge=0,
        lt=2**64,
        description="Response id: increases within a session; 0 means no response yet",
    ),
]

# The bounds every number on the wire is validated against (docs/protocol.md, "Ranges"). Each is far beyond
# any legitimate value and well inside what the receiver computes with it: a time in ns plus an hour of audio
# stays inside int64, which is what the UDP datagrams carry.
MAX_AUDIO_MS = 3_600_000.0  # one hour: a response's audio is minutes (160 tokens a round, 4 rounds at most)
MAX_SESSION_MS = 1e12  # ~31 years of a session's input audio: only finiteness is the point
MAX_COUNT = 2**32 - 1  # frames, steps, segments, utterances: u32, like the audio frame's seq
MIN_SAMPLE_RATE_HZ = 8_000  # telephone speech, the lowest rate anyone sends speech at
MAX_SAMPLE_RATE_HZ = 192_000  # what the audio frame decoder accepts (audio_frame.MAX_SAMPLE_RATE)
MAX_RATE_HZ = 10_000.0  # control and state rates (the controller runs at 250 Hz)
MAX_JOINTS = 256  # as the UDP codec (udp.MAX_JOINTS)

MonotonicNs = Annotated[
    int, Field(ge=0, lt=2**63, description="Host-monotonic time, ns (CLOCK_MONOTONIC: non-negative, an int64)")
]
AudioMs = Annotated[
    float, Field(ge=0, le=MAX_AUDIO_MS, allow_inf_nan=False, description="Audio time within one response, ms")
]
SessionMs = Annotated[
    float, Field(ge=0, le=MAX_SESSION_MS, allow_inf_nan=False, description="Position in a session's input audio, ms")
]
Count = Annotated[int, Field(ge=0, le=MAX_COUNT)]
RobotName = Annotated[
    str, Field(min_length=1, max_length=64, description="A robot's configured name (services.robot, services.robots)")
]
SampleRateHz = Annotated[int, Field(ge=MIN_SAMPLE_RATE_HZ, le=MAX_SAMPLE_RATE_HZ, description="Audio rate, Hz")]
RateHz = Annotated[float, Field(gt=0, le=MAX_RATE_HZ, allow_inf_nan=False)]


def new_session_id() -> str:
    return uuid.uuid4().hex


def session_id_bytes(session_id: str) -> bytes:
    """The 16-byte form used in UDP datagrams."""
    return bytes.fromhex(session_id)


class Message(BaseModel):
    """Base of every JSON message: a `type` discriminator (set by each subclass) and the protocol version."""

    # No float on any link may be infinite or NaN (JSON's 1e999 parses as +inf): each is refused like any invalid field.
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    v: Literal[1] = PROTOCOL_VERSION


class SessionScoped(Message):
    session_id: SessionId


class ResponseScoped(SessionScoped):
    response_id: ResponseId


class ErrorMessage(Message):
    """Sent by any peer for input it refused; the session goes on."""

    type: Literal["error"] = "error"
    code: str = Field(description="Stable machine-readable reason, e.g. 'malformed', 'stale_response'")
    message: str
    session_id: SessionId | None = None
    response_id: ResponseId | None = None


class ProtocolError(ValueError):
    """Raised by `parse` for a message that is not valid JSON or not a valid message of the link."""

    def __init__(self, code: str, message: str) -> None:
        super().__init__(message)
        self.code = code

    def to_message(self) -> ErrorMessage:
        return ErrorMessage(code=self.code, message=str(self))


M = TypeVar("M")


def parse(adapter: TypeAdapter[M], raw: str | bytes, max_bytes: int = 64 * 1024) -> M:
    """Parse one JSON message of a link, or raise `ProtocolError` with a short, loggable reason."""
    if len(raw) > max_bytes:
        raise ProtocolError("too_large", f"message of {len(raw)} bytes exceeds {max_bytes}")
    try:
        return adapter.validate_json(raw)
    except ValidationError as exc:
        first: dict[str, Any] = exc.errors(include_url=False)[0]
        where = ".".join(str(part) for part in first.get("loc", ())) or "message"
        code = "malformed_json" if first.get("type") == "json_invalid" else "invalid_message"
        raise ProtocolError(code, f"{where}: {first.get('msg', 'invalid')}") from None


def encode(message: Message) -> str:
    return message.model_dump_json()
