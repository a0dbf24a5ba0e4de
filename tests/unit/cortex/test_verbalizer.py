"""The verbalizer: one sentence per tool result with its key facts, and the check that a reply states them."""

from __future__ import annotations

from datetime import UTC, datetime

import pytest

from mira_common.config import load_config
from services.cortex.tools import ToolRegistry
from services.cortex.verbalizer import Statement, ask, combine, states, timer_done, verbalize

AFTER_MIDNIGHT_UTC = datetime(2026, 12, 22, 23, 27, tzinfo=UTC)  # Berlin: Wednesday 00:27


@pytest.fixture
def registry() -> ToolRegistry:
    return ToolRegistry(load_config().tools, lambda: AFTER_MIDNIGHT_UTC)


def said(registry: ToolRegistry, name: str, arguments: dict) -> Statement:
    return verbalize(name, arguments, registry.call(name, arguments))


def test_weather_says_the_city_the_condition_and_both_temperatures(registry: ToolRegistry) -> None:
    statement = said(registry, "get_weather", {"city": "Berlin", "day": "today"})
    assert statement.sentence == ("Today in Berlin it is usually cloudy, between minus 1 and 4 degrees.")
    assert states(statement.sentence, statement)
    tomorrow = said(registry, "get_weather", {"city": "San Francisco", "day": "tomorrow"})
    assert tomorrow.sentence.startswith("Tomorrow in San Francisco it is usually rainy, between 8 and 14 degrees")


def test_weather_for_a_city_without_data_says_so_and_names_no_other_weather(registry: ToolRegistry) -> None:
    statement = said(registry, "get_weather", {"city": "Madrid", "day": "today"})
    assert statement.sentence == (
        "I could not get the weather for Madrid: I only have weather data for Beijing, Berlin, London and "
        "San Francisco."
    )
    assert statement.failed and "degree" not in statement.sentence


def test_time_says_the_hour_and_minute_on_a_12_hour_clock_with_the_day(registry: ToolRegistry) -> None:
    statement = said(registry, "get_time", {})
    assert statement.sentence == "It is 12:27 a.m., on Wednesday."
    tokyo = said(registry, "get_time", {"timezone": "Tokyo"})
    assert tokyo.sentence == "In Tokyo it is 8:27 a.m., on Wednesday."
    unknown = said(registry, "get_time", {"timezone": "Springfield"})
    assert unknown.sentence == "I do not know the time zone of Springfield."


def test_a_full_hour_is_read_as_oclock() -> None:
    result = {"time": "15:00", "weekday": "Friday", "date": "2026-12-18", "timezone": "Europe/Berlin"}
    assert verbalize("get_time", {}, result).sentence == "It is 3 p.m., on Friday."


@pytest.mark.parametrize(
    ("seconds", "sentence"),
    [
        (180, "Your timer is set for three minutes."),
        (90, "Your timer is set for one minute and thirty seconds."),
        (5400, "Your timer is set for one hour and thirty minutes."),
    ],
)
def test_timer_says_the_duration_in_words(registry: ToolRegistry, seconds: int, sentence: str) -> None:
    statement = said(registry, "set_timer", {"seconds": seconds})
    assert statement.sentence == sentence and states(sentence, statement)


def test_timer_failures_and_the_timer_going_off(registry: ToolRegistry) -> None:
    statement = said(registry, "set_timer", {"seconds": 10**6})
    assert statement.sentence == "I could not set that timer: I can only set timers of up to twenty-four hours."
    assert timer_done("tea", 180) == "Your tea timer for three minutes is done."
    assert timer_done("timer", 60) == "Your timer for one minute is done."


def test_music_says_what_plays_or_what_it_has_instead(registry: ToolRegistry) -> None:
    assert said(registry, "play_music", {"query": "joplin"}).sentence == "Now playing The Entertainer by Scott Joplin."
    jazz = said(registry, "play_music", {"query": "jazz"})
    assert jazz.sentence == "I have no jazz in my music list, but I can play Gymnopédie Number 1 or Clair de Lune."
    satie = said(registry, "play_music", {"query": "satie"})
    assert satie.sentence == "Now playing Gymnopédie Number 1 by Erik Satie."  # espeak reads "No. 1" as "no one"
    assert states("Here is Gymnopédie Number 1.", satie)


def test_an_unknown_tool_failure_is_still_a_sentence() -> None:
    assert verbalize("launch", {}, {"error": "unknown tool"}).sentence == "I could not do that just now."


def test_questions_for_missing_arguments() -> None:
    assert ask("set_timer", "seconds") == "For how long?"
    assert ask("get_weather", "city") == "For which city?"


# --- fact containment ---------------------------------------------------------------------------------------

WEATHER = Statement("…", ("Berlin",), (frozenset({4}), frozenset({-1})))
MIDNIGHT = Statement("…", numbers=(frozenset({0, 12, 24}), frozenset({27})))
THREE_MINUTES = Statement("…", seconds=(180.0,))


@pytest.mark.parametrize(
    ("reply", "statement", "expected"),
    [
        ("In Berlin it will be cloudy, 4 degrees, minus 1 at night.", WEATHER, True),
        ("Berlin: four degrees by day and minus one at night.", WEATHER, True),
        ("Berlin: between -1 and 4.", WEATHER, True),
        ("I'm sorry, no.", WEATHER, False),
        ("It is cloudy in Berlin, about 4 degrees.", WEATHER, False),  # the low is missing
        ("In Munich it is 4 degrees and minus 1 at night.", WEATHER, False),  # another city
        ("It is 12:27.", MIDNIGHT, True),
        ("It's twelve twenty-seven at night.", MIDNIGHT, True),
        ("It is 00:27.", MIDNIGHT, True),
        ("2026-12-23", MIDNIGHT, False),
        ("Your timer is set for three minutes.", THREE_MINUTES, True),
        ("Timer set: 180 seconds.", THREE_MINUTES, True),
        ("Three.", THREE_MINUTES, False),
        ("Your timer is set for thirty minutes.", THREE_MINUTES, False),
    ],
)
def test_a_reply_states_a_result_only_with_all_its_key_facts(reply: str, statement: Statement, expected: bool) -> None:
    assert states(reply, statement) is expected


def test_a_failure_must_be_stated_as_one() -> None:
    failure = Statement("…", ("Madrid",), failed=True)
    assert states("Sorry, I have no weather data for Madrid.", failure)
    assert not states("Madrid is sunny and warm today.", failure)


def test_one_rounds_results_are_stated_together() -> None:
    both = combine([WEATHER, THREE_MINUTES])
    assert states("Berlin: 4 degrees, minus 1 at night. Your timer runs for three minutes.", both)
    assert not states("Berlin: 4 degrees, minus 1 at night.", both)


def test_minutes_below_ten_are_read_as_oh() -> None:
    result = {"time": "02:01", "weekday": "Tuesday", "date": "2026-12-22", "timezone": "Europe/Berlin"}
    statement = verbalize("get_time", {}, result)
    assert statement.sentence == "It is 2 oh 1 a.m., on Tuesday."  # espeak reads "2:01" as "two zero one"
    assert states(statement.sentence, statement)
