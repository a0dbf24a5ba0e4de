"""Continuations that keep every word: after an ignored interruption the robot says the bridge phrase, then
exactly what it had not said yet, from the word that was playing when the gate stopped it."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import pytest

from mira_common.config import load_config
from mira_common.protocol.bridge import BridgeOpen
from mira_common.protocol.client import CueEvent, Decision, DecisionEvent, ResponseStart, TextDelta, TtsSegment
from mira_common.protocol.rosco import CoSpeechOpen
from mira_common.tracing import EventName
from services.cortex.commands import Generate, Synthesize
from services.cortex.continuation import resume_index
from tests.unit.cortex.scripted import VAD_CHUNK_S, Harness, ScriptedModel, ScriptedTts

SECONDS_PER_CHAR = 0.05
CHUNK_S = 0.01
THRESHOLD_S = load_config().interruption.threshold_ms / 1000
GATE_DELAY_S = math.ceil(THRESHOLD_S / VAD_CHUNK_S) * VAD_CHUNK_S  # speech onset → the VAD chunk that fires the gate

SENTENCES = (
    "Mercury is the closest planet to the sun.",
    "Venus is the hottest planet of all, hotter even than Mercury.",
    "Earth is our home, and Mars is the red planet beside it.",
)
BODY = " ".join(SENTENCES)
BYSTANDER = "Just sent the location to them"


@dataclass
class EvenTts(ScriptedTts):
    """Speech at an even rate per character: the playhead's share of a sentence is the share of its characters."""

    sample_rate_hz: int = 16_000  # a whole number of samples per chunk: the audio lasts exactly what is computed
    chunk_s: float = CHUNK_S

    def synthesize(self, text: str) -> Iterator[bytes]:
        for _ in range(round(len(text) * SECONDS_PER_CHAR / self.chunk_s)):
            yield bytes(2 * round(self.sample_rate_hz * self.chunk_s))


def chunked(text: str, size: int = 5) -> list[str]:
    return [text[i : i + size] for i in range(0, len(text), size)]


def sentence_s(sentence: str) -> float:
    return round(len(sentence) * SECONDS_PER_CHAR / CHUNK_S) * CHUNK_S


def word_at(sentence: int, word: str) -> int:
    """Where `word` of SENTENCES[sentence] begins in BODY."""
    return len(" ".join(SENTENCES[:sentence])) + (1 if sentence else 0) + SENTENCES[sentence].index(word)


def bystander(harness: Harness, response_id: int, into_s: float) -> int:
    """A bystander's remark that trips the gate when the response's audio has played `into_s` seconds."""
    while response_id not in harness.players:
        harness.run(harness.now + 0.05)
    return harness.say(harness.players[response_id].started + into_s - GATE_DELAY_S, 1.4, BYSTANDER)


def ignored(harness: Harness, utterance: int) -> None:
    verdict = next(d for _, d in harness.commands(DecisionEvent) if d.utterance_id == utterance)
    assert verdict.decision is Decision.IGNORE


def interrupted(sentence: int, word: str, *later_replies: str, bridge: str = "As I was saying,", **options) -> Harness:
    """The robot says BODY; a bystander's remark trips the gate while `word` of `sentence` plays, and is IGNOREd."""
    resume = options.pop("resume", "word")
    generation = options.pop("generation", "auto")
    # Whole sentences from the first (no early first piece): the expectations below count sentences.
    dialogue = {"continuation_bridge": bridge, "continuation_resume": resume, "first_piece_words": 0}
    config = load_config(dialogue={**dialogue, "continuation_generation": generation})
    model = ScriptedModel([chunked("<motion:speak> " + BODY), *(chunked(reply) for reply in later_replies)])
    harness = Harness(config=config, model=model, tts=EvenTts(), report_interval_s=0.01, **options)
    harness.type(0.0, "Tell me about the planets")
    middle = SENTENCES[sentence].index(word) + len(word) / 2
    utterance = bystander(harness, 1, sum(sentence_s(s) for s in SENTENCES[:sentence]) + middle * SECONDS_PER_CHAR)
    harness.run(40.0)
    ((_, abort), *_) = harness.traces(EventName.EARLY_BARGE_IN_ABORT)
    assert abort.response_id == 1
    ignored(harness, utterance)
    return harness


def continuation(harness: Harness) -> tuple[str, str]:
    """Response 2's words as the client got them, and as TTS spoke them."""
    assert harness.first(ResponseStart, 2)[1].continuation
    client = "".join(delta.text for _, delta in harness.commands(TextDelta, 2))
    spoken = " ".join(command.text for _, command in harness.commands(Synthesize, 2))
    return client, spoken


@pytest.mark.parametrize(
    ("sentence", "word", "bridge"),
    [
        (0, "closest", "As I was saying,"),  # in the first sentence
        (0, "sun.", "As I was saying,"),  # the first sentence's last word
        (1, "hottest", "As I was saying,"),  # mid-reply
        (1, "hotter", ""),  # no bridge phrase configured
        (2, "Mars", "As I was saying,"),  # in the last sentence
    ],
)
def test_the_continuation_is_the_bridge_then_every_word_not_yet_heard(sentence: int, word: str, bridge: str) -> None:
    harness = interrupted(sentence, word, bridge=bridge)
    expected = " ".join(part for part in (bridge, BODY[word_at(sentence, word) :]) if part)
    assert continuation(harness) == (expected, expected)
    assert len(harness.model.requests) == 1  # the model had finished: nothing is regenerated
    before = BODY[: word_at(sentence, word)].strip()
    assert [m.content for m in harness.controller.history.messages if m.interrupted] == ([before] if before else [])
    assert harness.controller.history.messages[-1].content == expected  # what it said, once complete
    assert harness.first(TtsSegment, 2)[1].text == harness.first(Synthesize, 2)[1].text


