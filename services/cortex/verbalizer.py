"""What the robot says about a tool's result: one short sentence per result, with its key facts.

Deterministic, one function per tool, written for a TTS voice ("between minus 1 and 4 degrees", "12:27 a.m.",
"2 oh 1 p.m.", "three minutes"; heard back through espeak-ng and whisper by `mira eval speech`). Each returns a
`Statement`: the sentence, and the facts a reply must contain to state the same result (`states`): the
city, the temperatures, the hour and minute, the duration, the title. A failed call gets an honest
sentence ("I could not get the weather for Madrid: …"), never another city's weather. Also here: the
question for a missing argument, and the timer going off.

Who speaks the sentence is the controller's policy (`tools.result_speech`): the verbalizer itself, or
the dialogue model with this sentence as the fallback when its first sentence misses the facts.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

from mira_common.config import ToolsConfig
from services.cortex.spoken_numbers import duration_s, numbers_in, say_duration, tokens

NEGATIONS = {"no", "not", "cannot", "can't", "couldn't", "don't", "unable", "sorry", "only"}
QUESTIONS = {("set_timer", "seconds"): "For how long?", ("get_weather", "city"): "For which city?"}


@dataclass(frozen=True)
class Statement:
    sentence: str
    names: tuple[str, ...] = ()  # words a reply must contain: a city, a title
    numbers: tuple[frozenset[float], ...] = ()  # a reply must state one value of each (the hour as 0, 12 or 24)
    seconds: tuple[float, ...] = ()  # durations a reply must state
    failed: bool = False  # a failed call: a reply must also say that it failed


def speaks_tool_results(config: ToolsConfig, keyword_routing: bool) -> bool:
    """The verbalizer words tool results itself (auto: where keyword routing stands in for a model that cannot
    call tools, since such a model cannot read a result reliably either)."""
    return config.result_speech == "verbalizer" or (config.result_speech == "auto" and keyword_routing)


def states(text: str, statement: Statement) -> bool:
    """Whether `text` states the statement's facts: every name, one value of each number, every duration."""
    words = " ".join(tokens(text))
    if any(" ".join(tokens(name)) not in words for name in statement.names):
        return False
    found = numbers_in(text)
    if any(not (alternatives & found) for alternatives in statement.numbers):
        return False
    said = duration_s(text)
    if statement.seconds and (said is None or abs(said - sum(statement.seconds)) > 0.5):
        return False
    return not statement.failed or bool(NEGATIONS & set(words.split()))


def combine(statements: Iterable[Statement]) -> Statement:
    """The statements of one round's tool calls, as one."""
    parts = list(statements)
    return Statement(
        " ".join(s.sentence for s in parts),
        tuple(n for s in parts for n in s.names),
        tuple(n for s in parts for n in s.numbers),
        tuple(d for s in parts for d in s.seconds),
        any(s.failed for s in parts),
    )


def verbalize(name: str, arguments: dict[str, Any], result: dict[str, Any]) -> Statement:
    match name:
        case "get_weather":
            return say_weather(arguments, result)
        case "get_time":
            return say_time(arguments, result)
        case "set_timer":
            return say_timer(arguments, result)
        case "play_music":
            return say_music(arguments, result)
        case _:
            return Statement("I could not do that just now.", failed=True) if "error" in result else Statement("Done.")


def ask(name: str, argument: str) -> str:
    """The question for a tool request that lacks a required argument."""
    return QUESTIONS.get((name, argument), "Could you tell me a little more?")


def timer_done(label: str, seconds: float) -> str:
    what = "Your timer" if label == "timer" else f"Your {label} timer"
    return f"{what} for {say_duration(seconds)} is done."


# --- one function per tool ---------------------------------------------------------------------------------


def _degrees(celsius: float) -> str:
    value = round(celsius)
    return f"minus {-value}" if value < 0 else f"{value}"


