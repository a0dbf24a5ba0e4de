"""A short "stop" or "wait" stops the robot's speech on the first partial transcript that has it."""

from __future__ import annotations

import pytest

from mira_common.config import load_config
from mira_common.protocol.bridge import BridgeAbort
from mira_common.protocol.client import Decision, ResponseStart, TtsStop
from services.cortex.hold import HoldPhrases
from tests.unit.cortex.scripted import Harness
from tests.unit.cortex.test_controller import decision, end_status, presenting


@pytest.mark.parametrize(
    ("said", "held"),
    [
        ("Stop.", "stop"),
        ("Um, please stop talking", "please stop talking"),  # the longest configured phrase
        ("Okay MIRA, wait", "wait"),
        ("No, no, hold on a second", "hold on"),
        ("Quiet, please.", "quiet"),
        ("Stopping by the shop later?", None),  # a word that starts like one is not one
        ("Stop by the shop later?", None),  # a stop phrase with content after it is another sentence
        ("Tell me more about Mars", None),
        ("I said stop", None),  # not at the start: the turn's arbitration decides
    ],
)
def test_stop_and_hold_phrases_open_the_utterance(said: str, held: str | None) -> None:
    assert HoldPhrases(load_config().arbiter).heard(said) == held


def stopped_at(harness: Harness, response_id: int) -> float:
    return harness.first(TtsStop, response_id)[0]


def test_stop_on_the_partial_stops_speech_before_the_turn_ends() -> None:
    harness = presenting()
    harness.say(3.0, 0.35, "Stop.", partial=(0.25, "Stop."))
    harness.run(8.0)
    assert stopped_at(harness, 1) == pytest.approx(3.25, abs=0.02)  # at the partial, not at the final (3.65 s)
    assert harness.commands(BridgeAbort, 1) and end_status(harness, 1) == "aborted"
    assert decision(harness, 2).rule == "stop_command"
    assert not harness.commands(ResponseStart, 2)  # stop means quiet: no reply
    assert harness.controller.counters["stopped_on_partial"] == 1


def test_wait_then_a_question_stops_at_once_and_answers_the_question() -> None:
    harness = presenting("<motion:speak> Mars is the fourth planet.")
    harness.say(3.0, 1.8, "Wait, what about Mars?", partial=(0.3, "Wait,"))
    harness.run(10.0)
    assert stopped_at(harness, 1) == pytest.approx(3.3, abs=0.02)  # before the gate's 450 ms
    assert harness.commands(ResponseStart, 2)  # the question is answered
    assert not harness.first(ResponseStart, 2)[1].continuation


def test_a_stop_said_to_someone_else_lets_the_robot_continue() -> None:
    harness = presenting("<motion:speak> and then it goes on.")
    utterance = harness.say(3.0, 0.6, "Stop it, honey.", partial=(0.25, "Stop it"))
    harness.run(12.0)
    assert stopped_at(harness, 1) == pytest.approx(3.25, abs=0.02)
    assert decision(harness, utterance).decision is Decision.IGNORE  # the arbiter heard it was for someone else
    assert harness.first(ResponseStart, 2)[1].continuation  # the robot picks up where it was cut


def test_a_stop_phrase_while_the_robot_is_quiet_changes_nothing_early() -> None:
    harness = Harness()
    harness.say(1.0, 0.35, "Stop.", partial=(0.25, "Stop."))
    harness.run(4.0)
    assert harness.controller.counters["stopped_on_partial"] == 0