@pytest.mark.parametrize(
    ("sentence", "word", "resumes_at"),
    [(1, "hottest", "Venus"), (1, "Mercury", "hotter"), (2, "Mars", "and"), (2, "Earth", "Earth")],
)
def test_resuming_at_the_clause_backs_up_to_its_start(sentence: int, word: str, resumes_at: str) -> None:
    harness = interrupted(sentence, word, resume="clause")
    expected = "As I was saying, " + BODY[word_at(sentence, resumes_at) :]
    assert continuation(harness) == (expected, expected)


def test_interrupted_while_generating_it_says_the_rest_so_far_and_the_model_writes_only_what_follows() -> None:
    after = "<motion:speak> planet of all, hotter even than Mercury."
    harness = interrupted(0, "closest", after, token_interval_s=0.25)  # the model writes slower than it is spoken
    written = "".join(delta.text for _, delta in harness.commands(TextDelta, 1))  # whole words (the loop guard's)
    assert BODY.startswith(written) and len(SENTENCES[0]) < len(written) < len(BODY), "abort mid-generation"
    remainder = written[word_at(0, "closest") :]
    assert remainder == "closest planet to the sun. Venus is the hottest"  # a sentence not finished yet, too
    expected = f"As I was saying, {remainder} planet of all, hotter even than Mercury."
    assert continuation(harness) == (expected, expected)
    request = next(g.request for _, g in harness.commands(Generate, 2))
    assert request.continuation and request.cues == ("speak",)
    # The embedded model writes the reply so far again (held to it by its grammar) and goes on from there.
    assert request.prefix == written and request.messages[-1].role == "assistant"


def test_a_model_without_a_grammar_is_told_what_it_is_already_saying() -> None:
    after = "<motion:speak> planet of all, hotter even than Mercury."
    harness = interrupted(0, "closest", after, token_interval_s=0.25, generation="instruction")
    request = next(g.request for _, g in harness.commands(Generate, 2))
    remainder = "closest planet to the sun. Venus is the hottest"
    assert not request.prefix and f'"{remainder}"' in request.messages[-1].content


def test_a_continuation_cut_off_in_its_bridge_phrase_is_continued_with_the_bridge_said_once() -> None:
    bridge = "As I was saying,"
    config = load_config(dialogue={"continuation_bridge": bridge})
    model = ScriptedModel([chunked("<motion:speak> " + BODY)])
    harness = Harness(config=config, model=model, tts=EvenTts(), report_interval_s=0.01)
    harness.type(0.0, "Tell me about the planets")
    first = bystander(harness, 1, sentence_s(SENTENCES[0]) + (SENTENCES[1].index("hottest") + 3.5) * SECONDS_PER_CHAR)
    second = bystander(harness, 2, (bridge.index("saying,") + 3.5) * SECONDS_PER_CHAR)  # "As I was" heard
    harness.run(60.0)
    ignored(harness, first)
    ignored(harness, second)
    assert [t.response_id for _, t in harness.traces(EventName.EARLY_BARGE_IN_ABORT)] == [1, 2]
    expected = f"{bridge} {BODY[word_at(1, 'hottest') :]}"
    assert "".join(delta.text for _, delta in harness.commands(TextDelta, 3)) == expected
    assert harness.first(ResponseStart, 3)[1].continuation


def test_the_continuation_reopens_motion_under_its_own_response_id() -> None:
    harness = interrupted(1, "hottest")
    assert harness.first(CueEvent, 2)[1].cue == "speak"
    assert harness.first(BridgeOpen, 2) and harness.first(CoSpeechOpen, 2)
    ((_, start),) = [(t, s) for t, s in harness.traces(EventName.RESPONSE_START) if s.response_id == 2]
    assert start.attrs["continuation_of"] == 1
    assert harness.controller.counters["continuations"] == 1


def test_the_client_learns_each_sentence_and_where_its_audio_begins() -> None:
    harness = interrupted(2, "Mars")
    segments = [(s.segment, s.text, s.audio_ms) for _, s in harness.commands(TtsSegment, 1)]
    offsets = [round(sum(sentence_s(s) for s in SENTENCES[:i]) * 1e3, 1) for i in range(3)]
    assert segments == list(zip(range(3), SENTENCES, offsets, strict=True))


@pytest.mark.parametrize(
    ("share", "word", "clause"),
    [(0.0, "One", "One"), (0.3, "three,", "One"), (0.5, "four", "four"), (0.99, "six.", "four"), (1.0, "", "")],
)
def test_the_playhead_share_maps_to_the_word_being_heard(share: float, word: str, clause: str) -> None:
    text = "One two three, four five six."
    assert text[resume_index(text, share, "word") :].startswith(word)
    assert text[resume_index(text, share, "clause") :].startswith(clause)
    assert resume_index(text, 1.0, "word") == len(text)
