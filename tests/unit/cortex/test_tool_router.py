"""Keyword tool routing for a dialogue model without tool calls."""

from __future__ import annotations

import pytest

from mira_common.config import load_config
from services.cortex.tool_router import ToolRouter, uses_keyword_routing

TOOLS = {"get_weather", "get_time", "play_music", "set_timer"}


@pytest.fixture
def router() -> ToolRouter:
    return ToolRouter(load_config().tools, TOOLS)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("What's the weather like in Berlin?", ("get_weather", {"day": "today", "city": "Berlin"})),
        ("will it be raining tomorrow", ("get_weather", {"day": "tomorrow"})),
        ("What time is it?", ("get_time", {})),
        ("Set a timer for five minutes.", ("set_timer", {"seconds": 300.0})),
        ("timer for 90 seconds please", ("set_timer", {"seconds": 90.0})),
        ("Can you play some jazz music?", ("play_music", {"query": "jazz"})),
        ("Play some music.", ("play_music", {"query": ""})),
    ],
)
def test_a_tool_request_becomes_a_call(router: ToolRouter, text: str, expected: tuple) -> None:
    assert router.route(text) == expected


@pytest.mark.parametrize(
    "text", ["Hello, who are you?", "I had a long day at work", "Set a timer.", "Tell me about time travel"]
)
def test_other_turns_are_left_to_the_model(router: ToolRouter, text: str) -> None:
    assert router.route(text) is None


def test_routing_defaults_to_keywords_for_the_embedded_model_only() -> None:
    config = load_config()
    assert uses_keyword_routing(config)
    openai = config.model_copy(update={"llm": config.llm.model_copy(update={"backend": "openai"})})
    assert not uses_keyword_routing(openai)


def test_keywords_for_an_unknown_tool_are_a_configuration_error() -> None:
    with pytest.raises(ValueError, match="unknown tools"):
        ToolRouter(load_config().tools, {"get_time"})
