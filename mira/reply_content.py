"""What a turn's reply must say, judged on the words its listener heard: the demo's content checks.

A route check ("a reply moving by rosco", "tool get_weather ran") passes on a reply that says "I'm sorry,
no." after the weather; a person notices the words. So a scripted turn may also declare what its reply says,
in the dialogue evaluation's own terms and with its own judges (`mira/evaluation/dialogue/facts.py`: a word,
a number in digits or words, a value of the tool result; `refusal.py`: a bare refusal) — one definition of
"the reply states 4 degrees" for the demo and `mira eval dialogue` alike. The refusal judge is the
evaluation's, not CORTEX's guard: a check by the guard's own definition could never see the guard miss.

Only the words the client played count (`mira.heard.played`: the `tts_segment`s under its playhead): a fact
in a sentence that was synthesized but cut off by a stop, or never synthesized, was not told to anyone.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from pydantic import TypeAdapter

from mira.evaluation.dialogue.cases import AnyFact, Fact, result_facts
from mira.evaluation.dialogue.facts import judge
from mira.evaluation.dialogue.refusal import is_bare_refusal
from mira.evaluation.dialogue.transcript import ToolUse, TurnTranscript
from mira.heard import played, words

FACT: TypeAdapter[Fact] = TypeAdapter(Fact)
QUOTE_CHARS = 90  # of the played words, in a failed check's line


@dataclass(frozen=True)
class ReplyContent:
    """What the reply says. `facts` are written as in the case file (`configs/eval/dialogue.yaml`): "Berlin",
    3, {"result": "high_c"} (a value of the reply's own tool result), {"any": ["dragon", "dragons"]}."""

    what: str  # how the check's line names it: "the weather", "a greeting"
    facts: tuple[Any, ...] = ()
    no_bare_refusal: bool = False

    def __post_init__(self) -> None:
        # A typo in the script fails when it is imported, not minutes into a demo.
        for fact in result_facts(self.parsed()):
            if fact.turn not in (None, 1):
                raise ValueError(f"{self.what}: a demo reply states its own tool result, not turn {fact.turn}'s")

    def parsed(self) -> list[Fact]:
        return [FACT.validate_python(fact) for fact in self.facts]


@dataclass(frozen=True)
class ContentCheck:
    ok: bool
    what: str


def _shown(fact: Fact, text: str, turn: TurnTranscript) -> str:
    """The fact as found: for one of several, the one the reply said."""
    if isinstance(fact, AnyFact):
        said = next((option for option in fact.any if judge(option, text, [turn], 0).ok), fact.any[0])
        return _shown(said, text, turn)
    return judge(fact, text, [turn], 0).shown


def check_content(
    content: ReplyContent, events: Sequence[dict[str, Any]], played_s: float, received_s: float
) -> ContentCheck:
    """Whether one response said `content` in what its client played. `events` are the response's client events
    (`text_delta`, `tts_segment`, `tool_call`); `played_s` / `received_s` its playhead and audio received."""
    heard = played([e for e in events if e["type"] == "tts_segment"], played_s, received_s)
    received = "".join(e["text"] for e in events if e["type"] == "text_delta")
    tools = [
        ToolUse(e["name"], dict(e.get("arguments") or {}), e["result"])
        for e in events
        if e["type"] == "tool_call" and e.get("result") is not None
    ]
    turn = TurnTranscript("", said=heard, tools=tools)
    name = f"said {content.what}" + (", not a bare refusal" if content.no_bare_refusal else "")
    if not words(heard):
        return ContentCheck(False, f"{name}: none of the reply's {len(words(received))} words was played")
    facts = content.parsed()
    missing = [judged.shown for judged in (judge(fact, heard, [turn], 0) for fact in facts) if not judged.ok]
    problems = ([f"missing {'; '.join(missing)}"] if missing else []) + (
        ["a bare refusal"] if content.no_bare_refusal and is_bare_refusal(heard) else []
    )
    count = f"{len(words(heard))} of {len(words(received))} words played"
    if problems:
        quote = heard if len(heard) <= QUOTE_CHARS else heard[: QUOTE_CHARS - 1] + "…"
        return ContentCheck(False, f"{name}: {', '.join(problems)} — in the {count}: {quote!r}")
    stated = ", ".join(_shown(fact, heard, turn) for fact in facts)
    return ContentCheck(True, f"{name}: {stated} — in the {count}" if stated else f"{name} — in the {count}")