def _listing(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def say_weather(arguments: dict[str, Any], result: dict[str, Any]) -> Statement:
    if "error" in result:
        city = arguments.get("city")
        known = _listing(list(result.get("cities", []))) if result.get("cities") else ""
        where = f" for {city}" if city else ""
        only = f": I only have weather data for {known}" if known else ""
        return Statement(f"I could not get the weather{where}{only}.", (city,) if city else (), failed=True)
    city, high, low = result["city"], round(result["high_c"]), round(result["low_c"])
    day = "Tomorrow" if result.get("day") == "tomorrow" else "Today"
    # "usually": the offline tool reports climate normals, not a forecast, and says so. "Between 3 and 9
    # degrees": said as "with a high of 9 degrees", espeak's "of 9" came back from whisper as "of high in the
    # breeze" (mira eval speech); a range keeps the numbers apart from the words around them.
    unit = "degree" if high == 1 and low in (0, 1) else "degrees"
    span = f"around {_degrees(high)} {unit}" if high == low else f"between {_degrees(low)} and {_degrees(high)} {unit}"
    sentence = f"{day} in {city} it is usually {result['condition']}, {span}."
    return Statement(sentence, (city,), (frozenset({high}), frozenset({low})))


def say_time(arguments: dict[str, Any], result: dict[str, Any]) -> Statement:
    asked = arguments.get("timezone")
    place = str(asked).rsplit("/", 1)[-1].replace("_", " ") if asked else None
    if "error" in result:
        where = f"the time zone of {place}" if place else "the time"
        return Statement(f"I do not know {where}.", (place,) if place else (), failed=True)
    hour, minute = (int(part) for part in result["time"].split(":"))
    twelve = hour % 12 or 12
    # A 12-hour clock with a.m. or p.m., as a voice assistant says it: "at night" and "in the afternoon" after
    # espeak's minutes came back from whisper as "at the height" and "for the 18th afternoon" (mira eval speech);
    # "2:01" is "two oh one", as people say it, where espeak reads "two zero one".
    noon = "a.m." if hour < 12 else "p.m."
    if minute == 0:
        clock = f"{twelve} {noon}"
    elif minute < 10:
        clock = f"{twelve} oh {minute} {noon}"
    else:
        clock = f"{twelve}:{minute:02d} {noon}"
    opening = f"In {place} it is" if place else "It is"
    sentence = f"{opening} {clock}, on {result['weekday']}."
    hours = frozenset({hour, twelve} | ({24} if hour == 0 else set()))
    numbers = (hours,) if minute == 0 else (hours, frozenset({minute}))
    return Statement(sentence, numbers=numbers)


def say_timer(arguments: dict[str, Any], result: dict[str, Any]) -> Statement:
    if "error" in result:
        limit = result.get("max_seconds")
        up_to = f": I can only set timers of up to {say_duration(limit)}" if limit else ""
        return Statement(f"I could not set that timer{up_to}.", failed=True)
    seconds = float(result["seconds"])
    label = result.get("timer", "timer")
    what = "Your timer" if label == "timer" else f"Your {label} timer"
    return Statement(f"{what} is set for {say_duration(seconds)}.", seconds=(seconds,))


def _title(title: str) -> str:
    """A title as it is said: espeak reads "Gymnopédie No. 1" as "no one"."""
    return re.sub(r"\bNo\.\s*(?=\d)", "Number ", title)


def say_music(arguments: dict[str, Any], result: dict[str, Any]) -> Statement:
    if "error" in result:
        query = arguments.get("query") or "that"
        available = [_title(title) for title in result.get("available", [])[:2]]
        offer = f", but I can play {' or '.join(available)}" if available else ""
        return Statement(f"I have no {query} in my music list{offer}.", failed=True)
    title, artist = _title(result["playing"]), result.get("artist")
    by = f" by {artist}" if artist else ""
    return Statement(f"Now playing {title}{by}.", (title,))
