"""`mira eval turn`: the labelled set's parts, and the whole evaluation on a few synthesized sentences."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from mira.cli import build_parser
from mira.evaluation.turn.beat import ends_sentence, speech_runs, word_before
from mira.evaluation.turn.command import evaluate_turn
from mira.evaluation.turn.sentences import Sentence, sentences
from mira.evaluation.turn.synthetic import HESITATION_MS, hesitation_ms
from mira.evaluation.turn.words import Word
from mira_common.config import MiraConfig, VadConfig
from services.cortex.end_of_turn import transcript_is_complete

FEW = 4  # sentences, spoken by Piper: 8 pauses
METHODS = ("silence", "smart_turn", "transcript")


@pytest.fixture(scope="module")
def evaluated(tmp_path_factory: pytest.TempPathFactory) -> tuple[str, dict[str, Any]]:
    cache = tmp_path_factory.mktemp("turn-eval")
    return evaluate_turn(MiraConfig(), sentences()[:FEW], ("piper",), None, cache)


def test_every_sentence_has_one_cut_between_words() -> None:
    for sentence in sentences():
        assert 0 < sentence.cut_after < len(sentence.words)
    assert len(sentences()) >= 40
    assert Sentence.parse("Tell me | more.") == Sentence("Tell me more.", 2)
    for marked in ("No mark here.", "| At the start.", "At the end |"):
        with pytest.raises(ValueError, match="marks the cut"):
            Sentence.parse(marked)


def test_hesitations_spread_over_their_range() -> None:
    lengths = [hesitation_ms(i) for i in range(50)]
    assert HESITATION_MS[0] <= min(lengths) and max(lengths) <= HESITATION_MS[1]
    assert np.histogram(lengths, bins=4, range=HESITATION_MS)[0].min() >= 10  # every quarter of the range is used


def test_speech_runs_close_below_the_end_threshold_and_drop_blips() -> None:
    vad = VadConfig(start_threshold=0.5, end_threshold=0.35, min_speech_ms=64.0)
    probabilities = [0.1, 0.9, 0.4, 0.9, 0.2, 0.2, 0.8, 0.1, 0.1, 0.9, 0.9, 0.9]
    # 0.4 keeps the first run open; the lone 0.8 (32 ms) is a blip; the last run reaches the end.
    assert speech_runs(probabilities, vad) == [(1, 4), (9, 12)]


def test_a_beat_pause_is_labelled_by_the_word_before_it() -> None:
    words = [Word("I", 0.0, 0.2), Word("was", 0.2, 0.5), Word("tired.", 0.5, 1.0), Word("So", 1.6, 1.8)]
    assert word_before(words, 1.1) == 2 and ends_sentence(words[2])
    assert word_before(words, 0.6) == 1 and not ends_sentence(words[1])
    assert word_before(words, 0.05) is None
    assert ends_sentence(Word('"Really?"', 0.0, 1.0))


@pytest.mark.parametrize(
    ("text", "complete"),
    [
        ("What is the weather like in Berlin?", True),
        ("Can you tell me what the...", False),
        ("Can you tell me what the", False),
        ("I would like to.", False),
        ("Thank you so much for", False),
        ("How many?", True),
        ("", False),
        ("I was thinking, maybe", False),  # punctuated, and not ended as a sentence
        ("below", False),  # whisper leaves a fragment it is unsure of unpunctuated: wait
        ("tell me about", False),
    ],
)
def test_the_transcript_rule(text: str, complete: bool) -> None:
    assert transcript_is_complete(text) is complete


def test_the_command_line_parses() -> None:
    args = build_parser().parse_args(["eval", "turn", "--sentences", "3", "--no-beat", "--json"])
    assert args.sentences == 3 and args.no_beat and args.json


def test_the_report_has_a_row_per_source_and_method(evaluated: tuple[str, dict[str, Any]]) -> None:
    table, report = evaluated
    json.dumps(report)  # what --json prints
    assert report["pauses_per_source"] == {"piper": 2 * FEW}
    assert [(row["source"], row["method"]) for row in report["rows"]] == [("piper", m) for m in METHODS]
    for row in report["rows"]:
        assert row["incomplete"] == row["complete"] == FEW
        assert 0 <= row["false_cutoffs"] <= FEW and row["false_cutoff_rate"] == round(row["false_cutoffs"] / FEW, 3)
        assert row["missed"] == 0  # a synthetic complete utterance is followed by silence that lasts
        assert re.search(rf"^piper +{row['method']} ", table, re.MULTILINE)
    assert len(report["pauses"]) == 2 * FEW


def test_each_method_ends_when_it_says(evaluated: tuple[str, dict[str, Any]]) -> None:
    _, report = evaluated
    settings = report["settings"]
    for pause in report["pauses"]:
        assert pause["silence"]["end_ms"] == settings["silence_ms"]
        # Smart Turn is asked at the pause; the transcript rule judges the pause's own decode, begun at its first
        # silent chunk (32 ms), so it ends the turn at pause_ms or when that decode is done.
        answered_at = {
            "smart_turn": lambda ms: settings["pause_ms"] + ms,
            "transcript": lambda ms: max(settings["pause_ms"], 32 + ms),
        }
        for name, answered in answered_at.items():
            decision = pause[name]
            if decision["verdict"] == "complete":
                assert decision["end_ms"] == pytest.approx(answered(decision["inference_ms"]), abs=0.2)
            else:
                assert decision["end_ms"] == settings["max_silence_ms"]
        smart_turn = pause["smart_turn"]
        assert (smart_turn["probability"] >= settings["complete_threshold"]) is (smart_turn["verdict"] == "complete")


def test_false_cutoffs_follow_the_real_pause_lengths(evaluated: tuple[str, dict[str, Any]]) -> None:
    """What holds on these four sentences. Smart Turn is not among the better ones here: it hears most of Piper's
    cut sentences as finished (on the whole set it cuts off fewer than silence, mostly by chance; docs/latency.md)."""
    _, report = evaluated
    rows = {row["method"]: row for row in report["rows"]}
    hesitations = [p["length_ms"] for p in report["pauses"] if not p["complete"]]
    assert rows["silence"]["false_cutoffs"] == sum(length >= report["settings"]["silence_ms"] for length in hesitations)
    # whisper writes "…the..." for speech that stops mid-sentence, and the rule waits.
    assert rows["transcript"]["false_cutoffs"] < rows["silence"]["false_cutoffs"]


def test_the_cache_makes_a_second_run_equal(evaluated: tuple[str, dict[str, Any]], tmp_path: Path) -> None:
    _, report = evaluated
    again = evaluate_turn(MiraConfig(), sentences()[:1], ("piper",), tmp_path / "absent-beat", tmp_path)[1]
    first = [p for p in report["pauses"] if p["item"].startswith("piper-00")]
    assert [p["smart_turn"]["probability"] for p in again["pauses"]] == [p["smart_turn"]["probability"] for p in first]
    assert again["notes"] == [f"BEAT skipped: {tmp_path / 'absent-beat'} does not exist"]
