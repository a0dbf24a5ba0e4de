"""Numbers and durations in words and digits, read and written."""

from __future__ import annotations

import pytest

from services.cortex.spoken_numbers import duration_s, number_words, numbers_in, say_duration


@pytest.mark.parametrize(
    ("text", "seconds"),
    [
        ("three minutes", 180.0),
        ("Set a timer for 90 seconds.", 90.0),
        ("an hour and a half", 5400.0),
        ("one and a half hours", 5400.0),
        ("half an hour", 1800.0),
        ("a minute and a half", 90.0),
        ("twenty-five minutes", 1500.0),
        ("two hours and 30 minutes", 9000.0),
        ("for 10 min please", 600.0),
        ("1.5 hours", 5400.0),
        ("set a timer", None),
        ("for ten", None),
        ("a timer for me", None),
    ],
)
def test_durations_are_read_from_words_and_digits(text: str, seconds: float | None) -> None:
    assert duration_s(text) == seconds


def test_numbers_are_read_from_words_digits_and_signs() -> None:
    assert numbers_in("It is 4 degrees, a low of minus 1, or -3.") == {4.0, -1.0, -3.0}
    assert numbers_in("twelve twenty-seven") == {12.0, 27.0}
    assert numbers_in("12:27") == {12.0, 27.0}
    assert numbers_in("5-5-5") == {5.0}  # a dash between digits is no minus sign
    assert numbers_in("no numbers here") == set()


@pytest.mark.parametrize(
    ("seconds", "words"),
    [
        (1, "one second"),
        (45, "forty-five seconds"),
        (180, "three minutes"),
        (90, "one minute and thirty seconds"),
        (3661, "one hour, one minute and one second"),
        (86400, "twenty-four hours"),
    ],
)
def test_durations_are_written_in_words(seconds: float, words: str) -> None:
    assert say_duration(seconds) == words
    assert duration_s(words) == seconds  # and read back


def test_number_words() -> None:
    assert [number_words(n) for n in (0, 13, 20, 21, 99, 120)] == [
        "zero",
        "thirteen",
        "twenty",
        "twenty-one",
        "ninety-nine",
        "120",
    ]
