"""The demo's continuation check: what the client's listener heard, and whether the continuation said the rest."""

from __future__ import annotations

import pytest

from mira.heard import Heard, continuity, heard

SENTENCES = ("Mercury is the closest planet to the sun.", "Venus is the hottest planet of all.")
REPLY = " ".join(SENTENCES)
# 2.05 s for the first sentence, 1.75 s for the second: an even 0.05 s per character.
SEGMENTS = [
    {"segment": 0, "text": SENTENCES[0], "audio_ms": 0.0},
    {"segment": 1, "text": SENTENCES[1], "audio_ms": 2050.0},
]
RECEIVED_S = 2.05 + 1.75


@pytest.mark.parametrize(
    ("played_s", "expected"),
    [
        (0.0, Heard(0, 0)),
        (0.8, Heard(3, 0)),  # in "closest" (characters 15–21): "Mercury is the" heard
        (2.06, Heard(8, 0)),  # just into the second sentence: a lagging server may still resume in the first
        (2.8, Heard(11, 8)),  # in "hottest": "Venus is the" heard too
        (RECEIVED_S, Heard(15, 8)),
    ],
)
def test_the_playhead_tells_the_words_heard(played_s: float, expected: Heard) -> None:
    assert heard(SEGMENTS, played_s, RECEIVED_S) == expected


def test_text_not_synthesized_yet_was_not_heard() -> None:
    assert heard(SEGMENTS[:1], 2.05, 2.05) == Heard(8, 0)


@pytest.mark.parametrize(
    ("continued", "ok"),
    [
        ("As I was saying, hottest planet of all.", True),
        ("As I was saying, the hottest planet of all.", True),  # a word heard in part, said again
        ("As I was saying, Venus is the hottest planet of all.", True),  # from its clause's start
        ("As I was saying, hottest planet of all. And Mars is red.", True),  # the model's words after it
        ("As I was saying, planet of all.", False),  # "hottest" skipped
        ("As I was saying, hottest planet of our system.", False),  # a paraphrase
        ("Hottest planet of all.", False),  # no bridge
        ("As I was saying, the sun. Venus is the hottest planet of all.", False),  # repeats the sentence before
    ],
)
def test_the_continuation_must_be_the_bridge_and_every_word_not_heard(continued: str, ok: bool) -> None:
    listener = heard(SEGMENTS, 2.8, RECEIVED_S)
    assert continuity(REPLY, continued, "As I was saying,", listener).ok is ok


def test_without_a_bridge_the_continuation_is_the_remainder_alone() -> None:
    listener = heard(SEGMENTS, 2.8, RECEIVED_S)
    assert continuity(REPLY, "hottest planet of all.", "", listener).ok


def test_a_reply_without_audio_was_not_heard() -> None:
    assert heard([], 0.0, 0.0) == Heard(0, 0)
