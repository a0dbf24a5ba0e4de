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


def new_session_id() -> str:
    return uuid.uuid4().hex


def session_id_bytes(session_id: str) -> bytes:
    """The 16-byte form used in UDP datagrams."""
    return bytes.fromhex(session_id)


class Message(BaseModel):
    """Base of every JSON message: a `type` discriminator (set by each subclass) and the protocol version."""

    model_config = ConfigDict(extra="forbid", frozen=True)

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
