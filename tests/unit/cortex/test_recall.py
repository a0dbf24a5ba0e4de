"""Questions about the last turn: what it named must be in the answer, else the turn is said back."""

from __future__ import annotations

import pytest

from mira_common.config import load_config
from services.cortex.dialogue import ChatMessage, ToolCallRequest
from services.cortex.recall import Recollection, proper_names, recall, recall_target, topics
from services.cortex.verbalizer import Statement
from tests.unit.cortex.scripted import Harness, ScriptedModel
from tests.unit.cortex.test_grounded_replies import chunked, spoken

DIALOGUE = load_config().dialogue


@pytest.mark.parametrize(
    ("text", "target"),
    [
        ("What did I just ask you?", "user"),
        ("what did i say", "user"),
        ("What was my last question?", "user"),
        ("What did you just say?", "assistant"),
        ("What was your answer?", "assistant"),
        ("What did you do today?", None),
        ("What should I ask you?", None),
    ],
)
def test_questions_about_the_last_turn(text: str, target: str | None) -> None:
    assert recall_target(text) == target


def test_proper_names_are_capitalised_words_inside_a_sentence() -> None:
    text = "What's the weather in San Francisco? Tell MIRA. I'm asking for Alex."
    assert proper_names(text, {"mira"}) == ["San", "Francisco", "Alex"]


WEATHER_TURN = (
    ChatMessage("user", "What's the weather in beijing?"),  # a transcript without capitals
    ChatMessage(
        "assistant", tool_calls=(ToolCallRequest("routed-1", "get_weather", {"day": "today", "city": "Beijing"}),)
    ),
    ChatMessage("tool", '{"city": "Beijing"}', tool_call_id="routed-1"),
    ChatMessage("assistant", "Today in Beijing it is usually sunny.", cue="speak"),
)


def test_the_topic_is_the_other_content_words() -> None:
    assert topics("What's the weather like in Beijing today?", ["Beijing"]) == ("weather", "today")
    assert topics("Set a timer for 10 minutes, please.", []) == ("timer", "minutes")


def test_the_statement_is_the_turn_said_back_with_what_it_named() -> None:
    assert recall("What did I just ask you?", WEATHER_TURN, DIALOGUE, "MIRA") == Recollection(
        Statement("You asked me: What's the weather in beijing?", ("Beijing",)), ("weather",)
    )
    assert recall("What did you just say?", WEATHER_TURN, DIALOGUE, "MIRA") == Recollection(
        Statement("I said: Today in Beijing it is usually sunny.", ("Beijing",)), ()
    )


def test_a_turn_that_named_nothing_is_left_to_the_model() -> None:
    earlier = (ChatMessage("user", "How are you?"), ChatMessage("assistant", "I'm fine, thanks."))
    assert recall("What did I just ask you?", earlier, DIALOGUE, "MIRA") is None
    assert recall("Tell me about Paris.", WEATHER_TURN, DIALOGUE, "MIRA") is None


# --- the controller ------------------------------------------------------------------------------------------


def weather_then(follow_up: str, reply: str) -> tuple[Harness, ScriptedModel]:
    model = ScriptedModel([chunked(reply)])
    harness = Harness(model=model, keyword_tools=True)
    harness.type(0.0, "What's the weather in Beijing?")
    harness.run(8.0)
    harness.type(8.0, follow_up)
    harness.run(20.0)
    return harness, model


@pytest.mark.parametrize(
    "reply",
    [
        "<motion:speak> You asked for the weather. Nice!",  # the city lost
        "<motion:speak> Today I said it is today in Beijing. It was sunny.",  # the weather lost
    ],
)
def test_an_answer_that_loses_what_was_asked_is_replaced_by_the_request_said_back(reply: str) -> None:
    harness, model = weather_then("What did I just ask you?", reply)
    assert len(model.requests) == 1  # the model had its turn
    assert spoken(harness, 2) == "You asked me: What's the weather in Beijing?"
    assert harness.controller.counters["recall_said_back"] == 1


def test_an_answer_that_names_it_is_spoken() -> None:
    harness, _ = weather_then("What did I just ask you?", "<motion:speak> You asked about the weather in Beijing.")
    assert spoken(harness, 2) == "You asked about the weather in Beijing."
    assert harness.controller.counters["recall_said_back"] == 0


def test_the_model_sees_the_request_and_the_spoken_answer() -> None:
    from services.cortex.backends.llm import plain_messages

    _, model = weather_then("What did I just ask you?", "<motion:speak> You asked about Beijing.")
    prompt = plain_messages(model.requests[0])
    assert [m["role"] for m in prompt[1:]] == ["user", "assistant", "user"]
    assert prompt[2]["content"].endswith("Today in Beijing it is usually sunny, between minus 7 and 3 degrees.")
