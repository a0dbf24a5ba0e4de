"""Keyword tool routing for a dialogue model without tool calls: arguments come from the request."""

from __future__ import annotations

import pytest

from mira_common.config import load_config
from services.cortex.tool_router import Call, Missing, ToolRouter, named_place, uses_keyword_routing

TOOLS = {"get_weather", "get_time", "play_music", "set_timer"}


@pytest.fixture
def router() -> ToolRouter:
    return ToolRouter(load_config().tools, TOOLS)


@pytest.fixture
def homeless_router() -> ToolRouter:
    """A robot without a configured home city."""
    tools = load_config().tools.model_copy(update={"home_city": None})
    return ToolRouter(tools, TOOLS)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("What's the weather like in Berlin?", Call("get_weather", {"day": "today", "city": "Berlin"})),
        # A city the offline data lacks is still the city asked about: never replaced by another one.
        ("What's the weather like in Madrid today?", Call("get_weather", {"day": "today", "city": "Madrid"})),
        ("Weather for New York tomorrow, please.", Call("get_weather", {"day": "tomorrow", "city": "New York"})),
        (
            "Will it be raining in san francisco tomorrow",
            Call("get_weather", {"day": "tomorrow", "city": "San Francisco"}),
        ),
        ("Is London weather nice?", Call("get_weather", {"day": "today", "city": "London"})),
        # No city: the home city's weather (the tool fills it in and the answer names it).
        ("will it be raining tomorrow", Call("get_weather", {"day": "tomorrow"})),
        ("What's the weather like in the morning?", Call("get_weather", {"day": "today"})),
        ("What time is it?", Call("get_time", {})),
        ("What time is it in Tokyo?", Call("get_time", {"timezone": "Tokyo"})),
        ("Set a timer for five minutes.", Call("set_timer", {"seconds": 300.0})),
        ("Set a timer for three minutes.", Call("set_timer", {"seconds": 180.0})),
        ("timer for 90 seconds please", Call("set_timer", {"seconds": 90.0})),
        ("Set a timer for an hour and a half.", Call("set_timer", {"seconds": 5400.0})),
        ("Set a timer for twenty-five minutes", Call("set_timer", {"seconds": 1500.0})),
        ("Can you play some jazz music?", Call("play_music", {"query": "jazz"})),
        ("Play some music.", Call("play_music", {"query": ""})),
        # A name from the music list is queried as the list spells it.
        ("Play something by Scott Joplin", Call("play_music", {"query": "Scott Joplin"})),
    ],
)
def test_a_tool_request_becomes_a_call_with_the_arguments_it_names(
    router: ToolRouter, text: str, expected: Call
) -> None:
    assert router.route(text) == expected


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        # Music named from the list, without "play": the title, the artist by surname, a title without its number.
        ("I'd love to hear Clair de Lune.", Call("play_music", {"query": "Clair de Lune"})),
        ("Put on some Debussy", Call("play_music", {"query": "Claude Debussy"})),
        ("Could you play Gymnopedie for me?", Call("play_music", {"query": "Gymnopédie No. 1"})),
        ("Play The Entertainer", Call("play_music", {"query": "The Entertainer"})),
        ("I'd like to listen to some jazz music", Call("play_music", {"query": "jazz"})),
        ("Can you put on a song?", Call("play_music", {"query": ""})),
        # Weather words with a place or a day, in a request.
        (
            "Is it going to rain in Berlin tomorrow? Should I take an umbrella?",
            Call("get_weather", {"day": "tomorrow", "city": "Berlin"}),
        ),
        ("Will it be cold in Beijing tomorrow?", Call("get_weather", {"day": "tomorrow", "city": "Beijing"})),
        ("Is it sunny in London today?", Call("get_weather", {"day": "today", "city": "London"})),
        ("Do I need an umbrella?", Call("get_weather", {"day": "today"})),
        # A reminder with a duration is a timer.
        ("Remind me to check the oven in ten minutes", Call("set_timer", {"seconds": 600.0})),
        ("Remind me in 2 minutes to check the oven.", Call("set_timer", {"seconds": 120.0})),
    ],
)
def test_requests_in_other_words_are_routed(router: ToolRouter, text: str, expected: Call) -> None:
    assert router.route(text) == expected


@pytest.mark.parametrize(
    "text",
    [
        "My coffee is cold.",  # a weather word without a place or a day
        "It was so hot today.",  # a day, but no request
        "Tell me a story about the rain.",
        "Remind me what you said.",  # a reminder without a duration
        "I'd love to hear a story.",  # a listening verb without music
        "I'd love to hear about Debussy.",  # about him, not his music
        "Let's play a game.",
        "Who wrote Clair de Lune?",  # a title, but no request to play it
    ],
)
def test_argument_keywords_without_an_argument_or_a_request_are_left_to_the_model(
    router: ToolRouter, text: str
) -> None:
    assert router.route(text) is None


LONDON_TODAY = Call("get_weather", {"day": "today", "city": "London"})
TIME_HERE = Call("get_time", {})


