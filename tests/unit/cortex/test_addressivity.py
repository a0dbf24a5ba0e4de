"""The addressivity classifier: its corpus, its held-out split, the shipped weights, the learned arbiter."""

from __future__ import annotations

import json
from collections import Counter

import numpy as np
import pytest

from mira.cli import main
from mira_common.config import load_config
from mira_common.paths import repo_root
from mira_common.protocol.client import Decision
from models.addressivity.configuration import AddressivityConfig
from models.addressivity.corpus import CATEGORIES, RULE_CATEGORIES, build_corpus
from models.addressivity.features import Featurizer, Heard
from models.addressivity.modeling import AddressivityModel
from models.addressivity.train import addressed, heard, learnable, split_wordings
from services.cortex.arbiter import TurnContext
from services.cortex.backends import build_arbiter

CONFIG = load_config()
MODEL = AddressivityModel.load(repo_root() / CONFIG.arbiter.learned_model)
CORPUS = build_corpus(MODEL.config.corpus_seed, MODEL.config.per_wording)


def test_the_corpus_is_the_same_under_a_seed_and_labels_each_category_one_way() -> None:
    assert build_corpus(MODEL.config.corpus_seed, MODEL.config.per_wording) == CORPUS
    assert build_corpus(MODEL.config.corpus_seed + 1, MODEL.config.per_wording) != CORPUS
    assert {e.category for e in CORPUS} == set(CATEGORIES)
    for example in CORPUS:
        playing, decision = CATEGORIES[example.category]
        assert (example.playing, example.decision) == (playing, decision), example
    families = Counter(e.category for e in {(e.category, e.wording): e for e in CORPUS}.values())
    assert min(families.values()) >= 4, families  # enough ways of saying each to hold some out
    assert len(CORPUS) >= 5000


def test_no_wording_is_on_both_sides_of_the_split_and_every_category_is_tested() -> None:
    cases = learnable(CORPUS)
    assert not {e.category for e in cases} & set(RULE_CATEGORIES)
    kept, test = split_wordings(cases, MODEL.config.test_share, MODEL.config.split_seed)
    assert not {e.wording for e in kept} & {e.wording for e in test}
    assert {e.category for e in test} == {e.category for e in cases}
    assert 0.15 < len(test) / len(cases) < 0.4


def test_the_shipped_weights_are_this_code_s_and_report_what_they_score() -> None:
    assert MODEL.config == AddressivityConfig()  # retrain (`mira train addressivity`) when the features change
    _, test = split_wordings(learnable(CORPUS), MODEL.config.test_share, MODEL.config.split_seed)
    p = MODEL.probabilities([heard(e) for e in test])
    accuracy = float(np.mean([(q >= 0.5) == addressed(e) for q, e in zip(p, test, strict=True)]))
    assert accuracy == pytest.approx(MODEL.report["test_accuracy"], abs=1e-3)
    assert accuracy >= 0.8  # on wordings never trained on; the keyword rules score 0.61 here


def test_saved_weights_load_back_to_the_same_probabilities(tmp_path) -> None:
    MODEL.save(tmp_path)
    again = AddressivityModel.load(tmp_path)
    sample = [heard(e) for e in CORPUS[::97]]
    np.testing.assert_allclose(again.probabilities(sample), MODEL.probabilities(sample), rtol=1e-6)
    assert again.report == MODEL.report
    with pytest.raises(FileNotFoundError, match="mira train addressivity"):
        AddressivityModel.load(tmp_path / "absent")


def test_the_same_words_are_different_features_while_the_robot_speaks() -> None:
    featurizer = Featurizer(MODEL.config)
    speaking, silent = featurizer.transform([Heard("can you help", True, "", ()), Heard("can you help", False, "", ())])
    assert speaking.nnz and silent.nnz
    assert set(speaking.indices) != set(silent.indices)


@pytest.mark.parametrize(
    ("transcript", "playing", "expected"),
    [
        ("Could you grab the plates from the cupboard, please?", True, Decision.IGNORE),
        ("Sorry, I can't talk right now, I'll call you back later.", True, Decision.IGNORE),
        ("Hmm, what's the tallest mountain in Africa?", False, Decision.REPLY),
        ("That is not what I asked, I wanted a story about a dog.", True, Decision.INTERRUPT_AND_REPLY),
        ("Can you make it shorter?", True, Decision.INTERRUPT_AND_REPLY),
    ],
)
def test_the_learned_arbiter_decides_by_whom_speech_is_meant_for(
    transcript: str, playing: bool, expected: Decision
) -> None:
    arbiter = build_arbiter(CONFIG)
    assert CONFIG.arbiter.backend == "learned"
    robot = "Here is a story about a lighthouse cat" if playing else ""
    verdict = arbiter.decide(TurnContext(transcript, playing, robot))
    assert verdict.decision is expected, verdict
    assert verdict.rule is None  # the classifier decided, not a rule


def test_mira_eval_arbiter_prints_held_out_and_rule_accuracy(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["eval", "arbiter", "--backend", "learned", "--json"]) == 0
    report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    learned = report["backends"]["learned"]
    assert learned["rules"]["accuracy"] == 1.0
    assert learned["held_out"]["n"] == report["cases"]["held_out"] > 2000
    assert learned["held_out"]["accuracy"] >= 0.8
    assert set(learned["held_out"]["by_category"]) == set(CATEGORIES) - set(RULE_CATEGORIES)
    assert learned["held_out"]["latency_ms"]["p99"] < 10
