"""The demo's content checks on hand-made client events: what the words played of a reply said."""

from __future__ import annotations

from typing import Any

import pytest

from mira.conversation import DEMO_SCRIPT, DRAGON_STORY, GREETING, WEATHER_IN_BERLIN
from mira.heard import played
from mira.reply_content import ReplyContent, check_content
from services.cortex.verbalizer import say_weather

BERLIN = {"city": "Berlin", "day": "today", "condition": "cloudy", "high_c": 4, "low_c": -1, "source": "normals"}


def reply(*sentences: str, tool: dict[str, Any] | None = None, s_per_char: float = 0.05) -> list[dict[str, Any]]:
    """One response's client events: its tool call (announced, then with the result), its words, one
    `tts_segment` per sentence, each sentence's audio `s_per_char` seconds a character."""
    events: list[dict[str, Any]] = []
    if tool is not None:
        events.append({"type": "tool_call", "name": "get_weather", "arguments": {"city": "Berlin"}, "result": None})
        events.append({"type": "tool_call", "name": "get_weather", "arguments": {"city": "Berlin"}, "result": tool})
    audio_ms = 0.0
    for index, sentence in enumerate(sentences):
        events.append({"type": "text_delta", "text": sentence + " "})
        events.append({"type": "tts_segment", "segment": index, "text": sentence, "audio_ms": audio_ms})
        audio_ms += len(sentence) * s_per_char * 1e3
    return events


def audio_s(events: list[dict[str, Any]]) -> float:
    segments = [e for e in events if e["type"] == "tts_segment"]
    return segments[-1]["audio_ms"] / 1e3 + len(segments[-1]["text"]) * 0.05 if segments else 0.0


def all_played(content: ReplyContent, events: list[dict[str, Any]]):
    return check_content(content, events, audio_s(events), audio_s(events))


def test_the_script_checks_the_words_of_the_greeting_the_weather_and_the_story() -> None:
    contents = {turn.name: turn.content for turn in DEMO_SCRIPT if turn.content is not None}
    assert contents == {"greeting": GREETING, "tool request": WEATHER_IN_BERLIN, "long answer": DRAGON_STORY}


# --- the weather ---------------------------------------------------------------------------------------


def test_the_verbalizers_weather_sentence_states_every_fact() -> None:
    sentence = say_weather({"city": "Berlin"}, BERLIN).sentence  # what the demo's robot says
    check = all_played(WEATHER_IN_BERLIN, reply(sentence, tool=BERLIN))
    assert check.ok, check.what
    assert check.what == (
        "said the weather: Berlin, 4 (high_c), -1 (low_c), cloudy (condition) — in the 13 of 13 words played"
    )


def test_temperatures_in_words_count() -> None:
    events = reply("Berlin is cloudy today.", "The high is four degrees and the low minus one.", tool=BERLIN)
    assert all_played(WEATHER_IN_BERLIN, events).ok


def test_a_weather_reply_without_numbers_fails() -> None:
    check = all_played(WEATHER_IN_BERLIN, reply("Today in Berlin it is usually cloudy.", tool=BERLIN))
    assert not check.ok
    assert check.what == (
        "said the weather: missing 4 (high_c); -1 (low_c) — in the 7 of 7 words played: "
        "'Today in Berlin it is usually cloudy.'"
    )


def test_a_low_said_without_its_sign_is_another_number() -> None:
    events = reply("In Berlin it is cloudy, with a high of 4 degrees and a low of 1 degree.", tool=BERLIN)
    assert "missing -1 (low_c)" in all_played(WEATHER_IN_BERLIN, events).what


def test_the_temperatures_must_be_the_tools_not_any() -> None:
    events = reply("In Berlin it is cloudy, with a high of 12 degrees and a low of 3.", tool=BERLIN)
    assert not all_played(WEATHER_IN_BERLIN, events).ok


def test_without_a_tool_result_there_is_nothing_to_state() -> None:
    check = all_played(WEATHER_IN_BERLIN, reply("Today in Berlin it is cloudy, 4 degrees, low of minus 1."))
    assert not check.ok and "high_c (no tool result has it)" in check.what


def test_facts_received_but_never_played_were_not_said() -> None:
    """A stop during the first sentence: the client had the temperatures' sentence, the listener never heard it."""
    events = reply("Berlin is cloudy today.", "The high is 4 degrees and the low minus 1 degree.", tool=BERLIN)
    check = check_content(WEATHER_IN_BERLIN, events, 0.9, audio_s(events))
    assert not check.ok
    assert "missing 4 (high_c); -1 (low_c)" in check.what and "in the 3 of 15 words played" in check.what


# --- the story and the greeting ---------------------------------------------------------------------------


def test_a_story_that_mentions_its_subject_passes() -> None:
    events = reply("Once upon a time there was a dragon who loved to bake bread.", "Every night she lit the oven.")
    check = check_content(DRAGON_STORY, events, 3.6, audio_s(events))  # stopped in the second sentence
    assert check.ok
    assert check.what == "said a story about a dragon, not a bare refusal: dragon — in the 15 of 19 words played"


@pytest.mark.parametrize(
    ("said", "problem"),
    [
        ("I'm sorry, I can't do that.", "missing one of: dragon, dragons, a bare refusal"),
        ("Sorry, no.", "a bare refusal"),
        ("Sorry, no dragons.", None),  # names the subject: not bare, whatever it says of it
        ("Once upon a time there was a little fox who lived in the woods.", "missing one of: dragon, dragons —"),
    ],
)
def test_a_story_must_be_no_bare_refusal_and_on_its_subject(said: str, problem: str | None) -> None:
    check = all_played(DRAGON_STORY, reply(said))
    assert check.ok if problem is None else not check.ok and problem in check.what


def test_a_story_that_was_never_played_fails() -> None:
    check = check_content(DRAGON_STORY, reply("A dragon lived on a hill."), 0.0, 1.25)
    assert not check.ok
    assert check.what == "said a story about a dragon, not a bare refusal: none of the reply's 6 words was played"


@pytest.mark.parametrize(
    ("said", "ok", "shown"),
    [
        ("Hello, nice to meet you.", True, "said a greeting: hello — in the 5 of 5 words played"),
        ("It's very nice to meet you.", True, "said a greeting: nice to meet you — in the 6 of 6 words played"),
        ("The moon is far away.", False, "said a greeting: missing one of: hello, hi,"),
    ],
)
def test_the_greeting_must_greet(said: str, ok: bool, shown: str) -> None:
    check = all_played(GREETING, reply(said))
    assert check.ok is ok and check.what.startswith(shown)


def test_a_fact_the_case_file_could_not_hold_fails_at_once() -> None:
    with pytest.raises(ValueError):
        ReplyContent("the weather", ({"reslt": "high_c"},))
    with pytest.raises(ValueError, match="turn 2"):
        ReplyContent("the weather", ({"result": "high_c", "turn": 2},))


def test_the_words_played_are_those_under_the_playhead_as_written() -> None:
    segments = [e for e in reply("Mercury is the closest planet.", "Venus is hot.") if e["type"] == "tts_segment"]
    assert played(segments, 0.8, 2.15) == "Mercury is the"  # "closest" (characters 15–21) not yet heard in full
    assert played(segments, 1.8, 2.15) == "Mercury is the closest planet. Venus"
    assert played(segments, 2.15, 2.15) == "Mercury is the closest planet. Venus is hot."
    assert played([], 0.0, 0.0) == ""
