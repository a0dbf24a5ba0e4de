"""Bare refusals, and the turns they can never answer."""

from __future__ import annotations

import pytest

from mira_common.config import load_config
from services.cortex.refusal import answerable_act, is_bare_refusal, mentions, mentions_any, uses_refusal_guard


@pytest.mark.parametrize(
    "reply",
    [
        "I'm sorry, no.",
        "No.",
        "Sorry, I can't help with that.",
        "I’m afraid I cannot do that.",
        "Nope!",
        "I don't know.",
    ],
)
def test_bare_refusals_are_recognised(reply: str) -> None:
    assert is_bare_refusal(reply)


@pytest.mark.parametrize(
    "reply",
    [
        "I'm sorry, I can't fetch things, but I can tell you the time.",
        "No problem!",
        "No, I am a robot called MIRA.",
        "Hello, nice to meet you!",
        "Thank you!",
        "",  # no words at all is the paper's idle reply, not a refusal
    ],
)
def test_replies_with_content_are_not_bare_refusals(reply: str) -> None:
    assert not is_bare_refusal(reply)


@pytest.mark.parametrize(
    ("turn", "act"),
    [
        ("Who are you?", "name"),
        ("Hello, what is your name?", "name"),
        ("What's your name, robot?", "name"),
        ("Tell me about yourself.", "name"),
        ("What can you do?", "abilities"),
        ("What else can you do?", "abilities"),
        ("Are you a robot?", "self"),
        ("Hello, nice to meet you!", "greeting"),
        ("Can you tell me a story about a dragon?", "question"),
        ("Tell me a joke.", "question"),
        ("No, wait, that is not what I asked about.", None),  # an apology may answer an objection
        ("I had a long day at work", None),
    ],
)
def test_answerable_acts(turn: str, act: str | None) -> None:
    assert answerable_act(turn) == act


def test_the_guard_is_on_for_the_embedded_model_only() -> None:
    config = load_config()
    assert uses_refusal_guard(config)
    openai = config.model_copy(update={"llm": config.llm.model_copy(update={"backend": "openai"})})
    assert not uses_refusal_guard(openai)


def test_what_an_answer_must_mention() -> None:
    config = load_config()
    assert mentions("name", config) == ("MIRA",)
    assert set(mentions("abilities", config)) == {"talk", "gesture", "arms", "weather", "time", "timers", "music"}
    assert "good evening" in mentions("greeting", config)
    assert mentions("question", config) == mentions("self", config) == ()


@pytest.mark.parametrize(
    ("text", "found"),
    [
        ("I'm Mira, nice to meet you.", True),  # any case
        ("I can set a timer for you.", True),  # "timers" in the singular
        ("I can do a lot.", False),
        ("Miracles happen.", False),  # whole words only
    ],
)
def test_mentions_are_whole_words(text: str, found: bool) -> None:
    assert mentions_any(text, ("MIRA", "timers")) is found