@pytest.mark.parametrize(
    ("previous", "text", "expected"),
    [
        (LONDON_TODAY, "And tomorrow?", Call("get_weather", {"day": "tomorrow", "city": "London"})),
        (LONDON_TODAY, "What about Paris?", Call("get_weather", {"day": "today", "city": "Paris"})),
        (LONDON_TODAY, "How about Beijing tomorrow?", Call("get_weather", {"day": "tomorrow", "city": "Beijing"})),
        (LONDON_TODAY, "And in San Francisco?", Call("get_weather", {"day": "today", "city": "San Francisco"})),
        (LONDON_TODAY, "Tomorrow?", Call("get_weather", {"day": "tomorrow", "city": "London"})),
        (
            LONDON_TODAY,
            "And what about Rio de Janeiro?",
            Call("get_weather", {"day": "today", "city": "Rio de Janeiro"}),
        ),
        (TIME_HERE, "And in Tokyo?", Call("get_time", {"timezone": "Tokyo"})),
        (TIME_HERE, "What about New York?", Call("get_time", {"timezone": "New York"})),
        (TIME_HERE, "Tokyo?", Call("get_time", {"timezone": "Tokyo"})),
        (
            Call("set_timer", {"seconds": 300.0}),
            "And another one for ten minutes?",
            Call("set_timer", {"seconds": 600.0}),
        ),
        (
            Call("play_music", {"query": "ragtime"}),
            "What about Debussy?",
            Call("play_music", {"query": "Claude Debussy"}),
        ),
        (Call("play_music", {"query": "ragtime"}), "How about jazz?", Call("play_music", {"query": "jazz"})),
    ],
)
def test_an_elliptical_follow_up_repeats_the_previous_call_with_what_it_names(
    router: ToolRouter, previous: Call, text: str, expected: Call
) -> None:
    assert router.route(text, previous=previous) == expected


@pytest.mark.parametrize(
    ("previous", "text"),
    [
        (LONDON_TODAY, "And you?"),  # names nothing the weather takes
        (LONDON_TODAY, "Is that cold?"),
        (LONDON_TODAY, "Thanks, that's great."),
        (LONDON_TODAY, "And then what happened to the dragon in the end?"),  # too long to lean on the last turn
        (LONDON_TODAY, "What did I just ask you?"),
        (TIME_HERE, "And tomorrow?"),  # the time tool takes no day
        (Call("play_music", {"query": "ragtime"}), "What song is this?"),
    ],
)
def test_turns_that_do_not_lean_on_the_previous_call_are_not_follow_ups(
    router: ToolRouter, previous: Call, text: str
) -> None:
    assert router.route(text, previous=previous) is None


def test_a_request_of_its_own_wins_over_a_follow_up(router: ToolRouter) -> None:
    assert router.route("And what time is it?", previous=LONDON_TODAY) == TIME_HERE


def test_a_timer_without_a_duration_is_asked_for(router: ToolRouter) -> None:
    assert router.route("Set a timer.") == Missing("set_timer", "seconds")
    assert router.route("Set a timer for me please") == Missing("set_timer", "seconds")


def test_the_weather_without_a_city_is_asked_for_when_there_is_no_home_city(homeless_router: ToolRouter) -> None:
    assert homeless_router.route("What's the weather tomorrow?") == Missing("get_weather", "city", {"day": "tomorrow"})
    assert homeless_router.route("What's the weather in Paris?") == Call(
        "get_weather", {"day": "today", "city": "Paris"}
    )


WEATHER_TOMORROW = Missing("get_weather", "city", {"day": "tomorrow"})


@pytest.mark.parametrize(
    ("asked", "answer", "expected"),
    [
        (Missing("set_timer", "seconds"), "Three minutes.", Call("set_timer", {"seconds": 180.0})),
        (Missing("set_timer", "seconds"), "For 90 seconds, please", Call("set_timer", {"seconds": 90.0})),
        (WEATHER_TOMORROW, "Madrid.", Call("get_weather", {"day": "tomorrow", "city": "Madrid"})),
        (WEATHER_TOMORROW, "In Rio de Janeiro", Call("get_weather", {"day": "tomorrow", "city": "Rio De Janeiro"})),
    ],
)
def test_the_answer_to_the_robots_question_completes_the_call(
    homeless_router: ToolRouter, asked: Missing, answer: str, expected: Call
) -> None:
    assert homeless_router.route(answer, asked) == expected


def test_a_turn_that_does_not_answer_the_question_is_not_taken_for_an_answer(homeless_router: ToolRouter) -> None:
    assert homeless_router.route("I had a long day at work", Missing("set_timer", "seconds")) is None
    assert homeless_router.route("Tell me about the moon", Missing("get_weather", "city")) is None
    # Another tool request wins over the pending question.
    assert homeless_router.route("What time is it?", Missing("set_timer", "seconds")) == Call("get_time", {})


@pytest.mark.parametrize(
    ("text", "place"),
    [
        ("How's the weather in Paris tomorrow?", "Paris"),
        ("the weather in New York, tomorrow", "New York"),
        ("what's it like at the moment", None),
        ("weather for tomorrow", None),
        ("weather in general", None),
    ],
)
def test_a_place_is_what_follows_in_for_or_at(text: str, place: str | None) -> None:
    assert named_place(text) == place


@pytest.mark.parametrize(
    "text", ["Hello, who are you?", "I had a long day at work", "Tell me about time travel", "Let's play a game"]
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


@pytest.mark.parametrize(
    "update",
    [{"follow_up_openers": ("And",)}, {"follow_up_openers": ("",)}, {"argument_keywords": {"play_music": ("",)}}],
)
def test_routing_phrases_are_validated(update: dict[str, object]) -> None:
    from pydantic import ValidationError

    from mira_common.config import ToolsConfig

    with pytest.raises(ValidationError):
        ToolsConfig.model_validate(load_config().tools.model_dump() | update)
