"""What one typed turn produced, as the client saw it: the robot's words, cue, tool calls and the decision."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

BLANKS = re.compile(r"\s+")


@dataclass
class ToolUse:
    name: str
    arguments: dict[str, Any]
    result: dict[str, Any] | None = None  # None: announced, but no result came (the response was cut short)


@dataclass(frozen=True)
class AsideOutcome:
    """What followed a remark to someone else during the reply."""

    decision: str | None  # the arbiter's verdict on the aside (None: none came)
    continued: str  # the words of the reply's continuation ("" when the reply was never stopped)
    kept: bool  # the listener heard every word of the reply: it was never stopped, or its continuation said the rest
    detail: str

    def as_dict(self) -> dict[str, Any]:
        return {"decision": self.decision, "continued": self.continued, "kept": self.kept, "detail": self.detail}


@dataclass
class TurnTranscript:
    say: str
    said: str = ""  # the text the robot spoke (its text_delta events), whitespace collapsed
    cue: str | None = None  # the cue its response opened with
    decision: str | None = None
    tools: list[ToolUse] = field(default_factory=list)
    status: str = "completed"  # the response's end status, or why there was none ("timeout", "ignored", …)
    aside: AsideOutcome | None = None

    def result(self, key: str) -> Any:
        """The value of `key` in the first of this turn's tool results that has it, else None."""
        return next((use.result[key] for use in self.tools if use.result and key in use.result), None)

    def as_dict(self) -> dict[str, Any]:
        tools = [{"name": t.name, "arguments": t.arguments, "result": t.result} for t in self.tools]
        return {
            "say": self.say, "said": self.said, "cue": self.cue, "decision": self.decision, "tools": tools,
            "status": self.status, **({"aside": self.aside.as_dict()} if self.aside else {}),
        }  # fmt: skip


def collect(
    say: str, decision: str | None, events: Sequence[dict[str, Any]], response_id: int, status: str
) -> TurnTranscript:
    """The transcript of the turn answered by response `response_id`, from the events received since it was typed.

    A tool call is announced (no result) when it starts and sent again with its result; the two are one use.
    """
    turn = TurnTranscript(say, decision=decision, status=status)
    words: list[str] = []
    for event in events:
        if event.get("response_id") != response_id:
            continue
        match event["type"]:
            case "cue" if turn.cue is None:
                turn.cue = event["cue"]
            case "text_delta":
                words.append(event["text"])
            case "tool_call" if event.get("result") is None:
                turn.tools.append(ToolUse(event["name"], dict(event.get("arguments") or {})))
            case "tool_call":
                pending = next(
                    (u for u in turn.tools if u.result is None and u.name == event["name"]
                     and u.arguments == (event.get("arguments") or {})),
                    None,
                )  # fmt: skip
                if pending is None:
                    turn.tools.append(ToolUse(event["name"], dict(event.get("arguments") or {}), event["result"]))
                else:
                    pending.result = event["result"]
    turn.said = BLANKS.sub(" ", "".join(words)).strip()
    return turn
