"""Keyword tool routing, for dialogue models that cannot call tools (the embedded 135M model).

A user turn that contains one of a tool's phrases (`tools.keywords`) calls that tool before the
model speaks, with arguments read from the words: the first city the weather tool has data for, and
"tomorrow"; a duration for the timer; what follows "play" for music. The result enters the history
as a tool message, exactly as if the model had asked for it, so the model only has to say it.
A larger model with native tool calls (`llm.backend: openai`) decides for itself (`tools.routing`).
"""

from __future__ import annotations

import re
from typing import Any

from mira_common.config import MiraConfig, ToolsConfig

NUMBER_WORDS = {
    "a": 1,
    "an": 1,
    "one": 1,
    "two": 2,
    "three": 3,
    "four": 4,
    "five": 5,
    "six": 6,
    "seven": 7,
    "eight": 8,
    "nine": 9,
    "ten": 10,
    "fifteen": 15,
    "twenty": 20,
    "thirty": 30,
}
UNIT_S = {"second": 1.0, "minute": 60.0, "hour": 3600.0}
DURATION = re.compile(r"\b(\d+(?:\.\d+)?|" + "|".join(NUMBER_WORDS) + r")\s+(second|minute|hour)s?\b")
MUSIC_QUERY = re.compile(r"\bplay\s+(?:me\s+)?(?:some|a|the)?\s*(.*?)(?:\s+(?:music|song|please))*[.!?]*$")


def uses_keyword_routing(config: MiraConfig) -> bool:
    routing = config.tools.routing
    return routing == "keywords" or (routing == "auto" and config.llm.backend == "llama_cpp")


class ToolRouter:
    def __init__(self, config: ToolsConfig, tool_names: set[str]) -> None:
        unknown = set(config.keywords) - tool_names
        if unknown:
            raise ValueError(f"tools.keywords names unknown tools {sorted(unknown)}; tools: {sorted(tool_names)}")
        self.config = config
        self.phrases = {name: tuple(p.lower() for p in phrases) for name, phrases in config.keywords.items()}

    def route(self, text: str) -> tuple[str, dict[str, Any]] | None:
        """(tool name, arguments) for a turn that asks for a tool, else None."""
        said = " ".join(re.findall(r"[\w']+", text.lower()))
        for name, phrases in self.phrases.items():
            if any(re.search(rf"\b{re.escape(phrase)}\b", said) for phrase in phrases):
                arguments = self._arguments(name, said)
                if arguments is not None:
                    return name, arguments
        return None

    def _arguments(self, name: str, said: str) -> dict[str, Any] | None:
        match name:
            case "get_weather":
                city = next((c for c in self.config.climate if re.search(rf"\b{c.lower()}\b", said)), None)
                arguments: dict[str, Any] = {"day": "tomorrow" if "tomorrow" in said.split() else "today"}
                return arguments | ({"city": city} if city else {})
            case "set_timer":
                duration = DURATION.search(said)
                if duration is None:
                    return None  # "set a timer" without a duration: the model asks how long
                amount = NUMBER_WORDS.get(duration[1]) or float(duration[1])
                return {"seconds": amount * UNIT_S[duration[2]]}
            case "play_music":
                query = MUSIC_QUERY.search(said)
                words = query[1].strip() if query else ""
                return {"query": "" if words in ("", "something", "music") else words}
            case _:
                return {}
