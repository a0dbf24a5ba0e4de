"""Whether a reply states a fact: words, a number, or a value of a tool result rendered as it is spoken.

- A word fact ("Berlin", "how long") is found as a run of whole words, ignoring case, punctuation and
  accents ("Gymnopedie" is "Gymnopédie"; "can’t" is "can't"). "No." before a number is the word
  "number", as it is said: a title written "Gymnopédie No. 1" is spoken "Gymnopédie Number 1".
- A number fact (3, -2) is found when the reply states that number in digits or words ("3", "three",
  "minus two"; CORTEX's own reader of spoken numbers, `services/cortex/spoken_numbers.py`). A value
  with a fraction also matches its rounding: the robot says "4 degrees" for 3.6.
- A result fact (`{result: high_c}`) is rendered from the turn's tool result first: a number as above,
  text as words, a list as any one of its items; `as: duration` reads a value in seconds as any spoken
  duration ("five minutes", "300 seconds", "an hour and a half") in one sentence of the reply; `as: clock`
  reads "HH:MM" as its hour on a 12- or 24-hour dial and, unless it is on the hour, its minute ("2:05",
  "two oh five", "14:05"). Auto: by the value's type, and "HH:MM" strings as a clock.
- `{any: [...]}` holds when one of its facts does.
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from mira.evaluation.dialogue.cases import AnyFact, Fact, ResultFact
from mira.evaluation.dialogue.transcript import TurnTranscript
from services.cortex.spoken_numbers import duration_s, numbers_in

WORD = re.compile(r"[a-z0-9]+(?:'[a-z]+)*")
NUMBER_SIGN = re.compile(r"\bno\.\s*(?=\d)")  # "no. 1", in lower case
CLOCK = re.compile(r"^(\d{1,2}):(\d{2})$")
SENTENCE_END = re.compile(r"(?<=[.!?;])\s+")
DURATION_TOLERANCE_S = 0.5  # a duration is said in whole seconds at best


def words(text: str) -> list[str]:
    """Lower-case words without accents; an apostrophe inside a word stays ("can't", "o'clock")."""
    plain = unicodedata.normalize("NFKD", text.replace("’", "'")).encode("ascii", "ignore").decode()
    return WORD.findall(NUMBER_SIGN.sub("number ", plain.lower()))


def has_words(text: str, phrase: str) -> bool:
    wanted = words(phrase)
    return bool(wanted) and f" {' '.join(wanted)} " in f" {' '.join(words(text))} "


def states_number(text: str, value: float) -> bool:
    said = numbers_in(text)
    return value in said or float(round(value)) in said


def states_duration(text: str, seconds: float) -> bool:
    """Any one sentence of the reply (or all of it) states the duration: the rest may state others."""
    for part in (text, *SENTENCE_END.split(text)):
        said = duration_s(part)
        if said is not None and abs(said - seconds) <= DURATION_TOLERANCE_S:
            return True
    return False


def states_clock(text: str, clock: str) -> bool:
    match = CLOCK.match(clock.strip())
    if match is None:
        return has_words(text, clock)
    hour, minute = int(match[1]), int(match[2])
    hours = {hour, hour % 12 or 12} | ({0, 24} if hour == 0 else set())
    said = numbers_in(text)
    return bool(hours & said) and (minute == 0 or minute in said)


@dataclass(frozen=True)
class Judged:
    ok: bool
    shown: str  # the fact as it was looked for: "Berlin", "3 (high_c)", "one of: can't, cannot"


def judge(fact: Fact, text: str, turns: Sequence[TurnTranscript], index: int) -> Judged:
    """Whether `text`, the reply of turn `index` (0-based) of `turns`, states `fact`."""
    match fact:
        case AnyFact():
            judged = [judge(option, text, turns, index) for option in fact.any]
            return Judged(any(j.ok for j in judged), "one of: " + ", ".join(j.shown for j in judged))
        case ResultFact():
            return _judge_result(fact, text, turns, index)
        case str():
            return Judged(has_words(text, fact), fact)
        case _:
            return Judged(states_number(text, float(fact)), f"{fact:g}")


def _judge_result(fact: ResultFact, text: str, turns: Sequence[TurnTranscript], index: int) -> Judged:
    source = (fact.turn - 1) if fact.turn is not None else index
    where = f"{fact.result}" if source == index else f"{fact.result} of turn {source + 1}"
    value = turns[source].result(fact.result) if source < len(turns) else None
    if value is None:
        return Judged(False, f"{where} (no tool result has it)")
    ok, shown = _states_value(text, value, fact.render)
    return Judged(ok, f"{shown} ({where})")


def _states_value(text: str, value: Any, render: str) -> tuple[bool, str]:
    if render == "auto":
        if isinstance(value, list):
            judged = [_states_value(text, item, render) for item in value]
            return any(ok for ok, _ in judged), "one of: " + ", ".join(shown for _, shown in judged)
        if isinstance(value, int | float) and not isinstance(value, bool):
            render = "number"
        elif isinstance(value, str) and CLOCK.match(value.strip()):
            render = "clock"
        else:
            render = "text"
    if render in ("number", "duration"):
        try:
            number = float(value)
        except (TypeError, ValueError):
            return False, f"{value!r} (not a number)"
        if render == "duration":
            return states_duration(text, number), f"{number:g} s"
        return states_number(text, number), f"{number:g}"
    if render == "clock":
        return states_clock(text, str(value)), str(value)
    return has_words(text, str(value)), str(value)
