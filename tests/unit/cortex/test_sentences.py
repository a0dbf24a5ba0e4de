"""Sentence splitting for incremental TTS: chunking never changes the sentences, and none runs on."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from services.cortex.sentences import SentenceSplitter
from tests.unit.cortex.test_cues import chunked

MAX_CHARS = 60
words = st.lists(
    st.sampled_from(["Hello", "there", "Dr.", "Smith", "3.5", "is", "fine.", "What?", "yes!", "J.", "a,", "end…"]),
    max_size=40,
).map(" ".join)


def split(chunks: list[str]) -> list[str]:
    splitter = SentenceSplitter(MAX_CHARS)
    return [s for chunk in chunks for s in splitter.feed(chunk)] + splitter.flush()


@given(words, st.data())
def test_chunking_never_changes_the_sentences(text: str, data: st.DataObject) -> None:
    sentences = split(data.draw(chunked(text)))
    assert sentences == split([text])
    assert " ".join(sentences).split() == text.split()  # nothing lost, nothing added
    assert all(len(s) <= MAX_CHARS for s in sentences)


def test_sentence_ends_and_abbreviations() -> None:
    assert split(["Hello the", "re! Dr. Smith said 3.5 is fine. Wh", "at about J. Doe?"]) == [
        "Hello there!",
        "Dr. Smith said 3.5 is fine.",
        "What about J. Doe?",
    ]


def test_a_run_on_sentence_is_cut_at_a_clause() -> None:
    text = "We walked along the river, past the old mill and the bakery, and then we kept going until night"
    assert split([text]) == ["We walked along the river, past the old mill and the bakery,", text[61:]]


def first_pieces(text: str, first_words: int = 5) -> tuple[list[str], bool]:
    splitter = SentenceSplitter(MAX_CHARS * 3, first_words)
    pieces = [piece for word in text.split(" ") for piece in splitter.feed(word + " ")] + splitter.flush()
    return pieces, splitter.first_is_partial


@given(words, st.data())
def test_an_early_first_piece_never_changes_the_words_and_chunking_never_changes_the_pieces(
    text: str, data: st.DataObject
) -> None:
    def pieces(chunks: list[str]) -> list[str]:
        splitter = SentenceSplitter(MAX_CHARS, first_words=3)
        return [s for chunk in chunks for s in splitter.feed(chunk)] + splitter.flush()

    assert pieces(data.draw(chunked(text))) == pieces([text])
    assert " ".join(pieces([text])).split() == text.split()


@pytest.mark.parametrize(
    ("text", "first", "partial"),
    [
        ("It is usually cloudy in Berlin this month, a little above freezing.", "It is usually cloudy in Berlin", True),
        ("As I was saying, the moon is far away.", "As I was saying,", True),  # a clause comes first
        ("Hello! It is lovely to meet you.", "Hello!", False),  # a short sentence is its own first piece
        # Never inside a number, never after a word that cannot end a phrase:
        ("The moon is about three hundred eighty thousand kilometres away. It turns.", None, False),
        ("Sure thing I can help you with that right away.", "Sure thing I can help you", True),
        # No phrase boundary a few words on: any boundary after a content word outside a number will do.
        (
            "Red green blue cyan magenta yellow black white pink gold grey brown.",
            "Red green blue cyan magenta yellow black white pink gold",
            True,
        ),
        (
            "Once upon a time a small green dragon lived on a mountain.",
            "Once upon a time a small green dragon lived",
            True,
        ),
    ],
)
def test_the_first_piece_leaves_at_a_clause_or_a_phrase(text: str, first: str | None, partial: bool) -> None:
    pieces, first_is_partial = first_pieces(text)
    whole_sentence = SentenceSplitter(MAX_CHARS * 3).feed(text + " ")[0]
    assert pieces[0] == (first or whole_sentence)
    assert first_is_partial == partial


def test_only_the_first_piece_is_early() -> None:
    pieces, _ = first_pieces("It is cloudy in Berlin today. Tomorrow it will rain in the morning, then clear up.")
    assert pieces == ["It is cloudy in Berlin today.", "Tomorrow it will rain in the morning, then clear up."]


def test_a_sentence_too_long_is_cut_even_when_its_end_arrives_in_the_same_chunk() -> None:
    text = "Hello " * 10 + "fine. Hello"  # 65 characters to the full stop (found by hypothesis)
    assert split([text]) == split([text[:61], text[61:]]) == ["Hello " * 9 + "Hello", "fine.", "Hello"]
