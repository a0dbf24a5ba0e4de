"""Sentence splitting for incremental TTS: chunking never changes the sentences, and none runs on."""

from __future__ import annotations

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
