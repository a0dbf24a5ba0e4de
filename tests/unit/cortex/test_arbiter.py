"""The turn arbiter: deterministic rules, the embedded classifier, safe fallbacks, the dev set."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest

from mira.cli import main
from mira_common.config import load_config
from mira_common.protocol.client import Decision, ResponseStart
from services.cortex.arbiter import ArbiterBackend, LexicalClassifier, TurnArbiter, TurnContext
from services.cortex.backchannels import Backchannels
from services.cortex.backends import build_arbiter
from tests.unit.cortex.test_controller import decision, presenting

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

CONFIG = load_config()
ARBITER = build_arbiter(CONFIG)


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
        ("Okay, okay, yeah, mm-hmm.", True, Decision.IGNORE, "backchannel"),
        ("Stop!", True, Decision.INTERRUPT_AND_REPLY, "stop_command"),
        ("Please be quiet.", True, Decision.INTERRUPT_AND_REPLY, "stop_command"),
        ("Mira.", True, Decision.INTERRUPT_AND_REPLY, "wake_word"),
        ("Hey Mira what's next", False, Decision.REPLY, "wake_word"),
        ("at the edge of a quiet forest", True, Decision.IGNORE, "self_echo"),
        ("Maria, could you pass me the salt?", True, Decision.IGNORE, "other_addressee"),
        ("Hey Emily, is dinner ready?", False, Decision.IGNORE, "other_addressee"),
    ],
)
def test_rules(transcript: str, playing: bool, expected: Decision, rule: str) -> None:
    assert decide(transcript, playing) == (expected, rule)


@pytest.mark.parametrize("opener", ["Hmm", "Um", "Yeah", "Okay", "Honestly", "Mira", "Huh", "Basically"])
def test_a_filler_or_discourse_word_before_a_comma_names_nobody(opener: str) -> None:
    assert decide(f"{opener}, what's the tallest mountain in Africa?", playing=False) in {
        (Decision.REPLY, None),
        (Decision.REPLY, "wake_word"),
    }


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


# --- the robot's own speech heard back (services/cortex/self_echo.py) ---------------------------------

LONG_STORY = (
    f"{STORY}, and every morning she ran down to the river to drink. One day she met an old turtle who told "
    "her about a hidden garden beyond the hills, where the flowers sang when the wind blew through them."
)


@pytest.mark.parametrize(
    "heard",
    [
        "at the edge of a quiet forest",
        "and the edge of the quiet forrest",  # ASR errors: two words replaced, one misspelt
        "little fox lived at the edge",
        "she ran down the river to drink",  # a word dropped
    ],
)
def test_an_echo_with_asr_errors_is_the_robots_own_words(heard: str) -> None:
    assert decide(heard, robot=LONG_STORY) == (Decision.IGNORE, "self_echo")


@pytest.mark.parametrize(
    "said",
    [
        "tell me more about the little fox",
        "what did the fox do in the forest",
        "no, I wanted the story about the turtle",
        "was the garden beyond the hills real",
        "can the flowers really sing",
    ],
)
def test_a_user_turn_that_shares_some_of_the_robots_words_is_not_echo(said: str) -> None:
    assert decide(said, robot=LONG_STORY)[1] != "self_echo"


def test_the_robot_saying_its_own_name_heard_back_is_no_wake_word() -> None:
    robot = "Hi, I'm MIRA, your robot assistant, and I can tell you the weather."
    assert decide("MIRA, your robot assistant", robot=robot) == (Decision.IGNORE, "self_echo")
    assert decide("MIRA, what's the weather?", robot=robot)[1] == "wake_word"


def test_echo_is_matched_against_what_played_lately_when_the_playhead_is_known() -> None:
    played_lately = "where the flowers sang when the wind blew through them"
    said_long_ago = "at the edge of a quiet forest"
    verdict = ARBITER.decide(TurnContext(said_long_ago, True, LONG_STORY, robot_played=played_lately))
    assert verdict.rule != "self_echo"  # those words played too long ago to be heard back now
    verdict = ARBITER.decide(TurnContext("the flowers sang when the win blew", True, LONG_STORY, played_lately))
    assert verdict.rule == "self_echo"
    for question in ("when did the wind blow", "why did the flowers sing"):  # the person's own words around ours
        assert ARBITER.decide(TurnContext(question, True, LONG_STORY, played_lately)).rule != "self_echo"


def test_a_decision_takes_under_10_ms_at_the_99th_percentile() -> None:
    said = [
        "",
        "um",
        "Stop!",
        "okay, could you stop talking please",
        "Mira, what's next",
        "No, I meant the other one.",
        "Maria, could you pass me the salt?",
        "what did the fox do in the forest after she met the old turtle",
    ]
    contexts = [TurnContext(text, playing, LONG_STORY * 3) for text in said for playing in (True, False)]
    # This thread's CPU time: the cost on one core, not the other processes sharing the machine.
    arbiter = TurnArbiter(CONFIG.arbiter, LexicalClassifier(CONFIG.arbiter.robot_name), clock=time.thread_time)
    latencies = sorted(arbiter.decide(context).latency_ms for _ in range(25) for context in contexts)
    p99 = latencies[int(0.99 * (len(latencies) - 1))]
    print(f"arbiter decision: P50 {latencies[len(latencies) // 2]:.3f} ms, P99 {p99:.3f} ms over {len(latencies)}")
    assert p99 < 10.0


def test_the_robot_never_answers_its_own_echo_but_answers_the_person() -> None:
    harness = presenting("<motion:speak> Friday works too.")
    echo = harness.say(3.0, 0.4, "Our proposal is to move the tea meeting.")  # what it just played, misheard
    harness.run(8.0)
    assert decision(harness, echo).rule == "self_echo"
    assert not harness.commands(ResponseStart, 2)  # no reply to itself
    person = harness.say(8.0, 1.2, "Why not move the team meeting to Friday?")  # some of its words, and new ones
    harness.run(14.0)
    assert decision(harness, person).rule != "self_echo"
    assert harness.commands(ResponseStart, 2)


@pytest.mark.parametrize(
    ("transcript", "robot", "rule"),
    [
        ("Mira, set a timer for five minutes.", "Okay, I've set a timer for ten minutes.", "wake_word"),
        ("That's enough, thanks.", "The tree grew so big that more than a thousand birds lived in it.", "stop_command"),
        ("set a timer for ten minutes", "Okay, I've set a timer for ten minutes.", "self_echo"),
        ("I'm Mira, a companion robot", "Hi, I'm MIRA, a companion robot.", "self_echo"),  # its own name, played
    ],
)
def test_a_command_the_robot_never_said_is_no_echo_of_it(transcript: str, robot: str, rule: str) -> None:
    assert decide(transcript, playing=True, robot=robot)[1] == rule


@pytest.mark.parametrize(
    ("heard", "only"),
    [
        ("Mhm.", True),
        ("Uh-huh, okay.", True),
        ("yeah yeah I see", True),
        ("ha ha, right", True),
        ("", False),
        ("Okay, stop.", False),
        ("Um, the moon", False),
        ("I see what you mean", False),
    ],
)
def test_backchannels_are_listener_sounds_only(heard: str, only: bool) -> None:
    assert Backchannels(CONFIG.arbiter).only(heard) is only


@pytest.mark.parametrize(
    ("heard", "nothing"),
    [
        ("", True),
        ("and", True),
        ("M-A-M.", True),  # a hum, spelled
        ("Mmmmm", True),  # a hum, held
        ("Hmmm, mm.", True),
        ("and then the", True),
        ("So. Okay.", True),
        ("No.", False),
        ("What?", False),
        ("Hey Tom", False),
        ("Can you?", False),
        ("to the moon", False),
    ],
)
def test_what_says_nothing_while_the_robot_speaks(heard: str, nothing: bool) -> None:
    assert Backchannels(CONFIG.arbiter).says_nothing(heard) is nothing
    if heard:
        verdict = ARBITER.decide(TurnContext(heard, True, STORY))
        assert (verdict.rule in {"no_content", "backchannel", "filler"}) is nothing
