"""Numbers and durations as people say them, and as a TTS voice reads them well.

Reading: "three minutes", "90 seconds", "an hour and a half", "half an hour", "twenty-five minutes",
"two hours and 30 minutes" (a request's timer, or a reply that states one); every number in a text,
digits or words, with "minus" and a leading "-" (a reply that states a temperature or a time). Writing: a
duration in words ("one hour and thirty minutes"), since a timer confirmed as "5400 seconds" is no
confirmation a person can check. Text is matched in lower case, word by word.
"""

from __future__ import annotations

import re

UNITS = {
    "zero": 0, "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8, "nine": 9,
    "ten": 10, "eleven": 11, "twelve": 12, "thirteen": 13, "fourteen": 14, "fifteen": 15, "sixteen": 16,
    "seventeen": 17, "eighteen": 18, "nineteen": 19,
}  # fmt: skip
TENS = {"twenty": 20, "thirty": 30, "forty": 40, "fifty": 50, "sixty": 60, "seventy": 70, "eighty": 80, "ninety": 90}
WORD_VALUES = UNITS | TENS
UNIT_S = {
    "second": 1.0, "seconds": 1.0, "sec": 1.0, "secs": 1.0,
    "minute": 60.0, "minutes": 60.0, "min": 60.0, "mins": 60.0,
    "hour": 3600.0, "hours": 3600.0, "hr": 3600.0, "hrs": 3600.0,
}  # fmt: skip
DIGITS = re.compile(r"-?\d+(?:\.\d+)?")
# A "-" is a sign only where no word or digit precedes it: "-1" is minus one, "5-5" two fives.
TOKEN = re.compile(r"(?<!\w)-\d+(?:\.\d+)?|\d+(?:\.\d+)?|[a-z']+")


def tokens(text: str) -> list[str]:
    """Lower-case words and numbers: "twenty-five" is two words, "12:27" two numbers, "-1" one."""
    return TOKEN.findall(text.lower())


def _number(words: list[str], i: int) -> tuple[float | None, int]:
    """A number starting at words[i] (digits, or a number word run like "twenty five"), and where it ends."""
    if i >= len(words):
        return None, i
    word = words[i]
    if DIGITS.fullmatch(word):
        return float(word), i + 1
    if word in TENS:
        if i + 1 < len(words) and words[i + 1] in UNITS and 0 < UNITS[words[i + 1]] < 10:
            return float(TENS[word] + UNITS[words[i + 1]]), i + 2
        return float(TENS[word]), i + 1
    if word in UNITS:
        return float(UNITS[word]), i + 1
    return None, i


def numbers_in(text: str) -> set[float]:
    """Every number the text states: digits or words, negative after "minus" or a "-" sign."""
    words = tokens(text)
    found: set[float] = set()
    i = 0
    while i < len(words):
        negative = words[i] == "minus"
        value, end = _number(words, i + 1 if negative else i)
        if value is None:
            i += 1
            continue
        found.add(-value if negative else value)
        i = end
    return found


def _amount(words: list[str], i: int) -> tuple[float | None, int]:
    """How many of a unit: a number, "a"/"an" (one), "half a"/"half an", each optionally "and a half"."""
    if words[i : i + 2] in (["half", "a"], ["half", "an"]):
        return 0.5, i + 2
    value, end = (1.0, i + 1) if words[i] in ("a", "an") else _number(words, i)
    if value is not None and words[end : end + 3] == ["and", "a", "half"]:
        return value + 0.5, end + 3
    return value, end


def duration_s(text: str) -> float | None:
    """The duration a text states, in seconds (the sum of its parts), or None when it states none."""
    words = tokens(text)
    total, found, i = 0.0, False, 0
    while i < len(words):
        amount, end = _amount(words, i)
        if amount is None or end >= len(words) or words[end] not in UNIT_S:
            i += 1
            continue
        unit = UNIT_S[words[end]]
        end += 1
        if words[end : end + 3] == ["and", "a", "half"]:  # "an hour and a half"
            amount, end = amount + 0.5, end + 3
        total, found, i = total + amount * unit, True, end
    return total if found else None


def number_words(n: int) -> str:
    """0–99 in words ("twenty-five"), larger numbers as digits (a TTS voice reads those well)."""
    if n < 20:
        return next(word for word, value in UNITS.items() if value == n)
    if n < 100:
        tens = next(word for word, value in TENS.items() if value == n - n % 10)
        return tens if n % 10 == 0 else f"{tens}-{number_words(n % 10)}"
    return str(n)


def say_duration(seconds: float) -> str:
    """A duration in words, largest unit first: "three minutes", "one hour and thirty minutes"."""
    whole = round(seconds)
    if whole < 1:
        return f"{seconds:g} seconds"
    parts = []
    for unit, size in (("hour", 3600), ("minute", 60), ("second", 1)):
        count, whole = divmod(whole, size)
        if count:
            parts.append(f"{number_words(count)} {unit}{'s' if count != 1 else ''}")
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]
