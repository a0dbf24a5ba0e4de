"""`mira eval arbiter`: the whole turn arbiter (rules, then a backend) on wordings the classifier never saw.

The cases are the addressivity corpus's held-out wording families (models/addressivity/train.py splits them the
same way, by the seeds saved with the weights), so the learned backend is scored only on ways of saying things
it was not trained on; the rule categories (fillers, backchannels, laughter, stop commands, the wake word, the
robot's own echo) are scored on all their families, through the rules. Each backend given is run on the same
cases, with the deterministic rules in front as in the service. Latency is `TurnArbiter.decide` per case, rules
included, on this process's one thread. The dev set in ../shared, when present, is scored too.
"""

from __future__ import annotations

import json
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mira_common.config import MiraConfig
from mira_common.paths import repo_root
from models.addressivity.corpus import CATEGORIES, RULE_CATEGORIES, Example, build_corpus
from models.addressivity.modeling import AddressivityModel
from models.addressivity.train import learnable, split_wordings
from services.cortex.arbiter import Turn, TurnArbiter, TurnContext
from services.cortex.backends import build_arbiter

DEV_SET = repo_root().parent / "shared" / "eval" / "arbitration_dev.jsonl"


@dataclass(frozen=True)
class Case:
    context: TurnContext
    expected: str | None  # None: a case to decide, not to score
    category: str
    id: str | None = None


def read_cases(path: Path) -> list[Case]:
    """Cases as JSON lines (`mira arbitrate`'s format, the dev set's): the arbiter's context and the label."""
    cases = []
    for line in path.read_text().splitlines():
        if not line.strip():
            continue
        case = json.loads(line)
        context = TurnContext(
            transcript=case["transcript"],
            playback_active=case["playback_active"],
            robot_utterance=case.get("robot_utterance", ""),
            robot_played=case.get("robot_played", ""),
            history=tuple(Turn(t["role"], t["text"]) for t in case.get("history", [])),
            affect=case.get("affect"),
        )
        cases.append(Case(context, case.get("expected"), case.get("category") or "", case.get("id")))
    return cases


def context(example: Example) -> TurnContext:
    history = tuple(Turn(role, text) for role, text in example.history)
    return TurnContext(example.transcript, example.playing, example.robot_utterance, history=history)


def held_out_cases(model: AddressivityModel) -> list[Case]:
    """The test wordings of the classifier's categories and every wording of the rules' categories."""
    config = model.config
    corpus = build_corpus(config.corpus_seed, config.per_wording)
    _, test = split_wordings(learnable(corpus), config.test_share, config.split_seed)
    ruled = [e for e in corpus if e.category in RULE_CATEGORIES]
    return [Case(context(e), e.decision, e.category) for e in [*test, *ruled]]


def dev_cases(path: Path = DEV_SET) -> list[Case]:
    return read_cases(path) if path.is_file() else []


def score(arbiter: TurnArbiter, cases: Sequence[Case]) -> dict[str, Any]:
    by_category: dict[str, list[bool]] = defaultdict(list)
    latencies = []
    for case in cases:
        verdict = arbiter.decide(case.context)
        latencies.append(verdict.latency_ms)
        by_category[case.category].append(verdict.decision.value == case.expected)
    ok = [hit for hits in by_category.values() for hit in hits]
    return {
        "n": len(ok),
        "accuracy": round(float(np.mean(ok)), 4) if ok else None,
        "by_category": {
            c: {"n": len(v), "accuracy": round(float(np.mean(v)), 4)} for c, v in sorted(by_category.items())
        },
        "latency_ms": {
            "p50": round(float(np.percentile(latencies, 50)), 3) if latencies else None,
            "p99": round(float(np.percentile(latencies, 99)), 3) if latencies else None,
        },
    }


def evaluate_arbiter(config: MiraConfig, backends: Sequence[str]) -> tuple[str, dict[str, Any]]:
    model = AddressivityModel.load(repo_root() / config.arbiter.learned_model)
    cases = held_out_cases(model)
    learned = [c for c in cases if c.category not in RULE_CATEGORIES]
    ruled = [c for c in cases if c.category in RULE_CATEGORIES]
    dev = dev_cases()
    results: dict[str, Any] = {}
    for backend in backends:
        arbiter = build_arbiter(
            config.model_copy(update={"arbiter": config.arbiter.model_copy(update={"backend": backend})})
        )
        results[backend] = {
            "held_out": score(arbiter, learned),
            "rules": score(arbiter, ruled),
            "dev": score(arbiter, dev) if dev else None,
        }
    report = {"cases": {"held_out": len(learned), "rules": len(ruled), "dev": len(dev)}, "backends": results}
    return format_table(report, backends), report


def format_table(report: dict[str, Any], backends: Sequence[str]) -> str:
    results = report["backends"]
    head = f"{'category':26}{'robot':>9}{'expected':>21}{'n':>6}" + "".join(f"{b:>10}" for b in backends)
    lines = ["Turn arbiter on held-out wordings (rules first, then the backend); accuracy per category", head]
    for case_set in ("held_out", "rules"):
        for category, first in results[backends[0]][case_set]["by_category"].items():
            playing, expected = CATEGORIES[category]
            cells = "".join(f"{results[b][case_set]['by_category'][category]['accuracy']:>10.3f}" for b in backends)
            state = "speaking" if playing else "silent"
            lines.append(f"{category:26}{state:>9}{expected:>21}{first['n']:>6}{cells}")
    for label, key in (("held-out wordings", "held_out"), ("rule categories", "rules"), ("dev set", "dev")):
        if results[backends[0]][key] is None:
            continue
        n = results[backends[0]][key]["n"]
        cells = "".join(f"{results[b][key]['accuracy']:>10.3f}" for b in backends)
        lines.append(f"{'= ' + label:56}{n:>6}{cells}")
    for percentile in ("p50", "p99"):
        cells = "".join(f"{results[b]['held_out']['latency_ms'][percentile]:>10.2f}" for b in backends)
        lines.append(f"{'decision ms ' + percentile + ' (held-out)':62}{cells}")
    return "\n".join(lines)
