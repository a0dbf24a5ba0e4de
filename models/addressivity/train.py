"""Fit the addressivity classifier on the corpus, holding out whole wording families for the report.

The split is by wording (`Example.wording`), per category: a test transcript's template was never seen in
training, so the report says how the model does on ways of saying things it has not met, not on new fillings of
known sentences. C is chosen on validation wordings carved from the training ones; the test wordings are scored
once, at the end. The deterministic rules' categories (fillers, backchannels, stop commands, the wake word, the
robot's own echo) never reach the classifier, so it is neither trained nor scored on them.
"""

from __future__ import annotations

import math
import time
from collections import defaultdict
from collections.abc import Sequence
from typing import Any

import numpy as np
from sklearn.linear_model import LogisticRegression

from models.addressivity.configuration import AddressivityConfig
from models.addressivity.corpus import RULE_CATEGORIES, Example, build_corpus
from models.addressivity.features import Featurizer, Heard
from models.addressivity.modeling import AddressivityModel


def heard(example: Example) -> Heard:
    return Heard(example.transcript, example.playing, example.robot_utterance, example.history)


def addressed(example: Example) -> bool:
    return example.decision != "IGNORE"


def split_wordings(examples: Sequence[Example], share: float, seed: int) -> tuple[list[Example], list[Example]]:
    """(kept, held out): `share` of each category's wording families, at least one, chosen by `seed`."""
    families: dict[str, list[str]] = defaultdict(list)
    for example in examples:
        if example.wording not in families[example.category]:
            families[example.category].append(example.wording)
    rng = np.random.default_rng(seed)
    held: set[str] = set()
    for category in sorted(families):
        names = sorted(families[category])
        count = max(1, math.ceil(share * len(names))) if len(names) > 1 else 0
        held.update(rng.permutation(names)[:count].tolist())
    return [e for e in examples if e.wording not in held], [e for e in examples if e.wording in held]


def learnable(examples: Sequence[Example]) -> list[Example]:
    return [e for e in examples if e.category not in RULE_CATEGORIES]


def by_category(examples: Sequence[Example], correct: Sequence[bool]) -> dict[str, dict[str, Any]]:
    tally: dict[str, list[bool]] = defaultdict(list)
    for example, ok in zip(examples, correct, strict=True):
        tally[example.category].append(ok)
    return {c: {"n": len(v), "accuracy": round(float(np.mean(v)), 4)} for c, v in sorted(tally.items())}


def _fit(featurizer: Featurizer, examples: Sequence[Example], c: float, config: AddressivityConfig):
    model = LogisticRegression(C=c, max_iter=config.max_iter)
    model.fit(featurizer.transform([heard(e) for e in examples]), [addressed(e) for e in examples])
    return model


def train(config: AddressivityConfig) -> AddressivityModel:
    started = time.perf_counter()
    corpus = learnable(build_corpus(config.corpus_seed, config.per_wording))
    kept, test = split_wordings(corpus, config.test_share, config.split_seed)
    fitting, validation = split_wordings(kept, config.validation_share, config.split_seed + 1)
    featurizer = Featurizer(config)
    validation_x = featurizer.transform([heard(e) for e in validation])
    validation_y = np.array([addressed(e) for e in validation])
    scores = {}
    for c in config.c_grid:
        fitted = _fit(featurizer, fitting, c, config)
        scores[c] = float(np.mean(fitted.predict(validation_x) == validation_y))
    best = max(config.c_grid, key=lambda c: (scores[c], -c))  # ties: the stronger regularisation
    final = _fit(featurizer, kept, best, config)
    model = AddressivityModel(config, final.coef_[0], float(final.intercept_[0]), {})
    test_p = model.probabilities([heard(e) for e in test])
    correct = [(p >= 0.5) == addressed(e) for p, e in zip(test_p, test, strict=True)]
    model.report = {
        "examples": {"train": len(kept), "test": len(test)},
        "wordings": {
            "train": len({e.wording for e in kept}),
            "test": len({e.wording for e in test}),
        },
        "validation_accuracy_by_c": {str(c): round(s, 4) for c, s in scores.items()},
        "c": best,
        "test_accuracy": round(float(np.mean(correct)), 4),
        "test_by_category": by_category(test, correct),
        "seconds": round(time.perf_counter() - started, 1),
    }
    return model
