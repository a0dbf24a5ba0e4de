"""Elliptical follow-ups: the fragment that leans on the previous turn, and a name in it."""

from __future__ import annotations

import pytest

from services.cortex.follow_up import Fragment, fragment, proper_name

OPENERS = ("and", "what about", "how about")


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("And tomorrow?", Fragment("tomorrow", opened=True)),
        ("What about Paris?", Fragment("Paris", opened=True)),
        ("And what about New York tomorrow?", Fragment("New York tomorrow", opened=True)),  # openers in a row
        ("How about in Tokyo?", Fragment("in Tokyo", opened=True)),
        ("In Tokyo?", Fragment("In Tokyo", opened=False)),  # a bare phrase
        ("Tomorrow.", Fragment("Tomorrow", opened=False)),
    ],
)
def test_the_fragment_is_the_turn_without_its_openers(text: str, expected: Fragment) -> None:
    assert fragment(text, OPENERS, max_words=6) == expected


@pytest.mark.parametrize(
    "text",
    [
        "And then the dragon flew all the way over the mountains.",  # a sentence of its own
        "Can you tell me a story about a dragon?",
        "And",  # nothing after the opener
        "",
    ],
)
def test_a_turn_that_stands_on_its_own_has_no_fragment(text: str) -> None:
    assert fragment(text, OPENERS, max_words=6) is None


def test_an_opener_is_a_whole_word() -> None:
    assert fragment("Andrew?", OPENERS, max_words=6) == Fragment("Andrew", opened=False)


@pytest.mark.parametrize(
    ("text", "name"),
    [
        ("Paris", "Paris"),
        ("New York tomorrow", "New York"),
        ("Rio de Janeiro", "Rio de Janeiro"),
        ("the weather in Buenos Aires", "Buenos Aires"),
        ("you", None),
        ("I", None),  # a pronoun is no place
        ("a story", None),
        ("Paris de", "Paris"),
    ],
)
def test_a_proper_name_is_a_run_of_capitalised_words(text: str, name: str | None) -> None:
    assert proper_name(text, {"i", "you", "tomorrow", "the"}) == name
