"""The turn arbiter: deterministic rules, the embedded classifier, safe fallbacks, the dev set."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mira.cli import main
from mira_common.config import load_config
from mira_common.protocol.client import Decision
from services.cortex.arbiter import ArbiterBackend, TurnArbiter, TurnContext
from services.cortex.backends import build_arbiter

DEV_SET = Path(__file__).resolve().parents[3].parent / "shared" / "eval" / "arbitration_dev.jsonl"
RULE_CATEGORIES = {
    "empty",
    "filler",
    "laughter",
    "backchannel",
    "stop_command",
    "wake_word",
    "wake_word_idle",
    "self_echo",
}
STORY = "Once upon a time a little fox lived at the edge of a quiet forest"

ARBITER = build_arbiter(load_config())


def decide(transcript: str, playing: bool = True, robot: str = STORY) -> tuple[Decision, str | None]:
    verdict = ARBITER.decide(TurnContext(transcript, playing, robot))
    return verdict.decision, verdict.rule


@pytest.mark.parametrize(
    ("transcript", "playing", "expected", "rule"),
    [
        ("", True, Decision.IGNORE, "empty"),
        ("Um... uh", True, Decision.IGNORE, "filler"),
        ("ha ha", False, Decision.IGNORE, "laughter"),
        ("Uh-huh.", True, Decision.IGNORE, "backchannel"),
        ("Stop!", True, Decision.INTERRUPT_AND_REPLY, "stop_command"),
        ("Please be quiet.", True, Decision.INTERRUPT_AND_REPLY, "stop_command"),
        ("Mira.", True, Decision.INTERRUPT_AND_REPLY, "wake_word"),
        ("Hey Mira what's next", False, Decision.REPLY, "wake_word"),
        ("at the edge of a quiet forest", True, Decision.IGNORE, "self_echo"),
    ],
)
def test_rules(transcript: str, playing: bool, expected: Decision, rule: str) -> None:
    assert decide(transcript, playing) == (expected, rule)


def test_a_backchannel_when_idle_is_not_a_rule_decision() -> None:
    decision, rule = decide("Yes.", playing=False, robot="Shall I set a reminder?")
    assert (decision, rule) == (Decision.REPLY, None)  # an answer to the robot's question


@pytest.mark.parametrize(
    ("transcript", "playing", "expected"),
    [
        ("Maria, could you pass me the salt?", True, Decision.IGNORE),  # a vocative naming someone else
        ("Are you hungry, sweetie?", False, Decision.IGNORE),
        ("Okay, talk to you later, bye.", True, Decision.IGNORE),  # a phone call
        ("He already paid them yesterday.", False, Decision.IGNORE),
        ("No, I meant the other forest.", True, Decision.INTERRUPT_AND_REPLY),
        ("Can you tell it faster?", True, Decision.INTERRUPT_AND_REPLY),
        ("How tall are giraffes?", False, Decision.REPLY),
        ("I had a long day at work.", False, Decision.REPLY),
        ("Hello, who are you?", False, Decision.REPLY),  # an interjection before the comma is no vocative
        ("Thanks, that was nice.", False, Decision.REPLY),
        ("Hey Tom, did you remember to feed the cat?", True, Decision.IGNORE),  # a vocative after "hey"
        ("Oh Anna, can you open the door?", True, Decision.IGNORE),
        ("Hey, can you say that again?", True, Decision.INTERRUPT_AND_REPLY),
    ],
)
def test_the_embedded_classifier_on_cases_not_in_the_dev_set(
    transcript: str, playing: bool, expected: Decision
) -> None:
    assert decide(transcript, playing)[0] is expected


class Broken:
    name = "broken"

    def classify(self, context: TurnContext, preliminary: Decision) -> tuple[Decision, str]:
        raise TimeoutError("no answer")


class Slow:
    name = "slow"

    def __init__(self, clock: list[float]) -> None:
        self.clock = clock

    def classify(self, context: TurnContext, preliminary: Decision) -> tuple[Decision, str]:
        self.clock[0] += 10.0  # ten virtual seconds
        return Decision.INTERRUPT_AND_REPLY, "late"


@pytest.mark.parametrize("playing", [True, False])
def test_backend_failure_and_timeout_fall_back_safely(playing: bool) -> None:
    config = load_config().arbiter
    safe = Decision.IGNORE if playing else Decision.REPLY
    broken: ArbiterBackend = Broken()
    verdict = TurnArbiter(config, broken).decide(TurnContext("Something ambiguous here", playing, STORY))
    assert (verdict.decision, verdict.basis) == (safe, "fallback") and "no answer" in verdict.reason
    now = [0.0]
    slow = TurnArbiter(config, Slow(now), clock=lambda: now[0])
    verdict = slow.decide(TurnContext("Something ambiguous here", playing, STORY))
    assert (verdict.decision, verdict.basis) == (safe, "fallback")


@pytest.mark.shared
@pytest.mark.skipif(not DEV_SET.exists(), reason="../shared/eval is absent")
def test_dev_set_accuracy_and_every_rule_case_by_rule(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["arbitrate", str(DEV_SET), "--json"]) == 0
    report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert report["accuracy"] >= 0.9
    for case in report["cases"]:
        if case["category"] in RULE_CATEGORIES:
            assert case["decision"] == case["expected"], case
            assert case["basis"] not in ("model", "fallback"), case  # decided by a rule
            assert case["latency_ms"] < 10
