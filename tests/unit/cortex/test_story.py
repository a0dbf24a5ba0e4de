"""A request for a story, and the opening the controller asks the reply to start with."""

from __future__ import annotations

import pytest

from services.cortex.commands import Generate
from services.cortex.story import asks_for_story
from tests.unit.cortex.scripted import Harness, ScriptedModel


@pytest.mark.parametrize(
    "said",
    [
        "Tell me a story.",
        "Can you tell me a story about a dragon?",
        "Tell me a short bedtime story.",
        "Could you read me a fairy tale?",
        "Do you know any good stories?",
        "Make up a tale about a brave mouse.",
        "I'd love a funny story about a cat.",
    ],
)
def test_requests_for_a_story_are_recognised(said: str) -> None:
    assert asks_for_story(said)


@pytest.mark.parametrize(
    "said",
    [
        "That's a long story.",
        "What is the weather like?",
        "My story is boring, I work in an office.",
        "Tell me the time.",
    ],
)
def test_other_turns_are_not_story_requests(said: str) -> None:
    assert not asks_for_story(said)


def test_a_story_request_asks_for_the_story_opening_and_its_retry_keeps_it() -> None:
    model = ScriptedModel(["<motion:speak> I'm sorry, I can't.", "<motion:speak> Once upon a time, a fox sang."])
    harness = Harness(model=model)
    harness.type(0.0, "Tell me a story about a fox.")
    harness.run(12.0)
    first, retry = (g.request for _, g in harness.commands(Generate, 1))
    assert first.opening == retry.opening == harness.config.dialogue.story_opening == "Once upon a time"


def test_other_turns_ask_for_no_opening() -> None:
    harness = Harness(model=ScriptedModel(["<motion:speak> I like the rain."]))
    harness.type(0.0, "What do you think of the rain?")
    harness.run(6.0)
    assert [g.request.opening for _, g in harness.commands(Generate, 1)] == [""]
