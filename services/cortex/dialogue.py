"""Dialogue state for the Reactive Dialogue Generator: the history and the prompts built from it.

Messages follow the OpenAI chat format (system / user / assistant with tool calls / tool), so any
backend can send them as they are. What the history keeps of an interrupted response is what the user
actually heard (up to the playhead), marked as interrupted; an IGNOREd utterance never enters it.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, Literal

from mira_common.config import DialogueConfig
from services.cortex.arbiter import Turn

Role = Literal["system", "user", "assistant", "tool"]
INTERRUPTED_MARK = " […interrupted]"


@dataclass(frozen=True)
class ToolCallRequest:
    call_id: str
    name: str
    arguments: dict[str, Any]


@dataclass(frozen=True)
class ChatMessage:
    role: Role
    content: str = ""
    tool_calls: tuple[ToolCallRequest, ...] = ()
    tool_call_id: str | None = None
    interrupted: bool = False
    cue: str | None = None  # an assistant turn's embodiment cue, rendered as the model wrote it
    affect: str | None = None  # a user turn's vocal affect, rendered as a note after the words

    def to_openai(self, notes: bool = True) -> dict[str, Any]:
        """The chat-completions message; `notes=False` leaves out the bracketed affect and interruption notes."""
        content = self.content + (INTERRUPTED_MARK if self.interrupted and notes else "")
        if self.cue is not None:
            content = f"<motion:{self.cue}> {content}"
        if self.affect is not None and notes:
            content = f"{content} [voice: {self.affect}]"
        message: dict[str, Any] = {"role": self.role, "content": content}
        if self.tool_calls:
            message["tool_calls"] = [
                {
                    "id": call.call_id,
                    "type": "function",
                    "function": {"name": call.name, "arguments": json.dumps(call.arguments)},
                }
                for call in self.tool_calls
            ]
        if self.tool_call_id is not None:
            message["tool_call_id"] = self.tool_call_id
        return message


@dataclass(frozen=True)
class GenerationRequest:
    """One LLM round for a response: the whole prompt and the tools it may call."""

    messages: tuple[ChatMessage, ...]
    tools: tuple[dict[str, Any], ...] = ()
    continuation: bool = False
    cues: tuple[str, ...] = ()  # the cues the reply may open with (the cue prior); () = the whole vocabulary
    opening: str = ""  # the words the reply's speech must start with ('' = any): a story's opening
    prefix: str = ""  # a continuation's reply so far: written out again first, and only what follows is new


@dataclass
class DialogueHistory:
    max_turns: int
    messages: list[ChatMessage] = field(default_factory=list)

    def add(self, message: ChatMessage) -> None:
        self.messages.append(message)
        self._trim()

    def _trim(self) -> None:
        """Keep the last `max_turns` user turns and everything after the oldest kept one (tool pairs stay whole)."""
        users = [i for i, m in enumerate(self.messages) if m.role == "user"]
        if len(users) > self.max_turns:
            del self.messages[: users[-self.max_turns]]

    def recent_turns(self, count: int) -> tuple[Turn, ...]:
        """The last `count` spoken turns, for the turn arbiter."""
        spoken = [m for m in self.messages if m.role in ("user", "assistant") and m.content]
        return tuple(Turn(m.role, m.content) for m in spoken[-count:]) if count else ()


class PromptBuilder:
    """System prompt = persona + task + the cue instruction; a trailing system note steers special turns."""

    def __init__(self, config: DialogueConfig, cues: Iterable[str]) -> None:
        self.config = config
        self.system = "\n\n".join(
            [config.persona, config.task, config.cue_instruction.replace("{cues}", ", ".join(cues))]
        )

    def build(
        self,
        history: DialogueHistory,
        tools: tuple[dict[str, Any], ...],
        note: str | None = None,
        continuation: bool = False,
        cues: tuple[str, ...] = (),
        opening: str = "",
        prefix: str = "",
    ) -> GenerationRequest:
        """The system prompt never changes between turns (vocal affect rides on each user turn instead), so a
        local model's prompt cache keeps it — and every earlier turn — from one turn to the next."""
        tail = (ChatMessage("system", note),) if note else ()
        messages = (ChatMessage("system", self.system), *history.messages, *tail)
        return GenerationRequest(messages, tools, continuation, cues, opening, prefix)

    def continuation_note(self, spoken: str, unspoken: str) -> str:
        return self.config.continuation_instruction.replace("{spoken}", spoken).replace("{unspoken}", unspoken)

    def timer_note(self, label: str) -> str:
        return self.config.timer_instruction.replace("{label}", label)
