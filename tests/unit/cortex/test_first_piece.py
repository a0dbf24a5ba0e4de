"""A reply starts speaking at its first clause or phrase, and a screened first sentence is still judged whole."""

from __future__ import annotations

from mira_common.config import load_config
from services.cortex.commands import Synthesize
from tests.unit.cortex.scripted import Harness, ScriptedModel


def words(reply: str) -> list[str]:
    """The reply as the model streams it: a word at a time."""
    return [f"{word} " for word in reply.split()]


def synthesized(harness: Harness, response_id: int) -> list[tuple[float, str]]:
    return [(t, command.text) for t, command in harness.commands(Synthesize, response_id)]


def test_the_first_piece_goes_to_tts_before_its_sentence_is_written() -> None:
    reply = "<motion:speak> It is usually cloudy in Berlin this month, a little above freezing."

    def spoken(first_piece_words: int) -> list[tuple[float, str]]:
        config = load_config(dialogue={"first_piece_words": first_piece_words})
        harness = Harness(config=config, model=ScriptedModel([words(reply)]), token_interval_s=0.05)
        harness.type(0.0, "What is Berlin like in winter?")  # a question: its first sentence is screened
        harness.run(10.0)
        return synthesized(harness, 1)

    (early_at, first), (_, rest) = spoken(5)
    assert (first, rest) == ("It is usually cloudy in Berlin", "this month, a little above freezing.")
    ((whole_at, whole),) = spoken(0)
    assert whole == f"{first} {rest}"
    assert whole_at - early_at > 4 * 0.05  # the sentence ended five words after the piece left


def test_a_first_piece_that_fails_its_screen_is_judged_with_the_rest_of_its_sentence() -> None:
    # Asked its name, the reply must name the robot: "Well," alone does not, the whole sentence does.
    harness = Harness(model=ScriptedModel([words("<motion:speak> Well, my name is MIRA. I am a robot.")]))
    harness.type(0.0, "What is your name?")
    harness.run(10.0)
    assert [text for _, text in synthesized(harness, 1)] == ["Well, my name is MIRA.", "I am a robot."]
    assert harness.controller.counters["introductions"] == 0


def test_a_first_piece_that_opens_a_bare_refusal_is_never_spoken() -> None:
    harness = Harness(model=ScriptedModel([words("<motion:speak> I'm sorry, I can't do that.")]))
    harness.type(0.0, "Tell me a story about a dragon.")
    harness.run(10.0)
    spoken = " ".join(text for _, text in synthesized(harness, 1))
    assert "sorry" not in spoken.lower()
    assert harness.controller.counters["bare_refusal_retries"] == 1
